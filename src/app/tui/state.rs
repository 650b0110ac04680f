//! The TUI state: plain data, everything a frame shows. Changed only by [`super::update::update`].

use super::engine::{ChartData, CurveSample, Readout, TrajectoryData};
use super::fields::{self, FieldId};
use crate::app::scenario::{Scenario, TrajectoryModel};

/// Which pane receives the arrow keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Focus {
    /// The stability chart: arrows move the cursor.
    #[default]
    Chart,
    /// The parameters: arrows select and nudge fields.
    Params,
}

/// What the trajectory pane draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TrajView {
    /// psi(tau).
    #[default]
    Time,
    /// Phase portrait (psi, psi').
    Phase,
    /// The (u, thetadot) figure-8 of the limit cycle (sleigh mode).
    Figure8,
}

/// A preset the picker offers.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PresetEntry {
    /// Name (built-in) or path (user file) passed to `preset::load`.
    pub name: String,
    /// One-line description.
    pub description: String,
}

/// A modal overlay on top of the panes.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Overlay {
    /// None.
    #[default]
    None,
    /// The key help.
    Help,
    /// The preset picker.
    Picker {
        /// Entries (built-ins then user files).
        entries: Vec<PresetEntry>,
        /// Selected index.
        selected: usize,
    },
    /// Asking for a file name to save to.
    SavePrompt {
        /// Typed text.
        text: String,
    },
    /// The file exists: overwrite?
    ConfirmOverwrite {
        /// Target path.
        path: String,
    },
}

/// A job result slot: the value and whether it belongs to the current generation.
#[derive(Debug, Clone, PartialEq)]
pub struct Slot<T> {
    /// The last result (possibly from an older generation while a new one computes).
    pub value: Option<Result<T, String>>,
    /// True while a newer job is pending (the value is stale).
    pub pending: bool,
}

impl<T> Default for Slot<T> {
    fn default() -> Self {
        Self {
            value: None,
            pending: false,
        }
    }
}

impl<T> Slot<T> {
    /// The value when it is an Ok result.
    pub fn ok(&self) -> Option<&T> {
        match &self.value {
            Some(Ok(v)) => Some(v),
            _ => None,
        }
    }
}

/// Chart progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ChartProgress {
    /// Points done in the current pass.
    pub done: usize,
    /// Points in the current pass.
    pub total: usize,
    /// True when the shown chart is only the coarse pass.
    pub coarse: bool,
}

/// Last compute times (interactive status bar only; never drawn by `render_frame`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timings {
    /// Last full chart pass, ms.
    pub chart_ms: Option<f64>,
    /// Last readout, ms.
    pub readout_ms: Option<f64>,
    /// Last trajectory, ms.
    pub trajectory_ms: Option<f64>,
}

/// A one-line message in the status bar (edit refusals, load/save results).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Message {
    /// Text.
    pub text: String,
    /// True for errors.
    pub error: bool,
}

/// Everything on screen.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// The scenario being explored.
    pub scenario: Scenario,
    /// Preset name shown in the status bar.
    pub preset_name: String,
    /// The chart window of the loaded preset (reset with `0`).
    pub base_window: ([f64; 2], [f64; 2]),
    /// Terminal size (columns, rows).
    pub size: (u16, u16),
    /// Pane with the arrow keys.
    pub focus: Focus,
    /// Index into `fields::visible(mode)`.
    pub selected: usize,
    /// First line of the Parameters list on screen (scrolled minimally to keep the selection
    /// visible; kept by `update` so a click does not make the list jump).
    pub params_first: usize,
    /// Text being typed for the selected field (Enter .. Enter/Esc).
    pub edit: Option<String>,
    /// Status message.
    pub message: Option<Message>,
    /// Chart cursor (delta, epsilon), always inside the chart window.
    pub cursor: (f64, f64),
    /// The chart.
    pub chart: Slot<ChartData>,
    /// Chart progress.
    pub progress: ChartProgress,
    /// Transition curves.
    pub curves: Slot<Vec<CurveSample>>,
    /// Floquet readout at the cursor.
    pub readout: Slot<Readout>,
    /// Trajectories at the cursor.
    pub trajectory: Slot<TrajectoryData>,
    /// Trajectory pane view.
    pub traj_view: TrajView,
    /// Modal overlay.
    pub overlay: Overlay,
    /// Generation of chart and curves jobs (bumped when the scenario changes).
    pub chart_gen: u64,
    /// Generation of readout and trajectory jobs (bumped when the cursor or scenario changes).
    pub point_gen: u64,
    /// Interactive session (shows timings); false for `render_frame`.
    pub interactive: bool,
    /// Progressive refinement (coarse chart pass first); false for `render_frame`.
    pub progressive: bool,
    /// Last compute times.
    pub timings: Timings,
    /// Set when the user asked to quit.
    pub quit: bool,
}

impl State {
    /// A fresh state for a scenario (nothing computed yet; call [`super::update::start`]).
    pub fn new(scenario: Scenario, preset_name: &str, size: (u16, u16)) -> Self {
        let base_window = (scenario.chart.delta, scenario.chart.epsilon);
        let mut s = Self {
            cursor: (scenario.cursor.delta, scenario.cursor.epsilon),
            scenario,
            preset_name: preset_name.to_string(),
            base_window,
            size,
            focus: Focus::Chart,
            selected: 0,
            params_first: 0,
            edit: None,
            message: None,
            chart: Slot::default(),
            progress: ChartProgress::default(),
            curves: Slot::default(),
            readout: Slot::default(),
            trajectory: Slot::default(),
            traj_view: TrajView::Time,
            overlay: Overlay::None,
            chart_gen: 0,
            point_gen: 0,
            interactive: false,
            progressive: false,
            timings: Timings::default(),
            quit: false,
        };
        s.clamp_cursor();
        s
    }

    /// The fields shown in the current mode.
    pub fn fields(&self) -> Vec<FieldId> {
        fields::visible(self.scenario.mode)
    }

    /// The selected field.
    pub fn selected_field(&self) -> FieldId {
        let f = self.fields();
        f[self.selected.min(f.len() - 1)]
    }

    /// Keep the cursor inside the chart window (and finite).
    pub fn clamp_cursor(&mut self) {
        let [d0, d1] = self.scenario.chart.delta;
        let [e0, e1] = self.scenario.chart.epsilon;
        let (mut d, mut e) = self.cursor;
        if !d.is_finite() {
            d = 0.5 * (d0 + d1);
        }
        if !e.is_finite() {
            e = 0.5 * (e0 + e1);
        }
        self.cursor = (
            d.clamp(d0.min(d1), d1.max(d0)),
            e.clamp(e0.min(e1), e1.max(e0)),
        );
        self.scenario.cursor.delta = self.cursor.0;
        self.scenario.cursor.epsilon = self.cursor.1;
    }

    /// True when a trajectory model is shown.
    pub fn shows(&self, m: TrajectoryModel) -> bool {
        self.scenario.trajectory.models.contains(&m)
    }
}
