//! What floats above the panels: the shortcut help, the dialog that asks before an export
//! replaces files, the typed-path window and the "Drop to open" veil while a file is dragged over
//! the window.

use std::path::PathBuf;

use super::commands::Command;
use super::export::ReplaceDialog;
use super::files::{FileDialogs, Purpose};
use super::shortcuts::SHORTCUTS;

/// How many existing files the dialog lists.
const LISTED_FILES: usize = 8;

/// Draws the overlays that are open; returns what the user chose in them.
pub fn show(
    ctx: &egui::Context,
    help: bool,
    replace: Option<&ReplaceDialog>,
    files: &mut FileDialogs,
    recent: &[PathBuf],
) -> Vec<Command> {
    let mut commands = Vec::new();
    if let Some((purpose, path)) = files.show_typed(ctx, recent) {
        commands.push(path_command(purpose, path));
    }
    if help && !help_window(ctx) {
        commands.push(Command::ToggleHelp);
    }
    if let Some(dialog) = replace {
        commands.extend(replace_dialog(ctx, dialog));
    }
    drop_veil(ctx);
    commands
}

/// The command that uses a path chosen for `purpose`.
pub fn path_command(purpose: Purpose, path: PathBuf) -> Command {
    match purpose {
        Purpose::Open => Command::Open(path),
        Purpose::ExportPng => Command::Export(path),
        Purpose::ExportTable => Command::ExportTable(path),
        Purpose::ExportSpectra => Command::ExportSpectra(path),
        Purpose::Compare => Command::CompareWith(path),
        Purpose::LightFile(slot) => Command::LightFile(slot, path),
    }
}

/// The shortcut table; false once the user closed it.
fn help_window(ctx: &egui::Context) -> bool {
    let mut open = true;
    egui::Window::new("Keyboard shortcuts").open(&mut open).collapsible(false).show(ctx, |ui| {
        egui::Grid::new("shortcuts").num_columns(2).show(ui, |ui| {
            for (key, what) in SHORTCUTS {
                ui.strong(key);
                ui.label(what);
                ui.end_row();
            }
        });
    });
    open
}

fn replace_dialog(ctx: &egui::Context, dialog: &ReplaceDialog) -> Option<Command> {
    let mut decision = None;
    egui::Modal::new(egui::Id::unique("confirm overwrite")).show(ctx, |ui| {
        ui.heading("Replace existing files?");
        for p in dialog.existing.iter().take(LISTED_FILES) {
            ui.monospace(p.display().to_string());
        }
        ui.horizontal(|ui| {
            if ui.button("Replace").clicked() {
                decision = Some(Command::ConfirmReplace);
            }
            if ui.button("Cancel").clicked() {
                decision = Some(Command::CancelReplace);
            }
        });
    });
    decision
}

/// Darkens the window while files are dragged over it.
fn drop_veil(ctx: &egui::Context) {
    if ctx.input(|i| i.raw.hovered_files.is_empty()) {
        return;
    }
    let screen = ctx.content_rect();
    let painter = ctx.layer_painter(egui::LayerId::new(egui::Order::Foreground, egui::Id::unique("drop")));
    painter.rect_filled(screen, 0.0, egui::Color32::from_black_alpha(160));
    painter.text(
        screen.center(),
        egui::Align2::CENTER_CENTER,
        "Drop to open (Ctrl: compare with)",
        egui::FontId::proportional(28.0),
        egui::Color32::WHITE,
    );
}
