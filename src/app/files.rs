//! Choosing files: the native dialog (rfd) on its own thread so the UI never waits, and, where no
//! native dialog can open (no XDG desktop portal and no zenity, as under a bare Xvfb), a window
//! that says so and takes a typed path instead — never a dead button.

use std::path::PathBuf;
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::time::{Duration, Instant};

use crate::core::formats::registry::all_extensions;

/// What a chosen path is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    /// An image to open.
    Open,
    /// A PNG to write.
    ExportPng,
    /// A folder for the k-table.
    ExportTable,
    /// A CSV of spectra to write.
    ExportSpectra,
    /// A reference image to compare with.
    Compare,
    /// A `wavelength,value` CSV to light the image with.
    LightFile(LightSlot),
}

/// Which light a CSV chosen in a dialog becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LightSlot {
    /// The illuminant of the image (the light controls).
    Illuminant,
    /// The metamerism view's second light.
    MetamerismB,
}

impl Purpose {
    fn title(self) -> &'static str {
        match self {
            Purpose::Open => "Open a spectral image",
            Purpose::ExportPng => "Export PNG",
            Purpose::ExportTable => "Export the k-table (one PNG per k)",
            Purpose::ExportSpectra => "Save spectra as CSV",
            Purpose::Compare => "Compare with a reference image",
            Purpose::LightFile(_) => "Open an illuminant (wavelength,value CSV)",
        }
    }
    fn action(self) -> &'static str {
        match self {
            Purpose::Open | Purpose::LightFile(_) => "Open",
            Purpose::Compare => "Compare",
            Purpose::ExportPng | Purpose::ExportTable | Purpose::ExportSpectra => "Export",
        }
    }
}

/// A native dialog that returned nothing faster than this did not really open.
const INSTANT_FAILURE: Duration = Duration::from_millis(250);

/// Why no native dialog is offered, or `None` when one may work.
pub fn native_dialog_unavailable() -> Option<String> {
    let has_bus = std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some_and(|v| !v.is_empty());
    let has_zenity = std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join("zenity").is_file()));
    (!has_bus && !has_zenity).then(|| {
        "No native file dialog is available here (no D-Bus session bus for the XDG desktop portal, \
         and no zenity). Type a path instead."
            .to_string()
    })
}

/// A running native dialog.
struct Native {
    purpose: Purpose,
    started: Instant,
    answer: Receiver<Option<PathBuf>>,
}

/// The typed-path window.
#[derive(Debug, Clone, PartialEq)]
pub struct Typed {
    /// What the path is for.
    pub purpose: Purpose,
    /// The text.
    pub path: String,
    /// Why the native dialog is not used.
    pub note: Option<String>,
}

/// Open/save dialogs and their fallback.
#[derive(Default)]
pub struct FileDialogs {
    native: Option<Native>,
    /// The fallback window, while open.
    pub typed: Option<Typed>,
    /// Set to force the typed-path window (tests; or after a native dialog failed).
    pub native_disabled: Option<String>,
}

impl FileDialogs {
    /// Asks for a path: the native dialog when possible, else the typed-path window.
    pub fn ask(&mut self, purpose: Purpose, folder: Option<PathBuf>, suggested: String) {
        let unavailable = self.native_disabled.clone().or_else(native_dialog_unavailable);
        if let Some(note) = unavailable {
            let path = folder.map_or(suggested.clone(), |f| f.join(&suggested).display().to_string());
            self.typed = Some(Typed { purpose, path, note: Some(note) });
            return;
        }
        let (tx, rx) = mpsc::channel();
        let spawned = std::thread::Builder::new().name("spectone-file-dialog".into()).spawn(move || {
            let mut dialog = rfd::FileDialog::new().set_title(purpose.title());
            if let Some(f) = folder {
                dialog = dialog.set_directory(f);
            }
            let answer = match purpose {
                Purpose::Open | Purpose::Compare => dialog.add_filter("spectral image", &all_extensions()).pick_file(),
                Purpose::ExportPng => dialog.add_filter("PNG", &["png"]).set_file_name(suggested).save_file(),
                Purpose::ExportTable => dialog.pick_folder(),
                Purpose::ExportSpectra => dialog.add_filter("CSV", &["csv"]).set_file_name(suggested).save_file(),
                Purpose::LightFile(_) => dialog.add_filter("illuminant CSV", &["csv"]).pick_file(),
            };
            // The UI may have gone; then nobody needs the answer.
            let _ = tx.send(answer);
        });
        match spawned {
            Ok(_) => self.native = Some(Native { purpose, started: Instant::now(), answer: rx }),
            Err(e) => {
                self.typed = Some(Typed {
                    purpose,
                    path: String::new(),
                    note: Some(format!("cannot start the file dialog: {e}")),
                })
            }
        }
    }

    /// A path chosen in the native dialog, if one arrived this frame.
    pub fn poll(&mut self) -> Option<(Purpose, PathBuf)> {
        let native = self.native.as_ref()?;
        match native.answer.try_recv() {
            Ok(Some(path)) => {
                let purpose = native.purpose;
                self.native = None;
                Some((purpose, path))
            }
            Ok(None) | Err(TryRecvError::Disconnected) => {
                if native.started.elapsed() < INSTANT_FAILURE {
                    // Returned at once: the dialog never showed (portal missing or refused).
                    let note = "The native file dialog did not open (no XDG desktop portal?). Type a path instead.";
                    self.native_disabled = Some(note.to_string());
                    self.typed = Some(Typed { purpose: native.purpose, path: String::new(), note: Some(note.into()) });
                }
                self.native = None;
                None
            }
            Err(TryRecvError::Empty) => None,
        }
    }

    /// Whether a native dialog is open.
    pub fn native_open(&self) -> bool {
        self.native.is_some()
    }

    /// Draws the typed-path window; returns the path when the user confirms.
    pub fn show_typed(&mut self, ctx: &egui::Context, recent: &[PathBuf]) -> Option<(Purpose, PathBuf)> {
        let typed = self.typed.as_mut()?;
        let mut open = true;
        let mut chosen = None;
        egui::Window::new(typed.purpose.title()).open(&mut open).collapsible(false).resizable(false).show(ctx, |ui| {
            if let Some(note) = &typed.note {
                ui.label(note);
            }
            let field =
                egui::TextEdit::singleline(&mut typed.path).id(egui::Id::unique("typed path")).desired_width(420.0);
            let response = ui.add(field).labelled_by(ui.label("path").id);
            let enter = response.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if ui.button(typed.purpose.action()).clicked() || enter {
                let text = typed.path.trim();
                if !text.is_empty() {
                    chosen = Some((typed.purpose, PathBuf::from(text)));
                }
            }
            if typed.purpose == Purpose::Open && !recent.is_empty() {
                ui.separator();
                ui.label("recent");
                for p in recent {
                    if ui.link(p.display().to_string()).clicked() {
                        chosen = Some((Purpose::Open, p.clone()));
                    }
                }
            }
        });
        if chosen.is_some() || !open {
            self.typed = None;
        }
        chosen
    }
}
