//! What a panel draws inside its plot rectangle: a chart (class fills by marching squares on the
//! grid and on the refined squares' sub-grids, heat-map cells, hatching of the unstable
//! classes, transition curves, the xi_bar = 0 locus, the cursor) or a line figure (grid lines
//! and clipped series).

use super::*;

/// Diagonal hatching over a rectangle (the key's swatch).
pub(super) fn hatch_rect(sc: &mut Scene, r: Rect, fs: f64) {
    let step = hatch_step(fs);
    let mut c = (r.x0 + r.y0) - (r.x0 + r.y0).rem_euclid(step);
    while c < r.x1 + r.y1 {
        // The line x + y = c inside r.
        let xa = (c - r.y1).max(r.x0);
        let xb = (c - r.y0).min(r.x1);
        if xb > xa {
            sc.shapes
                .push(hatch_line(vec![(xa, c - xa), (xb, c - xb)], fs));
        }
        c += step;
    }
}

pub(super) fn hatch_step(fs: f64) -> f64 {
    (0.5 * fs).max(4.0)
}

/// The stroke width of the hatching, px.
pub(super) fn hatch_width(fs: f64) -> f64 {
    (fs / 12.0).max(1.0)
}

/// A hatch stroke (the only translucent lines of a figure).
pub(super) fn hatch_line(points: Vec<(f64, f64)>, fs: f64) -> Shape {
    Shape::Line {
        points,
        colour: (0, 0, 0),
        width: hatch_width(fs),
        dash: None,
        alpha: 0.55,
    }
}

/// The colour of a chart point on a panel's layer.
pub(super) fn point_rgb(p: &ChartPoint, layer: LayerName, bar: Option<&Bar>) -> (Rgb, bool) {
    if let Some((label, k)) = palette::category(p, layer) {
        return (k, palette::hatched(label));
    }
    if p.class == Class::Unreachable {
        return (palette::class_rgb(p.class), false);
    }
    match (palette::layer_value(p, layer), bar) {
        (Some(v), Some(b)) if b.layer == layer => {
            (palette::map_rgb(&b.map, v).unwrap_or(UNDEFINED), false)
        }
        _ => (UNDEFINED, false),
    }
}

/// A refined square's sub-squares per side and its sub-nodes' colours (row-major).
type SubGrid = (usize, Vec<(Rgb, bool)>);

pub(super) fn draw_chart(sc: &mut Scene, c: &ChartFigure, plot: Rect, bars: &[Bar], fs: f64) {
    let bar = bars.iter().find(|b| b.layer == c.layer);
    let spec = &c.chart.spec;
    let (nx, ny) = (spec.n_delta, spec.n_epsilon);
    let (x0, x1) = spec.delta;
    let (y0, y1) = spec.epsilon;
    let to_px = |x: f64, y: f64| {
        (
            plot.x0 + (x - x0) / (x1 - x0) * plot.w(),
            plot.y1 - (y - y0) / (y1 - y0) * plot.h(),
        )
    };
    if nx >= 2 && ny >= 2 && c.chart.points.len() == nx * ny {
        let cols: Vec<(Rgb, bool)> = c
            .chart
            .points
            .iter()
            .map(|p| point_rgb(p, c.layer, bar))
            .collect();
        let at = |i: usize, j: usize| cols[j * nx + i];
        let node = |i: usize, j: usize| to_px(spec.delta_at(i), spec.epsilon_at(j));
        // Refined squares: their sub-grids' colours, by lower-left node.
        let refined: std::collections::HashMap<(usize, usize), SubGrid> = c
            .refined
            .iter()
            .filter(|r| r.at.0 + 1 < nx && r.at.1 + 1 < ny && r.points.len() == (r.n + 1).pow(2))
            .map(|r| {
                let sub = r
                    .points
                    .iter()
                    .map(|p| point_rgb(p, c.layer, bar))
                    .collect();
                (r.at, (r.n, sub))
            })
            .collect();
        let sub_node = |(i, j): (usize, usize), n: usize, a: usize, b: usize| {
            let f = |k: usize| k as f64 / n as f64;
            let x = spec.delta_at(i) + (spec.delta_at(i + 1) - spec.delta_at(i)) * f(a);
            let y = spec.epsilon_at(j) + (spec.epsilon_at(j + 1) - spec.epsilon_at(j)) * f(b);
            to_px(x, y)
        };
        let categorical = palette::layer_scale(c.layer).is_none();
        if categorical {
            let mut regions = Vec::new();
            let pts = &c.chart.points;
            let located = &c.crossings;
            let u = located.n;
            let edge = |(a, b): (usize, usize), (p, q): (usize, usize)| {
                located
                    .get((a * u, b * u), (p * u, q * u))
                    .unwrap_or_else(|| crossing(&pts[b * nx + a], &pts[q * nx + p], c.layer))
            };
            squares(
                sc,
                (nx, ny),
                &at,
                &node,
                &edge,
                &|i, j| refined.contains_key(&(i, j)),
                &mut regions,
            );
            for r in &c.refined {
                let Some((n, sub)) = refined.get(&r.at) else {
                    continue;
                };
                let (n, ij) = (*n, r.at);
                let m = n + 1;
                let node = |a: usize, b: usize| (ij.0 * n + a, ij.1 * n + b);
                let edge = |(a, b): (usize, usize), (p, q): (usize, usize)| {
                    located
                        .get(node(a, b), node(p, q))
                        .filter(|_| located.n == n)
                        .unwrap_or_else(|| {
                            crossing(&r.points[b * m + a], &r.points[q * m + p], c.layer)
                        })
                };
                squares(
                    sc,
                    (m, m),
                    &|a, b| sub[b * m + a],
                    &|a, b| sub_node(ij, n, a, b),
                    &edge,
                    &|_, _| false,
                    &mut regions,
                );
            }
            hatch_regions(sc, &regions, fs);
        } else {
            cells(sc, c, nx, ny, &at, &plot, &to_px);
            // Each sub-node's colour on its sub-cell, inside the square.
            for (ij, (n, sub)) in c
                .refined
                .iter()
                .filter_map(|r| refined.get(&r.at).map(|v| (r.at, v)))
            {
                let n = *n;
                let (lo, hi) = (sub_node(ij, n, 0, n), sub_node(ij, n, n, 0));
                for b in 0..=n {
                    for a in 0..=n {
                        let (p, q) = (
                            sub_node(ij, n, a.saturating_sub(1), b + 1),
                            sub_node(ij, n, (a + 1).min(n), b.saturating_sub(1)),
                        );
                        let here = sub_node(ij, n, a, b);
                        let half = |u: f64, v: f64| (u + v) / 2.0;
                        let r = Rect {
                            x0: if a == 0 { here.0 } else { half(p.0, here.0) }.max(lo.0),
                            x1: if a == n { here.0 } else { half(q.0, here.0) }.min(hi.0) + 0.5,
                            y0: if b == n { here.1 } else { half(p.1, here.1) }.max(lo.1),
                            y1: if b == 0 { here.1 } else { half(q.1, here.1) }.min(hi.1) + 0.5,
                        };
                        if r.x1 > r.x0 && r.y1 > r.y0 {
                            sc.shapes.push(Shape::Fill(r, sub[b * (n + 1) + a].0));
                        }
                    }
                }
            }
        }
        // Hatching of the hatched categories, sampled along each line (bilinear on the
        // sub-grid inside a refined square).
        let hatch_any =
            cols.iter().any(|c| c.1) || refined.values().any(|(_, s)| s.iter().any(|c| c.1));
        if hatch_any && !categorical {
            let bilinear = |h: &dyn Fn(usize, usize) -> f64, u: f64, v: f64| {
                h(0, 0) * (1.0 - u) * (1.0 - v)
                    + h(1, 0) * u * (1.0 - v)
                    + h(0, 1) * (1.0 - u) * v
                    + h(1, 1) * u * v
            };
            hatch_field(sc, plot, fs, |px, py| {
                let fx = (px - plot.x0) / plot.w() * (x1 - x0) + x0;
                let fy = (plot.y1 - py) / plot.h() * (y1 - y0) + y0;
                let gi = ((fx - spec.delta.0) / (spec.delta.1 - spec.delta.0) * (nx - 1) as f64)
                    .clamp(0.0, (nx - 1) as f64);
                let gj = ((fy - spec.epsilon.0) / (spec.epsilon.1 - spec.epsilon.0)
                    * (ny - 1) as f64)
                    .clamp(0.0, (ny - 1) as f64);
                let (i, j) = ((gi as usize).min(nx - 2), (gj as usize).min(ny - 2));
                let (u, v) = (gi - i as f64, gj - j as f64);
                let on = |c: (Rgb, bool)| if c.1 { 1.0 } else { 0.0 };
                if !categorical {
                    return on(at(gi.round() as usize, gj.round() as usize)) > 0.5;
                }
                if let Some((n, sub)) = refined.get(&(i, j)) {
                    let n = *n;
                    let (su, sv) = (u * n as f64, v * n as f64);
                    let (a, b) = ((su as usize).min(n - 1), (sv as usize).min(n - 1));
                    let h = |da: usize, db: usize| on(sub[(b + db) * (n + 1) + a + da]);
                    return bilinear(&h, su - a as f64, sv - b as f64) >= 0.5;
                }
                let h = |da: usize, db: usize| on(at(i + da, j + db));
                bilinear(&h, u, v) >= 0.5
            });
        }
    }
    let lw = (fs / 8.0).max(1.0) + 1.0;
    let window = ((x0, x1), (y0, y1));
    for s in &c.curves {
        for piece in clip_polyline(&s.points, window) {
            let pts = piece.into_iter().map(|(x, y)| to_px(x, y)).collect();
            sc.shapes.push(line(pts, BLACK, lw));
        }
    }
    for chain in chain_segments(&c.locus) {
        for piece in clip_polyline(&chain, window) {
            let pts = piece.into_iter().map(|(x, y)| to_px(x, y)).collect();
            sc.shapes.push(locus_style(pts, fs));
        }
    }
    if let Some(cur) = c.cursor
        && cur.0 >= x0
        && cur.0 <= x1
        && cur.1 >= y0
        && cur.1 <= y1
    {
        cross(sc, to_px(cur.0, cur.1), fs);
    }
}

/// Where a class boundary crosses the grid edge from point `p` to point `q`, as a fraction of
/// the edge from `p`: the zero of the verdict's continuous indicator
/// ([`boundary::indicator_crossing`]), the midpoint where none changes sign (a crossing
/// located by bisection, [`boundary::Crossings`], takes precedence when drawing).
pub(super) fn crossing(p: &ChartPoint, q: &ChartPoint, layer: LayerName) -> f64 {
    super::super::boundary::indicator_crossing(p, q, layer).unwrap_or(0.5)
}

/// Categorical fill on the squares between the `nx` x `ny` grid nodes: a square whose four
/// corners agree is one colour (runs along x merged); a square of two colours is split by
/// marching squares at the points where the boundary crosses its edges (`cross`, from the
/// first node of an edge, [`crossing`]), so boundaries run along the interpolated zero of the
/// verdict, not in steps of a cell. The regions of hatched colours, exactly, are pushed on
/// `hatched` (polygons in px).
pub(super) fn squares(
    sc: &mut Scene,
    (nx, ny): (usize, usize),
    at: &dyn Fn(usize, usize) -> (Rgb, bool),
    node: &dyn Fn(usize, usize) -> (f64, f64),
    cross: &dyn Fn((usize, usize), (usize, usize)) -> f64,
    skip: &dyn Fn(usize, usize) -> bool,
    hatched: &mut Vec<Vec<(f64, f64)>>,
) {
    for j in 0..ny - 1 {
        let mut i = 0;
        while i < nx - 1 {
            let corners = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
            let c0 = corners[0].0;
            if corners.iter().all(|c| c.0 == c0) {
                let mut k = i + 1;
                while k < nx - 1 && at(k + 1, j).0 == c0 && at(k + 1, j + 1).0 == c0 {
                    k += 1;
                }
                let (a, b) = (node(i, j + 1), node(k, j));
                sc.shapes.push(Shape::Fill(
                    Rect {
                        x0: a.0,
                        y0: a.1,
                        x1: b.0 + 0.5,
                        y1: b.1 + 0.5,
                    },
                    c0,
                ));
                if corners[0].1 {
                    hatched.push(vec![a, (b.0, a.1), b, (a.0, b.1)]);
                }
                i = k;
                continue;
            }
            if skip(i, j) {
                i += 1;
                continue;
            }
            let idx = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let pos = idx.map(|(a, b)| node(a, b));
            // The boundary's crossing of the edge from corner a to corner b.
            let edge = |a: usize, b: usize| {
                let t = cross(idx[a], idx[b]);
                (
                    pos[a].0 + t * (pos[b].0 - pos[a].0),
                    pos[a].1 + t * (pos[b].1 - pos[a].1),
                )
            };
            let mut distinct: Vec<Rgb> = corners.iter().map(|c| c.0).collect();
            distinct.dedup();
            if distinct.first() == distinct.last() && distinct.len() > 1 {
                distinct.pop();
            }
            let mut uniq = distinct.clone();
            uniq.sort();
            uniq.dedup();
            if uniq.len() == 2 {
                // The background: corner 0's colour on the whole square, the other's region
                // on top (corners of it and the crossings where the colour changes).
                let bg = corners[0];
                let fg_rgb = if uniq[0] == bg.0 { uniq[1] } else { uniq[0] };
                let fg = *corners.iter().find(|c| c.0 == fg_rgb).unwrap_or(&bg);
                sc.shapes.push(Shape::Polygon(pos.to_vec(), bg.0));
                let walk = |colour: Rgb| {
                    let mut poly = Vec::new();
                    for k in 0..4 {
                        let n = (k + 1) % 4;
                        if corners[k].0 == colour {
                            poly.push(pos[k]);
                        }
                        if (corners[k].0 == colour) != (corners[n].0 == colour) {
                            poly.push(edge(k, n));
                        }
                    }
                    poly
                };
                let fg_poly = walk(fg.0);
                if fg.1 {
                    hatched.push(fg_poly.clone());
                }
                if bg.1 {
                    // Corner 0's region: the complement of the other's, two corner
                    // triangles when the colours alternate (the other's region joins them).
                    if corners[0].0 == corners[2].0 && corners[1].0 == corners[3].0 {
                        hatched.push(vec![pos[0], edge(0, 1), edge(3, 0)]);
                        hatched.push(vec![pos[2], edge(2, 3), edge(1, 2)]);
                    } else {
                        hatched.push(walk(bg.0));
                    }
                }
                sc.shapes.push(Shape::Polygon(fg_poly, fg.0));
            } else {
                // Three or four colours: each corner's quarter, up to the crossings on its
                // edges and the centre.
                let centre = (
                    pos.iter().map(|p| p.0).sum::<f64>() / 4.0,
                    pos.iter().map(|p| p.1).sum::<f64>() / 4.0,
                );
                for k in 0..4 {
                    let (p, n) = ((k + 3) % 4, (k + 1) % 4);
                    let quarter = vec![pos[k], edge(k, n), centre, edge(p, k)];
                    if corners[k].1 {
                        hatched.push(quarter.clone());
                    }
                    sc.shapes.push(Shape::Polygon(quarter, corners[k].0));
                }
            }
            i += 1;
        }
    }
}

/// 45-degree hatching clipped to `regions` (polygons in px, the hatched classes' regions):
/// each hatch line's intersections with every region, merged along the line and shortened
/// by half the stroke width at each end, so no stroke reaches outside its region.
pub(super) fn hatch_regions(sc: &mut Scene, regions: &[Vec<(f64, f64)>], fs: f64) {
    let step = hatch_step(fs);
    let mut lines: std::collections::BTreeMap<i64, Vec<(f64, f64)>> = Default::default();
    for poly in regions.iter().filter(|p| p.len() >= 3) {
        let sums = poly.iter().map(|p| p.0 + p.1);
        let lo = sums.clone().fold(f64::INFINITY, f64::min);
        let hi = sums.fold(f64::NEG_INFINITY, f64::max);
        for m in (lo / step).ceil() as i64..=(hi / step).floor() as i64 {
            let c = m as f64 * step;
            // x where the line x + y = c crosses each edge (even-odd pairs).
            let mut xs: Vec<f64> = Vec::new();
            for k in 0..poly.len() {
                let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
                let (sp, sq) = (p.0 + p.1 - c, q.0 + q.1 - c);
                if (sp > 0.0) != (sq > 0.0) {
                    xs.push(p.0 + (q.0 - p.0) * sp / (sp - sq));
                }
            }
            xs.sort_by(f64::total_cmp);
            for pair in xs.chunks_exact(2) {
                if pair[1] > pair[0] {
                    lines.entry(m).or_default().push((pair[0], pair[1]));
                }
            }
        }
    }
    let width = hatch_width(fs);
    // Half the stroke width along the line (at 45 degrees), in x.
    let inset = 0.5 * width / std::f64::consts::SQRT_2;
    for (m, mut spans) in lines {
        let c = m as f64 * step;
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut merged: Vec<(f64, f64)> = Vec::new();
        for (a, b) in spans {
            match merged.last_mut() {
                Some(last) if a <= last.1 + 1e-6 => last.1 = last.1.max(b),
                _ => merged.push((a, b)),
            }
        }
        for (a, b) in merged {
            let (a, b) = (a + inset, b - inset);
            if b > a {
                sc.shapes.push(hatch_line(vec![(a, c - a), (b, c - b)], fs));
            }
        }
    }
}

/// A continuous layer: one cell per grid node (runs of equal colour along x merged).
pub(super) fn cells(
    sc: &mut Scene,
    c: &ChartFigure,
    nx: usize,
    ny: usize,
    at: &dyn Fn(usize, usize) -> (Rgb, bool),
    plot: &Rect,
    to_px: &dyn Fn(f64, f64) -> (f64, f64),
) {
    let spec = &c.chart.spec;
    let edge = |n: usize, lo: f64, hi: f64, f: &dyn Fn(usize) -> f64| -> Vec<f64> {
        let mut e = vec![lo];
        for i in 1..n {
            e.push(0.5 * (f(i - 1) + f(i)));
        }
        e.push(hi);
        e
    };
    let ex = edge(nx, spec.delta.0, spec.delta.1, &|i| spec.delta_at(i));
    let ey = edge(ny, spec.epsilon.0, spec.epsilon.1, &|j| spec.epsilon_at(j));
    for j in 0..ny {
        let mut i = 0;
        while i < nx {
            let col = at(i, j).0;
            let mut k = i + 1;
            while k < nx && at(k, j).0 == col {
                k += 1;
            }
            let (a, b) = (to_px(ex[i], ey[j + 1]), to_px(ex[k], ey[j]));
            sc.shapes.push(Shape::Fill(
                Rect {
                    x0: a.0.max(plot.x0),
                    y0: a.1.max(plot.y0),
                    x1: (b.0 + 0.5).min(plot.x1),
                    y1: (b.1 + 0.5).min(plot.y1),
                },
                col,
            ));
            i = k;
        }
    }
}

/// 45-degree hatching over the part of the plot where `inside` holds, sampled every pixel
/// along each line.
pub(super) fn hatch_field(sc: &mut Scene, plot: Rect, fs: f64, inside: impl Fn(f64, f64) -> bool) {
    let step = hatch_step(fs);
    let mut c = (plot.x0 + plot.y0) - (plot.x0 + plot.y0).rem_euclid(step) + step;
    while c < plot.x1 + plot.y1 {
        let xa = (c - plot.y1).max(plot.x0);
        let xb = (c - plot.y0).min(plot.x1);
        let mut run: Option<f64> = None;
        let mut x = xa;
        while x <= xb {
            let on = inside(x, c - x);
            match (on, run) {
                (true, None) => run = Some(x),
                (false, Some(s)) => {
                    sc.shapes.push(hatch_line(vec![(s, c - s), (x, c - x)], fs));
                    run = None;
                }
                _ => {}
            }
            x += 1.0;
        }
        if let Some(s) = run {
            sc.shapes
                .push(hatch_line(vec![(s, c - s), (xb, c - xb)], fs));
        }
        c += step;
    }
}

/// Join marching-squares segments that share end points into polylines (so a dashed line
/// has a continuous dash pattern).
pub(super) fn chain_segments(segs: &[[(f64, f64); 2]]) -> Vec<Vec<(f64, f64)>> {
    use std::collections::HashMap;
    let key = |p: (f64, f64)| ((p.0 * 1e7).round() as i64, (p.1 * 1e7).round() as i64);
    let mut by_end: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (k, s) in segs.iter().enumerate() {
        by_end.entry(key(s[0])).or_default().push(k);
        by_end.entry(key(s[1])).or_default().push(k);
    }
    let mut used = vec![false; segs.len()];
    let mut out = Vec::new();
    for start in 0..segs.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut chain = std::collections::VecDeque::from(vec![segs[start][0], segs[start][1]]);
        for forward in [true, false] {
            loop {
                let end = if forward {
                    *chain.back().unwrap()
                } else {
                    *chain.front().unwrap()
                };
                let next = by_end
                    .get(&key(end))
                    .and_then(|v| v.iter().copied().find(|&k| !used[k]));
                let Some(k) = next else { break };
                used[k] = true;
                let s = segs[k];
                let other = if key(s[0]) == key(end) { s[1] } else { s[0] };
                if forward {
                    chain.push_back(other);
                } else {
                    chain.push_front(other);
                }
            }
        }
        out.push(chain.into_iter().collect());
    }
    out
}

pub(super) fn draw_lines(
    sc: &mut Scene,
    panel: usize,
    l: &LineFigure,
    plot: Rect,
    a: &PanelAxes,
    log_y: bool,
    fs: f64,
) {
    // Light grid at the ticks.
    for (v, _) in a.x.ticks(((plot.w() / (6.0 * fs)) as usize).max(2)) {
        let x = px_of(&a.x, v, plot.x0, plot.x1);
        sc.shapes
            .push(line(vec![(x, plot.y0), (x, plot.y1)], (225, 225, 225), 1.0));
    }
    for (v, _) in a.y.ticks(((plot.h() / (2.2 * fs)) as usize).max(2)) {
        let y = px_of(&a.y, v, plot.y1, plot.y0);
        sc.shapes
            .push(line(vec![(plot.x0, y), (plot.x1, y)], (225, 225, 225), 1.0));
    }
    let window = ((a.x.lo, a.x.hi), (a.y.lo, a.y.hi));
    for (k, (label, pts)) in plotted(l, log_y).into_iter().enumerate() {
        let mut drawn = Vec::new();
        for piece in clip_polyline(&pts, window) {
            let px: Vec<(f64, f64)> = piece
                .into_iter()
                .map(|(x, y)| {
                    (
                        px_of(&a.x, x, plot.x0, plot.x1),
                        px_of(&a.y, y, plot.y1, plot.y0),
                    )
                })
                .collect();
            drawn.extend(px.iter().copied());
            sc.shapes.push(series_style(k, px, fs));
        }
        sc.series.push(DrawnSeries {
            panel,
            label,
            points: drawn,
        });
    }
}

/// The parts of a polyline inside the window (Liang-Barsky clipping of each segment).
pub fn clip_polyline(
    points: &[(f64, f64)],
    ((x0, x1), (y0, y1)): ((f64, f64), (f64, f64)),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut inside = true;
        for (p, q) in [
            (-dx, a.0 - x0),
            (dx, x1 - a.0),
            (-dy, a.1 - y0),
            (dy, y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    inside = false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !inside || t0 > t1 {
            if current.len() >= 2 {
                out.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        // Unclipped ends stay exact (so consecutive segments join).
        let start = if t0 == 0.0 {
            a
        } else {
            (a.0 + t0 * dx, a.1 + t0 * dy)
        };
        let end = if t1 == 1.0 {
            b
        } else {
            (a.0 + t1 * dx, a.1 + t1 * dy)
        };
        if current.last() != Some(&start) {
            if current.len() >= 2 {
                out.push(std::mem::take(&mut current));
            }
            current = vec![start];
        }
        current.push(end);
        if t1 < 1.0 {
            out.push(std::mem::take(&mut current));
        }
    }
    if current.len() >= 2 {
        out.push(current);
    }
    out
}
