//! Export from the viewer: the displayed image at full resolution as PNG (8 or 16 bit, settings
//! in text chunks like `spectone render`), and the k-table of the current image (one PNG per seed
//! k). Both run on a thread, render through a `Pipeline` holding the worker's cached stages (the
//! path `spectone render` takes), write through `core::export` (atomic, never a partial file) and
//! overwrite only after the user confirmed.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver};
use std::sync::Arc;
use std::time::Duration;

use thiserror::Error;

use super::worker::Frame;
use crate::core::colour::exposure::Exposure;
use crate::core::colour::tonemap::{ToneError, ToneK};
use crate::core::pipeline::{Pipeline, PipelineError, Request, XyzStage};
use crate::core::render::display::DisplaySettings;
use crate::core::render::export::{
    export_image, k_table_file, settings_metadata, write_atomically, BitDepth, EncodeError, ExportError, ExportOptions,
    SEED_KS,
};
use crate::core::source::Source;

/// Why an export from the viewer failed.
#[derive(Debug, Error)]
pub enum ViewerExportError {
    /// Writing a file failed.
    #[error(transparent)]
    Write(#[from] ExportError),
    /// A k of the table was refused.
    #[error(transparent)]
    K(#[from] ToneError),
    /// The display stages did not run.
    #[error(transparent)]
    Render(#[from] PipelineError),
    /// The export thread could not start.
    #[error("cannot start the export: {0}")]
    Thread(std::io::Error),
}

/// What a frame showed, to render again at full resolution through a [`Pipeline`] holding the
/// stages the worker cached for it (so an export is what `spectone render` writes).
#[derive(Debug, Clone)]
pub struct Shown {
    /// The frame's request, with the settings it was shown with.
    request: Request,
    source: Arc<Source>,
    file_exposure: Exposure,
    xyz: Arc<XyzStage>,
}

impl Shown {
    /// What `frame` shows.
    pub fn of(frame: &Frame) -> Self {
        let request = Request { settings: frame.settings, exposure_from_file: false, ..frame.job.request.clone() };
        Self {
            request,
            source: Arc::clone(&frame.source),
            file_exposure: frame.file_exposure,
            xyz: Arc::clone(&frame.xyz),
        }
    }

    fn pipeline(&self) -> Pipeline {
        Pipeline::with_stages(
            self.request.input.clone(),
            Arc::clone(&self.source),
            self.file_exposure,
            self.request.xyz.clone(),
            Arc::clone(&self.xyz),
        )
    }

    fn settings(&self) -> DisplaySettings {
        self.request.settings
    }
}

/// One export to run.
#[derive(Debug, Clone)]
pub enum ExportJob {
    /// The displayed image to `path`.
    Png {
        /// Output file.
        path: PathBuf,
        /// The frame to render again.
        shown: Shown,
        /// PNG bit depth.
        depth: BitDepth,
    },
    /// `k_<k>.png` for each seed k into `folder`.
    Table {
        /// Output folder.
        folder: PathBuf,
        /// The frame whose settings other than k are used.
        shown: Shown,
        /// PNG bit depth.
        depth: BitDepth,
    },
    /// A CSV of spectra (`app::spectrum_export`) to `path`.
    Spectra {
        /// Output file.
        path: PathBuf,
        /// The text.
        csv: String,
    },
}

impl ExportJob {
    /// Files this job writes.
    pub fn targets(&self) -> Vec<PathBuf> {
        match self {
            ExportJob::Png { path, .. } | ExportJob::Spectra { path, .. } => vec![path.clone()],
            ExportJob::Table { folder, .. } => SEED_KS.iter().map(|k| table_file(folder, *k)).collect(),
        }
    }

    /// Targets that already exist (the user must confirm replacing them).
    pub fn existing(&self) -> Vec<PathBuf> {
        self.targets().into_iter().filter(|p| p.exists()).collect()
    }

    /// Writes the files; `force` replaces existing ones. Returns a summary line.
    pub fn run(&self, force: bool) -> Result<String, ViewerExportError> {
        match self {
            ExportJob::Png { path, shown, depth } => {
                let frame = shown.pipeline().display_image(&shown.request)?;
                let size = export_image(&frame.image, path, &options(shown, &frame.settings, *depth, force))?;
                Ok(format!("wrote {} ({} bytes, k = {})", path.display(), size, frame.settings.k))
            }
            ExportJob::Table { folder, shown, depth } => {
                std::fs::create_dir_all(folder).map_err(|source| ExportError::Io { path: folder.clone(), source })?;
                let mut pipeline = shown.pipeline();
                for k in SEED_KS {
                    let settings = DisplaySettings { k: ToneK::new(k)?, ..shown.settings() };
                    let frame = pipeline.display_image(&Request { settings, ..shown.request.clone() })?;
                    let options = options(shown, &frame.settings, *depth, force);
                    export_image(&frame.image, &table_file(folder, k), &options)?;
                }
                Ok(format!("wrote {} k-table PNGs to {}", SEED_KS.len(), folder.display()))
            }
            ExportJob::Spectra { path, csv } => {
                let size = write_atomically(path, force, |f| f.write_all(csv.as_bytes()).map_err(EncodeError::from))?;
                Ok(format!("wrote {} ({size} bytes)", path.display()))
            }
        }
    }
}

/// `folder/k_<k>.png`, named as `spectone table` names it.
pub fn table_file(folder: &Path, k: f64) -> PathBuf {
    k_table_file(folder, &k.to_string(), "png")
}

fn options(shown: &Shown, settings: &DisplaySettings, depth: BitDepth, force: bool) -> ExportOptions {
    ExportOptions {
        bit_depth: depth,
        force,
        metadata: settings_metadata(
            settings,
            shown.request.xyz.observer,
            &shown.request.xyz.illuminant,
            shown.request.xyz.vision.as_ref(),
            &shown.request.input.name(),
            depth,
        ),
        ..ExportOptions::default()
    }
}

/// An export waiting for the user to confirm replacing `existing`, the targets found on disk when
/// the dialog opened (checked once, not every frame).
pub struct ReplaceDialog {
    /// The export to run once confirmed.
    pub job: ExportJob,
    /// Its targets that already exist.
    pub existing: Vec<PathBuf>,
}

/// A running export.
pub struct RunningExport {
    result: Receiver<Result<String, ViewerExportError>>,
}

impl RunningExport {
    /// Starts `job` on its own thread.
    pub fn start(job: ExportJob, force: bool) -> Result<Self, ViewerExportError> {
        let (tx, rx) = mpsc::channel();
        std::thread::Builder::new()
            .name("spectone-export".into())
            .spawn(move || {
                // The UI may have closed; then nobody reads the result.
                let _ = tx.send(job.run(force));
            })
            .map_err(ViewerExportError::Thread)?;
        Ok(Self { result: rx })
    }

    /// The result, once finished.
    pub fn poll(&self) -> Option<Result<String, ViewerExportError>> {
        self.result.try_recv().ok()
    }

    /// Waits up to `timeout` for the result (tests).
    pub fn wait(&self, timeout: Duration) -> Option<Result<String, ViewerExportError>> {
        self.result.recv_timeout(timeout).ok()
    }
}
