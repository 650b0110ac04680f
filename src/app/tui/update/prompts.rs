//! Keys for an open overlay: help, message log, the save prompt and the confirm questions.

use super::*;

/// Keys for an open overlay; false when none is open.
pub(super) fn overlay_key(s: &mut State, k: &KeyEvent, cmds: &mut Vec<Command>) -> bool {
    // How far the help scrolls in this frame (it depends on the filter, not on the overlay).
    let last = match s.overlay {
        Overlay::Help { .. } => {
            let (cols, rows) = s.size;
            let area = ratatui::layout::Rect::new(0, 0, cols, rows);
            crate::app::tui::view::overlay::help_last_first(s, area)
        }
        _ => 0,
    };
    match &mut s.overlay {
        Overlay::None => return false,
        Overlay::Messages { first } => match lookup(Section::Help, k) {
            Some(Action::Scroll(n)) => {
                // By lines, as the popup wraps them at this terminal's width; the last
                // position shows the newest line at the bottom.
                use crate::app::tui::state::{log_lines, log_width};
                let (cols, rows) = s.size;
                let lines = log_lines(&s.log, log_width(cols)).len();
                let visible = (rows.saturating_sub(4) as usize).saturating_sub(2).max(1);
                let last = lines.saturating_sub(visible);
                *first = (*first)
                    .min(last)
                    .saturating_add_signed(n as isize)
                    .min(last)
            }
            _ => s.overlay = Overlay::None,
        },
        Overlay::Help { first } if s.help_filter.typing => {
            let f = &mut s.help_filter;
            match type_into(&mut f.text, k, Section::Typing) {
                Some(Action::Accept) => f.typing = false,
                Some(Action::Cancel) => *f = Default::default(),
                _ => *first = 0,
            }
        }
        Overlay::Help { first } => match lookup(Section::Help, k) {
            Some(Action::Scroll(n)) => {
                // Never past the help's end (its last row at the bottom of the box), so that
                // scrolling back up moves at once.
                *first = (*first)
                    .min(last)
                    .saturating_add_signed(n as isize)
                    .min(last)
            }
            Some(Action::Find) => s.help_filter.typing = true,
            _ => {
                s.overlay = Overlay::None;
                s.help_filter = Default::default();
                if lookup(Section::Main, k) == Some(Action::Quit) {
                    request_quit(s, cmds);
                }
            }
        },
        Overlay::Picker(p) => match picker_key(p, k) {
            PickerOutcome::Stay => {}
            PickerOutcome::Close => s.overlay = Overlay::None,
            PickerOutcome::Load(name) => {
                if s.modified() {
                    s.overlay = Overlay::ConfirmLoad { name };
                } else {
                    s.overlay = Overlay::None;
                    load(s, name, cmds);
                }
            }
        },
        Overlay::SavePrompt { text } => match type_into(text, k, Section::Typing) {
            Some(Action::Cancel) => {
                s.overlay = Overlay::None;
                if s.after_save.take().is_some() {
                    info(s, "save cancelled: edits kept");
                }
            }
            Some(Action::Accept) => {
                let path = text.trim().to_string();
                if path.is_empty() {
                    s.overlay = Overlay::None;
                    s.after_save = None;
                    error(s, "save cancelled: empty file name");
                } else {
                    s.saving = Some(s.scenario.clone());
                    cmds.push(Command::Save {
                        scenario: s.scenario.clone(),
                        path,
                        force: false,
                    });
                }
            }
            _ => {}
        },
        Overlay::ConfirmOverwrite { path } => {
            if matches!(k.code, KeyCode::Char('y' | 'Y')) {
                let path = path.clone();
                s.saving = Some(s.scenario.clone());
                cmds.push(Command::Save {
                    scenario: s.scenario.clone(),
                    path,
                    force: true,
                });
            } else {
                s.saving = None;
                s.after_save = None;
                info(s, "not overwritten");
            }
            s.overlay = Overlay::None;
        }
        Overlay::ConfirmQuit => {
            s.overlay = Overlay::None;
            match k.code {
                KeyCode::Char('y' | 'Y' | 'q' | 'Q') => quit(s, cmds),
                KeyCode::Char('s') => save_then(s, AfterSave::Quit),
                _ => info(s, "not quitting (Q quits at once)"),
            }
        }
        Overlay::ConfirmLoad { name } => {
            let name = name.clone();
            s.overlay = Overlay::None;
            match k.code {
                KeyCode::Char('y' | 'Y') => load(s, name, cmds),
                KeyCode::Char('s') => save_then(s, AfterSave::Load(name)),
                _ => info(s, format!("{name} not loaded: edits kept")),
            }
        }
        Overlay::ConfirmExport { .. } => {
            s.overlay = Overlay::None;
            if matches!(k.code, KeyCode::Char('y' | 'Y')) {
                export(s, true, cmds);
            } else {
                info(s, "export: nothing overwritten");
            }
        }
    }
    true
}

/// Ask the runtime to load preset `name` (replacing the scenario; an undoable step).
pub(super) fn load(s: &mut State, name: String, cmds: &mut Vec<Command>) {
    s.loading = Some(name.clone());
    cmds.push(Command::LoadPreset(name));
}

/// Open the save prompt; `then` follows a successful save.
pub(super) fn save_then(s: &mut State, then: AfterSave) {
    s.after_save = Some(then);
    s.overlay = Overlay::SavePrompt {
        text: format!("{}-copy.toml", file_stem(&s.preset_name)),
    };
}

pub(super) fn request_quit(s: &mut State, cmds: &mut Vec<Command>) {
    if s.modified() {
        s.overlay = Overlay::ConfirmQuit;
    } else {
        quit(s, cmds);
    }
}
