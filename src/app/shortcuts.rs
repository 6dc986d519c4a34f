//! Keyboard shortcuts and dropped files, read from the frame's input as [`Command`]s. The table
//! [`SHORTCUTS`] is what the help overlay lists.

use egui::{Key, KeyboardShortcut, Modifiers};

use super::commands::Command;
use super::compare::mode::CompareMode;

/// Shortcuts, as listed in the help overlay.
pub const SHORTCUTS: [(&str, &str); 14] = [
    ("Ctrl+O", "open a file (or drop one onto the window; with Ctrl held, compare with it)"),
    ("Ctrl+S", "export the image as PNG"),
    ("Ctrl+T", "export the k-table"),
    ("0", "fit the image to the window"),
    ("1", "one image pixel per screen pixel"),
    ("wheel / drag", "zoom around the cursor / pan"),
    ("A", "auto k"),
    ("M", "toggle clamp ↔ mapping"),
    ("B", "comparing: show A or the reference B"),
    ("W", "comparing: the wipe, A left and B right of a line you drag"),
    ("D", "comparing: the difference as a heat map"),
    ("Esc", "cancel loading, close dialogs"),
    ("F1 or ?", "this help"),
    ("double-click", "fit"),
];

/// The commands this frame's keys ask for; `loading` when Esc should also cancel a load. Single
/// keys count only while no text field has the keyboard.
pub fn read(ctx: &egui::Context, loading: bool) -> Vec<Command> {
    let mut commands = Vec::new();
    let shortcut = |key| ctx.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, key)));
    let shortcuts =
        [(Key::O, Command::OpenDialog), (Key::S, Command::ExportDialog), (Key::T, Command::ExportTableDialog)];
    for (key, command) in shortcuts {
        if shortcut(key) {
            commands.push(command);
        }
    }
    if ctx.input(|i| i.key_pressed(Key::Escape)) {
        if loading {
            commands.push(Command::Cancel);
        }
        commands.push(Command::CloseDialogs);
    }
    if ctx.egui_wants_keyboard_input() {
        return commands;
    }
    let pressed = |key| ctx.input(|i| i.key_pressed(key) && i.modifiers.is_none());
    let keys = [
        (Key::Num0, Command::Fit),
        (Key::Num1, Command::ActualSize),
        (Key::A, Command::AutoK),
        (Key::M, Command::ToggleGamutMode),
        (Key::B, Command::ToggleAB),
        (Key::W, Command::ToggleCompareMode(CompareMode::Wipe)),
        (Key::D, Command::ToggleCompareMode(CompareMode::Difference)),
    ];
    for (key, command) in keys {
        if pressed(key) {
            commands.push(command);
        }
    }
    if pressed(Key::F1) || ctx.input(|i| i.events.iter().any(|e| matches!(e, egui::Event::Text(t) if t == "?"))) {
        commands.push(Command::ToggleHelp);
    }
    commands
}

/// The first file dropped onto the window this frame: opened, or with Ctrl (⌘) held compared
/// with.
pub fn dropped_file(ctx: &egui::Context) -> Option<Command> {
    let (path, compare) =
        ctx.input(|i| Some((i.raw.dropped_files.first()?.path().to_path_buf(), i.modifiers.command)))?;
    Some(if compare { Command::CompareWith(path) } else { Command::Open(path) })
}
