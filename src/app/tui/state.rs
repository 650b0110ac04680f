//! The TUI state: plain data, everything a frame shows. Changed only by [`super::update::update`].

use super::engine::{ChartData, CurveSample, Readout, SweepKey, TrajectoryData};
use super::fields::{self, FieldId};
use crate::app::axes::{Axis, Plane};
use crate::app::scenario::{Scenario, TrajectoryModel};

/// The chart axes and their windows as loaded (what `0` returns to).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseWindow {
    /// The x and y axes.
    pub axes: (Axis, Axis),
    /// Their windows.
    pub windows: ([f64; 2], [f64; 2]),
}

impl BaseWindow {
    /// The axes and windows of `s`.
    pub fn of(s: &Scenario) -> BaseWindow {
        BaseWindow {
            axes: s.axes(),
            windows: (s.axis_window(0), s.axis_window(1)),
        }
    }

    /// `s` with these axes and windows.
    pub fn apply(&self, s: &Scenario) -> Scenario {
        let mut out = s.clone();
        out.set_axis(0, self.axes.0, self.windows.0);
        out.set_axis(1, self.axes.1, self.windows.1);
        out
    }
}

/// The scenario's cursor on its chart axes: (delta, epsilon) itself by default, its gait or
/// field values otherwise (the window's centre where it has none).
pub fn plane_cursor(s: &Scenario) -> (f64, f64) {
    if s.axes() == (Axis::Delta, Axis::Epsilon) {
        return (s.cursor.delta, s.cursor.epsilon);
    }
    Plane::new(s)
        .ok()
        .and_then(|p| p.cursor())
        .unwrap_or((f64::NAN, f64::NAN))
}

pub use crate::app::scenario::TrajectoryView as TrajView;

/// Which pane receives the arrow keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Focus {
    /// The stability chart: arrows move the cursor.
    #[default]
    Chart,
    /// The parameters: arrows select and nudge fields.
    Params,
}

/// A preset the picker offers.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PresetEntry {
    /// Name (built-in) or path (user file) passed to `preset::load`.
    pub name: String,
    /// One-line description (for a file that does not load: why).
    pub description: String,
    /// Why the file does not load (its located error), when it does not: the picker marks it.
    pub problem: Option<String>,
}

/// The preset picker: every entry, a filter typed by the user, the selection among the matches.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Picker {
    /// Entries (built-ins then user files).
    pub entries: Vec<PresetEntry>,
    /// Filter text: every whitespace-separated term must occur (case-insensitively) in the
    /// name or the description.
    pub filter: String,
    /// Selected position in [`Picker::matches`].
    pub selected: usize,
    /// List keys mode (after Tab): j k g G move instead of typing into the filter.
    pub list_keys: bool,
}

impl Picker {
    /// Indices of the entries matching the filter, name matches first, then list order.
    pub fn matches(&self) -> Vec<usize> {
        let terms: Vec<String> = self
            .filter
            .split_whitespace()
            .map(|t| t.to_lowercase())
            .collect();
        let mut hits: Vec<(bool, usize)> = self
            .entries
            .iter()
            .enumerate()
            .filter_map(|(i, e)| {
                let name = e.name.to_lowercase();
                let text = format!("{name} {}", e.description.to_lowercase());
                terms
                    .iter()
                    .all(|t| text.contains(t.as_str()))
                    .then(|| (!terms.iter().all(|t| name.contains(t.as_str())), i))
            })
            .collect();
        hits.sort();
        hits.into_iter().map(|(_, i)| i).collect()
    }

    /// The selected entry, if any matches.
    pub fn selected_entry(&self) -> Option<&PresetEntry> {
        let m = self.matches();
        m.get(self.selected.min(m.len().saturating_sub(1)))
            .map(|&i| &self.entries[i])
    }

    /// Select the entry named `name` (clearing the filter when it hides it); false if absent.
    pub fn select_name(&mut self, name: &str) -> bool {
        if let Some(p) = self
            .matches()
            .iter()
            .position(|&i| self.entries[i].name == name)
        {
            self.selected = p;
            return true;
        }
        false
    }
}

/// A modal overlay on top of the panes.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Overlay {
    /// None.
    #[default]
    None,
    /// The key help, scrolled by `first` lines.
    Help {
        /// First line shown.
        first: usize,
    },
    /// The preset picker.
    Picker(Picker),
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
    /// Unsaved edits: quit anyway? (y / q quit, s saves first, anything else stays)
    ConfirmQuit,
    /// Unsaved edits: load this preset anyway? (y loads, s saves first, anything else keeps
    /// the edits)
    ConfirmLoad {
        /// The preset to load (name or path).
        name: String,
    },
    /// The message log (`!`): every status message and error of the session in full, newest
    /// last, wrapped ([`log_lines`]) and scrolled by `first` lines; also opened for an error too
    /// long for the status line.
    Messages {
        /// First line shown (`usize::MAX`: the end, the newest message's last line at the
        /// bottom).
        first: usize,
    },
    /// Export files exist: overwrite them?
    ConfirmExport {
        /// The existing targets.
        paths: Vec<String>,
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

/// A finished chart sweep kept for redrawing: every layer it has the columns of is drawn from
/// it without sweeping again, while nothing it depends on changes ([`SweepKey`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CachedSweep {
    /// What it was computed for.
    pub key: SweepKey,
    /// The chart.
    pub chart: ChartData,
}

/// Most sweeps kept (a full-model sweep of 200 x 100 points is a few MB).
pub const MAX_SWEEPS: usize = 3;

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

/// A one-line message in the status bar (edit refusals, load/save results). It clears on the
/// next key or after [`MESSAGE_SECONDS`] (the runtime sends `Event::MessageExpired(id)`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Message {
    /// Text.
    pub text: String,
    /// True for errors.
    pub error: bool,
    /// Serial number (a timer for an older message does not clear a newer one).
    pub id: u64,
}

/// Most messages the log keeps (the oldest go first).
pub const MAX_LOG: usize = 500;

/// The message log's text width in a terminal `cols` wide (its popup is at most 100 columns,
/// two of border and two of the error mark).
pub fn log_width(cols: u16) -> usize {
    (cols.saturating_sub(4).min(100) as usize)
        .saturating_sub(4)
        .max(10)
}

/// One line of the message log as shown: which message, its text, and whether it is the
/// message's first line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogLine {
    /// Index of the message in the log.
    pub message: usize,
    /// The line's text.
    pub text: String,
    /// The message's first line (it carries the error mark).
    pub first: bool,
}

/// `text` wrapped to `width` columns: at spaces, each of its lines on its own; a word longer
/// than a line alone is split at the width (nothing is ever dropped).
pub fn wrap_words(text: &str, width: usize) -> Vec<String> {
    let width = width.max(1);
    let mut lines: Vec<String> = Vec::new();
    for para in text.split('\n') {
        let mut cur = String::new();
        for word in para.split(' ').filter(|w| !w.is_empty()) {
            let n = cur.chars().count();
            if n > 0 && n + 1 + word.chars().count() > width {
                lines.push(std::mem::take(&mut cur));
            }
            if !cur.is_empty() {
                cur.push(' ');
            }
            cur.push_str(word);
            while cur.chars().count() > width {
                let head: String = cur.chars().take(width).collect();
                cur = cur.chars().skip(width).collect();
                lines.push(head);
            }
        }
        lines.push(cur);
    }
    lines
}

/// The log's messages wrapped to `width` columns ([`wrap_words`]).
pub fn log_lines(log: &[Message], width: usize) -> Vec<LogLine> {
    let mut out = Vec::new();
    for (k, m) in log.iter().enumerate() {
        out.extend(
            wrap_words(&m.text, width)
                .into_iter()
                .enumerate()
                .map(|(i, text)| LogLine {
                    message: k,
                    text,
                    first: i == 0,
                }),
        );
    }
    out
}

/// Seconds a status message stays (unless a key clears it sooner).
pub const MESSAGE_SECONDS: u64 = 5;

/// A key that waits for a letter: `m` (set a mark) or `'` (jump to one).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pending {
    /// `m`: the next letter names a bookmark at the cursor.
    Mark,
    /// `'`: the next letter jumps to that bookmark.
    Jump,
}

/// Where a scenario came from: what a preset load replaces besides the scenario, and what
/// undoing the load restores.
#[derive(Debug, Clone, PartialEq)]
pub struct Origin {
    /// Preset name shown in the status bar.
    pub preset_name: String,
    /// What the preset was loaded from.
    pub preset_source: String,
    /// The scenario as loaded or last saved.
    pub saved: Scenario,
    /// The loaded chart axes and windows.
    pub base_window: BaseWindow,
}

/// One undo step: a scenario, and its origin when the step is a preset load (undoing it
/// returns to the scenario as it was, edits and preset name included).
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The scenario.
    pub scenario: Scenario,
    /// Set for a preset load.
    pub origin: Option<Box<Origin>>,
}

/// What to do once a save asked for by a confirmation (`s` in the quit or load question)
/// has succeeded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AfterSave {
    /// Quit.
    Quit,
    /// Load this preset.
    Load(String),
}

/// Undo / redo of parameter edits and preset loads: steps before (undo) and after (redo) the
/// current one.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct History {
    /// Older steps, newest last.
    pub undo: Vec<Step>,
    /// Undone steps, newest undo last.
    pub redo: Vec<Step>,
}

/// The help overlay's filter (`/`): rows whose keys or text contain it (any case).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct HelpFilter {
    /// The text.
    pub text: String,
    /// Keys type into it (after `/`, until Enter or Esc).
    pub typing: bool,
}

/// A Parameters search being typed (`/`): the text, and the selection to return to (Esc).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Find {
    /// The text.
    pub text: String,
    /// The selection before the search.
    pub from: usize,
}

/// Most undo steps kept.
pub const MAX_UNDO: usize = 200;

/// Everything on screen.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// The scenario being explored.
    pub scenario: Scenario,
    /// Preset name shown in the status bar.
    pub preset_name: String,
    /// What the preset was loaded from (built-in name or path; the picker opens on it).
    pub preset_source: String,
    /// The scenario as loaded or last saved (the `[+]` marker compares with it).
    pub saved: Scenario,
    /// Undo / redo stacks.
    pub history: History,
    /// A key waiting for its letter (`m` / `'`).
    pub pending: Option<Pending>,
    /// Serial number of the last message.
    pub message_seq: u64,
    /// The preset being loaded (from the picker), until it arrives.
    pub loading: Option<String>,
    /// The scenario being saved, until the save is confirmed.
    pub saving: Option<Scenario>,
    /// What follows a save started from a confirmation (quit, load).
    pub after_save: Option<AfterSave>,
    /// The chart axes and windows of the loaded preset (reset with `0`).
    pub base_window: BaseWindow,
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
    /// Every message of the session, newest last (at most [`MAX_LOG`]).
    pub log: Vec<Message>,
    /// Chart cursor (x, y) on the chart's axes (delta, epsilon by default), always inside the
    /// chart window. Its delta and epsilon, where they are axes, are the scenario's cursor.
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
    /// Generation of chart jobs (bumped when a sweep is started).
    pub chart_gen: u64,
    /// The sweep of the chart job of `chart_gen` while it runs (None once it has finished).
    pub chart_job: Option<SweepKey>,
    /// Finished sweeps still valid for the scenario, most recently used first (at most
    /// [`MAX_SWEEPS`]).
    pub sweeps: Vec<CachedSweep>,
    /// Generation of curves jobs (bumped when what the curves depend on changes).
    pub curves_gen: u64,
    /// What the curves of `curves_gen` are computed for ([`super::engine::curves_key`]).
    pub curves_for: Option<crate::app::scenario::Scenario>,
    /// Wall time per point of the last full-model pass, ms (interactive; estimates the next).
    pub full_point_ms: Option<f64>,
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
    /// Why this session cannot save or export (`s` and `e` show it and leave the hint bar),
    /// or None: it can.
    pub save_refusal: Option<String>,
    /// Theme and step sizes (the configuration file's, [`super::config`]).
    pub settings: super::config::Settings,
    /// The help overlay's filter.
    pub help_filter: HelpFilter,
    /// A Parameters search being typed.
    pub find: Option<Find>,
}

impl State {
    /// A fresh state for a scenario (nothing computed yet; call [`super::update::start`]).
    pub fn new(scenario: Scenario, preset_name: &str, size: (u16, u16)) -> Self {
        let base_window = BaseWindow::of(&scenario);
        let mut s = Self {
            cursor: plane_cursor(&scenario),
            traj_view: scenario.trajectory.view,
            saved: scenario.clone(),
            scenario,
            preset_name: preset_name.to_string(),
            preset_source: preset_name.to_string(),
            history: History::default(),
            pending: None,
            message_seq: 0,
            loading: None,
            saving: None,
            after_save: None,
            base_window,
            size,
            focus: Focus::Chart,
            selected: 0,
            params_first: 0,
            edit: None,
            message: None,
            log: Vec::new(),
            chart: Slot::default(),
            progress: ChartProgress::default(),
            curves: Slot::default(),
            readout: Slot::default(),
            trajectory: Slot::default(),
            overlay: Overlay::None,
            chart_gen: 0,
            chart_job: None,
            sweeps: Vec::new(),
            curves_gen: 0,
            curves_for: None,
            full_point_ms: None,
            point_gen: 0,
            interactive: false,
            progressive: false,
            timings: Timings::default(),
            quit: false,
            save_refusal: None,
            settings: Default::default(),
            help_filter: HelpFilter::default(),
            find: None,
        };
        if s.traj_view == TrajView::Figure8 && s.scenario.mode != crate::app::scenario::Mode::Sleigh
        {
            s.traj_view = TrajView::Time;
        }
        s.clamp_cursor();
        s
    }

    /// The full-model sweep the chart on screen waits for: its estimated remaining wall time,
    /// s (None for other sweeps): the points left (the coarse pass's, then the grid's) at the
    /// last full-model pass's measured rate, or at [`super::engine::FULL_POINT_MS`] before one.
    pub fn full_sweep_left(&self) -> Option<f64> {
        self.chart_job.as_ref().filter(|k| k.layers.full)?;
        if !self.chart.pending {
            return None;
        }
        let per = self
            .full_point_ms
            .filter(|v| v.is_finite() && *v > 0.0)
            .unwrap_or(super::engine::FULL_POINT_MS);
        let p = &self.progress;
        let grid: usize = self.scenario.chart.grid.iter().product();
        let mut left = p.total.saturating_sub(p.done);
        // The coarse pass running (its points counted): the grid's follow.
        if p.coarse && p.total < grid {
            left += grid;
        }
        Some(left as f64 * per / 1e3)
    }

    /// Where the current scenario came from.
    pub fn origin(&self) -> Origin {
        Origin {
            preset_name: self.preset_name.clone(),
            preset_source: self.preset_source.clone(),
            saved: self.saved.clone(),
            base_window: self.base_window,
        }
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

    /// Keep the cursor inside the chart window (and finite); the axes that are delta or
    /// epsilon set the scenario's cursor.
    pub fn clamp_cursor(&mut self) {
        let [d0, d1] = self.scenario.axis_window(0);
        let [e0, e1] = self.scenario.axis_window(1);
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
        let (x, y) = self.scenario.axes();
        for (axis, v) in [(x, self.cursor.0), (y, self.cursor.1)] {
            match axis {
                Axis::Delta => self.scenario.cursor.delta = v,
                Axis::Epsilon => self.scenario.cursor.epsilon = v,
                _ => {}
            }
        }
    }

    /// True on the default chart axes (delta, epsilon).
    pub fn default_axes(&self) -> bool {
        self.scenario.axes() == (Axis::Delta, Axis::Epsilon)
    }

    /// True when the parameters differ from the loaded or saved scenario (the cursor and the
    /// roll pane's view do not count).
    pub fn modified(&self) -> bool {
        let strip = |s: &Scenario| {
            let mut s = s.clone();
            s.cursor = Default::default();
            s.trajectory.view = Default::default();
            s.trajectory.models.clear();
            s
        };
        strip(&self.scenario) != strip(&self.saved)
    }

    /// True when a trajectory model is shown.
    pub fn shows(&self, m: TrajectoryModel) -> bool {
        self.scenario.trajectory.models.contains(&m)
    }
}

/// A duration for the status line: "under 1 s", "about 4 s", "about 2 min".
pub fn duration_text(seconds: f64) -> String {
    if !seconds.is_finite() || seconds < 1.0 {
        "under 1 s".into()
    } else if seconds < 90.0 {
        format!("about {seconds:.0} s")
    } else {
        format!("about {:.0} min", seconds / 60.0)
    }
}
