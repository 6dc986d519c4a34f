//! The menu bar: File (open, seed scene, recent files, exports), View (fit, reset, watch, See
//! as), Help, and the name of the image on screen. Every entry returns a [`Command`], except See
//! as ([`super::see_as`]), which edits the vision in the view state.

use std::path::PathBuf;

use super::commands::Command;
use super::see_as;
use crate::core::colour::vision::Vision;

/// The label of the View menu's watch toggle.
pub const WATCH_ITEM: &str = "Watch file for changes";

/// The state of the View menu's watch toggle.
#[derive(Debug, Clone, Copy)]
pub struct WatchItem {
    /// A watch runs (ticked; clicking stops it).
    pub watching: bool,
    /// A file is on screen that could be watched.
    pub can_watch: bool,
}

/// Draws the menu bar; `exportable` when there is an image to export; `vision` is View ▸ See
/// as's choice.
pub fn show(
    ui: &mut egui::Ui,
    recent: &[PathBuf],
    vision: &mut Option<Vision>,
    exportable: bool,
    watch: WatchItem,
    image_name: &str,
) -> Vec<Command> {
    let mut commands = Vec::new();
    egui::MenuBar::new().ui(ui, |ui| {
        ui.menu_button("File", |ui| file_menu(ui, recent, exportable, &mut commands));
        ui.menu_button("View", |ui| {
            if ui.button("Fit  0").clicked() {
                commands.push(Command::Fit);
            }
            if ui.button("Reset settings").clicked() {
                commands.push(Command::ResetSettings);
            }
            let mut ticked = watch.watching;
            let enabled = watch.watching || watch.can_watch;
            if ui.add_enabled(enabled, egui::Checkbox::new(&mut ticked, WATCH_ITEM)).clicked() {
                commands.push(Command::ToggleWatch);
            }
            ui.menu_button(see_as::SEE_AS, |ui| see_as::show(ui, vision));
        });
        if ui.button("Help").clicked() {
            commands.push(Command::ToggleHelp);
        }
        ui.separator();
        ui.label(image_name);
    });
    commands
}

fn file_menu(ui: &mut egui::Ui, recent: &[PathBuf], exportable: bool, commands: &mut Vec<Command>) {
    if ui.button("Open…  Ctrl+O").clicked() {
        commands.push(Command::OpenDialog);
    }
    if ui.button("Seed scene").clicked() {
        commands.push(Command::OpenSeed);
    }
    if ui.button(super::compare::COMPARE_WITH).clicked() {
        commands.push(Command::CompareDialog);
    }
    ui.menu_button("Recent files", |ui| {
        if recent.is_empty() {
            ui.weak("none yet");
        }
        for p in recent {
            if ui.button(p.display().to_string()).clicked() {
                commands.push(Command::Open(p.clone()));
            }
        }
    });
    ui.separator();
    if ui.add_enabled(exportable, egui::Button::new("Export PNG…  Ctrl+S")).clicked() {
        commands.push(Command::ExportDialog);
    }
    if ui.add_enabled(exportable, egui::Button::new("Export k-table…  Ctrl+T")).clicked() {
        commands.push(Command::ExportTableDialog);
    }
}
