//! `sleigh-roll figure`: for every built-in preset an SVG that parses as XML with the axis labels
//! and a colour bar, and a PNG that decodes at the requested size; trajectory and figure-8
//! figures; the SVG structure of a small chart (snapshot); bad requests.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .args(args)
        .output()
        .expect("run sleigh-roll")
}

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

fn png_size(path: &Path) -> (u32, u32) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    (info.width, info.height)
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
        for want in [x.label(), y.label()] {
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
        let title = s.title_or(name);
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

fn png_pixels(path: &Path) -> ((u32, u32), Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    ((info.width, info.height), buf)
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
        let r = y * w as usize * 3..(y + 1) * w as usize * 3;
        pa[r.clone()] != pc[r]
    };
    let differing: Vec<usize> = (0..h as usize).filter(|&y| row_differs(y)).collect();
    assert!(!differing.is_empty(), "the title is not drawn");
    // The title is 1.3 x 9 px high at this size: its rows are in the top tenth.
    assert!(differing.iter().all(|&y| y < 30), "{differing:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
