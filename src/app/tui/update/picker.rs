//! The preset picker: its keys (filter typing or list keys) and its built-in entries.

use super::*;

/// What a key in the picker leads to.
pub(super) enum PickerOutcome {
    /// The picker stays open.
    Stay,
    /// The picker closes.
    Close,
    /// Load this preset (the caller asks first when there are unsaved edits).
    Load(String),
}

/// A key in the picker.
pub(super) fn picker_key(p: &mut Picker, k: &KeyEvent) -> PickerOutcome {
    let listed = if p.list_keys {
        lookup(Section::PickerList, k)
    } else {
        None
    };
    let action = match listed.or_else(|| lookup(Section::Picker, k)) {
        Some(a) => Some(a),
        None if p.list_keys => None,
        None => {
            let before = p.filter.clone();
            type_into(&mut p.filter, k, Section::Picker);
            if p.filter != before {
                p.selected = 0;
            }
            None
        }
    };
    let n = p.matches().len();
    match action {
        Some(Action::Scroll(d)) => {
            let last = n.saturating_sub(1);
            p.selected = match d {
                i16::MIN => 0,
                i16::MAX => last,
                d => p.selected.saturating_add_signed(d as isize).min(last),
            };
        }
        Some(Action::DeleteChar) => {
            p.filter.pop();
            p.selected = 0;
        }
        Some(Action::ClearText) => {
            p.filter.clear();
            p.selected = 0;
        }
        Some(Action::ListKeys) => p.list_keys = !p.list_keys,
        Some(Action::Load) => {
            if let Some(e) = p.selected_entry() {
                return PickerOutcome::Load(e.name.clone());
            }
        }
        Some(Action::Close) => return PickerOutcome::Close,
        _ => {}
    }
    PickerOutcome::Stay
}

/// The built-in presets (known without I/O), for the picker to open at once.
pub fn builtin_entries() -> Vec<PresetEntry> {
    static LIST: std::sync::OnceLock<Vec<PresetEntry>> = std::sync::OnceLock::new();
    LIST.get_or_init(|| {
        crate::app::preset::builtin()
            .into_iter()
            .map(|p| PresetEntry {
                name: p.name,
                description: p.description,
                problem: None,
            })
            .collect()
    })
    .clone()
}
