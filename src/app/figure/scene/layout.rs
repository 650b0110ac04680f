//! The figure's layout: the canvas, the title and caption, the notes at the bottom, the key
//! column, and the grid of panels ((a), (b), ... with their titles), whose plots are aligned
//! per row and column and share the axes their neighbours have.

use super::*;

/// Lay out the panels in `rows` x `cols`.
pub fn layout(panels: &[Panel], opts: &FigureOptions) -> Scene {
    let (w, h) = (opts.size.0 as f64, opts.size.1 as f64);
    let fs = font_px(opts.size);
    let m = (0.7 * fs).round();
    let mut sc = Scene {
        size: opts.size,
        ..Scene::default()
    };
    sc.shapes.push(Shape::Fill(
        Rect {
            x0: 0.0,
            y0: 0.0,
            x1: w,
            y1: h,
        },
        (255, 255, 255),
    ));
    let n = panels.len().max(1);
    let (rows, cols) = opts.layout.unwrap_or(if n == 1 {
        (1, 1)
    } else if n <= 3 {
        (1, n)
    } else {
        (n.div_ceil(2), 2)
    });
    // Title and caption, centred, wrapped to the width.
    let mut y = m;
    let (lines, ts) = fit(&opts.title, fs * 1.3, w - 2.0 * m, 2);
    for l in lines {
        y += font::ABOVE * ts;
        sc.texts
            .push(text(l, (w / 2.0, y), ts, Align::Center, BLACK));
        y += (font::BELOW + 0.1) * ts;
    }
    if !opts.subtitle.is_empty() {
        let (lines, cs) = fit(&opts.subtitle, fs * 0.85, w - 2.0 * m, 2);
        for l in lines {
            y += font::ABOVE * cs;
            sc.texts
                .push(text(l, (w / 2.0, y), cs, Align::Center, GREY));
            y += (font::BELOW + 0.15) * cs;
        }
    }
    let top = y + 0.4 * fs;
    // Notes at the bottom, wrapped.
    let mut notes: Vec<String> = Vec::new();
    for p in panels {
        let ns = match &p.data {
            FigureData::Chart(c) => &c.notes,
            FigureData::Lines(l) => &l.notes,
        };
        for note in ns {
            if !notes.contains(note) {
                notes.push(note.clone());
            }
        }
    }
    let ns = fs * 0.8;
    let mut note_lines = Vec::new();
    for note in &notes {
        note_lines.extend(fit(note, ns, w - 2.0 * m, 3).0);
    }
    let bottom = h - m - note_lines.len() as f64 * (font::ABOVE + font::BELOW + 0.1) * ns;
    let mut ny = bottom + 0.2 * fs;
    for l in note_lines {
        ny += font::ABOVE * ns;
        sc.texts.push(text(l, (m, ny), ns, Align::Left, GREY));
        ny += (font::BELOW + 0.1) * ns;
    }
    // The key column: one key per layer (class swatches or a colour bar), then the legend.
    let bars = shared_bars(panels);
    let groups = key_groups(panels, &bars);
    let entries = legend_entries(panels, fs);
    let col_max = (0.3 * w).max(6.0 * fs);
    let key_w = key_width(&groups, &entries, fs).min(col_max);
    let gap = fs;
    let grid = Rect {
        x0: m,
        y0: top,
        x1: w - m - key_w - gap,
        y1: bottom,
    };
    draw_key(
        &mut sc,
        &groups,
        &entries,
        fs,
        grid.x1 + gap,
        w - m,
        top,
        bottom,
    );
    // Shared axes: the same labels and windows in every panel.
    let axes: Vec<PanelAxes> = panels
        .iter()
        .map(|p| panel_axes(&p.data, opts.log_y))
        .collect();
    // A panel leaves out its x tick labels and title when the panel below has the same x axis,
    // and its y labels when the panel to its left has the same y axis.
    let same_x = |a: &PanelAxes, b: &PanelAxes| {
        a.labels.0 == b.labels.0
            && (a.x.lo - b.x.lo).abs() < 1e-12
            && (a.x.hi - b.x.hi).abs() < 1e-12
    };
    let same_y = |a: &PanelAxes, b: &PanelAxes| {
        a.labels.1 == b.labels.1
            && a.y.log == b.y.log
            && (a.y.lo - b.y.lo).abs() < 1e-12
            && (a.y.hi - b.y.hi).abs() < 1e-12
    };
    let cell_w = grid.w() / cols as f64;
    let cell_h = grid.h() / rows as f64;
    let mut placed = Vec::new();
    for (k, p) in panels.iter().enumerate() {
        let (r, c) = (k / cols, k % cols);
        let cell = Rect {
            x0: grid.x0 + c as f64 * cell_w,
            y0: grid.y0 + r as f64 * cell_h,
            x1: grid.x0 + (c + 1) as f64 * cell_w,
            y1: grid.y0 + (r + 1) as f64 * cell_h,
        };
        let mut cell_top = cell.y0;
        if n > 1 {
            let label = format!("({})", (b'a' + (k % 26) as u8) as char);
            let (lines, s) = fit(&format!("{label} {}", p.title), fs, cell.w() - 0.5 * fs, 2);
            for l in lines {
                cell_top += font::ABOVE * s;
                sc.texts.push(text(
                    l,
                    (cell.x0 + 0.5 * fs, cell_top),
                    s,
                    Align::Left,
                    BLACK,
                ));
                cell_top += (font::BELOW + 0.1) * s;
            }
            cell_top += 0.3 * fs;
            sc.panel_labels.push(label);
        }
        let x_labels = k + cols >= n || !same_x(&axes[k], &axes[k + cols]);
        let y_labels = c == 0 || !same_y(&axes[k], &axes[k - 1]);
        let a = &axes[k];
        placed.push((r, c, x_labels, y_labels));
        sc.plots
            .push(plot_rect(&a.y, cell, cell_top, fs, x_labels, y_labels));
    }
    // Align the plots: one left edge per column, one top and bottom per row.
    let plots = sc.plots.clone();
    for (k, p) in sc.plots.iter_mut().enumerate() {
        let (r, c, _, _) = placed[k];
        let (mut x0, mut y0, mut y1) = (p.x0, p.y0, p.y1);
        for (j, q) in plots.iter().enumerate() {
            if placed[j].1 == c {
                x0 = x0.max(q.x0);
            }
            if placed[j].0 == r {
                y0 = y0.max(q.y0);
                y1 = y1.min(q.y1);
            }
        }
        (p.x0, p.y0, p.y1) = (x0, y0, y1);
    }
    for (k, p) in panels.iter().enumerate() {
        let (_, _, x_labels, y_labels) = placed[k];
        let a = &axes[k];
        let plot = sc.plots[k];
        match &p.data {
            FigureData::Chart(ch) => draw_chart(&mut sc, ch, plot, &bars, fs),
            FigureData::Lines(l) => draw_lines(&mut sc, k, l, plot, a, opts.log_y, fs),
        }
        draw_axes(&mut sc, a, plot, fs, x_labels, y_labels);
    }
    sc
}
