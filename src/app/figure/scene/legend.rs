//! The key column right of the plots: one key per layer (class swatches, or a colour bar from
//! `colour_bar`), titled with its panels' letters when there are several, then the legend of
//! curves, locus, cursor and series; line styles of the series (Okabe-Ito hues, dashes).

use super::*;

/// An entry of the key column.
pub(super) enum KeyEntry {
    /// A class swatch (colour, hatched) and its label.
    Swatch(Rgb, bool, String),
    /// A line sample and its label.
    Line(Shape, String),
    /// A cross (the cursor).
    Marker(String),
}

/// A key of the key column, with its title.
pub(super) enum KeyGroup {
    /// The class swatches of a categorical layer.
    Classes(String, Vec<KeyEntry>),
    /// The colour bar of a continuous layer.
    Scale(String, Bar),
}

pub(super) const OKABE_LINES: [Rgb; 4] =
    [(0, 114, 178), (213, 94, 0), (0, 158, 115), (204, 121, 167)];

/// Dash and gap of each series, in font sizes: solid, dashed, dotted, long dashes.
pub(super) const DASHES: [Option<(f64, f64)>; 4] = [
    None,
    Some((0.9, 0.45)),
    Some((0.25, 0.35)),
    Some((1.6, 0.5)),
];

/// The panel letters of the chart panels showing `layer`: "(a, c) " (empty for one panel).
pub(super) fn panel_letters(panels: &[Panel], layer: LayerName) -> String {
    if panels.len() < 2 {
        return String::new();
    }
    let letters: Vec<String> = panels
        .iter()
        .enumerate()
        .filter(|(_, p)| matches!(&p.data, FigureData::Chart(c) if c.layer == layer))
        .map(|(k, _)| ((b'a' + (k % 26) as u8) as char).to_string())
        .collect();
    format!("({}) ", letters.join(", "))
}

/// The keys of the panels' layers: the class swatches of each categorical layer (the
/// categories present in any panel of it, in legend order) and the colour bar of each
/// continuous layer. With more than one key, each title names its panels.
pub(super) fn key_groups(panels: &[Panel], bars: &[Bar]) -> Vec<KeyGroup> {
    let mut layers: Vec<LayerName> = Vec::new();
    for p in panels {
        if let FigureData::Chart(c) = &p.data
            && !layers.contains(&c.layer)
        {
            layers.push(c.layer);
        }
    }
    let mut groups: Vec<(LayerName, KeyGroup)> = Vec::new();
    for layer in layers {
        if let Some(b) = bars.iter().find(|b| b.layer == layer) {
            groups.push((layer, KeyGroup::Scale(String::new(), b.clone())));
            continue;
        }
        if palette::layer_scale(layer).is_some() {
            continue;
        }
        let present = |label: &str| {
            panels.iter().any(|p| match &p.data {
                FigureData::Chart(c) if c.layer == layer => c
                    .chart
                    .points
                    .iter()
                    .any(|q| palette::category(q, layer).is_some_and(|(l, _)| l == label)),
                _ => false,
            })
        };
        let swatches: Vec<KeyEntry> = palette::categories(layer)
            .into_iter()
            .filter(|(label, _, _)| present(label))
            .map(|(label, colour, hatched)| {
                KeyEntry::Swatch(colour, hatched, palette::category_name(label))
            })
            .collect();
        if !swatches.is_empty() {
            groups.push((layer, KeyGroup::Classes(String::new(), swatches)));
        }
    }
    let many = groups.len() > 1;
    groups
        .into_iter()
        .map(|(layer, g)| {
            let prefix = if many {
                panel_letters(panels, layer)
            } else {
                String::new()
            };
            let title = format!("{prefix}{}", layer_label(layer));
            match g {
                KeyGroup::Classes(_, s) => KeyGroup::Classes(title, s),
                KeyGroup::Scale(_, b) => KeyGroup::Scale(title, b),
            }
        })
        .collect()
}

/// The legend: the curves, the locus, the cursor, the series, once each.
pub(super) fn legend_entries(panels: &[Panel], fs: f64) -> Vec<KeyEntry> {
    let mut out = Vec::new();
    let mut labels: Vec<String> = Vec::new();
    let mut push = |e: KeyEntry, out: &mut Vec<KeyEntry>| {
        let l = entry_label(&e).to_string();
        if !labels.contains(&l) {
            labels.push(l);
            out.push(e);
        }
    };
    let lw = (fs / 8.0).max(1.0) + 1.0;
    for p in panels {
        match &p.data {
            FigureData::Chart(c) => {
                if !c.curves.is_empty() {
                    push(
                        KeyEntry::Line(
                            line(vec![], BLACK, lw),
                            "transition curves, |λ| = 1".into(),
                        ),
                        &mut out,
                    );
                }
                if !c.locus.is_empty() {
                    push(
                        KeyEntry::Line(locus_style(vec![], fs), "mean damping ξ̄ = 0".into()),
                        &mut out,
                    );
                }
                if c.cursor.is_some() {
                    push(KeyEntry::Marker("cursor".into()), &mut out);
                }
            }
            FigureData::Lines(l) => {
                for (k, s) in l.series.iter().enumerate() {
                    push(
                        KeyEntry::Line(series_style(k, vec![], fs), s.label.clone()),
                        &mut out,
                    );
                }
            }
        }
    }
    out
}

pub(super) fn entry_label(e: &KeyEntry) -> &str {
    match e {
        KeyEntry::Swatch(_, _, l) | KeyEntry::Line(_, l) | KeyEntry::Marker(l) => l,
    }
}

pub(super) fn locus_style(points: Vec<(f64, f64)>, fs: f64) -> Shape {
    Shape::Line {
        points,
        colour: (0, 60, 170),
        width: (fs / 6.0).max(1.5),
        dash: Some((0.5 * fs, 0.4 * fs)),
        alpha: 1.0,
    }
}

pub(super) fn series_style(k: usize, points: Vec<(f64, f64)>, fs: f64) -> Shape {
    Shape::Line {
        points,
        colour: OKABE_LINES[k % OKABE_LINES.len()],
        width: (fs / 8.0).max(1.0) + 1.0,
        dash: DASHES[k % DASHES.len()].map(|(d, g)| (d * fs, g * fs)),
        alpha: 1.0,
    }
}

pub(super) fn key_width(groups: &[KeyGroup], legend: &[KeyEntry], fs: f64) -> f64 {
    let sample = 2.2 * fs;
    let mut w: f64 = 0.0;
    let row = |e: &KeyEntry| sample + 0.5 * fs + font::text_width(entry_label(e), fs) + 2.0;
    for e in legend {
        w = w.max(row(e));
    }
    for g in groups {
        match g {
            KeyGroup::Classes(_, swatches) => {
                for e in swatches {
                    w = w.max(row(e));
                }
            }
            KeyGroup::Scale(title, b) => {
                let ticks = bar_ticks(b, 8, 0.0);
                let tw = ticks
                    .iter()
                    .map(|(_, l)| font::text_width(l, fs))
                    .fold(0.0, f64::max);
                w = w.max(1.3 * fs + 0.5 * fs + tw + 0.3 * fs);
                w = w.max((font::text_width(title, fs * 0.9) + 2.0).min(14.0 * fs));
            }
        }
    }
    w
}

#[allow(clippy::too_many_arguments)]
pub(super) fn draw_key(
    sc: &mut Scene,
    groups: &[KeyGroup],
    legend: &[KeyEntry],
    fs: f64,
    x0: f64,
    x1: f64,
    top: f64,
    bottom: f64,
) {
    let width = x1 - x0;
    let mut y = top + 0.5 * fs;
    // The class keys first, then the colour bars sharing the height left above the legend.
    for g in groups {
        if let KeyGroup::Classes(title, swatches) = g {
            let start = y;
            let (lines, s) = fit(title, fs * 0.9, width, 2);
            for l in lines {
                y += font::ABOVE * s;
                sc.texts.push(text(l, (x0, y), s, Align::Left, BLACK));
                y += (font::BELOW + 0.1) * s;
            }
            y += 0.4 * fs;
            y = draw_rows(sc, swatches, fs, x0, x1, y);
            sc.bars.push(Rect {
                x0,
                x1,
                y0: start,
                y1: y,
            });
            if legend.is_empty() || groups.len() > 1 {
                y += 0.8 * fs;
            }
        }
    }
    let scales: Vec<(&String, &Bar)> = groups
        .iter()
        .filter_map(|g| match g {
            KeyGroup::Scale(t, b) => Some((t, b)),
            _ => None,
        })
        .collect();
    let legend_h = legend.len() as f64 * 1.8 * fs + 1.5 * fs;
    let bars_top = y;
    let share = (bottom - legend_h - bars_top) / scales.len().max(1) as f64;
    for (k, (title, b)) in scales.iter().enumerate() {
        let limit = bars_top + (k + 1) as f64 * share;
        y = draw_bar(sc, title, b, fs, (x0, x1), y, limit, top, bottom);
    }
    if legend.is_empty() {
        return;
    }
    let start = y;
    y = draw_rows(sc, legend, fs, x0, x1, y);
    sc.legends.push(Rect {
        x0,
        x1,
        y0: start,
        y1: y,
    });
}

/// Key rows from `y` (a swatch, line sample or cross, and its label, wrapped): the y below.
pub(super) fn draw_rows(
    sc: &mut Scene,
    entries: &[KeyEntry],
    fs: f64,
    x0: f64,
    x1: f64,
    mut y: f64,
) -> f64 {
    let width = x1 - x0;
    let sample = 2.2 * fs;
    let label_w = width - sample - 0.5 * fs;
    for e in entries {
        let (lines, s) = fit(entry_label(e), fs, label_w, 2);
        let row_h = (lines.len() as f64 * (font::ABOVE + font::BELOW + 0.05) * s).max(1.4 * fs);
        let mid = y + row_h / 2.0;
        match e {
            KeyEntry::Swatch(c, hatched, _) => {
                let r = Rect {
                    x0,
                    x1: x0 + sample,
                    y0: mid - 0.6 * fs,
                    y1: mid + 0.6 * fs,
                };
                sc.shapes.push(Shape::Fill(r, *c));
                if *hatched {
                    hatch_rect(sc, r, fs);
                }
                sc.shapes.push(Shape::Frame(r, BLACK, 1.0));
            }
            KeyEntry::Line(shape, _) => {
                let mut s2 = shape.clone();
                if let Shape::Line { points, .. } = &mut s2 {
                    *points = vec![(x0, mid), (x0 + sample, mid)];
                }
                sc.shapes.push(s2);
            }
            KeyEntry::Marker(_) => {
                cross(sc, (x0 + sample / 2.0, mid), fs);
            }
        }
        let mut ly = mid - row_h / 2.0
            + (row_h - lines.len() as f64 * (font::ABOVE + font::BELOW + 0.05) * s) / 2.0;
        for l in lines {
            ly += font::ABOVE * s;
            sc.texts
                .push(text(l, (x0 + sample + 0.5 * fs, ly), s, Align::Left, BLACK));
            ly += (font::BELOW + 0.05) * s;
        }
        y += row_h + 0.4 * fs;
    }
    y
}

pub(super) fn cross(sc: &mut Scene, (x, y): (f64, f64), fs: f64) {
    let r = 0.45 * fs;
    let w = (fs / 8.0).max(1.0) + 1.0;
    sc.shapes
        .push(line(vec![(x - r, y - r), (x + r, y + r)], BLACK, w));
    sc.shapes
        .push(line(vec![(x - r, y + r), (x + r, y - r)], BLACK, w));
}
