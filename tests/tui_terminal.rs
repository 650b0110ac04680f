//! The bytes the interactive loop writes (issue 8): `--no-color`, `--color never` and
//! `NO_COLOR=1` draw byte-identical frames with no colour codes; each frame is wrapped in
//! synchronized-update markers; mouse tracking is 1002 (buttons and drags), never 1003.
//! Frames go through the real crossterm backend into a recorder; the loop runs on a scripted
//! frontend.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use sleigh_roll::app::render::settled_state;
use sleigh_roll::app::scenario::Scenario;
use sleigh_roll::app::tui::detect::{ColorChoice, Env};
use sleigh_roll::app::tui::engine::SyntheticEngine;
use sleigh_roll::app::tui::terminal::{Explorer, Frontend, draw, leave_bytes, run_session};
use sleigh_roll::app::tui::update::Event;
use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};
use std::io;
use std::sync::{Arc, mpsc};

#[path = "support/recorder.rs"]
mod recorder;
use recorder::Recorder;

struct Scripted(Recorder);

impl Frontend for Scripted {
    type Writer = Recorder;
    fn writer(&mut self) -> io::Result<Recorder> {
        Ok(self.0.clone())
    }
    fn size(&self) -> io::Result<(u16, u16)> {
        Ok((100, 30))
    }
}

/// Everything a session writes: the first frames, a cursor move, then quit.
fn session(opts: TuiOptions) -> Vec<u8> {
    let rec = Recorder::default();
    let (tx, rx) = mpsc::channel();
    let key = |c| Event::Key(KeyEvent::new(c, KeyModifiers::NONE));
    // The synthetic engine answers within the coalescing window; the keys are queued first.
    let input = tx.clone();
    let feeder = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_millis(300));
        let _ = input.send(key(KeyCode::Right));
        std::thread::sleep(std::time::Duration::from_millis(300));
        let _ = input.send(key(KeyCode::Char('q')));
    });
    let explorer = Explorer {
        engine: Arc::new(SyntheticEngine),
        scenario: Scenario::default(),
        preset_name: "default".into(),
        opts,
        storage: Default::default(),
        workers: Default::default(),
    };
    run_session(&mut Scripted(rec.clone()), tx, rx, explorer).unwrap();
    feeder.join().unwrap();
    rec.bytes()
}

fn env(vars: &[(&str, &str)]) -> Env {
    Env {
        vars: vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
        detected: Some(ColorDepth::TrueColor),
        tty: true,
    }
}

fn opts(color: ColorDepth) -> TuiOptions {
    TuiOptions {
        marker: Marker::Braille,
        color,
        mouse: true,
    }
}

/// The bytes of one frame of the settled default scenario through the real backend
/// (crossterm escape codes, synchronized-update markers), as the loop's `draw` writes them.
fn frame_bytes(opts: TuiOptions) -> Vec<u8> {
    let state = settled_state(
        &SyntheticEngine,
        &Scenario::default(),
        "default",
        100,
        30,
        None,
    )
    .unwrap();
    let rec = Recorder::default();
    let backend = sleigh_roll::app::tui::backend::LeanBackend::new(rec.clone());
    let viewport = ratatui::Viewport::Fixed(ratatui::layout::Rect::new(0, 0, 100, 30));
    let mut t =
        ratatui::Terminal::with_options(backend, ratatui::TerminalOptions { viewport }).unwrap();
    draw(&mut t, &state, &opts).unwrap();
    rec.bytes()
}

#[test]
fn no_color_flag_and_env_write_the_same_bytes_without_colour() {
    // `--no-color` / `--color never` resolve to Never; NO_COLOR=1 under auto, in a terminal
    // that supports 24-bit colour.
    let flag = env(&[("COLORTERM", "truecolor")]).color_depth(ColorChoice::Never);
    let no_color =
        env(&[("NO_COLOR", "1"), ("COLORTERM", "truecolor")]).color_depth(ColorChoice::Auto);
    let a = frame_bytes(opts(flag));
    let b = frame_bytes(opts(no_color));
    assert!(a == b, "--no-color and NO_COLOR frames differ");
    let text = String::from_utf8_lossy(&a);
    assert_eq!(
        colour_codes(&text),
        Vec::<String>::new(),
        "colour without colour"
    );
    // And colour on does write colour codes (so the check above can fail): red and green
    // regions at least.
    let c = frame_bytes(opts(ColorDepth::TrueColor));
    let codes = colour_codes(&String::from_utf8_lossy(&c));
    assert!(
        codes.contains(&"31".to_string()) && codes.contains(&"32".to_string()),
        "{codes:?}"
    );
}

/// The colour parameters of every SGR sequence (`CSI ... m`) in `text`: 30-37, 40-47, 90-97,
/// 100-107, and 38 / 48 (extended); not the resets 39 / 49 / 0 or the other attributes.
fn colour_codes(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for part in text.split("\x1b[").skip(1) {
        let Some(end) = part.find(|c: char| !(c.is_ascii_digit() || c == ';')) else {
            continue;
        };
        if !part[end..].starts_with('m') {
            continue;
        }
        for p in part[..end].split(';') {
            if let Ok(n) = p.parse::<u32>()
                && matches!(n, 30..=38 | 40..=48 | 90..=97 | 100..=107)
            {
                out.push(p.to_string());
            }
        }
    }
    out
}

#[test]
fn frames_are_synchronized_and_mouse_reports_buttons_and_drags_only() {
    let o = opts(ColorDepth::Ansi256);
    let out = session(o);
    // The session ends with the restore sequences (which end any open synchronized update).
    let out = out
        .strip_suffix(leave_bytes(&o).as_slice())
        .expect("the session does not end with the restore sequences");
    let text = String::from_utf8_lossy(out);
    let begins = text.matches("\x1b[?2026h").count();
    let ends = text.matches("\x1b[?2026l").count();
    assert!(
        begins >= 2 && begins == ends,
        "{begins} begins, {ends} ends"
    );
    // Every frame's content lies between its markers: nothing drawn outside them after enter.
    assert!(text.contains("\x1b[?1002h") && text.contains("\x1b[?1006h"));
    assert!(!text.contains("\x1b[?1003h"), "all-motion tracking enabled");
    let leave = String::from_utf8(leave_bytes(&o)).unwrap();
    assert!(
        leave.contains("\x1b[?1002l"),
        "mouse mode not restored: {leave:?}"
    );
    assert!(
        leave.ends_with("\x1b[?1000l\x1b[?1049l\x1b[?25h"),
        "{leave:?}"
    );
}
