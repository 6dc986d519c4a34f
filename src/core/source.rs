//! What an input is before colour: the built-in scene, a spectral cube, or an image that is
//! already colour (XYZ). Opening a file decides which; later stages run only what it needs.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::bispectral::BispectralImage;
use super::exposure::Exposure;
use super::exr::{read_exr_with_progress, ExrContent, ExrError, ExrImage, ReadOptions};
use super::image::{SpectralImage, XyzImage};
use super::npy::{read_npy_cube, NpyError};
use super::scene::SeedScene;

/// Why an input could not be opened.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SourceError {
    /// No reader handles this file name.
    #[error("{0}: unsupported input format (expected a spectral .exr or a .npy cube)")]
    UnsupportedFormat(PathBuf),
    /// The file exists but could not be read or understood.
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
    /// An OpenEXR file could not be read.
    #[error(transparent)]
    Exr(#[from] ExrError),
    /// A NumPy cube could not be read.
    #[error(transparent)]
    Npy(#[from] NpyError),
}

/// How to open a file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OpenOptions {
    /// OpenEXR layer choice and memory limit.
    pub exr: ReadOptions,
    /// Band centres (nm) of a `.npy` cube, one per band.
    pub wavelengths: Option<Vec<f64>>,
}

/// An input image.
#[derive(Debug, Clone)]
pub enum Source {
    /// The seed page's analytic scene, integrated in closed form.
    Seed(SeedScene),
    /// A binned spectral cube (emissive or reflective).
    Spectral(SpectralImage),
    /// A reflectance image with fluorescent (off-diagonal) reradiation terms.
    Bispectral(BispectralImage),
    /// An image that is already CIE XYZ (from an RGB or XYZ file).
    Colour(XyzImage),
}

/// An opened file: its image, and what its header asks for when showing it.
#[derive(Debug, Clone)]
pub struct Opened {
    /// The image.
    pub source: Source,
    /// The file's `EV` attribute (0 when absent, and for `.npy` cubes).
    pub exposure: Exposure,
}

impl Opened {
    /// Opens `path` by its extension: `.exr` (spectral or colour) or `.npy` (H×W×B cube),
    /// reporting the decoded fraction (0…1) of an EXR to `on_progress`, which may return `Break`
    /// to cancel (the open then fails with [`ExrError::Cancelled`]).
    pub fn open(
        path: &Path,
        options: &OpenOptions,
        on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<Opened, SourceError> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("exr") => Self::from_exr(path, read_exr_with_progress(path, &options.exr, on_progress)?),
            Some("npy") => {
                let wavelengths = options.wavelengths.as_deref().ok_or_else(|| SourceError::Invalid {
                    path: path.to_path_buf(),
                    message: "a .npy cube needs its band wavelengths (--wavelengths 400:700:10 or a list)".into(),
                })?;
                let source = Source::Spectral(read_npy_cube(path, wavelengths, options.exr.max_memory)?);
                Ok(Opened { source, exposure: Exposure::NONE })
            }
            _ => Err(SourceError::UnsupportedFormat(path.to_path_buf())),
        }
    }
}

impl Opened {
    /// The image of a read EXR, with its `EV` attribute checked.
    pub fn from_exr(path: &Path, exr: ExrImage) -> Result<Opened, SourceError> {
        let exposure = match exr.info.ev {
            None => Exposure::NONE,
            Some(ev) => Exposure::new(ev).map_err(|e| SourceError::Invalid {
                path: path.to_path_buf(),
                message: format!("attribute `EV`: {e}"),
            })?,
        };
        Ok(Opened { source: exr.content.into(), exposure })
    }
}

impl From<ExrContent> for Source {
    /// What the colour stages need of a read EXR: S0 of an emissive file (S1–S3 are polarisation,
    /// not colour), the reflectance cube, the bispectral matrix, or the colour image.
    fn from(content: ExrContent) -> Source {
        match content {
            ExrContent::Emissive { s0, .. } => Source::Spectral(s0),
            ExrContent::Reflective(image) => Source::Spectral(image),
            ExrContent::Bispectral(image) => Source::Bispectral(image),
            ExrContent::Colour(xyz) => Source::Colour(xyz),
        }
    }
}

impl Source {
    /// Opens `path` by its extension with default options.
    pub fn open(path: &Path) -> Result<Source, SourceError> {
        Self::open_with(path, &OpenOptions::default())
    }

    /// The image of [`Opened::open`], without progress; for callers that want the physical
    /// values only (the file's `EV` is dropped: `spectone xyz`, `accuracy`, tests).
    pub fn open_with(path: &Path, options: &OpenOptions) -> Result<Source, SourceError> {
        Ok(Opened::open(path, options, &mut |_| ControlFlow::Continue(()))?.source)
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (usize, usize) {
        match self {
            Source::Seed(s) => (s.width, s.height),
            Source::Spectral(s) => (s.width(), s.height()),
            Source::Bispectral(b) => (b.diagonal().width(), b.diagonal().height()),
            Source::Colour(c) => (c.width(), c.height()),
        }
    }
}
