//! Export from the viewer: the displayed image at full resolution as PNG (8 or 16 bit, settings
//! in text chunks like `spectone render`), and the k-table of the current image (one PNG per seed
//! k). Both run on a thread, write through `core::export` (atomic, never a partial file) and
//! overwrite only after the user confirmed.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver};
use std::sync::Arc;
use std::time::Duration;

use super::controls::SEED_KS;
use crate::cli::render::settings_metadata;
use crate::core::display::DisplaySettings;
use crate::core::export::{export_image, BitDepth, ExportOptions};
use crate::core::image::XyzImage;
use crate::core::pipeline::{render_timed, XyzStage};
use crate::core::tonemap::ToneK;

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
    pub fn run(&self, force: bool) -> Result<String, String> {
        match self {
            ExportJob::Png { path, xyz, settings, source, depth } => {
                let (image, _, _) = render_timed(&xyz.xyz, settings);
                let size =
                    export_image(&image, path, &options(settings, source, *depth, force)).map_err(|e| e.to_string())?;
                Ok(format!("wrote {} ({} bytes, k = {})", path.display(), size, settings.k))
            }
            ExportJob::Table { folder, xyz, settings, source, depth } => {
                std::fs::create_dir_all(folder)
                    .map_err(|e| format!("cannot create output folder {}: {e}", folder.display()))?;
                for k in SEED_KS {
                    let settings = DisplaySettings { k: ToneK::new(k).map_err(|e| e.to_string())?, ..*settings };
                    let (image, _, _) = render_timed(xyz, &settings);
                    export_image(&image, &table_file(folder, k), &options(&settings, source, *depth, force))
                        .map_err(|e| e.to_string())?;
                }
                Ok(format!("wrote {} k-table PNGs to {}", SEED_KS.len(), folder.display()))
            }
        }
    }
}

/// `folder/k_<k>.png`, k written as the CLI's table does (`k_0.005.png`).
pub fn table_file(folder: &Path, k: f64) -> PathBuf {
    folder.join(format!("k_{k}.png"))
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
    result: Receiver<Result<String, String>>,
}

impl RunningExport {
    /// Starts `job` on its own thread.
    pub fn start(job: ExportJob, force: bool) -> Result<Self, String> {
        let (tx, rx) = mpsc::channel();
        std::thread::Builder::new()
            .name("spectone-export".into())
            .spawn(move || {
                // The UI may have closed; then nobody reads the result.
                let _ = tx.send(job.run(force));
            })
            .map_err(|e| format!("cannot start the export: {e}"))?;
        Ok(Self { result: rx })
    }

    /// The result, once finished.
    pub fn poll(&self) -> Option<Result<String, String>> {
        self.result.try_recv().ok()
    }

    /// Waits up to `timeout` for the result (tests).
    pub fn wait(&self, timeout: Duration) -> Option<Result<String, String>> {
        self.result.recv_timeout(timeout).ok()
    }
}
