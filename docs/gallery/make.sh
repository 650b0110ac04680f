#!/bin/sh
# Regenerate the README gallery: `sh docs/gallery/make.sh` from the repository root (needs
# `sleigh-roll` on PATH, or SLEIGH_ROLL=target/release/sleigh-roll). The test
# `gallery_images_are_what_the_code_draws` (tests/cli_figure.rs) runs every `$B figure` line
# below and compares the decoded pixels with the committed images.
set -e
B=${SLEIGH_ROLL:-sleigh-roll}
D=docs/gallery
PX=840x560
$B figure --preset default --px $PX --out $D/default.png
$B figure --preset gait-plane --px $PX --out $D/gait-plane.png
$B figure --preset fig9-response-amplitude --px $PX --out $D/fig9-response-amplitude.png
$B figure --preset fig2-limit-cycle --kind figure8 --px $PX --out $D/fig2-limit-cycle-figure8.png
$B figure --preset fig8-nonlinear --kind trajectory --px $PX --out $D/fig8-nonlinear-trajectory.png
$B figure --preset fig4a-periodic-damping,fig4b-periodic-damping,fig4c-periodic-damping --px 1200x520 --out $D/fig4-periodic-damping.png
$B figure --preset fig6-linear-response --kind trajectory --px $PX --out $D/fig6-linear-response-log.png
