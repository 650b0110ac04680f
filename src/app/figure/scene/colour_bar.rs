//! Colour bars: one colour scale per continuous layer over the values of every panel showing it
//! (the amplitude layer capped at [`AMPLITUDE_CAP_RAD`]), its ticks with labelled ends, the strip
//! and the triangles marking saturated values.

use super::*;

/// The colour scale of a continuous layer, shared by the panels showing it.
#[derive(Clone)]
pub(super) struct Bar {
    pub(super) layer: LayerName,
    pub(super) map: ColorMap,
    pub(super) above: bool,
    pub(super) below: bool,
}

/// One colour scale per continuous layer, in the order the panels show them: every chart
/// panel of that layer is coloured on it, from the values of all of them (the same scale, so a
/// reader compares the panels).
pub(super) fn shared_bars(panels: &[Panel]) -> Vec<Bar> {
    let charts: Vec<&ChartFigure> = panels
        .iter()
        .filter_map(|p| match &p.data {
            FigureData::Chart(c) => Some(c),
            FigureData::Lines(_) => None,
        })
        .collect();
    let mut layers: Vec<LayerName> = Vec::new();
    for c in &charts {
        if palette::layer_scale(c.layer).is_some() && !layers.contains(&c.layer) {
            layers.push(c.layer);
        }
    }
    layers
        .into_iter()
        .filter_map(|layer| {
            let values: Vec<f64> = charts
                .iter()
                .filter(|c| c.layer == layer)
                .flat_map(|c| c.chart.points.iter())
                .filter_map(|p| palette::layer_value(p, layer))
                .collect();
            let mut map = palette::layer_map_of(values.iter().copied(), layer)?;
            if layer == LayerName::Amplitude && map.hi() > AMPLITUDE_CAP_RAD {
                let lo = if map.lo() < AMPLITUDE_CAP_RAD {
                    map.lo()
                } else {
                    AMPLITUDE_CAP_RAD / 10.0
                };
                map = ColorMap::new(lo, AMPLITUDE_CAP_RAD, map.scale(), map.palette()).ok()?;
            }
            let sat = map.saturation(values.iter().copied());
            Some(Bar {
                layer,
                above: sat.above > 0,
                below: sat.below > 0 && map.scale() == Scale::Linear,
                map,
            })
        })
        .collect()
}

/// Ticks of a colour bar: the map's ticks plus both ends (labelled with their values unless a
/// tick is nearer than `sep` along the bar, at least 0.08 of it), as (t in [0, 1], label).
pub(super) fn bar_ticks(b: &Bar, n: usize, sep: f64) -> Vec<(f64, String)> {
    let log = b.map.scale() == Scale::Log10;
    let ticks = b.map.ticks(n);
    // (t, value, label): a log bar's labels are made below, all in one style.
    let mut t: Vec<(f64, f64, String)> = ticks
        .into_iter()
        .map(|k| (k.t, k.value, clean_label(&k.label)))
        .collect();
    for (end, v) in [(0.0, b.map.lo()), (1.0, b.map.hi())] {
        if t.iter().all(|(p, _, _)| (p - end).abs() > sep.max(0.08)) {
            let step = (b.map.hi() - b.map.lo()) / 100.0;
            t.push((end, v, tick_label(v, step)));
        }
    }
    t.sort_by(|a, b| a.0.total_cmp(&b.0));
    if log {
        let values: Vec<f64> = t.iter().map(|x| x.1).collect();
        for (x, l) in t.iter_mut().zip(log_labels(&values)) {
            x.2 = l;
        }
    }
    t.into_iter().map(|(p, _, l)| (p, l)).collect()
}

/// Two significant digits, no trailing zeros.
pub(super) fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let step = 10f64.powf(v.abs().log10().floor() - 1.0);
    tick_label((v / step).round() * step, step)
}

pub(super) fn clean_label(l: &str) -> String {
    let l = if l.contains('.') && !l.contains('e') {
        l.trim_end_matches('0').trim_end_matches('.')
    } else {
        l
    };
    let l = if l == "-0" { "0" } else { l };
    l.replace('-', "−")
}

/// A colour bar from `y` (its title, the strip, its ticks and saturation marks), its strip
/// ending above `limit`: the y where the next key starts.
#[allow(clippy::too_many_arguments)]
pub(super) fn draw_bar(
    sc: &mut Scene,
    title: &str,
    b: &Bar,
    fs: f64,
    (x0, x1): (f64, f64),
    mut y: f64,
    limit: f64,
    top: f64,
    bottom: f64,
) -> f64 {
    let width = x1 - x0;
    let (lines, s) = fit(title, fs * 0.9, width, 3);
    let start = y;
    for l in lines {
        y += font::ABOVE * s;
        sc.texts.push(text(l, (x0, y), s, Align::Left, BLACK));
        y += (font::BELOW + 0.1) * s;
    }
    // The strip, leaving room below for the saturation mark.
    let tri = 0.9 * fs;
    let y_top = y + 0.6 * fs + if b.above { tri } else { 0.0 };
    let y_bot = (limit - if b.below { tri } else { 0.0 })
        .min(y_top + 0.7 * (bottom - top))
        .max(y_top + 4.0 * fs);
    let strip = Rect {
        x0,
        x1: x0 + 1.3 * fs,
        y0: y_top,
        y1: y_bot,
    };
    let steps = 160;
    for k in 0..steps {
        let (a, c) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
        let r = Rect {
            x0: strip.x0,
            x1: strip.x1,
            y0: strip.y1 - c * strip.h(),
            y1: strip.y1 - a * strip.h() + 0.5,
        };
        sc.shapes
            .push(Shape::Fill(r, palette::bar_rgb(&b.map, (a + c) / 2.0)));
    }
    sc.shapes.push(Shape::Frame(strip, BLACK, 1.0));
    let n = ((strip.h() / (2.2 * fs)) as usize).max(2);
    for (t, l) in bar_ticks(b, n, 1.5 * fs / strip.h()) {
        let ty = strip.y1 - t * strip.h();
        sc.shapes.push(line(
            vec![(strip.x1, ty), (strip.x1 + 0.4 * fs, ty)],
            BLACK,
            1.0,
        ));
        sc.texts.push(text(
            l,
            (strip.x1 + 0.6 * fs, ty - 0.25 * fs),
            fs,
            Align::Left,
            BLACK,
        ));
    }
    let mut marks = Rect { ..strip };
    if b.above {
        let c = palette::bar_rgb(&b.map, 1.0);
        let pts = [
            (strip.x0, strip.y0),
            (strip.x1, strip.y0),
            ((strip.x0 + strip.x1) / 2.0, strip.y0 - tri),
        ];
        sc.shapes.push(Shape::Triangle(pts, c));
        sc.shapes
            .push(line(vec![pts[0], pts[2], pts[1]], BLACK, 1.0));
        sc.texts.push(text(
            "saturated",
            (strip.x1 + 0.6 * fs, strip.y0 - tri - 0.1 * fs),
            fs * 0.8,
            Align::Left,
            GREY,
        ));
        marks.y0 = strip.y0 - tri - 0.4 * fs;
    }
    if b.below {
        let c = palette::bar_rgb(&b.map, 0.0);
        let pts = [
            (strip.x0, strip.y1),
            (strip.x1, strip.y1),
            ((strip.x0 + strip.x1) / 2.0, strip.y1 + tri),
        ];
        sc.shapes.push(Shape::Triangle(pts, c));
        sc.shapes
            .push(line(vec![pts[0], pts[2], pts[1]], BLACK, 1.0));
        marks.y1 = strip.y1 + tri;
    }
    sc.bars.push(Rect {
        x0: strip.x0,
        x1,
        y0: start,
        y1: marks.y1,
    });
    y = marks.y1 + 1.2 * fs;
    y
}
