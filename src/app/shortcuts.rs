//! Keyboard shortcuts and dropped files, read from the frame's input as [`Command`]s. The table
//! [`SHORTCUTS`] is what the help overlay lists.

use std::path::PathBuf;

use egui::{Key, KeyboardShortcut, Modifiers};

use super::commands::Command;

/// Shortcuts, as listed in the help overlay.
pub const SHORTCUTS: [(&str, &str); 11] = [
    ("Ctrl+O", "open a file (or drop one onto the window)"),
    ("Ctrl+S", "export the image as PNG"),
    ("Ctrl+T", "export the k-table"),
    ("0", "fit the image to the window"),
    ("1", "one image pixel per screen pixel"),
    ("wheel / drag", "zoom around the cursor / pan"),
    ("A", "auto k"),
    ("M", "toggle clamp ↔ mapping"),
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

/// The first file dropped onto the window this frame.
pub fn dropped_file(ctx: &egui::Context) -> Option<PathBuf> {
    ctx.input(|i| i.raw.dropped_files.first().map(|f| f.path().to_path_buf()))
}
