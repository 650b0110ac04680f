#!/bin/sh
# Regenerate the README gallery (run from the repository root; needs `sleigh-roll` on PATH or
# SLEIGH_ROLL=path/to/sleigh-roll).
set -e
B=${SLEIGH_ROLL:-sleigh-roll}
D=docs/gallery
PX=840x560
$B figure --preset default --px $PX --out $D/default.png
$B figure --preset gait-plane --px $PX --out $D/gait-plane.png
$B figure --preset fig9-response-amplitude --px $PX --out $D/fig9-response-amplitude.png
$B figure --preset fig2-limit-cycle --kind figure8 --px $PX --out $D/fig2-limit-cycle-figure8.png
$B figure --preset fig8-nonlinear --kind trajectory --px $PX --out $D/fig8-nonlinear-trajectory.png
