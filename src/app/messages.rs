//! Progress, errors and notices at the bottom of the side panel: the worker's stage with a
//! cancel button (after 200 ms, so quick jobs do not flicker), a waiting file dialog, a running
//! export, the last error with "dismiss", the last notice, and a stopped worker.

use std::time::{Duration, Instant};

use super::commands::Command;

/// A job shorter than this shows no spinner.
const SPINNER_DELAY: Duration = Duration::from_millis(200);

/// What the messages area shows this frame.
pub struct Messages<'a> {
    /// Since when the worker is busy, and the stage it is in.
    pub loading: Option<(Instant, Option<String>)>,
    /// A native file dialog is open.
    pub dialog_open: bool,
    /// An export is running.
    pub exporting: bool,
    /// The last error.
    pub error: Option<&'a str>,
    /// The last notice.
    pub notice: Option<&'a str>,
    /// The worker thread is alive.
    pub worker_running: bool,
}

/// Draws the messages; returns cancel or dismiss when clicked.
pub fn show(ui: &mut egui::Ui, messages: &Messages<'_>) -> Vec<Command> {
    let mut commands = Vec::new();
    if let Some((since, stage)) = &messages.loading {
        if since.elapsed() > SPINNER_DELAY {
            ui.separator();
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label(stage.clone().unwrap_or_else(|| "converting".into()));
                if ui.button("Cancel").clicked() {
                    commands.push(Command::Cancel);
                }
            });
        } else {
            ui.ctx().request_repaint_after(SPINNER_DELAY + Duration::from_millis(20));
        }
    }
    if messages.dialog_open {
        ui.label("waiting for the file dialog…");
    }
    if messages.exporting {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label("exporting…");
        });
    }
    if let Some(e) = messages.error {
        ui.separator();
        ui.colored_label(ui.visuals().error_fg_color, format!("Error: {e}"));
        if ui.small_button("dismiss").clicked() {
            commands.push(Command::DismissError);
        }
    }
    if let Some(n) = messages.notice {
        ui.separator();
        ui.label(n);
    }
    if !messages.worker_running {
        ui.colored_label(ui.visuals().error_fg_color, "The conversion worker stopped; restart the viewer.");
    }
    commands
}
