//! What panels, menus and shortcuts ask the app to do: a [`Command`] is returned while drawing and
//! run afterwards by [`SpectoneApp::run_command`], so no panel does I/O or reaches into another
//! panel's state mid-draw.

use std::path::PathBuf;

use thiserror::Error;

use super::compare::mode::CompareMode;
use super::compare::Asked;
use super::export::{ExportJob, ReplaceDialog, RunningExport, Shown, ViewerExportError};
use super::files::{LightSlot, Purpose};
use super::spectrum_export::{spectra_of, Chosen};
use super::state::{mapping_strategies, seed_scene_k, GamutMode, ViewState};
use super::viewer::PixelRect;
use super::SpectoneApp;
use crate::core::colour::white_balance::WhiteBalance;
use crate::core::input::{Input, SEED_WORD};
use crate::core::readable::CauseChain;
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::illuminant::{Illuminant, IlluminantError, UnknownIlluminant};

/// An action a panel, menu or shortcut asks for; applied after drawing.
#[derive(Debug, Clone, PartialEq)]
#[must_use]
pub enum Command {
    /// Ask for a file to open.
    OpenDialog,
    /// Open this file.
    Open(PathBuf),
    /// Show the built-in scene.
    OpenSeed,
    /// Ask where to export the PNG.
    ExportDialog,
    /// Export the PNG here.
    Export(PathBuf),
    /// Ask for the k-table folder.
    ExportTableDialog,
    /// Export the k-table into this folder.
    ExportTable(PathBuf),
    /// Replace the existing files the open overwrite dialog lists.
    ConfirmReplace,
    /// Close the overwrite dialog; nothing is written.
    CancelReplace,
    /// k = key / log-average luminance.
    AutoK,
    /// Switch the gamut toggle between clamp and mapping.
    ToggleGamutMode,
    /// Every persisted choice back to its default (the recent files stay).
    ResetSettings,
    /// Fit the image to the view.
    Fit,
    /// One image pixel per screen pixel.
    ActualSize,
    /// Show or hide the shortcut overlay.
    ToggleHelp,
    /// Close the help overlay, the overwrite dialog and the typed-path window.
    CloseDialogs,
    /// Hide the error message.
    DismissError,
    /// Stop the running load.
    Cancel,
    /// Pin this pixel, or unpin it when pinned.
    TogglePin((usize, usize)),
    /// Unpin every pixel.
    ClearPins,
    /// Arm the eyedropper (the next click on the image picks the white), or disarm it.
    ToggleEyedropper,
    /// This pixel is white: the white balance from now on.
    PickWhite((usize, usize)),
    /// The region's mean is white.
    WhiteFromRegion,
    /// Ask for a CSV to light the image with (or to be the metamerism view's second light).
    LightFileDialog(LightSlot),
    /// Light with the CSV here, once it reads as a light.
    LightFile(LightSlot, PathBuf),
    /// Show the mean spectrum of this rectangle.
    SelectRegion(PixelRect),
    /// Forget the region.
    ClearRegion,
    /// Watch the open file and reload it when it changes, or stop watching.
    ToggleWatch,
    /// Copy the hovered, pinned and region spectra to the clipboard as CSV.
    CopySpectra,
    /// Ask where to save the spectra CSV.
    ExportSpectraDialog,
    /// Save the spectra CSV here.
    ExportSpectra(PathBuf),
    /// Ask for a reference image.
    CompareDialog,
    /// Compare with this reference image.
    CompareWith(PathBuf),
    /// End the comparison.
    StopComparing,
    /// Show A instead of B, or B instead of anything else.
    ToggleAB,
    /// Show this comparison mode, or A when it is shown.
    ToggleCompareMode(CompareMode),
}

/// Why a chosen file is no illuminant.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum LightFileError {
    /// Its name is no illuminant (a light file is a `.csv`).
    #[error(transparent)]
    Name(#[from] UnknownIlluminant),
    /// It cannot be read, is no `wavelength,value` table, or has no white.
    #[error(transparent)]
    Spectrum(#[from] IlluminantError),
}

/// The light in the CSV at `path`, read as `--illuminant FILE.csv` reads it (the same parser),
/// and checked to have a white for `observer`, so that a bad file is refused here with its reason
/// rather than when the image is lit.
pub fn light_from_file(path: &std::path::Path, observer: Observer) -> Result<Illuminant, LightFileError> {
    let light: Illuminant = path.display().to_string().parse()?;
    light.white(observer)?;
    Ok(light)
}

impl From<Asked> for Command {
    fn from(asked: Asked) -> Self {
        match asked {
            Asked::ToggleAB => Command::ToggleAB,
            Asked::Dialog => Command::CompareDialog,
            Asked::Stop => Command::StopComparing,
        }
    }
}

impl SpectoneApp {
    /// Runs one command.
    pub fn run_command(&mut self, command: Command) {
        match command {
            Command::OpenDialog => {
                self.ui.files.ask(Purpose::Open, self.state.last_folder.clone(), String::new());
            }
            Command::Open(path) => {
                self.ui.notice = None;
                self.ui.open_at_auto = self.state.auto_k_for_files;
                self.state.forget_picked_white();
                self.image = Input::file(path);
            }
            Command::OpenSeed => {
                self.ui.k_auto = false;
                self.ui.open_at_auto = false;
                self.state.k = seed_scene_k();
                self.state.forget_picked_white();
                self.image = Input::default();
            }
            Command::ExportDialog => {
                let name = self.suggested_png();
                self.ui.files.ask(Purpose::ExportPng, self.state.last_folder.clone(), name);
            }
            Command::ExportTableDialog => {
                self.ui.files.ask(Purpose::ExportTable, self.state.last_folder.clone(), "k-table".into());
            }
            Command::Export(path) => self.export_png(path),
            Command::ExportTable(folder) => self.export_table(folder),
            Command::ConfirmReplace => {
                if let Some(dialog) = self.ui.replace.take() {
                    self.launch_export(dialog.job, true);
                }
            }
            Command::CancelReplace => self.ui.replace = None,
            Command::AutoK => self.apply_auto_k(),
            Command::ToggleWatch => self.toggle_watch(),
            Command::CopySpectra | Command::ExportSpectraDialog | Command::ExportSpectra(_) => {
                self.run_spectra_command(command);
            }
            Command::CompareDialog => {
                self.ui.files.ask(Purpose::Compare, self.state.last_folder.clone(), String::new());
            }
            Command::CompareWith(path) => self.ui.compare.set(path),
            Command::LightFileDialog(slot) => {
                self.ui.files.ask(Purpose::LightFile(slot), self.state.last_folder.clone(), String::new());
            }
            Command::LightFile(slot, path) => self.use_light_file(slot, &path),
            Command::StopComparing => self.ui.compare.stop(),
            command => self.run_view_command(command),
        }
    }

    /// The commands that only change what the window shows.
    fn run_view_command(&mut self, command: Command) {
        match command {
            Command::ToggleGamutMode if mapping_strategies().next().is_some() => {
                self.state.gamut_mode = match self.state.gamut_mode {
                    GamutMode::Clamp => GamutMode::Map,
                    GamutMode::Map => GamutMode::Clamp,
                };
            }
            Command::ResetSettings => {
                let recent = std::mem::take(&mut self.state.recent);
                self.state = ViewState { recent, ..ViewState::default() };
                self.ui.k_auto = false;
            }
            Command::Fit => self.ui.viewer.fit(),
            Command::ActualSize => {
                if let (Some(view), Some(frame)) = (self.ui.viewer.view_rect, &self.frame) {
                    self.ui.viewer.actual_size(view, frame.size(), self.ctx.pixels_per_point());
                }
            }
            Command::ToggleHelp => self.ui.help = !self.ui.help,
            Command::CloseDialogs => {
                self.ui.help = false;
                self.ui.replace = None;
                self.ui.files.typed = None;
            }
            Command::DismissError => self.ui.error = None,
            Command::Cancel => self.worker.cancel(),
            Command::TogglePin(at) => self.ui.pins.toggle(at),
            Command::ClearPins => self.ui.pins.clear(),
            Command::ToggleEyedropper => self.ui.eyedropper = !self.ui.eyedropper,
            Command::PickWhite(at) => {
                self.state.white_balance = Some(WhiteBalance::Pixels { from: at, to: at });
                self.ui.eyedropper = false;
            }
            Command::WhiteFromRegion => match self.ui.region {
                Some(rect) => self.state.white_balance = Some(WhiteBalance::Pixels { from: rect.start, to: rect.end }),
                None => self.ui.notice = Some("shift-drag a region over the image first".into()),
            },
            Command::SelectRegion(rect) => self.ui.region = Some(rect),
            Command::ClearRegion => self.ui.region = None,
            Command::ToggleAB => self.ui.compare.toggle_ab(),
            Command::ToggleCompareMode(mode) => self.ui.compare.toggle_mode(mode),
            _ => {}
        }
    }

    /// The light in the CSV at `path` becomes the light of `slot`, or the panel says why not.
    fn use_light_file(&mut self, slot: LightSlot, path: &std::path::Path) {
        let (light, error) = match slot {
            LightSlot::Illuminant => (&mut self.state.illuminant, &mut self.ui.controls.lights.file_error),
            LightSlot::MetamerismB => (&mut self.ui.metamerism.light_b, &mut self.ui.metamerism.file_error),
        };
        match light_from_file(path, self.state.observer) {
            Ok(read) => (*light, *error) = (read, None),
            Err(why) => *error = Some(CauseChain(&why).to_string()),
        }
        self.state.remember_folder(path);
    }

    /// k follows the image's auto k from now on (until the user fixes one).
    fn apply_auto_k(&mut self) {
        match self.frame.as_ref().map(|f| &f.auto_k) {
            Some(Ok(chosen)) => {
                self.state.k = chosen.k;
                self.ui.k_auto = true;
                if let Some(notice) = chosen.notice() {
                    self.ui.notice = Some(notice.to_string());
                }
            }
            Some(Err(e)) => self.ui.error = Some(CauseChain(e).to_string()),
            None => {}
        }
    }

    /// Copies or saves the CSV of the spectra pointed at (`spectrum_export`).
    fn run_spectra_command(&mut self, command: Command) {
        let Some(frame) = &self.frame else { return };
        let chosen = Chosen { hovered: self.ui.last_hovered, pins: &self.ui.pins, region: self.views.region() };
        let csv = match spectra_of(&frame.source, &frame.input().name(), &chosen, &self.spectra) {
            Ok(Some(csv)) => csv,
            Ok(None) => {
                self.ui.notice = Some("no spectra to export: hover or pin pixels of a spectral image".into());
                return;
            }
            Err(e) => {
                self.ui.error = Some(CauseChain(&e).to_string());
                return;
            }
        };
        match command {
            Command::CopySpectra => {
                self.ctx.copy_text(csv);
                self.ui.notice = Some("copied the spectra CSV to the clipboard".into());
            }
            Command::ExportSpectraDialog => {
                let name = format!("{}_spectra.csv", self.file_stem());
                self.ui.files.ask(Purpose::ExportSpectra, self.state.last_folder.clone(), name);
            }
            Command::ExportSpectra(path) => {
                self.state.remember_folder(&path);
                self.start_export(ExportJob::Spectra { path, csv });
            }
            _ => {}
        }
    }

    fn export_png(&mut self, path: PathBuf) {
        let Some(frame) = &self.frame else { return };
        self.state.remember_folder(&path);
        let job = ExportJob::Png { path, shown: Shown::of(frame), depth: self.state.bit_depth };
        self.start_export(job);
    }

    fn export_table(&mut self, folder: PathBuf) {
        let Some(frame) = &self.frame else { return };
        self.state.last_folder = Some(folder.clone());
        let job = ExportJob::Table { folder, shown: Shown::of(frame), depth: self.state.bit_depth };
        self.start_export(job);
    }

    /// Starts `job`, or first asks before replacing files; the disk is checked once, here.
    fn start_export(&mut self, job: ExportJob) {
        let existing = job.existing();
        if existing.is_empty() {
            self.launch_export(job, false);
        } else {
            self.ui.replace = Some(ReplaceDialog { job, existing });
        }
    }

    fn launch_export(&mut self, job: ExportJob, force: bool) {
        match RunningExport::start(job, force) {
            Ok(running) => self.ui.export = Some(running),
            Err(e) => self.ui.error = Some(CauseChain(&e).to_string()),
        }
    }

    /// Shows how the export ended (`None`: it never reported back).
    pub(super) fn finish_export(&mut self, result: Option<Result<String, ViewerExportError>>) {
        match result {
            Some(Ok(line)) => self.ui.notice = Some(line),
            Some(Err(e)) => self.ui.error = Some(CauseChain(&e).to_string()),
            None => self.ui.error = Some("the export did not finish".into()),
        }
    }

    fn suggested_png(&self) -> String {
        format!("{}_k{}_{}.png", self.file_stem(), self.state.k, self.state.gamut())
    }

    /// The shown file's stem ([`SEED_WORD`] for the seed scene), for suggested export names.
    fn file_stem(&self) -> String {
        match self.shown_image() {
            Some(Input::File { path: p, .. }) => {
                p.file_stem().map_or("image".into(), |s| s.to_string_lossy().into_owned())
            }
            _ => SEED_WORD.to_string(),
        }
    }
}
