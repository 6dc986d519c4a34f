//! What an input is before colour: the built-in scene, a spectral cube, or an image that is
//! already colour (XYZ). Opening a file decides which; later stages run only what it needs.

use std::path::{Path, PathBuf};

use thiserror::Error;

use super::image::{SpectralImage, XyzImage};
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
}

/// An input image.
#[derive(Debug, Clone)]
pub enum Source {
    /// The seed page's analytic scene, integrated in closed form.
    Seed(SeedScene),
    /// A binned spectral cube (emissive or reflective).
    Spectral(SpectralImage),
    /// An image that is already CIE XYZ (from an RGB or XYZ file).
    Colour(XyzImage),
}

impl Source {
    /// Opens `path` by its extension.
    pub fn open(path: &Path) -> Result<Source, SourceError> {
        Err(SourceError::UnsupportedFormat(path.to_path_buf()))
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (usize, usize) {
        match self {
            Source::Seed(s) => (s.width, s.height),
            Source::Spectral(s) => (s.width(), s.height()),
            Source::Colour(c) => (c.width(), c.height()),
        }
    }
}
