//! Snapshots of every chart layer, without colour (plain text, as `render` prints by default)
//! and with colour (ANSI, as `render --color always` prints), at 120x40 and 80x24: the heat
//! maps with their colour bar, the stability classes. Synthetic engine (about the drawing, not
//! the numerics).

use sleigh_roll::app::render::{frame_ansi, frame_text, settled_state};
use sleigh_roll::app::scenario::{LayerName, Scenario};
use sleigh_roll::app::tui::engine::SyntheticEngine;
use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};
use std::collections::BTreeSet;

const LAYERS: [(LayerName, &str); 5] = [
    (LayerName::Stability, "stability"),
    (LayerName::MaxAbs, "max_abs"),
    (LayerName::XiBar, "xi_bar"),
    (LayerName::Forcing, "forcing"),
    (LayerName::Amplitude, "amplitude"),
];

fn frames(layer: LayerName, w: u16, h: u16) -> (String, String) {
    let mut sc = Scenario::default();
    sc.chart.layer = layer;
    let s = settled_state(&SyntheticEngine, &sc, "default", w, h, None).unwrap();
    let plain = TuiOptions {
        marker: Marker::Braille,
        color: ColorDepth::None,
        mouse: false,
    };
    let color = TuiOptions {
        color: ColorDepth::TrueColor,
        ..plain
    };
    (frame_text(&s, w, h, &plain), frame_ansi(&s, w, h, &color))
}

/// Distinct 24-bit background colours in an ANSI frame.
fn backgrounds(ansi: &str) -> BTreeSet<String> {
    ansi.split("48;2;")
        .skip(1)
        .filter_map(|rest| rest.split('m').next().map(str::to_string))
        .collect()
}

#[test]
fn every_layer_with_and_without_colour() {
    for (w, h) in [(120u16, 40u16), (80, 24)] {
        for (layer, name) in LAYERS {
            let (plain, ansi) = frames(layer, w, h);
            assert_eq!(plain.lines().count(), h as usize);
            assert!(plain.lines().all(|l| l.chars().count() == w as usize));
            // The colour frame has the same text once the codes are stripped.
            let stripped: String = {
                let mut out = String::new();
                let mut esc = false;
                for c in ansi.chars() {
                    match (esc, c) {
                        (false, '\x1b') => esc = true,
                        (true, 'm') => esc = false,
                        (true, _) => {}
                        (false, c) => out.push(c),
                    }
                }
                out
            };
            let heat = layer != LayerName::Stability;
            if heat {
                // A viridis map: many cell colours, and the bar's tick labels in the text.
                // (80x24: a plot of 7 rows under the y-axis title.)
                let n = backgrounds(&ansi).len();
                assert!(n >= 7, "{name} {w}x{h}: {n} background colours");
                assert!(plain.contains(&format!("[{name}]")), "{name}");
            } else {
                assert!(backgrounds(&ansi).is_empty(), "classes have no heat map");
            }
            let (pl, st): (Vec<&str>, Vec<&str>) =
                (plain.lines().collect(), stripped.lines().collect());
            assert_eq!(pl.len(), st.len());
            insta::assert_snapshot!(format!("{name}_{w}x{h}_plain"), plain);
            insta::assert_snapshot!(format!("{name}_{w}x{h}_color"), ansi);
        }
    }
}

mod sweep_cache {
    //! One sweep for the full-model layers: switching among `full`, `roll`, `agreement` (and
    //! to any layer whose columns a sweep has, and back) draws from the finished sweep; an
    //! edit of anything the sweep reads sweeps again; stale results never show.

    use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
    use sleigh_roll::app::render::{frame_text, settled_state};
    use sleigh_roll::app::scenario::{LayerName, Scenario};
    use sleigh_roll::app::tui::engine::{
        ChartData, ChartRequest, CurveSample, Engine, JobError, Progress, Readout, SyntheticEngine,
        TrajectoryData, chart_layers,
    };
    use sleigh_roll::app::tui::jobs::run_sync;
    use sleigh_roll::app::tui::state::State;
    use sleigh_roll::app::tui::update::{Command, Event, start, update};
    use sleigh_roll::app::tui::{Marker, TuiOptions};
    use std::sync::Mutex;
    use std::sync::atomic::AtomicBool;

    /// The synthetic engine, counting chart sweeps (all, and those with the full model).
    #[derive(Default)]
    struct Counting {
        sweeps: Mutex<(usize, usize)>,
    }

    impl Counting {
        fn counts(&self) -> (usize, usize) {
            *self.sweeps.lock().unwrap()
        }
    }

    impl Engine for Counting {
        fn chart(
            &self,
            req: &ChartRequest,
            cancel: &AtomicBool,
            progress: Option<Progress<'_>>,
        ) -> Result<ChartData, JobError> {
            let mut c = self.sweeps.lock().unwrap();
            c.0 += 1;
            c.1 += usize::from(chart_layers(&req.scenario).full);
            drop(c);
            SyntheticEngine.chart(req, cancel, progress)
        }
        fn curves(&self, s: &Scenario, n_max: u32) -> Result<Vec<CurveSample>, String> {
            SyntheticEngine.curves(s, n_max)
        }
        fn readout(&self, s: &Scenario, d: f64, e: f64) -> Result<Readout, String> {
            SyntheticEngine.readout(s, d, e)
        }
        fn trajectory(&self, s: &Scenario, d: f64, e: f64) -> Result<TrajectoryData, String> {
            SyntheticEngine.trajectory(s, d, e)
        }
    }

    fn ch(c: char) -> Event {
        Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE))
    }

    fn key(c: KeyCode) -> Event {
        Event::Key(KeyEvent::new(c, KeyModifiers::NONE))
    }

    /// Apply the events one by one, running what each asks for to completion.
    fn press(e: &Counting, mut s: State, evs: impl IntoIterator<Item = Event>) -> State {
        for ev in evs {
            let (n, cmds) = update(s, ev);
            s = run_sync(e, n, cmds);
        }
        s
    }

    fn chart_cmds(cmds: &[Command]) -> usize {
        cmds.iter()
            .filter(|c| matches!(c, Command::Chart { .. }))
            .count()
    }

    const PLAIN: TuiOptions = TuiOptions {
        marker: Marker::Ascii,
        color: sleigh_roll::app::tui::ColorDepth::None,
        mouse: false,
    };

    /// The panes a fresh explorer opened on `layer` shows (an independent computation).
    fn fresh_frame(layer: LayerName) -> String {
        let mut sc = Scenario::default();
        sc.chart.layer = layer;
        let s = settled_state(&SyntheticEngine, &sc, "default", 120, 40, None).unwrap();
        panes(&s)
    }

    /// The frame without its status line (which marks the switched layer as an edit, `[+]`).
    fn panes(s: &State) -> String {
        let t = frame_text(s, 120, 40, &PLAIN);
        let mut lines: Vec<&str> = t.lines().collect();
        lines.pop();
        lines.join("\n")
    }

    fn started(e: &Counting) -> State {
        let (s, cmds) = start(State::new(Scenario::default(), "default", (120, 40)));
        run_sync(e, s, cmds)
    }

    #[test]
    fn full_roll_agreement_take_one_sweep_and_other_layers_go_and_come_back() {
        let e = Counting::default();
        let s = started(&e);
        assert_eq!(s.scenario.chart.layer, LayerName::Stability);
        assert_eq!(e.counts(), (1, 0));
        // C from stability: agreement (the full-model sweep), then roll and full from it.
        let s = press(&e, s, [ch('C')]);
        assert_eq!(s.scenario.chart.layer, LayerName::Agreement);
        assert_eq!(e.counts(), (2, 1));
        let mut s = s;
        for (k, layer) in [('C', LayerName::Roll), ('C', LayerName::Full)] {
            let (n, cmds) = update(s, ch(k));
            assert_eq!(chart_cmds(&cmds), 0, "{layer:?}: no sweep");
            assert!(
                !cmds
                    .iter()
                    .any(|c| matches!(c, Command::Readout { .. } | Command::Trajectory { .. })),
                "{layer:?}: the point jobs do not depend on which full-model layer: {cmds:?}"
            );
            s = run_sync(&e, n, cmds);
            assert_eq!(s.scenario.chart.layer, layer);
            assert!(!s.chart.pending);
            assert_eq!(panes(&s), fresh_frame(layer), "{layer:?}");
        }
        assert_eq!(e.counts(), (2, 1), "one full-model sweep for three layers");
        // On to amplitude (a column the sweep lacks: a cheap sweep), then back to full, roll,
        // agreement and stability: no sweep.
        let s = press(&e, s, [ch('C')]);
        assert_eq!(s.scenario.chart.layer, LayerName::Amplitude);
        assert_eq!(e.counts(), (3, 1));
        let mut s = s;
        for layer in [
            LayerName::Full,
            LayerName::Roll,
            LayerName::Agreement,
            LayerName::Stability,
        ] {
            s = press(&e, s, [ch('c')]);
            assert_eq!(s.scenario.chart.layer, layer);
            assert_eq!(panes(&s), fresh_frame(layer), "{layer:?}");
        }
        assert_eq!(e.counts(), (3, 1), "drawn from the kept sweeps");
    }

    #[test]
    fn an_edit_of_what_the_sweep_reads_sweeps_again_and_nothing_else_does() {
        let e = Counting::default();
        let s = press(&e, started(&e), [ch('C')]);
        assert_eq!(e.counts(), (2, 1));
        // The window (zoom in) is read by the sweep: a new one, then roll and full from it.
        let s = press(&e, s, [ch('+')]);
        assert_eq!(e.counts(), (3, 2));
        let s = press(&e, s, [ch('C'), ch('C')]);
        assert_eq!(s.scenario.chart.layer, LayerName::Full);
        assert_eq!(e.counts(), (3, 2));
        // Undo: the layer switches come back from the sweep; then the window is restored:
        // sweep again (the old window's sweep was dropped with the edit).
        let s = press(&e, s, [ch('u'), ch('u')]);
        assert_eq!(s.scenario.chart.layer, LayerName::Agreement);
        assert_eq!(e.counts(), (3, 2));
        let s = press(&e, s, [ch('u')]);
        assert_eq!(e.counts(), (4, 3));
        // The cursor, the roll view and the trajectory models are not read by the sweep.
        let s = press(
            &e,
            s,
            [key(KeyCode::Right), key(KeyCode::Up), ch('v'), ch('1')],
        );
        assert_eq!(e.counts(), (4, 3));
        // psi0 starts the settling run of every full-model point: sweep again on a
        // full-model layer; on stability it does not, but the kept full sweep is dropped.
        let edit_psi0 = |s: State, v: &str| {
            let mut next = s.scenario.clone();
            next.trajectory.psi0 = v.parse().unwrap();
            let mut s = press(&e, s, [key(KeyCode::Tab)]);
            let target = s
                .fields()
                .iter()
                .position(|f| *f == sleigh_roll::app::tui::fields::FieldId::Psi0)
                .unwrap();
            s.selected = target;
            let mut evs = vec![key(KeyCode::Enter)];
            evs.extend(std::iter::repeat_n(key(KeyCode::Backspace), 20));
            evs.extend(v.chars().map(ch));
            evs.push(key(KeyCode::Enter));
            evs.push(key(KeyCode::Tab));
            let s = press(&e, s, evs);
            assert_eq!(s.scenario.trajectory.psi0, next.trajectory.psi0);
            s
        };
        let s = edit_psi0(s, "0.02");
        assert_eq!(e.counts(), (5, 4), "psi0 on the full layer");
        assert_eq!(s.scenario.chart.layer, LayerName::Agreement);
        let s = press(&e, s, [ch('c')]);
        assert_eq!(s.scenario.chart.layer, LayerName::Stability);
        assert_eq!(e.counts(), (5, 4), "stability from the full sweep");
        let s = edit_psi0(s, "0.03");
        assert_eq!(e.counts(), (5, 4), "psi0 is not read by the reduced sweep");
        let s = press(&e, s, [ch('C')]);
        assert_eq!(s.scenario.chart.layer, LayerName::Agreement);
        assert_eq!(
            e.counts(),
            (6, 5),
            "the full sweep for the old psi0 was dropped"
        );
    }

    #[test]
    fn stale_sweeps_never_overwrite_and_a_running_sweep_serves_its_layers() {
        let e = Counting::default();
        let s = started(&e);
        // Agreement: a full-model sweep starts (not run yet; the point jobs are).
        let (s, cmds) = update(s, ch('C'));
        assert_eq!(chart_cmds(&cmds), 1);
        let (job, rest): (Vec<Command>, Vec<Command>) = cmds
            .into_iter()
            .partition(|c| matches!(c, Command::Chart { .. }));
        let job = job.into_iter().next().unwrap();
        let s = run_sync(&e, s, rest);
        // Roll while it runs: no second sweep, the chart waits for the running one.
        let (s, cmds) = update(s, ch('C'));
        assert_eq!(chart_cmds(&cmds), 0);
        assert!(s.chart.pending);
        let s = run_sync(&e, s, cmds);
        // Its result arrives and is drawn for roll.
        let s = run_sync(&e, s, vec![job.clone()]);
        assert_eq!(s.scenario.chart.layer, LayerName::Roll);
        assert!(!s.chart.pending);
        assert_eq!(panes(&s), fresh_frame(LayerName::Roll));
        // A zoom starts a newer sweep; the older one's result (replayed) is dropped, drawn
        // nowhere and not kept.
        let (s, cmds) = update(s, ch('+'));
        assert_eq!(chart_cmds(&cmds), 1);
        let shown = s.chart.value.clone();
        let s = run_sync(&e, s, vec![job]);
        assert!(s.chart.pending, "still waiting for the newer sweep");
        assert_eq!(s.chart.value, shown);
        assert!(s.sweeps.is_empty(), "the older window's sweep is not kept");
    }

    #[test]
    fn the_first_full_model_layer_says_what_it_computes_and_how_long() {
        let e = Counting::default();
        let mut s = started(&e);
        s.interactive = true;
        s.progressive = true;
        let (s, _) = update(s, ch('C'));
        let m = s.message.as_ref().expect("a status message").text.clone();
        // 200 x 100 points (and the 50 x 25 coarse pass first) at 6 ms a point.
        assert_eq!(m, "full-model sweep at 200x100: orbit, roll and agreement");
        assert_eq!(
            sleigh_roll::app::tui::view::chart_status(&s),
            "full model coarse 0%, about 2 min left"
        );
        let t = frame_text(&s, 120, 40, &PLAIN);
        let status = t.lines().last().unwrap();
        let head = " default [+] | sleigh | full model coarse 0%, about 2 min left | ";
        assert_eq!(
            status,
            format!("{head}{m}{}", " ".repeat(120 - head.len() - m.len())),
            "what and how long, whole at 120x40"
        );
        // The coarse pass's own rate then estimates the rest: 1250 points in 250 ms.
        let coarse = SyntheticEngine
            .chart(
                &ChartRequest {
                    scenario: s.scenario.clone(),
                    n_delta: 50,
                    n_epsilon: 25,
                },
                &AtomicBool::new(false),
                None,
            )
            .unwrap();
        let generation = s.chart_gen;
        let (s, _) = update(
            s,
            Event::ChartDone {
                generation,
                coarse: true,
                result: Ok(coarse),
                ms: 250.0,
            },
        );
        assert_eq!(
            sleigh_roll::app::tui::view::chart_status(&s),
            "full model coarse 0%, about 4 s left"
        );
        // Switching to roll and full while it runs says nothing new about a sweep.
        let (s, cmds) = update(s, ch('C'));
        assert_eq!(chart_cmds(&cmds), 0);
        assert!(s.message.is_none(), "{:?}", s.message);
    }
}
