//! update() without a terminal: event sequences produce the expected state and commands.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers, MouseButton, MouseEvent, MouseEventKind};
use sleigh_roll::app::scenario::{Mode, Scenario};
use sleigh_roll::app::tui::engine::SyntheticEngine;
use sleigh_roll::app::tui::fields::FieldId;
use sleigh_roll::app::tui::jobs::run_sync;
use sleigh_roll::app::tui::layout;
use sleigh_roll::app::tui::state::{Focus, Overlay, PresetEntry, State};
use sleigh_roll::app::tui::state::{Picker, TrajView};
use sleigh_roll::app::tui::update::{Command, Event, start, update};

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

/// The commands' kinds, without the status message timers.
fn kinds(cmds: &[Command]) -> Vec<&'static str> {
    cmds.iter()
        .filter(|c| !matches!(c, Command::ExpireMessage(_)))
        .map(|c| match c {
            Command::Chart { .. } => "chart",
            Command::Curves { .. } => "curves",
            Command::Readout { .. } => "readout",
            Command::Trajectory { .. } => "trajectory",
            Command::ListPresets => "list",
            Command::LoadPreset(_) => "load",
            Command::Save { .. } => "save",
            Command::Export(_) => "export",
            Command::ExpireMessage(_) => "expire",
            Command::Suspend => "suspend",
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
fn arrows_move_the_cursor_by_a_fiftieth_and_shift_by_ten_of_them() {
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
    assert!((s.cursor.0 - (d0 - 9.0 * w / 50.0)).abs() < 1e-12);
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
    assert!(kinds(&cmds).is_empty());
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
            problem: None,
        },
        PresetEntry {
            name: "fig3a-mathieu".into(),
            description: "b".into(),
            problem: None,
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
    assert_eq!(s.base_window.windows, ([0.0, 1.0], [0.0, 1.0]));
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
    // Inside the clicked cell (snapped to a round step smaller than a cell).
    let centre = -0.25 + 2.75 * ((r.width / 2) as f64 + 0.5) / r.width as f64;
    assert!((s.cursor.0 - centre).abs() <= cell_d / 2.0 + 1e-12);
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
    assert_eq!(s.overlay, Overlay::Help { first: 0 });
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
    use sleigh_roll::app::render::frame_text;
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

fn ctrl(c: char) -> Event {
    Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL))
}

/// A capital letter as terminals send it (with the Shift modifier).
fn cap(c: char) -> Event {
    Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::SHIFT))
}

/// Commands other than the message timers.
fn work(cmds: &[Command]) -> Vec<&'static str> {
    kinds(cmds)
}

fn text(s: &State) -> String {
    s.message
        .as_ref()
        .map(|m| m.text.clone())
        .unwrap_or_default()
}

#[test]
fn capital_hjkl_step_ten_times_hjkl() {
    // Capitals are the larger step (vim / btop): from (0.7, 0.02) `l` moves +0.055
    // (2.75 / 50), `L` +0.55; the help says so.
    let s = settled(hill());
    assert_eq!(s.cursor, (0.7, 0.02));
    let (l, _) = feed(s.clone(), [ch('l')]);
    assert!((l.cursor.0 - 0.755).abs() < 1e-12, "{:?}", l.cursor);
    for e in [cap('L'), ch('L'), shift(KeyCode::Right)] {
        let (big, _) = feed(s.clone(), [e]);
        assert!((big.cursor.0 - 1.25).abs() < 1e-12, "{:?}", big.cursor);
    }
    let (k, _) = feed(s.clone(), [cap('K')]);
    assert!((k.cursor.1 - 0.42).abs() < 1e-12, "{:?}", k.cursor);
    let (h, _) = feed(s.clone(), [cap('H')]);
    assert!((h.cursor.0 - 0.15).abs() < 1e-12, "{:?}", h.cursor);
    let (j, _) = feed(s, [cap('J')]);
    assert_eq!(j.cursor.1, 0.0, "clamped at the window");
    let help = sleigh_roll::app::tui::keymap::BINDINGS
        .iter()
        .map(|b| b.help);
    assert!(
        help.clone()
            .any(|h| h.starts_with("chart: 10 cursor steps"))
    );
    assert!(!help.clone().any(|h| h.contains("1/10")));
}

#[test]
fn keys_typed_ahead_after_p_go_to_the_picker() {
    // `p fig3 Enter` in one burst: the picker opens at once with the built-ins (the user
    // files arrive later), the filter takes the letters and Enter loads the first match.
    let s = settled(hill());
    let before = s.cursor;
    let mut evs = vec![ch('p')];
    evs.extend("fig3".chars().map(ch));
    evs.push(key(KeyCode::Enter));
    let (s, cmds) = feed(s, evs);
    assert_eq!(s.cursor, before, "no key reached the chart");
    assert_eq!(
        cmds.iter()
            .filter(|c| !matches!(c, Command::ExpireMessage(_)))
            .cloned()
            .collect::<Vec<_>>(),
        vec![
            Command::ListPresets,
            Command::LoadPreset("fig3a-mathieu".into())
        ]
    );
    assert_eq!(s.overlay, Overlay::None);
    // The list arriving after the picker closed does not reopen it.
    let (s, _) = feed(s, [Event::PresetList(vec![])]);
    assert_eq!(s.overlay, Overlay::None);
    // `p j j Enter`: j types into the filter; no match, Enter loads nothing.
    let (s, cmds) = feed(s, [ch('p'), ch('j'), ch('j'), key(KeyCode::Enter)]);
    assert_eq!(work(&cmds), ["list"]);
    assert!(matches!(&s.overlay, Overlay::Picker(p) if p.filter == "jj"));
}

fn entries(names: &[&str]) -> Vec<PresetEntry> {
    names
        .iter()
        .map(|n| PresetEntry {
            name: n.to_string(),
            description: format!("about {n}"),
            problem: None,
        })
        .collect()
}

fn picker(s: &State) -> &Picker {
    match &s.overlay {
        Overlay::Picker(p) => p,
        o => panic!("no picker: {o:?}"),
    }
}

#[test]
fn picker_opens_on_the_current_preset_and_moves_like_a_list() {
    let mut s = settled(hill());
    s.preset_source = "fig5a-mean-damping-0".into();
    let (s, _) = feed(s, [ch('p')]);
    let n = sleigh_roll::app::preset::builtin_names().len();
    assert_eq!(picker(&s).entries.len(), n);
    assert_eq!(
        picker(&s).selected_entry().unwrap().name,
        "fig5a-mean-damping-0"
    );
    // User files arrive: the selection stays on the same entry.
    let mut all = sleigh_roll::app::tui::update::builtin_entries();
    all.extend(entries(&["./mine.toml"]));
    let (s, _) = feed(s, [Event::PresetList(all)]);
    assert_eq!(picker(&s).entries.len(), n + 1);
    assert_eq!(
        picker(&s).selected_entry().unwrap().name,
        "fig5a-mean-damping-0"
    );
    let (s, _) = feed(s, [key(KeyCode::End)]);
    assert_eq!(picker(&s).selected_entry().unwrap().name, "./mine.toml");
    let (s, _) = feed(s, [key(KeyCode::Home)]);
    assert_eq!(picker(&s).selected, 0);
    let (s, _) = feed(s, [key(KeyCode::PageDown)]);
    assert_eq!(picker(&s).selected, 10);
    let (s, _) = feed(s, [key(KeyCode::PageDown), key(KeyCode::PageDown)]);
    assert_eq!(picker(&s).selected, n, "PageDown stops at the last");
    let (s, _) = feed(s, [key(KeyCode::PageUp), key(KeyCode::Up)]);
    assert_eq!(picker(&s).selected, n - 11);
    // Tab: list keys; g G j k move, letters no longer type.
    let (s, _) = feed(s, [key(KeyCode::Tab), ch('g')]);
    assert_eq!(picker(&s).selected, 0);
    let (s, _) = feed(s, [ch('G')]);
    assert_eq!(picker(&s).selected, n);
    let (s, _) = feed(s, [ch('k'), ch('k'), ch('j')]);
    assert_eq!(picker(&s).selected, n - 1);
    assert_eq!(picker(&s).filter, "");
    // `/` types again; the filter matches descriptions too, case-insensitively.
    let (s, _) = feed(s, "/mathieu".chars().map(ch));
    let p = picker(&s);
    let names: Vec<&str> = p
        .matches()
        .iter()
        .map(|&i| p.entries[i].name.as_str())
        .collect();
    assert!(
        names.starts_with(&["fig3a-mathieu", "fig3b-mathieu-damped"]),
        "{names:?}"
    );
    assert!(
        names.contains(&"hill"),
        "hill's description names Mathieu: {names:?}"
    );
    let (s, _) = feed(s, std::iter::repeat_n(key(KeyCode::Backspace), 7));
    assert_eq!(picker(&s).filter, "");
    let (s, _) = feed(s, [key(KeyCode::Esc)]);
    assert_eq!(s.overlay, Overlay::None);
}

#[test]
fn zooming_out_at_the_preset_window_clamps_to_epsilon_ge_0() {
    // The case: `-` at [0, 1] around epsilon = 0.02 would give [-0.02, 1.98].
    let s = settled(hill());
    let (s, cmds) = feed(s, [ch('-')]);
    assert_eq!(s.scenario.chart.epsilon, [0.0, 2.0]);
    assert!((s.scenario.chart.delta[1] - s.scenario.chart.delta[0] - 5.5).abs() < 1e-12);
    assert!(work(&cmds).contains(&"chart"));
    let m = s.message.clone().unwrap();
    assert!(!m.error && m.text.contains("epsilon >= 0"), "{m:?}");
    // Panning down at epsilon.min = 0 moves nothing and says why, without an error.
    let (s2, cmds) = feed(s.clone(), [ch('{')]);
    assert_eq!(s2.scenario.chart.epsilon, [0.0, 2.0]);
    assert!(work(&cmds).is_empty());
    assert!(!s2.message.as_ref().unwrap().error, "{:?}", s2.message);
    // Ctrl+Down too.
    let (s2, _) = feed(
        s2,
        [Event::Key(KeyEvent::new(
            KeyCode::Down,
            KeyModifiers::CONTROL,
        ))],
    );
    assert_eq!(s2.scenario.chart.epsilon, [0.0, 2.0]);
    // A pan down from [0.5, 2.5] stops at 0 with the height kept.
    let mut s3 = s;
    s3.scenario.chart.epsilon = [0.2, 2.2];
    let (s3, _) = feed(s3, [ch('{')]);
    assert_eq!(s3.scenario.chart.epsilon, [0.0, 2.0]);
}

#[test]
fn a_typed_negative_epsilon_min_is_clamped_to_0() {
    let mut sc = hill();
    sc.chart.epsilon = [0.5, 1.0];
    let s = select(settled(sc), FieldId::EpsMin);
    let (s, _) = feed(
        s,
        [
            key(KeyCode::Enter),
            ctrl('u'),
            ch('-'),
            ch('1'),
            key(KeyCode::Enter),
        ],
    );
    assert_eq!(s.scenario.chart.epsilon, [0.0, 1.0]);
    assert_eq!(s.edit, None);
    assert!(text(&s).contains("clamped to 0"), "{:?}", s.message);
}

#[test]
fn fig2_limit_cycle_opens_on_the_figure8() {
    let sc = sleigh_roll::app::preset::load("fig2-limit-cycle").unwrap();
    let s = State::new(sc.clone(), "fig2-limit-cycle", (120, 40));
    assert_eq!(s.traj_view, TrajView::Figure8);
    // Also when picked from another preset's session.
    let s = settled(hill());
    let (s, _) = feed(
        s,
        [Event::PresetLoaded(Ok(("fig2-limit-cycle".into(), sc)))],
    );
    assert_eq!(s.traj_view, TrajView::Figure8);
    // Other presets open on psi(tau).
    let (s, _) = feed(
        s,
        [Event::PresetLoaded(Ok((
            "default".into(),
            sleigh_roll::app::preset::load("default").unwrap(),
        )))],
    );
    assert_eq!(s.traj_view, TrajView::Time);
}

#[test]
fn xi_bar_nudges_treat_off_as_below_zero() {
    use sleigh_roll::app::scenario::DampingTarget;
    let s = select(settled(Scenario::default()), FieldId::XiBarTarget);
    assert_eq!(s.scenario.damping, None);
    let msg = |s: &State| {
        s.message
            .as_ref()
            .map(|m| m.text.clone())
            .unwrap_or_default()
    };
    let (s, cmds) = feed(s.clone(), [key(KeyCode::Left)]);
    assert_eq!(s.scenario.damping, None, "left from off stays off");
    assert!(work(&cmds).is_empty());
    assert!(msg(&s).contains("Right holds xi_bar = 0"), "{}", msg(&s));
    let (s, _) = feed(s, [key(KeyCode::Right)]);
    assert_eq!(s.scenario.damping, Some(DampingTarget { xi_bar: 0.0 }));
    // Turning the target on says how to turn it off again.
    assert!(msg(&s).contains("typing off goes back"), "{}", msg(&s));
    let (s, _) = feed(s, [key(KeyCode::Right), key(KeyCode::Right)]);
    assert_eq!(s.scenario.damping, Some(DampingTarget { xi_bar: 0.1 }));
    let (s, _) = feed(s, [key(KeyCode::Left), key(KeyCode::Left)]);
    assert_eq!(s.scenario.damping, Some(DampingTarget { xi_bar: 0.0 }));
    let (s, _) = feed(s, [key(KeyCode::Left)]);
    assert_eq!(s.scenario.damping, None, "left from 0 is off again");
    assert!(msg(&s).contains("xi_bar off"), "{}", msg(&s));
    // A coarse nudge from 0.2 stops at 0 first.
    let mut s2 = s.clone();
    s2.scenario.damping = Some(DampingTarget { xi_bar: 0.2 });
    let (s2, _) = feed(s2, [shift(KeyCode::Left)]);
    assert_eq!(s2.scenario.damping, Some(DampingTarget { xi_bar: 0.0 }));
    // The editing hint says how to get back to off.
    let (s, _) = feed(s, [key(KeyCode::Enter)]);
    assert_eq!(s.edit.as_deref(), Some("off"));
    assert!(sleigh_roll::app::tui::fields::valid_range(FieldId::XiBarTarget).contains("off"));
}

#[test]
fn clicks_snap_to_round_coordinates_inside_the_cell() {
    use sleigh_roll::app::tui::fields::num;
    use sleigh_roll::app::tui::update::nice_step;
    let s = settled(hill());
    let r = layout::chart_plot(120, 40, false).unwrap();
    let cd = 2.75 / r.width as f64;
    let ce = 1.0 / r.height as f64;
    let (sd, se) = (nice_step(cd), nice_step(ce));
    assert!(
        sd <= cd && sd > cd / 5.0 && se <= ce && se > ce / 5.0,
        "{sd} {se}"
    );
    for (col, row) in [
        (r.x, r.y),
        (r.x + 17, r.y + 5),
        (r.x + r.width - 1, r.y + r.height - 1),
    ] {
        let (n, _) = feed(s.clone(), [click(col, row)]);
        let (d, e) = n.cursor;
        let (i, j) = ((col - r.x) as f64, (row - r.y) as f64);
        assert!(
            d >= -0.25 + i * cd - 1e-12 && d <= -0.25 + (i + 1.0) * cd + 1e-12,
            "{d}"
        );
        assert!(
            e <= 1.0 - j * ce + 1e-12 && e >= 1.0 - (j + 1.0) * ce - 1e-12,
            "{e}"
        );
        // Multiples of the step, shown with few digits (not 1.44643, 0.382353).
        assert!(((d / sd) - (d / sd).round()).abs() < 1e-9, "{d}");
        assert!(((e / se) - (e / se).round()).abs() < 1e-9, "{e}");
        assert!(
            num(d).len() <= 5 && num(e).len() <= 5,
            "{} {}",
            num(d),
            num(e)
        );
    }
}

#[test]
fn the_wheel_zooms_about_the_pointer() {
    let s = settled(hill());
    let r = layout::chart_plot(120, 40, false).unwrap();
    let at = |s: &State, col: u16, row: u16| {
        let [d0, d1] = s.scenario.chart.delta;
        let [e0, e1] = s.scenario.chart.epsilon;
        (
            d0 + ((col - r.x) as f64 + 0.5) / r.width as f64 * (d1 - d0),
            e1 - ((row - r.y) as f64 + 0.5) / r.height as f64 * (e1 - e0),
        )
    };
    let (col, row) = (r.x + 10, r.y + 4);
    let p0 = at(&s, col, row);
    let wheel = |kind| {
        Event::Mouse(MouseEvent {
            kind,
            column: col,
            row,
            modifiers: KeyModifiers::NONE,
        })
    };
    let (s, cmds) = feed(s, [wheel(MouseEventKind::ScrollUp)]);
    assert!(work(&cmds).contains(&"chart"));
    let [d0, d1] = s.scenario.chart.delta;
    assert!((d1 - d0 - 0.8 * 2.75).abs() < 1e-9);
    let p1 = at(&s, col, row);
    assert!(
        (p1.0 - p0.0).abs() < 1e-9 && (p1.1 - p0.1).abs() < 1e-9,
        "{p0:?} {p1:?}"
    );
    assert!(s.cursor.0 >= d0 && s.cursor.0 <= d1, "cursor kept inside");
    let (s, _) = feed(s, [wheel(MouseEventKind::ScrollDown)]);
    assert!((s.scenario.chart.delta[1] - s.scenario.chart.delta[0] - 2.75).abs() < 1e-9);
}

#[test]
fn undo_redo_and_the_modified_marker() {
    let s = select(settled(hill()), FieldId::Xi0);
    assert!(!s.modified());
    let (s, _) = feed(s, [key(KeyCode::Right), key(KeyCode::Right)]);
    assert_eq!(s.scenario.hill.xi0, 0.02);
    assert!(s.modified());
    // Cursor moves and views are not edits; undo keeps the cursor where it is.
    let (s, _) = feed(s, [key(KeyCode::Tab), ch('l'), ch('v')]);
    let cursor = s.cursor;
    let (s, cmds) = feed(s, [ch('u')]);
    assert_eq!(s.scenario.hill.xi0, 0.01);
    assert_eq!(work(&cmds), ["chart", "curves", "readout", "trajectory"]);
    let (s, _) = feed(s, [ch('u')]);
    assert_eq!(s.scenario.hill.xi0, 0.0);
    assert!(!s.modified(), "back to the loaded values: no [+]");
    assert_eq!(s.cursor, cursor);
    assert_eq!(s.traj_view, TrajView::Phase);
    let (s, cmds) = feed(s, [ch('u')]);
    assert!(text(&s).contains("nothing to undo") && work(&cmds).is_empty());
    let (s, _) = feed(s, [ctrl('r')]);
    assert_eq!(s.scenario.hill.xi0, 0.01);
    assert!(s.modified());
    // A new edit drops the redo branch.
    let (s, _) = feed(s, [ch('+')]);
    let (s, _) = feed(s, [ctrl('r')]);
    assert!(text(&s).contains("nothing to redo"));
    let (s, _) = feed(s, [ch('u'), ch('u')]);
    assert_eq!(s.scenario.chart.delta, [-0.25, 2.5]);
    assert_eq!(s.scenario.hill.xi0, 0.0);
    // Saving makes the current scenario the reference.
    let (s, _) = feed(s, [ctrl('r')]);
    assert!(s.modified());
    let (s, _) = feed(s, [ch('s'), key(KeyCode::Enter)]);
    let (s, _) = feed(s, [Event::Saved(Ok("x.toml".into()))]);
    assert!(!s.modified());
}

#[test]
fn quitting_with_unsaved_edits_asks() {
    let s = settled(hill());
    let (s1, cmds) = feed(s.clone(), [ch('q')]);
    assert!(
        s1.quit && cmds == vec![Command::Quit],
        "nothing to lose: quits"
    );
    let (s, _) = feed(s, [ch('+')]);
    let (s1, cmds) = feed(s.clone(), [ch('q')]);
    assert_eq!(s1.overlay, Overlay::ConfirmQuit);
    assert!(!s1.quit && work(&cmds).is_empty());
    let (s2, _) = feed(s1.clone(), [ch('n')]);
    assert!(!s2.quit && s2.overlay == Overlay::None);
    for k in [ch('q'), ch('y')] {
        let (s3, cmds) = feed(s1.clone(), [k]);
        assert!(s3.quit && cmds.contains(&Command::Quit));
    }
    let (s4, cmds) = feed(s, [cap('Q')]);
    assert!(s4.quit && cmds.contains(&Command::Quit), "Q quits at once");
}

#[test]
fn bookmarks_mark_and_jump_and_are_saved() {
    let s = settled(hill());
    let (s, _) = feed(s, [ch('m'), ch('a')]);
    assert_eq!(s.scenario.bookmarks.len(), 1);
    assert_eq!(s.scenario.bookmarks[0].name, "a");
    assert_eq!(
        (
            s.scenario.bookmarks[0].delta,
            s.scenario.bookmarks[0].epsilon
        ),
        (0.7, 0.02)
    );
    assert!(s.modified(), "marks are saved with the scenario");
    let (s, _) = feed(s, [ch('l'), ch('l'), ch('k'), ch('m'), ch('b')]);
    let b = s.cursor;
    let (s, cmds) = feed(s, [ch('\''), ch('a')]);
    assert_eq!(s.cursor, (0.7, 0.02));
    assert_eq!(work(&cmds), ["readout", "trajectory"]);
    let (s, _) = feed(s, [ch('\''), ch('b')]);
    assert_eq!(s.cursor, b);
    let (s, cmds) = feed(s, [ch('\''), ch('z')]);
    assert!(
        s.message.as_ref().unwrap().error && text(&s).contains("a b"),
        "{:?}",
        s.message
    );
    assert!(work(&cmds).is_empty());
    // A mark outside the window brings the window along.
    let (s, _) = feed(s, [ch('+'), ch('+'), ch('+')]);
    let (s, _) = feed(s, [ch('\''), ch('a')]);
    assert_eq!(s.cursor, (0.7, 0.02));
    // m then a non-letter cancels; the key does nothing else.
    let (s2, cmds) = feed(s.clone(), [ch('m'), ch('q')]);
    assert!(!s2.quit && work(&cmds).is_empty());
    // The marks round-trip through the preset file ([[bookmarks]], schema version 1).
    let text = sleigh_roll::app::preset::to_toml(&s.scenario);
    assert!(text.contains("[[bookmarks]]"), "{text}");
    assert!(text.contains("version = 1"));
    let back = sleigh_roll::app::preset::parse(&text, "saved").unwrap();
    assert_eq!(back.bookmarks, s.scenario.bookmarks);
    assert_eq!(back, s.scenario);
}

#[test]
fn messages_clear_on_the_next_key_and_after_a_while() {
    let s = settled(hill());
    let (s, cmds) = feed(s, [ch('u')]);
    let id = s.message.as_ref().unwrap().id;
    assert_eq!(cmds, vec![Command::ExpireMessage(id)]);
    // An older timer does not clear a newer message.
    let (s, _) = feed(s, [ch('u')]);
    let (s, _) = feed(s, [Event::MessageExpired(id)]);
    assert!(s.message.is_some());
    let id2 = s.message.as_ref().unwrap().id;
    let (s2, _) = feed(s.clone(), [Event::MessageExpired(id2)]);
    assert_eq!(s2.message, None);
    let (s3, _) = feed(s, [ch('l')]);
    assert_eq!(s3.message, None, "the next key clears it");
}

#[test]
fn export_writes_chart_csv_and_svg_and_trajectory_csv_and_asks_before_overwriting() {
    use sleigh_roll::app::export;
    let dir = std::env::temp_dir().join(format!("sleigh-w9-export-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut sc = Scenario::default();
    sc.chart.layer = sleigh_roll::app::scenario::LayerName::XiBar;
    sc.chart.grid = [5, 4];
    let s = settled(sc);
    let (s, cmds) = feed(s, [ch('e')]);
    let mut req = match &cmds[..] {
        [Command::Export(r)] => r.as_ref().clone(),
        c => panic!("{c:?}"),
    };
    assert_eq!(req.stem, "test");
    req.stem = dir.join("test").display().to_string();
    let ev = export::export(&req);
    let Event::Exported(Ok(paths)) = &ev else {
        panic!("{ev:?}")
    };
    let paths = paths.clone();
    let names: Vec<String> = paths
        .iter()
        .map(|p| {
            std::path::Path::new(p)
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    assert_eq!(
        names,
        [
            "test-chart.csv",
            "test-chart.svg",
            "test-homogeneous.csv",
            "test-forced.csv",
            "test-nonlinear.csv"
        ]
    );
    let chart = std::fs::read_to_string(&paths[0]).unwrap();
    let mut lines = chart.lines();
    assert_eq!(lines.next(), Some("delta,epsilon,max_abs,class,xi_bar"));
    assert_eq!(lines.count(), 5 * 4);
    // The chart's figure, as `sleigh-roll figure` draws it: axis labels, the layer's colour
    // bar with its unit, the title (the stem), the cursor in the legend.
    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let texts: Vec<String> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            n.children()
                .filter_map(|t| t.text())
                .collect::<String>()
                .trim()
                .to_string()
        })
        .collect();
    for want in [
        "δ",
        "ε",
        "test",
        sleigh_roll::app::figure::layer_label(sleigh_roll::app::scenario::LayerName::XiBar),
        "cursor",
    ] {
        assert!(
            texts.iter().any(|t| t == want),
            "{want:?} missing in {texts:?}"
        );
    }
    let hom = std::fs::read_to_string(&paths[2]).unwrap();
    assert!(hom.starts_with("tau,psi,psi_dot\n0,0.01,"), "{hom}");
    let nl = std::fs::read_to_string(&paths[4]).unwrap();
    assert!(nl.starts_with("tau,psi,psi_dot,t,u,theta_dot\n"), "{nl}");
    let (s, _) = feed(s, [ev]);
    assert!(
        text(&s).contains("test-chart.csv"),
        "paths shown: {:?}",
        s.message
    );
    // Again: the files exist, so it asks; n keeps them, y overwrites.
    let again = export::export(&req);
    let Event::ExportExists(existing) = &again else {
        panic!("{again:?}")
    };
    assert_eq!(existing.len(), 5);
    // The SVG alone existing is enough to ask.
    for p in &paths[..] {
        if !p.ends_with(".svg") {
            std::fs::remove_file(p).unwrap();
        }
    }
    let Event::ExportExists(only_svg) = export::export(&req) else {
        panic!("an existing SVG must be asked about")
    };
    assert_eq!(only_svg, vec![paths[1].clone()]);
    let (s, _) = feed(s, [again]);
    assert!(matches!(s.overlay, Overlay::ConfirmExport { .. }));
    let (s2, cmds) = feed(s.clone(), [ch('n')]);
    assert!(work(&cmds).is_empty() && s2.overlay == Overlay::None);
    let (_, cmds) = feed(s, [ch('y')]);
    assert!(matches!(&cmds[..], [Command::Export(r)] if r.force));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn user_files_in_the_picker_show_their_description() {
    use sleigh_roll::app::storage::io;
    let dir = std::env::temp_dir().join(format!("sleigh-w9-list-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("mine.toml"),
        "version = 1\ndescription = \"my own sleigh\"\n",
    )
    .unwrap();
    std::fs::write(dir.join("bare.toml"), "version = 1\n").unwrap();
    std::fs::write(dir.join("broken.toml"), "version = = 1\n").unwrap();
    std::fs::write(dir.join("notes.txt"), "x").unwrap();
    let list = io::list_presets_in(&dir);
    let n = sleigh_roll::app::preset::builtin_names().len();
    let user: Vec<(String, String)> = list[n..]
        .iter()
        .map(|e| {
            let f = std::path::Path::new(&e.name).file_name().unwrap();
            (f.to_string_lossy().into_owned(), e.description.clone())
        })
        .collect();
    let broken = list[n..]
        .iter()
        .find(|e| e.name.ends_with("broken.toml"))
        .unwrap();
    // The file that does not load is marked with its located error (file:line:column).
    let why = broken.problem.clone().expect("broken.toml is marked");
    assert!(why.contains("broken.toml:1:"), "{why}");
    assert_eq!(
        user,
        [
            (
                "bare.toml".to_string(),
                "(user file, no description)".to_string()
            ),
            ("broken.toml".to_string(), format!("cannot load: {why}")),
            ("mine.toml".to_string(), "my own sleigh".to_string()),
        ]
    );
    assert!(
        list.iter()
            .filter(|e| !e.name.ends_with("broken.toml"))
            .all(|e| e.problem.is_none()),
        "{list:?}"
    );
    // Drawn: a mark on its row, the reason in the row and under the list.
    use sleigh_roll::app::tui::{Marker, TuiOptions};
    let mut s = settled(hill());
    s.overlay = Overlay::Picker(Picker {
        entries: list.clone(),
        filter: "broken".into(),
        ..Picker::default()
    });
    for (marker, glyph) in [(Marker::Braille, '\u{2717}'), (Marker::Ascii, 'x')] {
        let o = TuiOptions {
            marker,
            ..Default::default()
        };
        let t = sleigh_roll::app::render::frame_text(&s, 120, 40, &o);
        let row = t.lines().find(|l| l.contains("broken.toml ")).unwrap();
        assert!(
            row.contains(&format!("broken.toml {glyph} cannot load: ")),
            "{t}"
        );
        assert!(t.contains("broken.toml: cannot load: "), "{t}");
    }
    // Loading it gives its located error, and the scenario stays.
    let before = s.scenario.clone();
    let (s, cmds) = feed(s, [key(KeyCode::Enter)]);
    assert!(
        cmds.iter()
            .any(|c| matches!(c, Command::LoadPreset(n) if n.ends_with("broken.toml"))),
        "{cmds:?}"
    );
    let (s, _) = feed(s, [Event::PresetLoaded(Err(why.clone()))]);
    assert_eq!(s.scenario, before);
    assert!(
        s.log.iter().any(|m| m.error && m.text == why),
        "{:?}",
        s.log
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn without_saving_s_and_e_say_why_and_open_nothing() {
    let mut s = settled(hill());
    s.save_refusal = Some("saving and export are disabled on this server".into());
    for c in ['s', 'e'] {
        let (n, cmds) = feed(s, [ch(c)]);
        s = n;
        assert!(matches!(s.overlay, Overlay::None), "{c}: {:?}", s.overlay);
        assert!(
            !kinds(&cmds).iter().any(|k| *k == "save" || *k == "export"),
            "{c}: {:?}",
            kinds(&cmds)
        );
        let m = s.message.as_ref().expect("a message");
        assert!(
            m.text.contains("saving and export are disabled"),
            "{}",
            m.text
        );
    }
    // With saving allowed, `s` opens the file-name prompt as before.
    let (n, _) = feed(settled(hill()), [ch('s')]);
    assert!(matches!(n.overlay, Overlay::SavePrompt { .. }));
}

/// The picker open on two entries, `fig3a-mathieu` selected.
fn picker_on_fig3a(s: State) -> State {
    let entries = vec![
        PresetEntry {
            name: "default".into(),
            description: "a".into(),
            problem: None,
        },
        PresetEntry {
            name: "fig3a-mathieu".into(),
            description: "b".into(),
            problem: None,
        },
    ];
    let (s, _) = feed(s, [ch('p'), Event::PresetList(entries), key(KeyCode::Down)]);
    s
}

#[test]
fn loading_a_preset_with_unsaved_edits_asks_and_undo_restores_the_edits() {
    let s = settled(hill());
    let (s, _) = feed(s, [ch('+')]);
    assert!(s.modified());
    let edited = s.scenario.clone();
    // p, Enter asks instead of loading.
    let (asked, cmds) = feed(picker_on_fig3a(s), [key(KeyCode::Enter)]);
    assert_eq!(
        asked.overlay,
        Overlay::ConfirmLoad {
            name: "fig3a-mathieu".into()
        }
    );
    assert!(!work(&cmds).contains(&"load"));
    // n (or any other key) keeps the edit.
    let (kept, cmds) = feed(asked.clone(), [ch('n')]);
    assert_eq!(kept.overlay, Overlay::None);
    assert!(work(&cmds).is_empty());
    assert_eq!(kept.scenario, edited);
    assert!(text(&kept).contains("not loaded"), "{}", text(&kept));
    // y loads; the load is an undoable step back to the edited scenario, [+] and name included.
    let (s, cmds) = feed(asked.clone(), [ch('y')]);
    assert!(cmds.contains(&Command::LoadPreset("fig3a-mathieu".into())));
    let loaded = Scenario::default();
    let (s, _) = feed(
        s,
        [Event::PresetLoaded(Ok((
            "fig3a-mathieu".into(),
            loaded.clone(),
        )))],
    );
    assert_eq!(s.preset_name, "fig3a-mathieu");
    assert!(!s.modified());
    let (s, cmds) = feed(s, [ch('u')]);
    assert_eq!(s.scenario, edited, "undo returns to the edited scenario");
    assert_eq!(s.preset_name, "test");
    assert!(s.modified(), "the edits are still unsaved");
    assert_eq!(s.scenario.mode, Mode::Hill);
    assert!(work(&cmds).contains(&"chart"));
    assert!(text(&s).contains("preset load undone"), "{}", text(&s));
    // Redo loads it again; a second undo reaches the edit before it.
    let (s, _) = feed(s, [ctrl('r')]);
    assert_eq!(s.preset_name, "fig3a-mathieu");
    assert_eq!(s.scenario.mode, loaded.mode);
    let (s, _) = feed(s, [ch('u'), ch('u')]);
    assert!(!s.modified(), "the edit before the load is undone too");
    // s saves first, then loads.
    let (s, _) = feed(s, [ch('+')]);
    let (s, _) = feed(picker_on_fig3a(s), [key(KeyCode::Enter), ch('s')]);
    assert!(matches!(s.overlay, Overlay::SavePrompt { .. }));
    let (s, cmds) = feed(s, [key(KeyCode::Enter)]);
    assert_eq!(work(&cmds), ["save"]);
    let (s, cmds) = feed(s, [Event::Saved(Ok("test-copy.toml".into()))]);
    assert!(cmds.contains(&Command::LoadPreset("fig3a-mathieu".into())));
    assert!(!s.modified());
    // A failed save does not load.
    let (s, _) = feed(s, [ch('+')]);
    let (s, _) = feed(
        picker_on_fig3a(s),
        [key(KeyCode::Enter), ch('s'), key(KeyCode::Enter)],
    );
    let (s, cmds) = feed(s, [Event::Saved(Err("disk full".into()))]);
    assert!(!cmds.contains(&Command::LoadPreset("fig3a-mathieu".into())));
    assert!(text(&s).contains("not loaded"), "{}", text(&s));
}

#[test]
fn quitting_s_saves_first_then_quits() {
    let s = settled(hill());
    let (s, _) = feed(s, [ch('+'), ch('q'), ch('s')]);
    assert!(matches!(s.overlay, Overlay::SavePrompt { .. }));
    let (s, _) = feed(s, [key(KeyCode::Enter)]);
    assert!(!s.quit);
    let (s, cmds) = feed(s, [Event::Saved(Ok("x.toml".into()))]);
    assert!(s.quit && cmds.contains(&Command::Quit));
}

#[test]
fn the_message_log_keeps_every_message_in_full_and_long_errors_open_it() {
    let s = settled(hill());
    let (s, _) = feed(s, [ch('u'), ch('m'), key(KeyCode::Esc)]);
    assert_eq!(s.log.len(), 3, "{:?}", s.log);
    assert_eq!(s.log[0].text, "nothing to undo");
    let (s, _) = feed(s, [ch('!')]);
    assert!(matches!(s.overlay, Overlay::Messages { .. }));
    let t = sleigh_roll::app::render::frame_text(&s, 120, 40, &Default::default());
    assert!(
        t.contains("nothing to undo") && t.contains("Messages (3;"),
        "{t}"
    );
    let (s, _) = feed(s, [ch('k'), ch('x')]);
    assert_eq!(s.overlay, Overlay::None, "other keys close it");
    // A long error (a preset parse error) opens the log with it in full.
    let long = format!(
        "bad.toml:3:1: {}",
        "chart.grid must be [N_delta, N_epsilon] ".repeat(4)
    );
    let (s, _) = feed(s, [Event::PresetLoaded(Err(long.clone()))]);
    assert!(matches!(s.overlay, Overlay::Messages { .. }));
    assert_eq!(s.log.last().unwrap().text, long);
    let t = sleigh_roll::app::render::frame_text(&s, 120, 40, &Default::default());
    let words = long.split_whitespace().count();
    let shown: usize = t.matches("N_epsilon]").count();
    assert!(
        shown >= 4,
        "every part of the error is shown ({words} words):\n{t}"
    );
}

#[test]
fn a_message_taller_than_the_log_is_wrapped_at_words_and_read_in_full_by_scrolling() {
    let mut s = settled(hill());
    s.size = (80, 24);
    // 300 distinct words (w0 .. w299) and one word longer than a line.
    let long_word = "x".repeat(150);
    let words: Vec<String> = (0..300).map(|k| format!("w{k}")).collect();
    let text = format!("{} {long_word} end", words.join(" "));
    let (s, _) = feed(s, [Event::PresetLoaded(Err(text.clone()))]);
    assert!(matches!(s.overlay, Overlay::Messages { .. }));
    // From the top, page by page to the end: every word once, whole, in order.
    let mut s = s;
    s.overlay = Overlay::Messages { first: 0 };
    let mut by_line = std::collections::BTreeMap::new();
    let mut last_title = String::new();
    for _ in 0..100 {
        let t = sleigh_roll::app::render::frame_text(&s, 80, 24, &Default::default());
        let title = t
            .lines()
            .find(|l| l.contains("Messages, lines"))
            .unwrap_or_else(|| panic!("{t}"))
            .to_string();
        if title == last_title {
            break;
        }
        // The popup's columns: between the corners of its title row.
        let chars = |l: &str| l.chars().collect::<Vec<char>>();
        let top = chars(&title);
        let x0 = top.iter().position(|&c| c == '\u{250f}').unwrap() + 1;
        let x1 = top.iter().rposition(|&c| c == '\u{2513}').unwrap();
        let rows: Vec<Vec<char>> = t.lines().map(chars).collect();
        let y0 = rows.iter().position(|r| *r == top).unwrap() + 1;
        let from: usize = title
            .split("lines ")
            .nth(1)
            .unwrap()
            .split('-')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        for (i, r) in rows[y0..]
            .iter()
            .take_while(|r| r[x0 - 1] == '\u{2503}')
            .enumerate()
        {
            let inner: String = r[x0..x1].iter().collect();
            by_line.insert(from + i, inner);
        }
        last_title = title;
        s = feed(s, [key(KeyCode::PageDown)]).0;
    }
    let mut seen: Vec<String> = by_line
        .values()
        .flat_map(|l| l.split_whitespace().map(str::to_string).collect::<Vec<_>>())
        .collect();
    seen.retain(|w| w != "!");
    assert_eq!(
        by_line.keys().copied().collect::<Vec<_>>(),
        (1..=by_line.len()).collect::<Vec<_>>()
    );
    let want: Vec<String> = text.split(' ').map(str::to_string).collect();
    // The long word is split at the line width (its pieces join up); nothing else is split.
    let joined: Vec<String> = {
        let mut out: Vec<String> = Vec::new();
        for w in seen {
            match out.last_mut() {
                Some(prev) if prev.starts_with('x') && w.starts_with('x') => prev.push_str(&w),
                _ => out.push(w),
            }
        }
        out
    };
    assert_eq!(joined, want);
}

#[test]
fn parameters_list_jumps_and_pages() {
    let s = update(settled(hill()), key(KeyCode::Tab)).0;
    let n = s.fields().len();
    let (s, _) = feed(s, [ch('G')]);
    assert_eq!(s.selected, n - 1);
    let (s, _) = feed(s, [ch('g')]);
    assert_eq!(s.selected, 0);
    let (s, _) = feed(s, [key(KeyCode::PageDown)]);
    assert_eq!(s.selected, 10.min(n - 1));
    let (s, _) = feed(s, [key(KeyCode::End), key(KeyCode::PageUp)]);
    assert_eq!(s.selected, n - 11);
    let (s, _) = feed(s, [key(KeyCode::Home)]);
    assert_eq!(s.selected, 0);
    // On the chart, g and G do nothing to the selection or the cursor.
    let c = settled(hill());
    let (c2, cmds) = feed(c.clone(), [ch('G'), ch('g')]);
    assert_eq!((c2.selected, c2.cursor), (c.selected, c.cursor));
    assert!(work(&cmds).is_empty());
}

#[test]
fn slash_finds_a_field_and_esc_returns() {
    let s = settled(Scenario::default());
    let (s, _) = feed(s, [ch('/')]);
    assert_eq!(s.focus, Focus::Params);
    let from = s.selected;
    let (s, _) = feed(s, "c_th".chars().map(ch));
    assert_eq!(s.selected_field(), FieldId::CTheta);
    // Descriptions match too: "yaw" is C_theta's.
    let (s, _) = feed(s, [key(KeyCode::Esc)]);
    assert_eq!((s.selected, s.find.is_none()), (from, true));
    let (s, _) = feed(s, std::iter::once(ch('/')).chain("yaw".chars().map(ch)));
    assert_eq!(s.selected_field(), FieldId::CTheta);
    let (s, _) = feed(s, [key(KeyCode::Enter)]);
    assert!(s.find.is_none());
    assert_eq!(s.selected_field(), FieldId::CTheta);
    // No match: said, selection kept, the search still open.
    let (s, _) = feed(s, std::iter::once(ch('/')).chain("#%".chars().map(ch)));
    assert!(
        s.message
            .as_ref()
            .unwrap()
            .text
            .contains("no field matches")
    );
    assert_eq!(s.selected_field(), FieldId::CTheta);
    // Typed letters do not act as keys while searching (no quit, no layer change).
    let (s, cmds) = feed(s, [key(KeyCode::Esc), ch('/'), ch('q'), ch('c')]);
    assert!(!s.quit && work(&cmds).is_empty());
}

#[test]
fn slash_filters_the_help() {
    use sleigh_roll::app::tui::view::overlay::filtered_help;
    let s = settled(hill());
    let (s, _) = feed(s, [ch('?'), ch('/')]);
    assert!(s.help_filter.typing);
    let (s, _) = feed(s, "undo".chars().map(ch));
    assert_eq!(s.help_filter.text, "undo");
    let rows = filtered_help(&s, &s.help_filter.text);
    let keys: Vec<&str> = rows
        .iter()
        .filter(|(_, d)| !d.is_empty())
        .map(|(k, _)| k.trim())
        .collect();
    assert_eq!(keys, ["u / Ctrl-R"]);
    assert_eq!(rows[0].0, "Keys:");
    // Enter keeps the filter and the help open (q typed into the filter did not quit).
    let (s, _) = feed(s, [key(KeyCode::Enter)]);
    assert!(matches!(s.overlay, Overlay::Help { .. }) && !s.help_filter.typing);
    // Any other key closes the help and clears the filter.
    let (s, _) = feed(s, [ch('x')]);
    assert_eq!(s.overlay, Overlay::None);
    assert_eq!(s.help_filter.text, "");
    let (s, _) = feed(s, [ch('?'), ch('/'), ch('q'), key(KeyCode::Esc)]);
    assert!(!s.quit && s.help_filter.text.is_empty());
    assert!(matches!(s.overlay, Overlay::Help { .. }));
}

#[test]
fn panning_keeps_the_cursor_on_round_values() {
    // Hill: delta [-0.25, 2.5], epsilon [0, 1], cursor (0.7, 0.02). Panning up a quarter
    // moves epsilon to [0.25, 1.25]: the cursor goes to 0.26 (a multiple of 0.02, the
    // largest round step within a cursor step), not to the edge's 0.25 plus noise.
    let s = settled(hill());
    let (s, _) = feed(s, [ch('}')]);
    assert_eq!(s.scenario.chart.epsilon, [0.25, 1.25]);
    assert_eq!(s.cursor, (0.7, 0.26));
    // Right twice: delta [1.125, 3.875]; 0.7 left behind goes to 1.15 (step 0.05).
    let (s, _) = feed(s, [ch(']'), ch(']')]);
    assert_eq!(s.cursor.0, 1.15);
    // The cursor inside the window is not moved.
    let (s2, _) = feed(s.clone(), [ch('{')]);
    assert_eq!(s2.cursor, s.cursor);
}

/// The help's title numbers at this state, drawn at 80x24: first row, last row, rows in all.
fn help_title_rows(s: &State) -> [usize; 3] {
    let t = sleigh_roll::app::render::frame_text(s, 80, 24, &Default::default());
    let title = t.lines().next().unwrap();
    assert!(title.contains("Keys, lines"), "{t}");
    let nums: Vec<usize> = title
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|n| n.parse().ok())
        .collect();
    [nums[0], nums[1], nums[2]]
}

#[test]
fn the_help_scrolls_no_further_than_its_last_row_so_one_key_up_moves_it() {
    let mut s = settled(hill());
    s.size = (80, 24);
    let (s, _) = feed(s, [ch('?')]);
    let [top, bottom, total] = help_title_rows(&s);
    assert_eq!(top, 1);
    assert!(
        bottom < total,
        "the help must scroll at 80x24: {bottom} of {total}"
    );
    let last = total - (bottom - top + 1);
    // Far more PageDowns than the help has pages: it stops with its last row at the bottom.
    let (s, _) = feed(s, std::iter::repeat_n(key(KeyCode::PageDown), 3 * total));
    assert_eq!(s.overlay, Overlay::Help { first: last });
    assert_eq!(help_title_rows(&s), [last + 1, total, total]);
    // One row up shows at once (the scroll did not run on past the end unseen).
    let (s, _) = feed(s, [key(KeyCode::Up)]);
    assert_eq!(s.overlay, Overlay::Help { first: last - 1 });
    assert_eq!(help_title_rows(&s), [last, total - 1, total]);
    // And back to the top, never below row 1.
    let (s, _) = feed(s, std::iter::repeat_n(ch('k'), 3 * total));
    assert_eq!(s.overlay, Overlay::Help { first: 0 });
    assert_eq!(help_title_rows(&s)[0], 1);
}

#[test]
fn the_help_wraps_long_descriptions_at_80_columns_and_scrolls_through_all_of_them() {
    use sleigh_roll::app::tui::view::overlay::help_lines;
    let mut s = settled(hill());
    s.size = (80, 24);
    let (mut s, _) = feed(s, [ch('?')]);
    let mut text: Vec<String> = Vec::new();
    for _ in 0..20 {
        let t = sleigh_roll::app::render::frame_text(&s, 80, 24, &Default::default());
        let title = t.lines().next().unwrap().to_string();
        assert!(title.contains("Keys, lines"), "{t}");
        // Every row inside the box, without its borders.
        text.extend(t.lines().skip(1).take(22).map(|l| {
            let c: Vec<char> = l.chars().collect();
            c[1..c.len() - 1].iter().collect::<String>()
        }));
        if title.contains(" of ") && {
            let nums: Vec<usize> = title
                .split(|c: char| !c.is_ascii_digit())
                .filter_map(|n| n.parse().ok())
                .collect();
            nums[1] == nums[2]
        } {
            break;
        }
        s = feed(s, [key(KeyCode::PageDown)]).0;
    }
    let all = text
        .join(" ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    for (k, d) in help_lines(&s) {
        let d = d.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(
            all.contains(&d),
            "{k}: {d:?} not shown in full:\n{}",
            text.join("\n")
        );
    }
}

/// The explorer's export of a reduced-model chart draws the same sharp class boundaries as
/// `sleigh-roll figure` (the squares near a boundary evaluated again, the crossings without an
/// indicator bisected): with the real engine and no transition curves (the export draws the
/// explorer's traced curves, the command its own), the two SVGs are the same bytes. Before the
/// export sharpened its boundaries they differed in every boundary path.
#[test]
fn the_exported_chart_figure_has_the_sharp_boundaries_of_the_figure_command() {
    use sleigh_roll::app::export;
    use sleigh_roll::app::figure::{self, FigureOptions, Kind};
    use sleigh_roll::app::scenario::Overlay as ChartOverlay;
    use sleigh_roll::app::tui::engine::AnalysisEngine;
    let dir = tempfile::tempdir().unwrap();
    let mut sc = sleigh_roll::app::preset::load("default").unwrap();
    sc.chart.grid = [16, 8];
    sc.chart.overlays = vec![ChartOverlay::XiBarZero];
    let (st, cmds) = start(State::new(sc.clone(), "test", (120, 40)));
    let st = run_sync(&AnalysisEngine, st, cmds);
    let (_, cmds) = feed(st, [ch('e')]);
    let mut req = match &cmds[..] {
        [Command::Export(r)] => r.as_ref().clone(),
        c => panic!("{c:?}"),
    };
    req.stem = dir.path().join("t").display().to_string();
    let files = export::export_files(&req).unwrap();
    let exported = &files
        .iter()
        .find(|(n, _)| n.ends_with("-chart.svg"))
        .expect("a chart figure")
        .1;
    let path = dir.path().join("f.svg");
    let opts = FigureOptions {
        kind: Kind::Chart,
        size: figure::DEFAULT_SIZE,
        title: sc.title_or("t"),
        subtitle: sc.caption.clone(),
        ..FigureOptions::default()
    };
    figure::write(&sc, &opts, &path).unwrap();
    let drawn = std::fs::read(&path).unwrap();
    assert!(
        exported == &drawn,
        "the export's SVG ({} bytes) differs from the figure's ({} bytes)",
        exported.len(),
        drawn.len()
    );
}
