//! update() without a terminal: event sequences produce the expected state and commands.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers, MouseButton, MouseEvent, MouseEventKind};
use sleigh_roll::app::scenario::{Mode, Scenario};
use sleigh_roll::app::tui::engine::SyntheticEngine;
use sleigh_roll::app::tui::fields::FieldId;
use sleigh_roll::app::tui::layout;
use sleigh_roll::app::tui::state::{Focus, Overlay, PresetEntry, State};
use sleigh_roll::app::tui::update::{Command, Event, start, update};
use sleigh_roll::app::tui::worker::run_sync;

fn hill() -> Scenario {
    Scenario {
        mode: Mode::Hill,
        ..Scenario::default()
    }
}

fn key(c: KeyCode) -> Event {
    Event::Key(KeyEvent::new(c, KeyModifiers::NONE))
}

fn shift(c: KeyCode) -> Event {
    Event::Key(KeyEvent::new(c, KeyModifiers::SHIFT))
}

fn ch(c: char) -> Event {
    key(KeyCode::Char(c))
}

/// A settled state: started and every job run by the synthetic engine.
fn settled(s: Scenario) -> State {
    let (st, cmds) = start(State::new(s, "test", (120, 40)));
    run_sync(&SyntheticEngine, st, cmds)
}

fn feed(mut s: State, evs: impl IntoIterator<Item = Event>) -> (State, Vec<Command>) {
    let mut all = Vec::new();
    for e in evs {
        let (n, c) = update(s, e);
        s = n;
        all.extend(c);
    }
    (s, all)
}

fn kinds(cmds: &[Command]) -> Vec<&'static str> {
    cmds.iter()
        .map(|c| match c {
            Command::Chart { .. } => "chart",
            Command::Curves { .. } => "curves",
            Command::Readout { .. } => "readout",
            Command::Trajectory { .. } => "trajectory",
            Command::ListPresets => "list",
            Command::LoadPreset(_) => "load",
            Command::Save { .. } => "save",
            Command::Quit => "quit",
        })
        .collect()
}

#[test]
fn start_requests_every_job_once() {
    let (s, cmds) = start(State::new(hill(), "test", (120, 40)));
    assert_eq!(kinds(&cmds), ["chart", "curves", "readout", "trajectory"]);
    assert_eq!((s.chart_gen, s.point_gen), (1, 1));
    let s = run_sync(&SyntheticEngine, s, cmds);
    assert!(!s.chart.pending && !s.readout.pending && !s.trajectory.pending);
    assert!(s.chart.ok().is_some() && s.readout.ok().is_some());
}

#[test]
fn arrows_move_the_cursor_by_a_fiftieth_and_shift_is_fine() {
    let s = settled(hill());
    let (d0, e0) = s.cursor;
    let w = 2.5 - -0.25;
    let (s, cmds) = feed(s, [key(KeyCode::Right)]);
    assert!((s.cursor.0 - (d0 + w / 50.0)).abs() < 1e-12);
    assert_eq!(s.cursor.1, e0);
    // A cursor move recomputes only the point jobs, with a new generation.
    assert_eq!(kinds(&cmds), ["readout", "trajectory"]);
    assert_eq!(s.point_gen, 2);
    assert_eq!(s.chart_gen, 1);
    let (s, _) = feed(s, [shift(KeyCode::Left), ch('k')]);
    assert!((s.cursor.0 - (d0 + 0.9 * w / 50.0)).abs() < 1e-12);
    assert!((s.cursor.1 - (e0 + 1.0 / 25.0)).abs() < 1e-12);
    // The scenario's cursor follows (so saving keeps it).
    assert_eq!(s.scenario.cursor.delta, s.cursor.0);
}

#[test]
fn cursor_is_clamped_to_the_window_and_stops_asking_for_work() {
    let s = settled(hill());
    let (s, _) = feed(s, std::iter::repeat_n(key(KeyCode::Down), 200));
    assert_eq!(s.cursor.1, 0.0);
    let (_, cmds) = feed(s, [key(KeyCode::Down)]);
    assert!(cmds.is_empty(), "no job for a move that changes nothing");
}

#[test]
fn stale_results_are_dropped_by_generation() {
    let s = settled(hill());
    let before = s.readout.clone();
    let (s, _) = feed(s, [key(KeyCode::Right)]); // point_gen 2
    let old = SyntheticEngine_readout(&s, 0.1, 0.1);
    let (s, _) = feed(
        s,
        [Event::ReadoutDone {
            generation: 1,
            result: Ok(old),
            ms: 1.0,
        }],
    );
    assert!(s.readout.pending, "still waiting for generation 2");
    assert_eq!(
        s.readout.value, before.value,
        "old value kept, stale one dropped"
    );
}

#[allow(non_snake_case)]
fn SyntheticEngine_readout(s: &State, d: f64, e: f64) -> sleigh_roll::app::tui::engine::Readout {
    use sleigh_roll::app::tui::engine::Engine;
    SyntheticEngine.readout(&s.scenario, d, e).unwrap()
}

fn select(mut s: State, id: FieldId) -> State {
    if s.focus != Focus::Params {
        s = update(s, key(KeyCode::Tab)).0;
    }
    let target = s.fields().iter().position(|f| *f == id).unwrap();
    while s.selected != target {
        let k = if s.selected < target {
            KeyCode::Down
        } else {
            KeyCode::Up
        };
        s = update(s, key(k)).0;
    }
    s
}

#[test]
fn typing_a_value_edits_the_scenario_and_recomputes() {
    let s = settled(hill());
    let s = select(s, FieldId::Xi0);
    let (s, _) = feed(s, [key(KeyCode::Enter)]);
    assert_eq!(s.edit.as_deref(), Some("0"));
    let (s, cmds) = feed(
        s,
        [
            key(KeyCode::Backspace),
            ch('0'),
            ch('.'),
            ch('1'),
            key(KeyCode::Enter),
        ],
    );
    assert_eq!(s.scenario.hill.xi0, 0.1);
    assert_eq!(s.edit, None);
    assert_eq!(kinds(&cmds), ["chart", "curves", "readout", "trajectory"]);
    assert_eq!(s.chart_gen, 2);
    assert!(s.chart.pending, "old chart stays visible, marked stale");
    assert!(s.chart.value.is_some());
}

#[test]
fn invalid_values_are_refused_naming_the_limit() {
    let s = settled(hill());
    let s = select(s, FieldId::DeltaMin);
    let (s, cmds) = feed(
        s,
        [
            key(KeyCode::Enter),
            key(KeyCode::Backspace),
            key(KeyCode::Backspace),
            key(KeyCode::Backspace),
            key(KeyCode::Backspace),
            key(KeyCode::Backspace),
            ch('5'),
            key(KeyCode::Enter),
        ],
    );
    assert!(cmds.is_empty());
    assert_eq!(s.scenario.chart.delta, [-0.25, 2.5]);
    let m = s.message.clone().unwrap();
    assert!(m.error && m.text.contains("chart.delta"), "{}", m.text);
    assert_eq!(s.edit.as_deref(), Some("5"), "the entry stays open to fix");
    let (s, _) = feed(s, [key(KeyCode::Esc)]);
    assert_eq!(s.edit, None);
    // Not a number.
    let (s, _) = feed(s, [key(KeyCode::Enter), ch('x'), key(KeyCode::Enter)]);
    assert!(s.message.unwrap().text.contains("not a finite number"));
}

#[test]
fn nudges_step_and_shift_is_coarse() {
    let s = settled(hill());
    let s = select(s, FieldId::NDelta);
    let (s, _) = feed(s, [key(KeyCode::Right)]);
    assert_eq!(s.scenario.chart.grid[0], 210);
    let (s, _) = feed(s, [shift(KeyCode::Left)]);
    assert_eq!(s.scenario.chart.grid[0], 110);
    let s = select(s, FieldId::Xi0);
    let (s, _) = feed(
        s,
        [
            key(KeyCode::Right),
            key(KeyCode::Right),
            key(KeyCode::Right),
        ],
    );
    assert_eq!(s.scenario.hill.xi0, 0.03, "no floating-point drift");
}

#[test]
fn mode_switch_changes_the_fields_shown() {
    let s = settled(hill());
    assert!(!s.fields().contains(&FieldId::Density));
    let s = select(s, FieldId::Mode);
    let (s, cmds) = feed(s, [key(KeyCode::Right)]);
    assert_eq!(s.scenario.mode, Mode::Sleigh);
    assert!(s.fields().contains(&FieldId::Density));
    assert_eq!(s.selected_field(), FieldId::Mode);
    assert!(kinds(&cmds).contains(&"chart"));
}

#[test]
fn preset_switch_through_the_picker() {
    let s = settled(hill());
    let (s, cmds) = feed(s, [ch('p')]);
    assert_eq!(kinds(&cmds), ["list"]);
    let entries = vec![
        PresetEntry {
            name: "default".into(),
            description: "a".into(),
        },
        PresetEntry {
            name: "fig3a-mathieu".into(),
            description: "b".into(),
        },
    ];
    let (s, cmds) = feed(
        s,
        [
            Event::PresetList(entries),
            key(KeyCode::Down),
            key(KeyCode::Enter),
        ],
    );
    assert_eq!(cmds, vec![Command::LoadPreset("fig3a-mathieu".into())]);
    assert_eq!(s.overlay, Overlay::None);
    let mut next = Scenario::default();
    next.chart.delta = [0.0, 1.0];
    next.cursor.delta = 0.25;
    next.cursor.epsilon = 0.1;
    let gens = (s.chart_gen, s.point_gen);
    let (s, cmds) = feed(
        s,
        [Event::PresetLoaded(Ok((
            "fig3a-mathieu".into(),
            next.clone(),
        )))],
    );
    assert_eq!(s.preset_name, "fig3a-mathieu");
    assert_eq!(s.scenario.mode, Mode::Sleigh);
    assert_eq!(s.cursor, (0.25, 0.1));
    assert_eq!(s.base_window, ([0.0, 1.0], [0.0, 1.0]));
    assert_eq!(kinds(&cmds), ["chart", "curves", "readout", "trajectory"]);
    assert!(
        s.chart_gen > gens.0 && s.point_gen > gens.1,
        "old jobs become stale"
    );
    // A broken preset is reported without leaving.
    let (s, _) = feed(
        s,
        [Event::PresetLoaded(Err(
            "bad.toml:3:1: body.density must be > 0".into(),
        ))],
    );
    assert!(!s.quit);
    assert!(s.message.unwrap().text.contains("body.density"));
}

#[test]
fn resize_and_mouse_click_place_the_cursor() {
    let s = settled(hill());
    let (s, _) = feed(s, [Event::Resize(80, 24)]);
    assert_eq!(s.size, (80, 24));
    let r = layout::chart_plot(80, 24, false).unwrap();
    // Click the middle cell of the plot.
    let click = Event::Mouse(MouseEvent {
        kind: MouseEventKind::Down(MouseButton::Left),
        column: r.x + r.width / 2,
        row: r.y + r.height / 2,
        modifiers: KeyModifiers::NONE,
    });
    let (s, cmds) = feed(s, [click]);
    assert_eq!(kinds(&cmds), ["readout", "trajectory"]);
    let cell_d = 2.75 / r.width as f64;
    let cell_e = 1.0 / r.height as f64;
    assert!(
        (s.cursor.0 - (-0.25 + 2.75 * ((r.width / 2) as f64 + 0.5) / r.width as f64)).abs() < 1e-12
    );
    assert!((s.cursor.0 - 1.125).abs() <= cell_d);
    assert!((s.cursor.1 - 0.5).abs() <= cell_e);
    // A click outside the plot does nothing.
    let outside = Event::Mouse(MouseEvent {
        kind: MouseEventKind::Down(MouseButton::Left),
        column: 0,
        row: 0,
        modifiers: KeyModifiers::NONE,
    });
    let (s2, cmds) = feed(s.clone(), [outside]);
    assert!(cmds.is_empty());
    assert_eq!(s2.cursor, s.cursor);
}

#[test]
fn zoom_pan_and_reset() {
    let s = settled(hill());
    let (s, cmds) = feed(s, [ch('+')]);
    let [a, b] = s.scenario.chart.delta;
    assert!((b - a - 1.375).abs() < 1e-12);
    assert!(a <= s.cursor.0 && s.cursor.0 <= b);
    assert!(kinds(&cmds).contains(&"chart"));
    let (s, _) = feed(s, [ch(']')]);
    assert!((s.scenario.chart.delta[0] - (a + 1.375 / 4.0)).abs() < 1e-12);
    let (s, _) = feed(s, [ch('0')]);
    assert_eq!(s.scenario.chart.delta, [-0.25, 2.5]);
    assert_eq!(s.scenario.chart.epsilon, [0.0, 1.0]);
}

#[test]
fn quit_help_and_toggles() {
    let s = settled(hill());
    let (s, _) = feed(s, [ch('?')]);
    assert_eq!(s.overlay, Overlay::Help);
    let (s, cmds) = feed(s, [ch('x')]);
    assert_eq!(s.overlay, Overlay::None);
    assert!(cmds.is_empty());
    let (s, _) = feed(s, [ch('2'), ch('v')]);
    assert!(!s.shows(sleigh_roll::app::scenario::TrajectoryModel::Forced));
    assert_eq!(s.traj_view, sleigh_roll::app::tui::state::TrajView::Phase);
    let (s1, cmds) = feed(s.clone(), [ch('q')]);
    assert!(s1.quit && cmds == vec![Command::Quit]);
    let ctrl_c = Event::Key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL));
    let (s2, cmds) = feed(s.clone(), [key(KeyCode::Tab), key(KeyCode::Enter), ctrl_c]);
    assert!(
        s2.quit && cmds == vec![Command::Quit],
        "Ctrl-C quits even while typing"
    );
    let (s3, cmds) = feed(s, [ch('s'), Event::Hangup]);
    assert!(
        s3.quit && cmds == vec![Command::Quit],
        "a hangup quits even in the save prompt"
    );
}

#[test]
fn save_prompt_asks_before_overwriting() {
    let s = settled(hill());
    let (s, _) = feed(s, [ch('s')]);
    assert!(matches!(s.overlay, Overlay::SavePrompt { .. }));
    let mut evs = vec![];
    for _ in 0..40 {
        evs.push(key(KeyCode::Backspace));
    }
    evs.extend("my.toml".chars().map(ch));
    evs.push(key(KeyCode::Enter));
    let (s, cmds) = feed(s, evs);
    assert!(matches!(&cmds[..], [Command::Save { path, force: false, .. }] if path == "my.toml"));
    let (s, _) = feed(s, [Event::SaveExists("my.toml".into())]);
    assert!(matches!(s.overlay, Overlay::ConfirmOverwrite { .. }));
    let (s, cmds) = feed(s, [ch('y')]);
    assert!(matches!(&cmds[..], [Command::Save { force: true, .. }]));
    let (s, _) = feed(s, [Event::Saved(Ok("my.toml".into()))]);
    assert_eq!(s.overlay, Overlay::None);
    assert!(s.message.unwrap().text.contains("saved my.toml"));
}

#[test]
fn text_entry_ignores_control_chords_and_ctrl_u_clears() {
    let s = settled(hill());
    let s = select(s, FieldId::Gamma);
    let ctrl = |c| Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL));
    let (s, _) = feed(s, [key(KeyCode::Enter), ctrl('x'), ch('1')]);
    assert_eq!(s.edit.as_deref(), Some("01"));
    let (s, _) = feed(s, [ctrl('u'), ch('2'), key(KeyCode::Enter)]);
    assert_eq!(s.scenario.hill.gamma, 2.0);
}

#[test]
fn alt_chords_are_ignored() {
    // Esc followed quickly by an arrow's escape sequence arrives as Alt+'[' then 'B'.
    let s = settled(hill());
    let before = s.scenario.clone();
    let alt = |c| Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::ALT));
    let (s, cmds) = feed(s, [alt('['), alt('q'), alt('+')]);
    assert!(cmds.is_empty());
    assert_eq!(s.scenario, before);
    assert!(!s.quit);
}

fn click(column: u16, row: u16) -> Event {
    Event::Mouse(MouseEvent {
        kind: MouseEventKind::Down(MouseButton::Left),
        column,
        row,
        modifiers: KeyModifiers::NONE,
    })
}

#[test]
fn clicking_a_parameter_row_selects_that_field() {
    use sleigh_roll::app::tui::worker::frame_text;
    use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};
    let opts = TuiOptions {
        marker: Marker::Ascii,
        color: ColorDepth::None,
        mouse: true,
    };
    // 120x40: the pane is the left column; row 1 is the "[mode]" header, row 4 hill's gamma.
    let s = settled(hill());
    let (s, cmds) = feed(s, [click(5, 4)]);
    assert!(cmds.is_empty(), "selecting computes nothing");
    assert_eq!(s.focus, Focus::Params);
    assert_eq!(s.selected_field(), FieldId::Gamma);
    let (s2, _) = feed(s.clone(), [click(5, 3)]); // the "[hill]" header
    assert_eq!(s2.selected, s.selected);
    // Every row that maps to a field shows the selection mark there after the click, also
    // once the list has scrolled (select the last field first) and at 80x24 (after Tab the
    // pane sits where the trajectory was).
    for (size, pre) in [
        ((120, 40), vec![]),
        ((120, 24), vec![key(KeyCode::Tab)]),
        ((80, 24), vec![key(KeyCode::Tab)]),
    ] {
        let mut s = settled(hill());
        s.size = size;
        let (mut s, _) = feed(s, pre);
        for _ in 0..40 {
            if s.size.1 == 24 && s.size.0 == 120 {
                s = feed(s, [key(KeyCode::Down)]).0;
            }
        }
        let p = layout::panes(size.0, size.1, s.focus == Focus::Params).unwrap();
        let mut hits = 0;
        for row in p.params.y..p.params.y + p.params.height {
            let (n, _) = feed(s.clone(), [click(p.params.x + 3, row)]);
            if n.selected != s.selected || n.focus != s.focus {
                hits += 1;
                let t = frame_text(&n, size.0, size.1, &opts);
                let line: Vec<char> = t.lines().nth(row as usize).unwrap().chars().collect();
                assert_eq!(
                    line[p.params.x as usize + 1],
                    '>',
                    "{size:?} row {row}\n{t}"
                );
            }
        }
        assert!(hits >= 5, "{size:?}: {hits} clickable rows");
    }
    // At 80x24 with the chart focused the parameters are hidden: a click there is the
    // trajectory pane and selects nothing.
    let mut s = settled(hill());
    s.size = (80, 24);
    let (n, cmds) = feed(s.clone(), [click(3, 15)]);
    assert!(cmds.is_empty());
    assert_eq!((n.selected, n.focus), (s.selected, Focus::Chart));
}
