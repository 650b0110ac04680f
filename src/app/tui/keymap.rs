//! The explorer's keys as one table: [`super::update`] dispatches through [`lookup`], the help
//! overlay and the README's key table list [`BINDINGS`], so what a key does and what the help
//! says cannot drift apart (`tests/tui_keymap.rs` checks both directions).

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// Where a binding applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    /// The panes (no overlay open, not typing).
    Main,
    /// The mouse (no chords: listed in the help only).
    Mouse,
    /// Typing a value or a file name.
    Typing,
    /// The preset picker (printable characters type into the filter).
    Picker,
    /// The preset picker after Tab (list keys instead of typing).
    PickerList,
    /// The help overlay.
    Help,
}

impl Section {
    /// Heading in the help overlay and the README.
    pub fn title(self) -> &'static str {
        match self {
            Section::Main => "Keys",
            Section::Mouse => "Mouse",
            Section::Typing => "Typing a value or file name",
            Section::Picker => "Preset picker (type to filter)",
            Section::PickerList => "Preset picker after Tab",
            Section::Help => "This help",
        }
    }
}

/// What a key does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Open the help.
    Help,
    /// Open the message log.
    Messages,
    /// Quit (asks when there are unsaved edits).
    Quit,
    /// Quit at once.
    QuitNow,
    /// Focus chart <-> parameters.
    Focus,
    /// Chart: move the cursor one step (d delta, d epsilon); parameters: select / nudge.
    Move(i8, i8),
    /// Chart: a large cursor step (ten steps, `[steps] large`); parameters: select /
    /// ten-step nudge.
    Large(i8, i8),
    /// Parameters: type a value.
    Edit,
    /// Zoom in (true) or out around the cursor.
    Zoom(bool),
    /// Pan by a quarter window (delta, epsilon direction).
    Pan(i8, i8),
    /// Reset the window to the preset's.
    Reset,
    /// Next (1) / previous (-1) chart layer.
    CycleLayer(i8),
    /// Toggle trajectory model 1, 2, 3.
    Toggle(u8),
    /// psi(tau) <-> phase portrait.
    PhaseView,
    /// The (u, thetadot) figure-8.
    Figure8,
    /// Open the preset picker.
    Picker,
    /// Save the scenario.
    Save,
    /// Export chart and trajectory CSV.
    Export,
    /// Undo the last parameter edit.
    Undo,
    /// Redo.
    Redo,
    /// `m` + letter: bookmark the cursor.
    Mark,
    /// `'` + letter: jump to a bookmark.
    Jump,
    /// Suspend to the shell (`fg` resumes).
    Suspend,
    /// Clear the status message.
    Dismiss,
    /// Typing: accept.
    Accept,
    /// Typing: cancel.
    Cancel,
    /// Typing: delete the last character.
    DeleteChar,
    /// Typing: clear the text.
    ClearText,
    /// Picker / help: move by (lines; `i16::MAX` = to the end, `i16::MIN` = to the start).
    Scroll(i16),
    /// Picker: switch between typing into the filter and the list keys.
    ListKeys,
    /// Picker: load the selected preset.
    Load,
    /// Close the overlay.
    Close,
    /// Parameters: select the first (`i16::MIN`) / last (`i16::MAX`) field, or move by a page.
    Select(i16),
    /// Parameters: find a field by name (`/`); the help: filter its rows.
    Find,
}

/// A key with the modifiers that matter (Shift is part of the character for letters and
/// symbols; for the other keys it is explicit).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chord {
    /// The key.
    pub code: KeyCode,
    /// Ctrl held.
    pub ctrl: bool,
    /// Shift held (ignored for characters).
    pub shift: bool,
}

const fn c(ch: char) -> Chord {
    Chord {
        code: KeyCode::Char(ch),
        ctrl: false,
        shift: false,
    }
}

const fn ctrl(ch: char) -> Chord {
    Chord {
        code: KeyCode::Char(ch),
        ctrl: true,
        shift: false,
    }
}

const fn k(code: KeyCode) -> Chord {
    Chord {
        code,
        ctrl: false,
        shift: false,
    }
}

const fn shift(code: KeyCode) -> Chord {
    Chord {
        code,
        ctrl: false,
        shift: true,
    }
}

const fn ctrl_k(code: KeyCode) -> Chord {
    Chord {
        code,
        ctrl: true,
        shift: false,
    }
}

impl Chord {
    /// True when the key event is this chord.
    pub fn matches(&self, e: &KeyEvent) -> bool {
        let ctrl = e.modifiers.contains(KeyModifiers::CONTROL);
        let shift = e.modifiers.contains(KeyModifiers::SHIFT);
        match (self.code, e.code) {
            (KeyCode::Char(a), KeyCode::Char(b)) => a == b && ctrl == self.ctrl,
            (KeyCode::BackTab, KeyCode::BackTab) => true,
            (a, b) => a == b && ctrl == self.ctrl && shift == self.shift,
        }
    }

    /// The chord as the help spells it: `q`, `Ctrl-R`, `Enter`, `Shift-Tab`; the four arrows
    /// share one name (`arrows`, `Shift+arrows`, `Ctrl+arrows`).
    pub fn name(&self) -> String {
        let arrows = |base: &str| {
            if self.ctrl {
                format!("Ctrl+{base}")
            } else if self.shift {
                format!("Shift+{base}")
            } else {
                base.to_string()
            }
        };
        match self.code {
            KeyCode::Char(ch) if self.ctrl => format!("Ctrl-{}", ch.to_ascii_uppercase()),
            KeyCode::Char(ch) => ch.to_string(),
            KeyCode::Left | KeyCode::Right | KeyCode::Up | KeyCode::Down => arrows("arrows"),
            KeyCode::BackTab => "Shift-Tab".into(),
            KeyCode::PageUp => "PageUp".into(),
            KeyCode::PageDown => "PageDown".into(),
            KeyCode::Home => "Home".into(),
            KeyCode::End => "End".into(),
            KeyCode::Enter => "Enter".into(),
            KeyCode::Esc => "Esc".into(),
            KeyCode::Tab => "Tab".into(),
            KeyCode::Backspace => "Backspace".into(),
            other => format!("{other:?}"),
        }
    }
}

/// One row of the help: the keys, what they do, and the chords with their actions.
#[derive(Debug, Clone, Copy)]
pub struct Binding {
    /// Where it applies.
    pub section: Section,
    /// The keys as shown (names every chord: see [`Chord::name`]).
    pub label: &'static str,
    /// What they do.
    pub help: &'static str,
    /// The chords and their actions (empty for the mouse).
    pub chords: &'static [(Chord, Action)],
}

const fn b(
    section: Section,
    label: &'static str,
    help: &'static str,
    chords: &'static [(Chord, Action)],
) -> Binding {
    Binding {
        section,
        label,
        help,
        chords,
    }
}

use Action as A;
use KeyCode::{Down, Left, Right, Up};
use Section as S;

/// Every key of the explorer, in help order.
pub const BINDINGS: &[Binding] = &[
    b(S::Main, "?", "this help", &[(c('?'), A::Help)]),
    b(
        S::Main,
        "!",
        "message log: every status message and error in full",
        &[(c('!'), A::Messages)],
    ),
    b(
        S::Main,
        "q",
        "quit (with unsaved edits: asks y/N; q again quits, s saves first)",
        &[(c('q'), A::Quit)],
    ),
    b(
        S::Main,
        "Q / Ctrl-C",
        "quit at once (Ctrl-C also while typing)",
        &[(c('Q'), A::QuitNow), (ctrl('c'), A::QuitNow)],
    ),
    b(
        S::Main,
        "Tab / Shift-Tab",
        "focus chart <-> params (params shown below 100 cols)",
        &[(k(KeyCode::Tab), A::Focus), (k(KeyCode::BackTab), A::Focus)],
    ),
    b(
        S::Main,
        "h j k l / arrows",
        "chart: move cursor (1/50, 1/25); params: select, nudge",
        &[
            (c('h'), A::Move(-1, 0)),
            (c('l'), A::Move(1, 0)),
            (c('j'), A::Move(0, -1)),
            (c('k'), A::Move(0, 1)),
            (k(Left), A::Move(-1, 0)),
            (k(Right), A::Move(1, 0)),
            (k(Down), A::Move(0, -1)),
            (k(Up), A::Move(0, 1)),
        ],
    ),
    b(
        S::Main,
        "H J K L / Shift+arrows",
        "chart: 10 cursor steps; params: select, 10-step nudge",
        &[
            (c('H'), A::Large(-1, 0)),
            (c('L'), A::Large(1, 0)),
            (c('J'), A::Large(0, -1)),
            (c('K'), A::Large(0, 1)),
            (shift(Left), A::Large(-1, 0)),
            (shift(Right), A::Large(1, 0)),
            (shift(Down), A::Large(0, -1)),
            (shift(Up), A::Large(0, 1)),
        ],
    ),
    b(
        S::Main,
        "Enter",
        "params: type a value (hint shows the valid range)",
        &[(k(KeyCode::Enter), A::Edit)],
    ),
    b(
        S::Main,
        "g G / Home End / PageUp PageDown",
        "params: first / last field, a page up / down",
        &[
            (c('g'), A::Select(i16::MIN)),
            (c('G'), A::Select(i16::MAX)),
            (k(KeyCode::Home), A::Select(i16::MIN)),
            (k(KeyCode::End), A::Select(i16::MAX)),
            (k(KeyCode::PageUp), A::Select(-10)),
            (k(KeyCode::PageDown), A::Select(10)),
        ],
    ),
    b(
        S::Main,
        "/",
        "params: find a field by name or description (Enter keeps, Esc returns)",
        &[(c('/'), A::Find)],
    ),
    b(
        S::Main,
        "+ = / - _",
        "zoom in / out around the cursor",
        &[
            (c('+'), A::Zoom(true)),
            (c('='), A::Zoom(true)),
            (c('-'), A::Zoom(false)),
            (c('_'), A::Zoom(false)),
        ],
    ),
    b(
        S::Main,
        "[ ] { } / Ctrl+arrows",
        "pan the chart window by a quarter",
        &[
            (c('['), A::Pan(-1, 0)),
            (c(']'), A::Pan(1, 0)),
            (c('{'), A::Pan(0, -1)),
            (c('}'), A::Pan(0, 1)),
            (ctrl_k(Left), A::Pan(-1, 0)),
            (ctrl_k(Right), A::Pan(1, 0)),
            (ctrl_k(Down), A::Pan(0, -1)),
            (ctrl_k(Up), A::Pan(0, 1)),
        ],
    ),
    b(
        S::Main,
        "0",
        "reset the window to the preset's",
        &[(c('0'), A::Reset)],
    ),
    b(
        S::Main,
        "c / C",
        "chart layer: next / previous (heat maps)",
        &[(c('c'), A::CycleLayer(1)), (c('C'), A::CycleLayer(-1))],
    ),
    b(
        S::Main,
        "1 2 3",
        "toggle homogeneous / forced / nonlinear",
        &[
            (c('1'), A::Toggle(1)),
            (c('2'), A::Toggle(2)),
            (c('3'), A::Toggle(3)),
        ],
    ),
    b(
        S::Main,
        "v",
        "trajectory: psi(tau) <-> phase portrait",
        &[(c('v'), A::PhaseView)],
    ),
    b(
        S::Main,
        "8",
        "sleigh mode: (u, thetadot) figure-8",
        &[(c('8'), A::Figure8)],
    ),
    b(
        S::Main,
        "p",
        "preset picker; with unsaved edits a load asks (y/N, s saves first)",
        &[(c('p'), A::Picker)],
    ),
    b(
        S::Main,
        "s",
        "save the scenario to a TOML file",
        &[(c('s'), A::Save)],
    ),
    b(
        S::Main,
        "e",
        "export chart CSV + SVG, trajectory CSV (./PRESET-*)",
        &[(c('e'), A::Export)],
    ),
    b(
        S::Main,
        "u / Ctrl-R",
        "undo / redo a parameter edit or a preset load",
        &[(c('u'), A::Undo), (ctrl('r'), A::Redo)],
    ),
    b(
        S::Main,
        "m",
        "m + letter: bookmark the cursor (saved with s)",
        &[(c('m'), A::Mark)],
    ),
    b(
        S::Main,
        "'",
        "' + letter: jump to that bookmark",
        &[(c('\''), A::Jump)],
    ),
    b(
        S::Main,
        "Ctrl-Z",
        "suspend to the shell (fg resumes)",
        &[(ctrl('z'), A::Suspend)],
    ),
    b(
        S::Main,
        "Esc",
        "clear the status message",
        &[(k(KeyCode::Esc), A::Dismiss)],
    ),
    b(
        S::Mouse,
        "click / drag",
        "place the cursor (snapped, rounded); select a parameter",
        &[],
    ),
    b(S::Mouse, "wheel", "zoom in / out about the pointer", &[]),
    b(
        S::Typing,
        "Enter / Esc",
        "accept / cancel",
        &[(k(KeyCode::Enter), A::Accept), (k(KeyCode::Esc), A::Cancel)],
    ),
    b(
        S::Typing,
        "Backspace / Ctrl-U",
        "delete a character / clear",
        &[
            (k(KeyCode::Backspace), A::DeleteChar),
            (ctrl('u'), A::ClearText),
        ],
    ),
    b(
        S::Picker,
        "arrows / Ctrl-P Ctrl-N",
        "previous / next match",
        &[
            (k(Up), A::Scroll(-1)),
            (k(Down), A::Scroll(1)),
            (ctrl('p'), A::Scroll(-1)),
            (ctrl('n'), A::Scroll(1)),
        ],
    ),
    b(
        S::Picker,
        "PageUp PageDown / Home End",
        "a page up / down, first / last",
        &[
            (k(KeyCode::PageUp), A::Scroll(-10)),
            (k(KeyCode::PageDown), A::Scroll(10)),
            (k(KeyCode::Home), A::Scroll(i16::MIN)),
            (k(KeyCode::End), A::Scroll(i16::MAX)),
        ],
    ),
    b(
        S::Picker,
        "Backspace / Ctrl-U",
        "edit the filter",
        &[
            (k(KeyCode::Backspace), A::DeleteChar),
            (ctrl('u'), A::ClearText),
        ],
    ),
    b(
        S::Picker,
        "Tab",
        "list keys (j k g G) <-> typing",
        &[(k(KeyCode::Tab), A::ListKeys)],
    ),
    b(
        S::Picker,
        "Enter / Esc",
        "load the selected preset / close",
        &[(k(KeyCode::Enter), A::Load), (k(KeyCode::Esc), A::Close)],
    ),
    b(
        S::PickerList,
        "j k / g G / /",
        "next / previous, first / last, back to typing",
        &[
            (c('j'), A::Scroll(1)),
            (c('k'), A::Scroll(-1)),
            (c('g'), A::Scroll(i16::MIN)),
            (c('G'), A::Scroll(i16::MAX)),
            (c('/'), A::ListKeys),
        ],
    ),
    b(
        S::Help,
        "j k / arrows / PageUp PageDown",
        "scroll this help or the message log; any other key closes it",
        &[
            (c('j'), A::Scroll(1)),
            (c('k'), A::Scroll(-1)),
            (k(Down), A::Scroll(1)),
            (k(Up), A::Scroll(-1)),
            (k(KeyCode::PageDown), A::Scroll(10)),
            (k(KeyCode::PageUp), A::Scroll(-10)),
        ],
    ),
    b(
        S::Help,
        "/",
        "help: filter its rows (type; Enter keeps, Esc clears)",
        &[(c('/'), A::Find)],
    ),
];

/// The action of a key event in a section (the first matching chord), or None.
pub fn lookup(section: Section, e: &KeyEvent) -> Option<Action> {
    BINDINGS
        .iter()
        .filter(|b| b.section == section)
        .flat_map(|b| b.chords.iter())
        .find(|(ch, _)| ch.matches(e))
        .map(|(_, a)| *a)
}

/// The sections in help order.
pub const SECTIONS: &[Section] = &[
    Section::Main,
    Section::Mouse,
    Section::Typing,
    Section::Picker,
    Section::PickerList,
    Section::Help,
];

/// The definition of mu shown under the keys (the readout's Floquet exponents).
pub const MU_NOTE: &str =
    "mu = ln(lambda) / 2 pi: Floquet exponent per unit tau (Re mu < 0 decays, > 0 grows)";

/// The README's key table (Markdown), generated from [`BINDINGS`].
pub fn markdown_table() -> String {
    let mut out = String::new();
    for sec in SECTIONS {
        out.push_str(&format!("\n| {} | |\n|---|---|\n", sec.title()));
        for bd in BINDINGS.iter().filter(|b| b.section == *sec) {
            let keys: Vec<String> = bd.label.split(" / ").map(|k| format!("`{k}`")).collect();
            out.push_str(&format!("| {} | {} |\n", keys.join(" / "), bd.help));
        }
    }
    out.push_str(&format!("\n{MU_NOTE}\n"));
    out
}
