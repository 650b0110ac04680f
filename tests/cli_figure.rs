//! `sleigh-roll figure`: for every built-in preset an SVG that parses as XML with the axis labels
//! and a colour bar, and a PNG that decodes at the requested size; trajectory and figure-8
//! figures; the SVG structure of a small chart (snapshot); bad requests.

#[path = "support/cli.rs"]
mod cli;

use cli::run;
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sleigh-roll-figure-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn figure(args: &[&str], out: &Path) {
    let mut a = vec!["figure"];
    a.extend_from_slice(args);
    a.extend(["--out", out.to_str().unwrap()]);
    let o = run(&a);
    assert!(
        o.status.success(),
        "{a:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// All text content of the SVG's <text> elements.
fn texts(doc: &roxmltree::Document) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            n.children()
                .filter_map(|t| t.text())
                .collect::<String>()
                .trim()
                .to_string()
        })
        .collect()
}

/// A PNG the program wrote (8-bit RGB): (width, height) and its RGB bytes.
fn decode_png(bytes: &[u8]) -> ((usize, usize), Vec<u8>) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    ((info.width as usize, info.height as usize), buf)
}

/// The PNG file at `path`, [`decode_png`].
fn png_pixels(path: &Path) -> ((usize, usize), Vec<u8>) {
    decode_png(&std::fs::read(path).unwrap())
}

fn png_size(path: &Path) -> (usize, usize) {
    png_pixels(path).0
}

#[test]
fn every_builtin_preset_gives_a_valid_svg_and_png() {
    let dir = tmp_dir("all");
    for name in sleigh_roll::app::preset::builtin_names() {
        let s = sleigh_roll::app::preset::load(name).unwrap();
        let (x, y) = s.axes();
        // A reduced grid keeps the debug-build test fast; the figure is the same drawing.
        let svg = dir.join(format!("{name}.svg"));
        figure(&["--preset", name, "--grid", "24x16"], &svg);
        let text = std::fs::read_to_string(&svg).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        let t = texts(&doc);
        let plain = sleigh_roll::app::figure::font::plain;
        for want in [plain(&x.label()), plain(&y.label())] {
            assert!(
                t.contains(&want),
                "{name}: axis label {want:?} missing in {t:?}"
            );
        }
        // The colour bar's (or class key's) title, wrapped to the key column.
        let bar = sleigh_roll::app::figure::layer_label(s.chart.layer);
        assert!(
            t.join(" ").contains(bar),
            "{name}: colour bar {bar:?} missing in {t:?}"
        );
        let title = plain(&s.title_or(name));
        assert!(
            t.contains(&title),
            "{name}: title {title:?} missing in {t:?}"
        );
        let png = dir.join(format!("{name}.png"));
        // The PNG takes the same drawing path; the overlays (the curves traced in sleigh mode
        // cost most of a debug-build figure) are covered by the SVG above.
        figure(
            &[
                "--preset",
                name,
                "--grid",
                "12x8",
                "--px",
                "300x200",
                "--set",
                "chart.overlays=[]",
            ],
            &png,
        );
        assert_eq!(png_size(&png), (300, 200), "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn trajectory_and_figure8_figures_have_their_legends() {
    let dir = tmp_dir("lines");
    let svg = dir.join("traj.svg");
    figure(
        &["--kind", "trajectory", "--set", "trajectory.periods=4"],
        &svg,
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    let t = texts(&roxmltree::Document::parse(&text).unwrap());
    for want in [
        "homogeneous linear",
        "linear forced",
        "full sleigh",
        "ψ (rad)",
    ] {
        assert!(t.iter().any(|s| s == want), "{want} missing in {t:?}");
    }
    let svg = dir.join("fig8.svg");
    figure(
        &[
            "--preset",
            "fig2-limit-cycle",
            "--kind",
            "figure8",
            "--set",
            "trajectory.periods=4",
        ],
        &svg,
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    let t = texts(&roxmltree::Document::parse(&text).unwrap());
    assert!(
        t.iter().any(|s| s == "u (m/s)") && t.iter().any(|s| s == "θ̇ (rad/s)"),
        "{t:?}"
    );
    assert!(
        t.iter().any(|s| s.starts_with("planar limit cycle")),
        "{t:?}"
    );
    assert!(
        t.iter().any(|s| s.starts_with("full sleigh rolling")),
        "{t:?}"
    );
    let png = dir.join("fig8.png");
    figure(
        &[
            "--kind",
            "figure8",
            "--px",
            "240x200",
            "--set",
            "trajectory.periods=2",
        ],
        &png,
    );
    assert_eq!(png_size(&png), (240, 200));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_figure_requests_fail_cleanly() {
    let dir = tmp_dir("bad");
    let jpg = dir.join("x.jpg");
    let o = run(&["figure", "--out", jpg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains(".svg or .png"));
    let svg = dir.join("x.svg");
    let o = run(&["figure", "--px", "10x10", "--out", svg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    // figure8 is the physical sleigh's: hill mode fails with a reason, no file written.
    let o = run(&[
        "figure",
        "--preset",
        "hill",
        "--kind",
        "figure8",
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("sleigh mode"));
    assert!(!svg.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The element structure of a small chart SVG: tags in document order (runs of the same tag
/// counted) and every text.
#[test]
fn small_chart_svg_structure_snapshot() {
    let dir = tmp_dir("snap");
    let svg = dir.join("small.svg");
    figure(
        &[
            "--preset",
            "fig3a-mathieu",
            "--grid",
            "12x8",
            "--px",
            "600x400",
            "--title",
            "small chart",
        ],
        &svg,
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let mut runs: Vec<(String, usize)> = Vec::new();
    for n in doc.descendants().filter(|n| n.is_element()) {
        let tag = n.tag_name().name().to_string();
        match runs.last_mut() {
            Some((t, k)) if *t == tag => *k += 1,
            _ => runs.push((tag, 1)),
        }
    }
    let structure: Vec<String> = runs.iter().map(|(t, k)| format!("{t} x{k}")).collect();
    insta::assert_snapshot!(
        "small_chart_svg",
        format!("{}\n---\n{}", structure.join("\n"), texts(&doc).join("\n"))
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Without --px the figure is publication size, 1200x800.
#[test]
fn the_default_png_is_1200_by_800() {
    let dir = tmp_dir("default");
    let png = dir.join("default.png");
    figure(&["--grid", "12x8", "--set", "chart.overlays=[]"], &png);
    assert_eq!(png_size(&png), (1200, 800));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// PNG text comes from the embedded font: with no fontconfig, an empty HOME and empty XDG
/// directories the bytes are the same as in the ordinary environment, and the title's glyphs
/// are really drawn (another title changes pixels in the title band, and only there).
#[test]
fn png_text_uses_the_embedded_font_only() {
    let dir = tmp_dir("font");
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let args = |title: &str, out: &Path| -> Vec<String> {
        [
            "figure",
            "--grid",
            "12x8",
            "--px",
            "400x300",
            "--title",
            title,
            "--out",
            out.to_str().unwrap(),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let (a, b, c) = (dir.join("a.png"), dir.join("b.png"), dir.join("c.png"));
    figure(
        &["--grid", "12x8", "--px", "400x300", "--title", "Title A"],
        &a,
    );
    let e = empty.to_str().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .args(args("Title A", &b))
        .env_clear()
        .env("HOME", e)
        .env("XDG_DATA_HOME", e)
        .env("XDG_CONFIG_HOME", e)
        .env("XDG_CACHE_HOME", e)
        .env("XDG_DATA_DIRS", e)
        .env("FONTCONFIG_FILE", "/dev/null")
        .env("FONTCONFIG_PATH", e)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    figure(
        &["--grid", "12x8", "--px", "400x300", "--title", "Other"],
        &c,
    );
    let ((w, h), pa) = png_pixels(&a);
    let (_, pc) = png_pixels(&c);
    assert_eq!((w, h), (400, 300));
    let row_differs = |y: usize| {
        let r = y * w * 3..(y + 1) * w * 3;
        pa[r.clone()] != pc[r]
    };
    let differing: Vec<usize> = (0..h).filter(|&y| row_differs(y)).collect();
    assert!(!differing.is_empty(), "the title is not drawn");
    // The title is 1.3 x 9 px high at this size: its rows are in the top tenth.
    assert!(differing.iter().all(|&y| y < 30), "{differing:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The box of an SVG <text> from its attributes and the embedded font's metrics (DejaVu Sans,
/// read here with ab_glyph, independently of the figure code): x, y, dy = 0.76em (top
/// anchor), text-anchor, font-size (the em), rotate(270, x, y).
fn svg_text_box(n: &roxmltree::Node) -> (f64, f64, f64, f64) {
    use ab_glyph::{Font, FontRef};
    let font = FontRef::try_from_slice(include_bytes!("../assets/fonts/DejaVuSans.ttf")).unwrap();
    let upem = font.units_per_em().unwrap() as f64;
    let num = |a: &str| n.attribute(a).unwrap_or("0").parse::<f64>().unwrap();
    let (x, y, em) = (num("x"), num("y"), num("font-size"));
    let text: String = n.children().filter_map(|t| t.text()).collect();
    let mut w = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let g = font.glyph_id(c);
        if let Some(p) = prev {
            w += font.kern_unscaled(p, g) as f64;
        }
        w += font.h_advance_unscaled(g) as f64;
        prev = Some(g);
    }
    let w = w / upem * em;
    assert_eq!(n.attribute("dy"), Some("0.76em"), "texts are top-anchored");
    let base = 0.76 * em;
    let (top, bottom) = (
        base - font.ascent_unscaled() as f64 / upem * em,
        base - font.descent_unscaled() as f64 / upem * em,
    );
    let (l, r) = match n.attribute("text-anchor") {
        Some("middle") => (-w / 2.0, w / 2.0),
        Some("end") => (-w, 0.0),
        _ => (0.0, w),
    };
    match n.attribute("transform") {
        // rotate(270): (dx, dy) -> (dy, -dx).
        Some(t) if t.starts_with("rotate(270") => (x + top, y - r, x + bottom, y - l),
        _ => (x + l, y + top, x + r, y + bottom),
    }
}

fn png_border_is_white(path: &Path) -> bool {
    let ((w, h), px) = png_pixels(path);
    let white = |x: usize, y: usize| px[(y * w + x) * 3..(y * w + x) * 3 + 3] == [255, 255, 255];
    (0..w).all(|x| white(x, 0) && white(x, 1) && white(x, h - 1) && white(x, h - 2))
        && (0..h).all(|y| white(0, y) && white(1, y) && white(w - 1, y) && white(w - 2, y))
}

/// Acceptance over every built-in preset, as SVG (1200x800) and PNG (600x400): every text
/// inside the canvas (extent from the font's metrics), no `eq:` label, the preset's title
/// drawn, a white border on the PNG (nothing reaches the edge); and in the laid-out scene,
/// no legend or colour bar intersecting a plot, every text inside the canvas.
#[test]
fn no_text_leaves_the_canvas_and_no_key_covers_a_plot() {
    use sleigh_roll::app::figure::{self, FigureOptions, Kind, Panel};
    let dir = tmp_dir("layout");
    for name in sleigh_roll::app::preset::builtin_names() {
        let s = sleigh_roll::app::preset::load(name).unwrap();
        for kind in ["chart", "trajectory"] {
            let svg = dir.join(format!("{name}-{kind}.svg"));
            // Four periods keep the full sleigh's trajectory quick; the layout is the same.
            let args = [
                "--preset",
                name,
                "--kind",
                kind,
                "--grid",
                "30x20",
                "--set",
                "trajectory.periods=4",
            ];
            figure(&args, &svg);
            let text = std::fs::read_to_string(&svg).unwrap();
            let doc = roxmltree::Document::parse(&text).unwrap();
            let mut all = Vec::new();
            for n in doc.descendants().filter(|n| n.has_tag_name("text")) {
                let t: String = n.children().filter_map(|t| t.text()).collect();
                let (x0, y0, x1, y1) = svg_text_box(&n);
                assert!(
                    x0 >= 0.0 && y0 >= 0.0 && x1 <= 1200.0 && y1 <= 800.0,
                    "{name} {kind}: {t:?} at ({x0:.1}, {y0:.1})-({x1:.1}, {y1:.1})"
                );
                assert!(!t.contains("eq:"), "{name} {kind}: {t:?}");
                // Subscripts are typeset, never spelled with an underscore (C_ψ, x_0).
                let chars: Vec<char> = t.chars().collect();
                assert!(
                    !chars
                        .windows(2)
                        .any(|w| w[0] == '_' && (w[1].is_alphanumeric() || w[1] == '{')),
                    "{name} {kind}: {t:?}"
                );
                all.push(t);
            }
            let title = s.title_or(name);
            let printed = sleigh_roll::app::figure::font::plain(&title);
            assert!(
                all.join(" ").contains(&printed),
                "{name}: {printed:?} in {all:?}"
            );
            // Each subscript of the title is a <tspan> lowered by dy (not baseline-shift,
            // which Firefox ignores), the text after it back on the baseline.
            assert!(!text.contains("baseline-shift"), "{name} {kind}");
            let subs = subscripts(&doc);
            let lowered = subscripts_are_lowered_and_reset(&doc, &format!("{name} {kind}"));
            assert_eq!(lowered, subs.len(), "{name} {kind}");
            if title.contains("C_ψ") {
                assert!(subs.iter().any(|t| t == "ψ"), "{name} {kind}: {subs:?}");
            }
            let png = dir.join(format!("{name}-{kind}.png"));
            figure(&[&args[..], &["--px", "600x400"]].concat(), &png);
            assert!(
                png_border_is_white(&png),
                "{name} {kind}: drawn to the edge"
            );
        }
        let mut small = s.clone();
        small.chart.grid = [30, 20];
        small.trajectory.periods = 4;
        for (kind, size) in [
            (Kind::Chart, (1200, 800)),
            (Kind::Chart, (600, 400)),
            (Kind::Trajectory, (600, 400)),
        ] {
            let data = figure::compute(&small, kind).unwrap();
            let opts = FigureOptions {
                kind,
                size,
                title: s.title_or(name),
                subtitle: s.caption.clone(),
                ..FigureOptions::default()
            };
            let sc = figure::scene(
                &[Panel {
                    data,
                    title: String::new(),
                }],
                &opts,
            )
            .unwrap();
            check_scene(&sc, name);
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn check_scene(sc: &sleigh_roll::app::figure::Scene, name: &str) {
    use sleigh_roll::app::figure::scene::Rect;
    let canvas = Rect {
        x0: 0.0,
        y0: 0.0,
        x1: sc.size.0 as f64,
        y1: sc.size.1 as f64,
    };
    for t in &sc.texts {
        assert!(
            canvas.contains(&t.extent()),
            "{name}: {t:?} {:?}",
            t.extent()
        );
    }
    assert!(!sc.plots.is_empty());
    for p in &sc.plots {
        for k in sc.legends.iter().chain(&sc.bars) {
            assert!(!k.intersects(p), "{name}: key {k:?} on plot {p:?}");
        }
        // No text inside a plot rectangle (labels and keys are outside).
        for t in &sc.texts {
            assert!(
                !t.extent().intersects(p),
                "{name}: {:?} on the plot",
                t.text
            );
        }
    }
}

/// `figure --preset fig4a,fig4b,fig4c --out fig4.svg`: three panels (a), (b), (c), one class
/// key (one colour scale), the y axis labelled once (shared).
#[test]
fn fig4_is_three_panels_with_one_colour_key() {
    let dir = tmp_dir("fig4");
    let svg = dir.join("fig4.svg");
    figure(
        &[
            "--preset",
            "fig4a-periodic-damping,fig4b-periodic-damping,fig4c-periodic-damping",
            "--grid",
            "40x20",
        ],
        &svg,
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    let t = texts(&roxmltree::Document::parse(&text).unwrap());
    for l in ["(a) ", "(b) ", "(c) "] {
        assert_eq!(
            t.iter().filter(|s| s.starts_with(l)).count(),
            1,
            "{l} in {t:?}"
        );
    }
    assert!(t.iter().any(|s| s.contains("7×10⁻³")), "{t:?}");
    assert_eq!(
        t.iter().filter(|s| *s == "stability class").count(),
        1,
        "{t:?}"
    );
    assert_eq!(t.iter().filter(|s| *s == "ε").count(), 1, "{t:?}");
    assert_eq!(
        t.iter().filter(|s| s.starts_with("stable")).count(),
        1,
        "{t:?}"
    );
    // The same through the library: three plots, one key, none over a plot.
    use sleigh_roll::app::figure::{self, FigureOptions, Kind, Panel};
    let panels: Vec<Panel> = [
        "fig4a-periodic-damping",
        "fig4b-periodic-damping",
        "fig4c-periodic-damping",
    ]
    .iter()
    .map(|n| {
        let mut s = sleigh_roll::app::preset::load(n).unwrap();
        s.chart.grid = [40, 20];
        Panel {
            data: figure::compute(&s, Kind::Chart).unwrap(),
            title: s.title_or(n),
        }
    })
    .collect();
    let opts = FigureOptions {
        size: (1200, 800),
        ..FigureOptions::default()
    };
    let sc = figure::scene(&panels, &opts).unwrap();
    assert_eq!(sc.plots.len(), 3);
    assert_eq!(sc.bars.len(), 1);
    assert_eq!(sc.panel_labels, ["(a)", "(b)", "(c)"]);
    check_scene(&sc, "fig4");
    // Side by side, the same height.
    assert!(
        sc.plots
            .windows(2)
            .all(|p| p[0].x1 < p[1].x0 && p[0].y0 == p[1].y0 && p[0].y1 == p[1].y1)
    );
    // Layouts: 3x1 stacks them; 1x2 has no room for three (usage error, exit 2).
    let o = run(&[
        "figure",
        "--preset",
        "fig4a-periodic-damping,fig4b-periodic-damping,fig4c-periodic-damping",
        "--layout",
        "1x2",
        "--out",
        dir.join("x.svg").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let stacked = FigureOptions {
        layout: Some((3, 1)),
        ..opts
    };
    let sc = figure::scene(&panels, &stacked).unwrap();
    assert!(
        sc.plots
            .windows(2)
            .all(|p| p[0].y1 < p[1].y0 && p[0].x0 == p[1].x0)
    );
    check_scene(&sc, "fig4 3x1");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Panels of different layers: one key per layer, titled with its panels' letters; the two
/// forcing panels share one colour bar (one scale), the amplitude panel has its own and is
/// coloured on it (no undefined white cells); the class key names its two panels. Axes are
/// shared where neighbours match: the top row's x axes (the same as below) have no tick labels,
/// the right column keeps its y labels only where its window differs from its left neighbour's.
#[test]
fn panels_of_different_layers_get_one_key_per_layer() {
    use sleigh_roll::app::figure::scene::{Rect, Shape};
    use sleigh_roll::app::figure::{self, FigureOptions, Kind, Panel};
    let names = [
        "fig7-forcing-coefficient",
        "fig9-response-amplitude",
        "fig7-forcing-coefficient-xi-bar-0.2",
        "fig3a-mathieu",
    ];
    let panels: Vec<Panel> = names
        .iter()
        .map(|n| {
            let mut s = sleigh_roll::app::preset::load(n).unwrap();
            s.chart.grid = [40, 20];
            Panel {
                data: figure::compute(&s, Kind::Chart).unwrap(),
                title: s.title_or(n),
            }
        })
        .collect();
    let opts = FigureOptions {
        size: (1200, 800),
        layout: Some((2, 2)),
        ..FigureOptions::default()
    };
    let sc = figure::scene(&panels, &opts).unwrap();
    check_scene(&sc, "mixed layers");
    let t: Vec<&str> = sc.texts.iter().map(|t| t.text.as_str()).collect();
    let joined = t.join(" ");
    // Two colour bars and one class key.
    assert_eq!(sc.bars.len(), 3, "{t:?}");
    assert!(joined.contains("(a, c) forcing coefficient"), "{t:?}");
    assert!(joined.contains("(b) steady amplitude"), "{t:?}");
    assert!(joined.contains("(d) stability class"), "{t:?}");
    // Panel (b) is coloured on its own bar: no white cell inside its plot.
    let inside = |r: &Rect, p: &Rect| {
        r.x0 >= p.x0 - 1.0 && r.x1 <= p.x1 + 1.0 && r.y0 >= p.y0 - 1.0 && r.y1 <= p.y1 + 1.0
    };
    let cells = |k: usize| {
        sc.shapes
            .iter()
            .filter_map(|s| match s {
                Shape::Fill(r, c) if inside(r, &sc.plots[k]) => Some(*c),
                _ => None,
            })
            .collect::<Vec<_>>()
    };
    for k in 0..3 {
        let c = cells(k);
        assert!(c.len() > 20, "panel {k}: {} cells", c.len());
        assert!(
            !c.contains(&(255, 255, 255)),
            "panel {k} has undefined cells"
        );
    }
    // Shared axes: the top row's x tick labels and titles are left out (the same axes below);
    // (b)'s epsilon window differs from (a)'s, (d)'s equals (c)'s.
    assert_eq!(t.iter().filter(|s| **s == "δ").count(), 2, "{t:?}");
    assert_eq!(t.iter().filter(|s| **s == "ε").count(), 3, "{t:?}");
    assert!(joined.contains("0.015"), "(b) keeps its y ticks: {t:?}");
}

/// The colour drawn at a pixel: the last filled rectangle or polygon under it (lines and
/// hatching left out).
fn colour_at(sc: &sleigh_roll::app::figure::Scene, (x, y): (f64, f64)) -> Option<(u8, u8, u8)> {
    use sleigh_roll::app::figure::scene::Shape;
    let in_poly = |pts: &[(f64, f64)]| {
        let mut inside = false;
        for k in 0..pts.len() {
            let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
            if (a.1 > y) != (b.1 > y) && x < a.0 + (y - a.1) / (b.1 - a.1) * (b.0 - a.0) {
                inside = !inside;
            }
        }
        inside
    };
    sc.shapes.iter().rev().find_map(|s| match s {
        Shape::Fill(r, c) if x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1 => Some(*c),
        Shape::Polygon(p, c) if p.len() >= 3 && in_poly(p) => Some(*c),
        _ => None,
    })
}

/// Sharp boundaries: fig3a on a coarse 40 x 20 grid (cells of about 20 x 32 px at 1200 x 800)
/// is refined near its class boundaries, so the drawn edge of the n = 1 tongue (bounded to
/// unstable-2T) lies within a few pixels of the transition curves traced by continuation (a
/// different method) at every epsilon scanned; drawn from the coarse grid alone (the refinement
/// left out) the same edge is off by up to half a cell.
#[test]
fn class_boundaries_follow_the_transition_curves_to_a_few_pixels() {
    use sleigh_roll::app::figure::{self, FigureData, FigureOptions, Kind, Panel};
    let mut s = sleigh_roll::app::preset::load("fig3a-mathieu").unwrap();
    s.chart.grid = [40, 20];
    let data = figure::compute(&s, Kind::Chart).unwrap();
    let FigureData::Chart(c) = &data else {
        panic!("a chart")
    };
    assert!(!c.refined.is_empty());
    for r in &c.refined {
        let (i, j) = r.at;
        let n = r.n;
        assert_eq!(r.points.len(), (n + 1) * (n + 1));
        assert_eq!(r.points[0].class, c.chart.point(i, j).class);
        assert_eq!(
            r.points[(n + 1) * (n + 1) - 1].class,
            c.chart.point(i + 1, j + 1).class
        );
        let mid = &r.points[(n / 2) * (n + 1) + n / 2];
        let (xa, xb) = (c.chart.spec.delta_at(i), c.chart.spec.delta_at(i + 1));
        assert!((mid.delta - (xa + xb) / 2.0).abs() < 1e-12);
    }
    // The n = 1 tongue's two transition curves at epsilon (linear between samples).
    let curve_delta = |label: &str, eps: f64| -> f64 {
        let pts = &c.curves.iter().find(|s| s.label == label).unwrap().points;
        pts.windows(2)
            .find(|w| (w[0].1 - eps) * (w[1].1 - eps) <= 0.0 && w[0].1 != w[1].1)
            .map(|w| w[0].0 + (eps - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
            .unwrap()
    };
    let (lo, hi) = ("n = 1 lo", "n = 1 hi");
    let opts = FigureOptions {
        size: (1200, 800),
        ..FigureOptions::default()
    };
    let worst = |data: &FigureData| -> f64 {
        let sc = figure::scene(
            &[Panel {
                data: data.clone(),
                title: String::new(),
            }],
            &opts,
        )
        .unwrap();
        let p = sc.plots[0];
        let (d0, d1) = c.chart.spec.delta;
        let (e0, e1) = c.chart.spec.epsilon;
        let to_px = |d: f64| p.x0 + (d - d0) / (d1 - d0) * (p.x1 - p.x0);
        let mut worst: f64 = 0.0;
        for k in 1..=16 {
            let eps = 0.1 + 0.8 * k as f64 / 17.0;
            let y = p.y1 - (eps - e0) / (e1 - e0) * (p.y1 - p.y0);
            let (a, b) = (curve_delta(lo, eps), curve_delta(hi, eps));
            let (a, b) = (a.min(b), a.max(b));
            // The drawn edges: where the colour changes near each curve.
            let inside = colour_at(&sc, (to_px((a + b) / 2.0), y)).unwrap();
            for (edge, dir) in [(a, -1.0), (b, 1.0)] {
                let mut x = to_px((a + b) / 2.0);
                while colour_at(&sc, (x, y)) == Some(inside) && x > p.x0 && x < p.x1 {
                    x += dir * 0.25;
                }
                worst = worst.max((x - to_px(edge)).abs());
            }
        }
        worst
    };
    let refined = worst(&data);
    let mut coarse = c.clone();
    coarse.refined.clear();
    let unrefined = worst(&FigureData::Chart(coarse));
    eprintln!(
        "drawn tongue edge off the curves by {refined:.2} px refined, {unrefined:.2} px coarse"
    );
    assert!(refined < 3.0, "refined edge off by {refined:.2} px");
    assert!(
        unrefined > 2.0 * refined,
        "coarse {unrefined:.2} px, refined {refined:.2} px"
    );
}

/// The drawn class boundaries of a chart figure at 1200 x 800 against crossings located
/// independently, by bisection with the model itself: along scan lines every `stride` px
/// (rows and columns of the plot), each drawn change between two colours whose points have no
/// continuous indicator there (`boundary::indicator_crossing` None: unreachable, bounded,
/// capsizes, no-orbit, between two unstable classes) is found on the scene to 0.01 px, the
/// model evaluated 5 px either side, and where those are the two drawn categories the true
/// crossing bisected between them to 0.001 px. Returns the distances (px) for the figure as
/// drawn and for the same figure with its located crossings left out (the edges' midpoints),
/// at most `most` of each.
fn boundary_errors(
    s: &sleigh_roll::app::scenario::Scenario,
    stride: f64,
    most: usize,
) -> (Vec<f64>, Vec<f64>) {
    use sleigh_roll::analysis::chart::{self, Layers};
    use sleigh_roll::app::figure::{self, FigureData, FigureOptions, Kind, Panel, boundary};
    let size = (1200, 800);
    let data = figure::compute_at(s, Kind::Chart, size).unwrap();
    let FigureData::Chart(c) = &data else {
        panic!("a chart")
    };
    let plane = sleigh_roll::app::axes::Plane::new(s).unwrap();
    let layer = c.layer;
    let layers = Layers {
        full: layer.is_full(),
        ..Layers::default()
    };
    let opts = FigureOptions {
        size,
        ..FigureOptions::default()
    };
    let scene_of = |d: FigureData| {
        figure::scene(
            &[Panel {
                data: d,
                title: String::new(),
            }],
            &opts,
        )
        .unwrap()
    };
    let mut midpoints = c.clone();
    midpoints.crossings = Default::default();
    let (d0, d1) = c.chart.spec.delta;
    let (e0, e1) = c.chart.spec.epsilon;
    let mut out = Vec::new();
    for (pass, sc) in [
        scene_of(data.clone()),
        scene_of(FigureData::Chart(midpoints)),
    ]
    .into_iter()
    .enumerate()
    {
        let p = sc.plots[0];
        let plane_at = |(x, y): (f64, f64)| {
            (
                d0 + (x - p.x0) / (p.x1 - p.x0) * (d1 - d0),
                e0 + (p.y1 - y) / (p.y1 - p.y0) * (e1 - e0),
            )
        };
        let model = |q: (f64, f64)| {
            let (x, y) = plane_at(q);
            chart::evaluate(&plane, x, y, layers)
        };
        let mut errors = Vec::new();
        let mut lines = Vec::new();
        let mut y = p.y0 + stride / 2.0;
        while y < p.y1 - 6.0 {
            lines.push(((p.x0 + 6.0, y), (1.0, 0.0), p.x1 - p.x0 - 12.0));
            y += stride;
        }
        let mut x = p.x0 + stride / 2.0;
        while x < p.x1 - 6.0 {
            lines.push(((x, p.y0 + 6.0), (0.0, 1.0), p.y1 - p.y0 - 12.0));
            x += stride;
        }
        'lines: for (start, dir, len) in lines {
            // The drawn change from colour a to another along the line through `from`, first
            // after s0 and before s1, to 0.01 px.
            let change = |from: (f64, f64), s0: f64, s1: f64| {
                let at = |s: f64| (from.0 + s * dir.0, from.1 + s * dir.1);
                let a = colour_at(&sc, at(s0));
                let mut s = s0;
                while s + 1.0 <= s1 {
                    let b = colour_at(&sc, at(s + 1.0));
                    if b != a {
                        let (mut lo, mut hi) = (s, s + 1.0);
                        while hi - lo > 0.01 {
                            let m = 0.5 * (lo + hi);
                            if colour_at(&sc, at(m)) == a {
                                lo = m;
                            } else {
                                hi = m;
                            }
                        }
                        return Some((0.5 * (lo + hi), a, b));
                    }
                    s += 1.0;
                }
                None
            };
            let at = |s: f64| (start.0 + s * dir.0, start.1 + s * dir.1);
            let mut s0 = 0.0;
            while let Some((drawn, a, b)) = change(start, s0, len) {
                s0 = drawn + 0.25;
                let (pa, pb) = (model(at(drawn - 5.0)), model(at(drawn + 5.0)));
                let colour = |q: &sleigh_roll::analysis::chart::ChartPoint| {
                    figure::category(q, layer).map(|k| k.1)
                };
                if (colour(&pa), colour(&pb)) != (a, b)
                    || boundary::indicator_crossing(&pa, &pb, layer).is_some()
                {
                    continue;
                }
                // The drawn boundary's slope from its crossings of the lines 1 px to either
                // side: the distance along the line times the sine of the crossing angle is
                // the distance from the boundary.
                let side = |k: f64| {
                    let o = (start.0 + k * dir.1, start.1 + k * dir.0);
                    change(o, drawn - 8.0, drawn + 8.0)
                        .filter(|c| (c.1, c.2) == (a, b))
                        .map(|c| c.0)
                };
                let (Some(minus), Some(plus)) = (side(-1.0), side(1.0)) else {
                    continue;
                };
                let sine = 1.0 / (1.0 + (0.5 * (plus - minus)).powi(2)).sqrt();
                let (mut lo, mut hi) = (drawn - 5.0, drawn + 5.0);
                while hi - lo > 0.001 {
                    let m = 0.5 * (lo + hi);
                    if colour(&model(at(m))) == a {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                let error = (drawn - 0.5 * (lo + hi)).abs() * sine;
                if pass == 0 && error > 1.0 {
                    eprintln!(
                        "off by {error:.2} px at {:?}: {} to {}",
                        plane_at(at(drawn)),
                        pa.class,
                        pb.class
                    );
                }
                errors.push(error);
                if errors.len() >= most {
                    break 'lines;
                }
            }
        }
        out.push(errors);
    }
    let midpoints = out.pop().unwrap();
    (out.pop().unwrap(), midpoints)
}

/// Sharp boundaries where no indicator is continuous: the bounded edge of the undamped
/// Mathieu chart (fig3a), the unreachable corner of the sleigh's chart (default), both on a
/// coarse 40 x 20 grid (cells of about 20 x 30 px at 1200 x 800, refined squares' sub-cells of
/// 5 x 8 px), and the full model's `capsizes` and `unreachable` edges (full-vs-reduced's
/// agreement layer on a small window). The drawn boundary lies within 1 px of the crossing
/// the model gives at every scanned point (so no staircase of cells or sub-cells remains);
/// drawn through the edges' midpoints instead it is off by more than 1.5 px somewhere.
#[test]
fn boundaries_without_an_indicator_are_located_to_a_pixel() {
    let load = |name: &str| sleigh_roll::app::preset::load(name).unwrap();
    let mut mathieu = load("fig3a-mathieu");
    mathieu.chart.grid = [40, 20];
    let mut sleigh = load("default");
    sleigh.chart.grid = [40, 20];
    sleigh.chart.delta = [-0.25, 0.5];
    sleigh.chart.epsilon = [0.0, 0.4];
    // The full model on two small windows of full-vs-reduced's agreement layer: the edge of
    // `capsizes` against `reduced-only-unstable`, and the unreachable corner against
    // `capsizes`.
    let window = |delta: [f64; 2], epsilon: [f64; 2], grid: [usize; 2]| {
        let mut s = load("full-vs-reduced");
        s.chart.delta = delta;
        s.chart.epsilon = epsilon;
        s.chart.grid = grid;
        s.chart.overlays.clear();
        s
    };
    let capsizes = window([-0.1, 0.1], [0.4, 0.7], [14, 10]);
    let unreachable = window([-0.25, -0.1], [0.0, 0.08], [8, 6]);
    for (name, s, stride, most) in [
        ("fig3a", &mathieu, 6.0, 400),
        ("default", &sleigh, 6.0, 400),
        ("full-vs-reduced capsizes", &capsizes, 24.0, 30),
        ("full-vs-reduced unreachable", &unreachable, 24.0, 30),
    ] {
        let (located, midpoints) = boundary_errors(s, stride, most);
        let worst = |e: &[f64]| e.iter().cloned().fold(0.0f64, f64::max);
        eprintln!(
            "{name}: {} crossings, drawn within {:.2} px (midpoints: {} within {:.2} px)",
            located.len(),
            worst(&located),
            midpoints.len(),
            worst(&midpoints)
        );
        assert!(
            located.len() >= 10,
            "{name}: {} crossings checked",
            located.len()
        );
        assert!(worst(&located) <= 1.0, "{name}: {:.2} px", worst(&located));
        assert!(
            worst(&midpoints) > 1.5,
            "{name}: midpoints {:.2} px",
            worst(&midpoints)
        );
    }
}

/// The fig6-linear-response trajectory figure with a log y axis at `size`: its data, options
/// and laid-out scene.
fn fig6_log_trajectory(
    size: (u32, u32),
) -> (
    sleigh_roll::app::figure::FigureData,
    sleigh_roll::app::figure::FigureOptions,
    sleigh_roll::app::figure::Scene,
) {
    use sleigh_roll::app::figure::{self, FigureOptions, Kind, Panel};
    let s = sleigh_roll::app::preset::load("fig6-linear-response").unwrap();
    let data = figure::compute(&s, Kind::Trajectory).unwrap();
    let opts = FigureOptions {
        kind: Kind::Trajectory,
        size,
        title: s.title_or("fig6"),
        log_y: true,
        ..FigureOptions::default()
    };
    let sc = figure::scene(
        &[Panel {
            data: data.clone(),
            title: String::new(),
        }],
        &opts,
    )
    .unwrap();
    (data, opts, sc)
}

/// `figure --preset fig6-linear-response --kind trajectory --log-y`: the homogeneous roll, as
/// drawn, decays along a straight line (at this point it is overdamped: |psi| decays without
/// oscillating, and the drawn points fit a line with r^2 > 0.999, going down the page), and
/// the forced roll does not decay.
#[test]
fn fig6_log_y_shows_the_homogeneous_decay_as_a_straight_line() {
    let (_, _, sc) = fig6_log_trajectory((1200, 800));
    check_scene(&sc, "fig6");
    let fit = |label: &str| {
        let pts = &sc.series.iter().find(|s| s.label == label).unwrap().points;
        // Past the first tenth (the initial transient), every drawn point.
        let x_start = pts[0].0 + 0.1 * (pts[pts.len() - 1].0 - pts[0].0);
        let peaks: Vec<(f64, f64)> = pts.iter().copied().filter(|p| p.0 >= x_start).collect();
        assert!(peaks.len() >= 100, "{label}: {} points", peaks.len());
        let n = peaks.len() as f64;
        let (mx, my) = (
            peaks.iter().map(|p| p.0).sum::<f64>() / n,
            peaks.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let sxy: f64 = peaks.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = peaks.iter().map(|p| (p.0 - mx).powi(2)).sum();
        let syy: f64 = peaks.iter().map(|p| (p.1 - my).powi(2)).sum();
        (sxy / sxx, sxy * sxy / (sxx * syy))
    };
    let (slope, r2) = fit("homogeneous linear");
    assert!(slope > 0.5, "the decay goes down the page: slope {slope}");
    assert!(r2 > 0.999, "r^2 = {r2}");
    let (forced_slope, _) = fit("linear forced");
    assert!(
        forced_slope.abs() < 0.1 * slope,
        "forced stays bounded: {forced_slope}"
    );
    // The CLI takes the flag.
    let dir = tmp_dir("fig6");
    let png = dir.join("fig6.png");
    figure(
        &[
            "--preset",
            "fig6-linear-response",
            "--kind",
            "trajectory",
            "--log-y",
            "--px",
            "600x400",
        ],
        &png,
    );
    assert!(png_border_is_white(&png));
    // The preset's `figure.log_y = true` draws the log scale without the flag;
    // `--set figure.log_y=false` draws psi itself.
    let y_title = |extra: &[&str]| {
        let svg = dir.join("fig6.svg");
        figure(
            &[
                &["--preset", "fig6-linear-response", "--kind", "trajectory"],
                extra,
            ]
            .concat(),
            &svg,
        );
        let text = std::fs::read_to_string(&svg).unwrap();
        texts(&roxmltree::Document::parse(&text).unwrap())
            .into_iter()
            .filter(|t| t.contains("ψ") && t.contains("rad"))
            .collect::<Vec<_>>()
    };
    assert_eq!(y_title(&[]), ["|ψ| (rad, log scale)"]);
    assert_eq!(y_title(&["--set", "figure.log_y=false"]), ["ψ (rad)"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The committed gallery is what the code draws: every `$B figure ...` line of
/// docs/gallery/make.sh, run into a temporary directory, gives the committed PNG's pixels
/// exactly (regenerate with `sh docs/gallery/make.sh`).
#[test]
fn gallery_images_are_what_the_code_draws() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let script = std::fs::read_to_string(root.join("docs/gallery/make.sh")).unwrap();
    let px = script
        .lines()
        .find_map(|l| l.strip_prefix("PX="))
        .expect("PX= in make.sh");
    let dir = tmp_dir("gallery");
    let mut checked = 0;
    for line in script.lines().filter(|l| l.starts_with("$B figure")) {
        let words: Vec<String> = line
            .split_whitespace()
            .skip(1)
            .map(|w| w.replace("$PX", px))
            .collect();
        let out = words
            .iter()
            .position(|w| w == "--out")
            .map(|i| words[i + 1].clone())
            .expect("--out");
        let file = out.strip_prefix("$D/").expect("written to $D");
        let fresh = dir.join(file);
        let args: Vec<String> = words
            .iter()
            .map(|w| {
                if *w == out {
                    fresh.to_str().unwrap().to_string()
                } else {
                    w.clone()
                }
            })
            .collect();
        let o = run(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(
            o.status.success(),
            "{line}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let committed = root.join("docs/gallery").join(file);
        assert!(
            png_pixels(&fresh) == png_pixels(&committed),
            "docs/gallery/{file} differs from what `{line}` draws: run sh docs/gallery/make.sh"
        );
        checked += 1;
    }
    assert!(checked >= 7, "{checked} gallery images");
    // Every committed image is made by the script.
    for e in std::fs::read_dir(root.join("docs/gallery")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".png") {
            assert!(
                script.contains(&format!("$D/{name}")),
                "{name} is not in make.sh"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A chart whose verdict is the sign of a linear field, log10 max |λ| = δ − 0.3 − 0.35 ε
/// (unstable on the right of the line δ = 0.3 + 0.35 ε), on a coarse 12 x 8 grid: cells of
/// about 70 x 90 px at 1200 x 800.
fn linear_verdict_chart() -> sleigh_roll::app::figure::FigureData {
    use sleigh_roll::analysis::chart::{Chart, ChartPoint, ChartSpec, Layers};
    use sleigh_roll::analysis::floquet::Class;
    use sleigh_roll::app::figure::{ChartFigure, FigureData};
    use sleigh_roll::app::scenario::LayerName;
    let spec = ChartSpec {
        delta: (0.0, 1.0),
        epsilon: (0.0, 1.0),
        n_delta: 12,
        n_epsilon: 8,
        layers: Layers::default(),
    };
    let mut points = Vec::new();
    for j in 0..spec.n_epsilon {
        for i in 0..spec.n_delta {
            let (d, e) = (spec.delta_at(i), spec.epsilon_at(j));
            let f = d - 0.3 - 0.35 * e;
            points.push(ChartPoint {
                delta: d,
                epsilon: e,
                max_abs: Some(10f64.powf(f)),
                class: if f > 0.0 {
                    Class::UnstableT
                } else {
                    Class::Stable
                },
                xi_bar: None,
                forcing: None,
                amplitude: None,
                amplitude_attracting: None,
                full: None,
            });
        }
    }
    FigureData::Chart(ChartFigure {
        chart: Chart {
            spec,
            points,
            elapsed: std::time::Duration::ZERO,
            threads: 1,
        },
        layer: LayerName::Stability,
        labels: ("δ".into(), "ε".into()),
        curves: Vec::new(),
        locus: Vec::new(),
        cursor: None,
        notes: Vec::new(),
        refined: Vec::new(),
        crossings: Default::default(),
    })
}

/// The class boundary is drawn where the verdict's indicator (log10 max |λ|) crosses zero,
/// interpolated along the grid edges, not at the edges' midpoints: on the coarse chart of a
/// linear field every pixel more than 1.5 px from the exact line δ = 0.3 + 0.35 ε has its
/// side's colour (midpoints put the edge up to half a cell, 35 px, off), and no hatch stroke
/// lies on the stable side.
#[test]
fn class_boundaries_follow_the_interpolated_zero_of_the_verdict() {
    use sleigh_roll::app::figure::{self, FigureOptions, Format, Kind, Panel};
    let data = linear_verdict_chart();
    let opts = FigureOptions {
        kind: Kind::Chart,
        size: (1200, 800),
        title: "linear verdict".into(),
        ..FigureOptions::default()
    };
    let panel = Panel {
        data: data.clone(),
        title: String::new(),
    };
    let sc = figure::scene(std::slice::from_ref(&panel), &opts).unwrap();
    let p = sc.plots[0];
    let ((w, _), px) = decode_png(&figure::render(&data, &opts, Format::Png).unwrap());
    let at = |x: usize, y: usize| -> [u8; 3] {
        let k = (y * w + x) * 3;
        [px[k], px[k + 1], px[k + 2]]
    };
    // Data coordinates and the distance to the line, px, of a pixel centre.
    let field = |x: usize, y: usize| {
        let d = (x as f64 + 0.5 - p.x0) / (p.x1 - p.x0);
        let e = (p.y1 - (y as f64 + 0.5)) / (p.y1 - p.y0);
        let f = d - 0.3 - 0.35 * e;
        let grad = ((1.0 / (p.x1 - p.x0)).powi(2) + (0.35 / (p.y1 - p.y0)).powi(2)).sqrt();
        (f, f.abs() / grad)
    };
    // The stable colour: near the top-left corner, far on the stable side.
    let stable = at(p.x0 as usize + 5, p.y0 as usize + 5);
    let (mut wrong, mut checked) = (Vec::new(), 0);
    for y in (p.y0 as usize + 3)..(p.y1 as usize - 3) {
        for x in (p.x0 as usize + 3)..(p.x1 as usize - 3) {
            let (f, dist) = field(x, y);
            if dist <= 1.5 {
                continue;
            }
            checked += 1;
            let ok = if f < 0.0 {
                at(x, y) == stable
            } else {
                at(x, y) != stable
            };
            if !ok && wrong.len() < 10 {
                wrong.push((x, y, f, dist, at(x, y)));
            }
        }
    }
    assert!(checked > 500_000, "{checked}");
    assert!(wrong.is_empty(), "pixels on the wrong side: {wrong:?}");
}

/// Hatching is clipped to its class exactly: on charts of built-in presets (coarse 40 x 20
/// grids, so cells are large), the pixels the hatch strokes change (the PNG against the same
/// scene painted without them) all lie within 1 px of the regions filled with a hatched
/// class's colour (the scene's fills rasterised here in paint order, 2 x 2 samples a pixel).
#[test]
fn hatching_stays_inside_the_hatched_classes() {
    use sleigh_roll::analysis::floquet::Class;
    use sleigh_roll::app::colormap::{ClassTheme, class_palette};
    use sleigh_roll::app::figure::scene::Shape;
    use sleigh_roll::app::figure::{self, FigureData, FigureOptions, Kind, Panel};
    let pal = class_palette(ClassTheme::default());
    let hatched: Vec<(u8, u8, u8)> = [
        Class::UnstableT,
        Class::UnstableTwoT,
        Class::UnstableComplex,
        Class::Overflow,
    ]
    .iter()
    .map(|&k| {
        let c = pal.class(k);
        (c.r, c.g, c.b)
    })
    .collect();
    for name in [
        "fig3a-mathieu",
        "fig3b-mathieu-damped",
        "fig4a-periodic-damping",
    ] {
        let mut s = sleigh_roll::app::preset::load(name).unwrap();
        s.chart.grid = [40, 20];
        s.chart.overlays.clear();
        let mut data = figure::compute(&s, Kind::Chart).unwrap();
        if let FigureData::Chart(c) = &mut data {
            c.cursor = None;
        }
        let opts = FigureOptions {
            kind: Kind::Chart,
            size: (1200, 800),
            title: s.title_or(name),
            ..FigureOptions::default()
        };
        let sc = figure::scene(
            &[Panel {
                data,
                title: String::new(),
            }],
            &opts,
        )
        .unwrap();
        let hatch = |sh: &Shape| matches!(sh, Shape::Line { alpha, .. } if *alpha < 1.0);
        assert!(sc.shapes.iter().any(hatch), "{name}: no hatching");
        let mut bare = sc.clone();
        bare.shapes.retain(|sh| !hatch(sh));
        let ((w, h), with) = decode_png(&figure::png_of_scene(&sc).unwrap());
        let (_, without) = decode_png(&figure::png_of_scene(&bare).unwrap());
        // Which pixels a hatched fill covers (any of 2 x 2 samples), the fills in paint order.
        let (sw, sh_) = (2 * w, 2 * h);
        let mut sample = vec![false; sw * sh_];
        for shape in &sc.shapes {
            let (poly, c) = match shape {
                Shape::Fill(r, c) => (
                    vec![(r.x0, r.y0), (r.x1, r.y0), (r.x1, r.y1), (r.x0, r.y1)],
                    c,
                ),
                Shape::Polygon(p, c) => (p.clone(), c),
                _ => continue,
            };
            let on = hatched.contains(c);
            let (lo_x, hi_x) = poly
                .iter()
                .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.0), a.1.max(p.0)));
            let (lo_y, hi_y) = poly
                .iter()
                .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.1), a.1.max(p.1)));
            let sx0 = ((2.0 * lo_x).floor().max(0.0)) as usize;
            let sx1 = ((2.0 * hi_x).ceil() as usize).min(sw);
            let sy0 = ((2.0 * lo_y).floor().max(0.0)) as usize;
            let sy1 = ((2.0 * hi_y).ceil() as usize).min(sh_);
            for sy in sy0..sy1 {
                let y = (sy as f64 + 0.5) / 2.0;
                for sx in sx0..sx1 {
                    let x = (sx as f64 + 0.5) / 2.0;
                    // Even-odd point in polygon.
                    let mut inside = false;
                    for k in 0..poly.len() {
                        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                        if (a.1 > y) != (b.1 > y) && x < a.0 + (y - a.1) / (b.1 - a.1) * (b.0 - a.0)
                        {
                            inside = !inside;
                        }
                    }
                    if inside {
                        sample[sy * sw + sx] = on;
                    }
                }
            }
        }
        let covered = |x: usize, y: usize| {
            (0..2).any(|dy| (0..2).any(|dx| sample[(2 * y + dy) * sw + 2 * x + dx]))
        };
        let p = sc.plots[0];
        let (mut stray, mut changed) = (Vec::new(), 0);
        for y in (p.y0 as usize + 2)..(p.y1 as usize - 2) {
            for x in (p.x0 as usize + 2)..(p.x1 as usize - 2) {
                let k = (y * w + x) * 3;
                if with[k..k + 3] == without[k..k + 3] {
                    continue;
                }
                changed += 1;
                let near = (y - 1..=y + 1).any(|yy| (x - 1..=x + 1).any(|xx| covered(xx, yy)));
                if !near && stray.len() < 10 {
                    stray.push((x, y));
                }
            }
        }
        assert!(changed > 1000, "{name}: {changed} hatch pixels");
        assert!(
            stray.is_empty(),
            "{name}: hatch outside its class at {stray:?}"
        );
    }
}

/// PNG lines and edges are antialiased: the plot of a trajectory figure holds many blends of
/// the line colours and the white ground (plotters' bitmap backend alone draws each line in
/// its one colour: a handful of distinct colours).
#[test]
fn png_lines_are_antialiased() {
    use sleigh_roll::app::figure::{self, Format};
    let (data, opts, sc) = fig6_log_trajectory((600, 400));
    let p = sc.plots[0];
    let ((w, _), px) = decode_png(&figure::render(&data, &opts, Format::Png).unwrap());
    let mut colours = std::collections::BTreeSet::new();
    for y in (p.y0 as usize + 3)..(p.y1 as usize - 3) {
        for x in (p.x0 as usize + 3)..(p.x1 as usize - 3) {
            let k = (y * w + x) * 3;
            colours.insert([px[k], px[k + 1], px[k + 2]]);
        }
    }
    assert!(colours.len() > 100, "{} colours in the plot", colours.len());
}

/// Every log scale labels its ticks in one style: on the y axis of the log-|ψ| trajectory and
/// on the colour bar of every built-in preset's chart (the reduced ones, 30 x 20), the tick
/// labels are all decimals or all powers of ten (10⁻⁴, 7.6×10⁻³), never "0.01" beside "10⁻⁴"
/// or "1e-3".
#[test]
fn log_scales_label_every_tick_in_one_style() {
    use sleigh_roll::app::figure::scene::Align;
    use sleigh_roll::app::figure::{self, FigureOptions, Kind, Panel, Scene};
    let numeric = |t: &str| {
        !t.is_empty()
            && t.chars()
                .all(|c| c.is_ascii_digit() || ".−-×e⁰¹²³⁴⁵⁶⁷⁸⁹⁻".contains(c))
    };
    let exponent = |t: &str| {
        t.chars().any(|c| "⁰¹²³⁴⁵⁶⁷⁸⁹".contains(c))
            || t.char_indices().any(|(k, c)| {
                c == 'e'
                    && k > 0
                    && t[k + 1..].starts_with(|d: char| d.is_ascii_digit() || d == '-' || d == '−')
            })
    };
    let one_style = |name: &str, what: &str, labels: &[String]| {
        let n = labels.iter().filter(|l| exponent(l)).count();
        assert!(
            n == 0 || n == labels.len(),
            "{name}: {what} labels in two styles: {labels:?}"
        );
    };
    let scene_of = |s: &sleigh_roll::app::scenario::Scenario, kind: Kind, log_y: bool| -> Scene {
        let data = figure::compute(s, kind).unwrap();
        let opts = FigureOptions {
            kind,
            size: (1200, 800),
            title: "t".into(),
            log_y,
            ..FigureOptions::default()
        };
        figure::scene(
            &[Panel {
                data,
                title: String::new(),
            }],
            &opts,
        )
        .unwrap()
    };
    let fig6 = sleigh_roll::app::preset::load("fig6-linear-response").unwrap();
    let sc = scene_of(&fig6, Kind::Trajectory, true);
    let p = sc.plots[0];
    let y_ticks: Vec<String> = sc
        .texts
        .iter()
        .filter(|t| t.align == Align::Right && t.extent().x1 <= p.x0 && numeric(&t.text))
        .map(|t| t.text.clone())
        .collect();
    assert!(y_ticks.len() >= 5, "{y_ticks:?}");
    one_style("fig6", "y tick", &y_ticks);
    assert!(y_ticks.iter().all(|l| exponent(l)), "{y_ticks:?}");
    let mut bars = 0;
    for name in sleigh_roll::app::preset::builtin_names() {
        let mut s = sleigh_roll::app::preset::load(name).unwrap();
        if s.chart.layer.is_full() {
            continue;
        }
        s.chart.grid = [30, 20];
        for layer in [s.chart.layer, sleigh_roll::app::scenario::LayerName::MaxAbs] {
            s.chart.layer = layer;
            let sc = scene_of(&s, Kind::Chart, false);
            for b in &sc.bars {
                let labels: Vec<String> = sc
                    .texts
                    .iter()
                    .filter(|t| b.contains(&t.extent()) && numeric(&t.text))
                    .map(|t| t.text.clone())
                    .collect();
                if labels.len() >= 2 {
                    bars += 1;
                    one_style(name, "colour bar", &labels);
                }
            }
        }
    }
    assert!(bars >= 10, "{bars} colour bars checked");
}

/// The `title` and `caption` lines of a built-in preset replaced by `title` (none if empty).
fn preset_titled(dir: &Path, file: &str, title: &str) -> PathBuf {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("presets/fig3a-mathieu.toml"),
    )
    .unwrap();
    let mut out: String = text
        .lines()
        .filter(|l| !l.starts_with("title =") && !l.starts_with("caption ="))
        .map(|l| format!("{l}\n"))
        .collect();
    if !title.is_empty() {
        out = out.replacen("mode =", &format!("title = \"{title}\"\nmode ="), 1);
    }
    let p = dir.join(file);
    std::fs::write(&p, out).unwrap();
    p
}

/// The subscript <tspan>s of an SVG document (smaller than their text).
fn subscripts(doc: &roxmltree::Document) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("tspan") && n.attribute("font-size").is_some())
        .filter_map(|n| n.text().map(str::to_string))
        .collect()
}

/// Every <text> with <tspan>s, read as a viewer that honours only `x`, `y` and `dy` (Firefox):
/// each subscript (a 70% tspan) lies 0.2 to 0.35 font sizes below the text's baseline (as in
/// the PNG: 0.22 of plotters' size, which is 1.24 of the SVG's font size), each run at the
/// text's size after it back on the baseline, and no tspan relies on `baseline-shift`.
fn subscripts_are_lowered_and_reset(doc: &roxmltree::Document, what: &str) -> usize {
    let mut seen = 0;
    for text in doc.descendants().filter(|n| n.has_tag_name("text")) {
        let size: f64 = text.attribute("font-size").unwrap().parse().unwrap();
        let mut shift = 0.0;
        for span in text.children().filter(|n| n.has_tag_name("tspan")) {
            assert_eq!(span.attribute("baseline-shift"), None, "{what}");
            let dy: f64 = span.attribute("dy").expect("a dy").parse().unwrap();
            shift += dy;
            let content = span.text().unwrap_or("");
            if span.attribute("font-size") == Some("70%") {
                assert!(
                    (0.2..=0.35).contains(&(shift / size)),
                    "{what}: subscript {content:?} {shift} px below, size {size}"
                );
                seen += 1;
            } else {
                assert_eq!(span.attribute("font-size"), None, "{what}");
                assert!(
                    shift.abs() < 1e-9,
                    "{what}: {content:?} {shift} px off the baseline"
                );
            }
        }
    }
    seen
}

#[test]
fn a_file_name_standing_in_for_a_title_is_printed_as_it_is() {
    let dir = tmp_dir("stem");
    let p = preset_titled(&dir, "my_preset.toml", "");
    let svg = dir.join("stem.svg");
    figure(&["--preset", p.to_str().unwrap(), "--grid", "6x4"], &svg);
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert!(
        texts(&doc).iter().any(|t| t.ends_with("/my_preset.toml")),
        "{:?}",
        texts(&doc)
    );
    assert_eq!(subscripts(&doc), Vec::<String>::new());
    // A title the preset writes keeps its markup.
    let p = preset_titled(&dir, "titled.toml", "x_p and my_preset");
    figure(&["--preset", p.to_str().unwrap(), "--grid", "6x4"], &svg);
    let doc_text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&doc_text).unwrap();
    assert_eq!(subscripts(&doc), vec!["p".to_string(), "p".to_string()]);
}

#[test]
fn subscript_marker_characters_in_a_title_leave_a_well_formed_svg() {
    let dir = tmp_dir("markers");
    let p = preset_titled(
        &dir,
        "markers.toml",
        "a\u{E000}b_c\u{E001}d \u{E002}\u{E003}\u{E001}e",
    );
    let svg = dir.join("markers.svg");
    figure(&["--preset", p.to_str().unwrap(), "--grid", "6x4"], &svg);
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("a well-formed SVG");
    assert_eq!(
        text.matches("<tspan").count(),
        text.matches("</tspan>").count()
    );
    assert_eq!(subscripts(&doc), vec!["c".to_string()]);
    assert_eq!(subscripts_are_lowered_and_reset(&doc, "markers"), 1);
    assert!(!text.contains(['\u{E000}', '\u{E001}', '\u{E002}', '\u{E003}']));
    assert!(
        texts(&doc)
            .iter()
            .any(|t| t.starts_with("ab") && t.ends_with("d e")),
        "{:?}",
        texts(&doc)
    );
}
