//! Export from the viewer: the displayed image at full resolution as PNG (8 or 16 bit, settings
//! in text chunks like `spectone render`), and the k-table of the current image (one PNG per seed
//! k). Both run on a thread, write through `core::export` (atomic, never a partial file) and
//! overwrite only after the user confirmed.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver};
use std::sync::Arc;
use std::time::Duration;

use thiserror::Error;

use crate::core::display::{render, DisplaySettings};
use crate::core::export::{
    export_image, k_table_file, settings_metadata, BitDepth, ExportError, ExportOptions, SEED_KS,
};
use crate::core::image::XyzImage;
use crate::core::pipeline::XyzStage;
use crate::core::tonemap::{ToneError, ToneK};

/// Why an export from the viewer failed.
#[derive(Debug, Error)]
pub enum ViewerExportError {
    /// Writing a file failed.
    #[error(transparent)]
    Write(#[from] ExportError),
    /// A k of the table was refused.
    #[error(transparent)]
    K(#[from] ToneError),
    /// The export thread could not start.
    #[error("cannot start the export: {0}")]
    Thread(std::io::Error),
}

/// One export to run.
#[derive(Debug, Clone)]
pub enum ExportJob {
    /// The displayed image to `path`.
    Png {
        /// Output file.
        path: PathBuf,
        /// Cached XYZ of the displayed image (rendered in full at export time).
        xyz: Arc<XyzStage>,
        /// The settings it was made with.
        settings: DisplaySettings,
        /// Name of the source, for metadata.
        source: String,
        /// PNG bit depth.
        depth: BitDepth,
    },
    /// `k_<k>.png` for each seed k into `folder`.
    Table {
        /// Output folder.
        folder: PathBuf,
        /// Cached XYZ of the image.
        xyz: Arc<XyzImage>,
        /// Settings other than k.
        settings: DisplaySettings,
        /// Name of the source, for metadata.
        source: String,
        /// PNG bit depth.
        depth: BitDepth,
    },
}

impl ExportJob {
    /// Files this job writes.
    pub fn targets(&self) -> Vec<PathBuf> {
        match self {
            ExportJob::Png { path, .. } => vec![path.clone()],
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
            ExportJob::Png { path, xyz, settings, source, depth } => {
                let (image, _) = render(&xyz.xyz, settings);
                let size = export_image(&image, path, &options(settings, source, *depth, force))?;
                Ok(format!("wrote {} ({} bytes, k = {})", path.display(), size, settings.k))
            }
            ExportJob::Table { folder, xyz, settings, source, depth } => {
                std::fs::create_dir_all(folder).map_err(|source| ExportError::Io { path: folder.clone(), source })?;
                for k in SEED_KS {
                    let settings = DisplaySettings { k: ToneK::new(k)?, ..*settings };
                    let (image, _) = render(xyz, &settings);
                    export_image(&image, &table_file(folder, k), &options(&settings, source, *depth, force))?;
                }
                Ok(format!("wrote {} k-table PNGs to {}", SEED_KS.len(), folder.display()))
            }
        }
    }
}

/// `folder/k_<k>.png`, named as `spectone table` names it.
pub fn table_file(folder: &Path, k: f64) -> PathBuf {
    k_table_file(folder, &k.to_string(), "png")
}

fn options(settings: &DisplaySettings, source: &str, depth: BitDepth, force: bool) -> ExportOptions {
    ExportOptions {
        bit_depth: depth,
        force,
        metadata: settings_metadata(settings, source, depth),
        ..ExportOptions::default()
    }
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
