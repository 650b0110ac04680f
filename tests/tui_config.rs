//! The configuration file as the explorer uses it: the theme changes the chart's colours, the
//! step sizes change what the keys do, and a bad file's located messages reach the status line
//! and the message log while the explorer keeps its defaults.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use sleigh_roll::app::scenario::{LayerName, Mode, Scenario};
use sleigh_roll::app::tui::config::{self, Settings, Steps};
use sleigh_roll::app::tui::engine::SyntheticEngine;
use sleigh_roll::app::tui::jobs::run_sync;
use sleigh_roll::app::tui::state::{Overlay, State};
use sleigh_roll::app::tui::update::{Event, start, update};
use sleigh_roll::app::tui::view;
use sleigh_roll::app::tui::{ColorDepth, Marker, ThemeName, TuiOptions};
use std::collections::HashSet;

fn settled(layer: LayerName) -> State {
    let mut sc = Scenario {
        mode: Mode::Hill,
        ..Scenario::default()
    };
    sc.chart.layer = layer;
    let (st, cmds) = start(State::new(sc, "test", (120, 40)));
    run_sync(&SyntheticEngine, st, cmds)
}

/// Every colour drawn in the chart pane (foreground and background).
fn chart_colours(s: &State, depth: ColorDepth) -> HashSet<Color> {
    let opts = TuiOptions {
        marker: Marker::Braille,
        color: depth,
        mouse: false,
    };
    let area = Rect::new(0, 0, s.size.0, s.size.1);
    let mut buf = Buffer::empty(area);
    view::draw(s, area, &mut buf, &opts);
    let p = sleigh_roll::app::tui::layout::chart_plot(s.size.0, s.size.1, false).unwrap();
    let mut out = HashSet::new();
    for y in p.y..p.y + p.height {
        for x in p.x..p.x + p.width {
            let c = &buf[(x, y)];
            out.insert(c.fg);
            out.insert(c.bg);
        }
    }
    out
}

fn configure(s: State, settings: Settings, problems: Vec<String>) -> State {
    update(s, Event::Configure { settings, problems }).0
}

#[test]
fn okabe_ito_theme_changes_the_chart_colours() {
    let okabe = Settings {
        theme: ThemeName::OkabeIto,
        ..Settings::default()
    };
    // Stability classes: red / green by default; Okabe-Ito vermillion / sky blue.
    let s = settled(LayerName::Stability);
    let default = chart_colours(&s, ColorDepth::TrueColor);
    assert!(default.contains(&Color::Red) && default.contains(&Color::Green));
    let s = configure(s, okabe, vec![]);
    let themed = chart_colours(&s, ColorDepth::TrueColor);
    assert!(themed.contains(&Color::Rgb(213, 94, 0)), "{themed:?}");
    assert!(themed.contains(&Color::Rgb(86, 180, 233)), "{themed:?}");
    assert!(!themed.contains(&Color::Red) && !themed.contains(&Color::Green));
    // 256 colours: the nearest xterm colours, not the ANSI red / green.
    let themed = chart_colours(&s, ColorDepth::Ansi256);
    assert!(!themed.contains(&Color::Red) && !themed.contains(&Color::Green));
    assert!(themed.iter().any(|c| matches!(c, Color::Indexed(_))));
    // Heat maps: cividis instead of viridis (viridis starts at #440154, cividis at #00204d).
    let s = settled(LayerName::MaxAbs);
    let viridis = chart_colours(&s, ColorDepth::TrueColor);
    let s = configure(s, okabe, vec![]);
    let cividis = chart_colours(&s, ColorDepth::TrueColor);
    let rgb = |set: &HashSet<Color>| -> HashSet<Color> {
        set.iter()
            .filter(|c| matches!(c, Color::Rgb(..)))
            .copied()
            .collect()
    };
    let (v, c) = (rgb(&viridis), rgb(&cividis));
    assert!(v.len() > 5 && c.len() > 5, "{v:?} {c:?}");
    assert!(
        v.is_disjoint(&c),
        "the two ramps share colours: {:?}",
        v.intersection(&c)
    );
    // Cividis has no purple: its blue channel never exceeds its red by much at the top, and
    // its low end is dark blue (b > r).
    assert!(c.iter().all(|col| match col {
        Color::Rgb(r, g, _) => *g as i32 >= *r as i32 - 60,
        _ => true,
    }));
}

#[test]
fn configured_steps_drive_the_keys_and_survive_a_preset_load() {
    let steps = Steps {
        cursor_x: 100,
        large: 4,
        ..Steps::default()
    };
    let s = configure(
        settled(LayerName::Stability),
        Settings {
            steps,
            ..Settings::default()
        },
        vec![],
    );
    let (d0, _) = s.cursor;
    let w = 2.5 - -0.25;
    let key = |c| Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
    let (s, _) = update(s, key('l'));
    assert!(
        (s.cursor.0 - (d0 + w / 100.0)).abs() < 1e-12,
        "{:?}",
        s.cursor
    );
    let (s, _) = update(s, key('L'));
    assert!(
        (s.cursor.0 - (d0 + 5.0 * w / 100.0)).abs() < 1e-12,
        "{:?}",
        s.cursor
    );
    let (s, _) = update(
        s,
        Event::PresetLoaded(Ok((
            "x".into(),
            Scenario {
                mode: Mode::Hill,
                ..Scenario::default()
            },
        ))),
    );
    assert_eq!(s.settings.steps, steps);
}

#[test]
fn a_bad_configuration_is_shown_located_and_kept_in_the_log() {
    let text = "theme = \"okabe-ito\"\nmarker = \"dots\"\n[steps]\nzoom = 0.5\n";
    let (cfg, problems) = config::parse(text, "/home/u/.config/sleigh-roll/config.toml");
    let problems: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
    assert_eq!(problems.len(), 2, "{problems:?}");
    assert!(problems[0].starts_with("/home/u/.config/sleigh-roll/config.toml:2:10: marker: "));
    assert!(problems[1].starts_with("/home/u/.config/sleigh-roll/config.toml:4:8: steps.zoom: "));
    // The good key is kept.
    assert_eq!(cfg.settings.theme, ThemeName::OkabeIto);
    let s = configure(
        settled(LayerName::Stability),
        cfg.settings,
        problems.clone(),
    );
    let logged: Vec<&str> = s.log.iter().map(|m| m.text.as_str()).collect();
    for p in &problems {
        assert!(logged.contains(&p.as_str()), "{logged:?}");
    }
    let m = s.message.as_ref().unwrap();
    assert!(m.error && m.text.contains("2 problems"), "{m:?}");
    assert_eq!(s.overlay, Overlay::None);
    assert_eq!(s.settings.steps, Steps::default());
}
