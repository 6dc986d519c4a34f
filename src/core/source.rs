//! What an input is before colour: the built-in scene, a spectral cube, or an image that is
//! already colour (XYZ). Opening a file decides which; later stages run only what it needs.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::colour::exposure::{Exposure, ExposureError};
use super::fix::{Fix, OpenOption};
use super::formats::band_folder::read_band_folder;
use super::formats::band_stack::{BandStackError, BandStackOptions};
use super::formats::enmap::{open_enmap_stream, read_enmap, EnmapError};
use super::formats::envi::{read_envi, EnviError, EnviOptions};
use super::formats::exr::{open_exr_stream, read_exr_with_progress, ExrContent, ExrError, ExrImage, ReadOptions};
use super::formats::hdf::stream::open_hdf_stream;
use super::formats::hdf::{read_hdf, HdfError, HdfOptions};
use super::formats::memory_limit::default_max_memory;
use super::formats::multiband_tiff::read_multiband_tiff;
use super::formats::npy::{read_npy_cube, NpyError};
use super::formats::npy_stream::open_npy_stream;
use super::formats::registry::{self, enmap_product, format_of, Reader};
use super::formats::tiff_stream::{open_tiff_stream, TiffStream};
use super::readable::OverMemoryLimit;
use super::spectral::bispectral::BispectralImage;
use super::spectral::image::{ColourImage, Quantity, SpectralImage};
use super::spectral::scene::SeedScene;
use super::streamed::{StreamError, StreamedCube};

/// Why an input could not be opened.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SourceError {
    /// No reader handles this file name.
    #[error("{}: unsupported input format (expected a {})", .0.display(), registry::list())]
    UnsupportedFormat(PathBuf),
    /// The file's `EV` attribute is not a usable exposure.
    #[error("{path}: attribute `EV`: {source}")]
    Exposure { path: PathBuf, source: ExposureError },
    /// A `.npy` cube was opened without the wavelengths of its bands.
    #[error("{0}: a .npy cube needs its band wavelengths")]
    MissingWavelengths(PathBuf),
    /// An OpenEXR file could not be read.
    #[error(transparent)]
    Exr(#[from] ExrError),
    /// A NumPy cube could not be read.
    #[error(transparent)]
    Npy(#[from] NpyError),
    /// An ENVI image could not be read.
    #[error(transparent)]
    Envi(#[from] EnviError),
    /// A multi-band TIFF or a folder of band images could not be read.
    #[error(transparent)]
    BandStack(#[from] BandStackError),
    /// An EnMAP product could not be read.
    #[error(transparent)]
    Enmap(#[from] EnmapError),
    /// An HDF5 product (EMIT, AVIRIS-3/5, PRISMA) could not be read.
    #[error(transparent)]
    Hdf(#[from] HdfError),
    /// A cube left in its file could not be read, or cannot do what was asked.
    #[error(transparent)]
    Stream(#[from] StreamError),
}

impl SourceError {
    /// The option that cures this error, if one does.
    pub fn fix(&self) -> Option<Fix> {
        match self {
            SourceError::MissingWavelengths(_) => Some(Fix::Open(OpenOption::Wavelengths)),
            SourceError::Exr(e) => e.fix(),
            SourceError::Npy(e) => e.fix(),
            SourceError::Envi(e) => e.fix(),
            SourceError::BandStack(e) => e.fix(),
            SourceError::Enmap(e) => e.fix(),
            SourceError::Hdf(e) => e.fix(),
            SourceError::Stream(e) => e.fix(),
            SourceError::UnsupportedFormat(_) | SourceError::Exposure { .. } => None,
        }
    }
}

/// Whether opening a spectral file reads its whole cube into memory, or leaves it in the file
/// (OpenEXR spectral layers whose channels share one part, `.npy` cubes, HDF5 products and
/// one-page GeoTIFFs with GDAL's band metadata and EnMAP images; other files and colour images are always read
/// whole).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CubeHolding {
    /// Read the whole cube (what `convert`, `accuracy` and `spectrum` need); refused when it
    /// needs more than `max_memory`.
    #[default]
    Whole,
    /// Read the whole cube when it fits `max_memory`, else leave it in the file (the viewer).
    WholeIfItFits,
    /// Leave the cube in the file whenever the format allows (`xyz`, `render`); refused when
    /// the XYZ image and the blocks in flight need more than `max_memory`.
    Streamed,
}

/// How to open a file.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenOptions {
    /// Refuse a file of any format whose decoded size (or, left in the file, whose XYZ image and
    /// blocks in flight) would exceed this many bytes; default: half the physical memory.
    pub max_memory: u64,
    /// Which spectral layer (channel prefix, or part name) of an OpenEXR file with several.
    pub layer: Option<String>,
    /// Band centres (nm) of a `.npy` cube, TIFF or band folder (and of an ENVI image, overriding
    /// its header), one per band.
    pub wavelengths: Option<Vec<f64>>,
    /// Radiance or reflectance for ENVI, TIFF and band folders, overriding what the file says.
    pub quantity: Option<Quantity>,
    /// Factor from an ENVI image's values to W·m⁻²·sr⁻¹·nm⁻¹, overriding its `data units`.
    pub units_scale: Option<f64>,
    /// Whether the cube is read whole or left in its file.
    pub holding: CubeHolding,
    /// Show an EMIT product on its orthorectified grid (through its GLT) instead of the sensor's.
    pub ortho: bool,
}

impl Default for OpenOptions {
    fn default() -> Self {
        Self {
            max_memory: default_max_memory(),
            layer: None,
            wavelengths: None,
            quantity: None,
            units_scale: None,
            holding: CubeHolding::default(),
            ortho: false,
        }
    }
}

impl OpenOptions {
    /// The OpenEXR reader's share of these options.
    pub fn exr(&self) -> ReadOptions {
        ReadOptions { layer: self.layer.clone(), max_memory: self.max_memory }
    }

    /// The ENVI reader's share of these options.
    pub fn envi(&self) -> EnviOptions {
        EnviOptions {
            max_memory: self.max_memory,
            quantity: self.quantity,
            units_scale: self.units_scale,
            wavelengths: self.wavelengths.clone(),
        }
    }

    /// The HDF5 products' reader's share of these options.
    pub fn hdf(&self) -> HdfOptions {
        HdfOptions { max_memory: self.max_memory, ortho: self.ortho }
    }

    /// The TIFF and band-folder readers' share of these options.
    pub fn band_stack(&self) -> BandStackOptions {
        BandStackOptions {
            wavelengths: self.wavelengths.clone(),
            quantity: self.quantity.unwrap_or(Quantity::Radiance),
            max_memory: self.max_memory,
        }
    }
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
    /// An image that is already CIE XYZ (from an RGB, XYZ, luminance or luminance/chroma file).
    Colour(ColourImage),
    /// A spectral (or bispectral) cube left in its file: integrated while it is read, its
    /// spectra read on demand.
    Streamed(StreamedCube),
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
    /// Opens `path` by the reader its format's entry in [`registry::FORMATS`] names: `.exr`
    /// (spectral or colour), `.npy` (H×W×B cube), an ENVI header or data file, a multi-band
    /// `.tif`, or a folder of band images, reporting the decoded fraction (0…1) of an EXR to
    /// `on_progress`, which may return `Break` to cancel (the open then fails with
    /// [`ExrError::Cancelled`]).
    pub fn open(
        path: &Path,
        options: &OpenOptions,
        on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<Opened, SourceError> {
        let format = format_of(path).ok_or_else(|| SourceError::UnsupportedFormat(path.to_path_buf()))?;
        let spectral = |image| Ok(Opened { source: Source::Spectral(image), exposure: Exposure::NONE });
        match format.reader {
            Reader::Exr => Self::open_exr(path, options, on_progress),
            Reader::Npy => Self::open_npy(path, options),
            Reader::Envi => spectral(read_envi(path, &options.envi())?.image),
            Reader::MultibandTiff => Self::open_tiff(path, options),
            Reader::Enmap => Self::open_enmap(path, options),
            Reader::Hdf => Self::open_hdf(path, options),
            Reader::BandFolder => spectral(read_band_folder(path, &options.band_stack())?.image),
        }
    }
}

impl Opened {
    /// An OpenEXR file: read whole, or left in the file as [`OpenOptions::holding`] asks (a
    /// colour image, or spectral channels spread over several parts, are always read whole).
    fn open_exr(
        path: &Path,
        options: &OpenOptions,
        on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<Opened, SourceError> {
        let read_whole = |on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>| {
            Self::from_exr(path, read_exr_with_progress(path, &options.exr(), on_progress)?)
        };
        if options.holding == CubeHolding::Whole {
            return read_whole(on_progress);
        }
        let Some(stream) = open_exr_stream(path, &options.exr())? else { return read_whole(on_progress) };
        let limit = options.max_memory;
        if options.holding == CubeHolding::WholeIfItFits && stream.whole_read_bytes() <= limit {
            return read_whole(on_progress);
        }
        OverMemoryLimit::check(stream.streaming_bytes(), limit)
            .map_err(|memory| ExrError::TooLarge { path: path.to_path_buf(), memory })?;
        let exposure = file_exposure(path, stream.info().ev)?;
        Ok(Opened { source: Source::Streamed(StreamedCube::exr(stream, limit)), exposure })
    }

    /// The image of a read EXR, with its `EV` attribute checked.
    pub fn from_exr(path: &Path, exr: ExrImage) -> Result<Opened, SourceError> {
        let exposure = file_exposure(path, exr.info.ev)?;
        Ok(Opened { source: exr.content.into(), exposure })
    }

    /// A `.npy` cube: read whole, or left in the file as [`OpenOptions::holding`] asks.
    fn open_npy(path: &Path, options: &OpenOptions) -> Result<Opened, SourceError> {
        let wavelengths =
            options.wavelengths.as_deref().ok_or_else(|| SourceError::MissingWavelengths(path.to_path_buf()))?;
        let limit = options.max_memory;
        let source = match options.holding {
            CubeHolding::Whole => Source::Spectral(read_npy_cube(path, wavelengths, limit)?),
            holding => {
                let stream = open_npy_stream(path, wavelengths)?;
                let (whole, streaming) = (stream.whole_read_bytes(), stream.streaming_bytes());
                if holding == CubeHolding::WholeIfItFits && whole <= limit {
                    Source::Spectral(read_npy_cube(path, wavelengths, limit)?)
                } else {
                    OverMemoryLimit::check(streaming, limit)
                        .map_err(|memory| NpyError::TooLarge { path: path.to_path_buf(), memory })?;
                    Source::Streamed(StreamedCube::npy(stream, limit))
                }
            }
        };
        Ok(Opened { source, exposure: Exposure::NONE })
    }

    /// A multi-band TIFF: read whole, or (a one-page GeoTIFF with GDAL's band metadata) left in
    /// the file as [`OpenOptions::holding`] asks.
    fn open_tiff(path: &Path, options: &OpenOptions) -> Result<Opened, SourceError> {
        let whole = || -> Result<Source, SourceError> {
            Ok(Source::Spectral(read_multiband_tiff(path, &options.band_stack())?.image))
        };
        let limit = options.max_memory;
        let source = match options.holding {
            CubeHolding::Whole => whole()?,
            holding => match open_tiff_stream(path, &options.band_stack())? {
                None => whole()?,
                Some(stream) if holding == CubeHolding::WholeIfItFits && stream.whole_read_bytes() <= limit => whole()?,
                Some(stream) => Self::streamed_tiff(path, stream, limit)?,
            },
        };
        Ok(Opened { source, exposure: Exposure::NONE })
    }

    /// An EnMAP image: read whole, or (one page) left in the file as [`OpenOptions::holding`] asks.
    fn open_enmap(path: &Path, options: &OpenOptions) -> Result<Opened, SourceError> {
        let product = enmap_product(path).ok_or_else(|| SourceError::UnsupportedFormat(path.to_path_buf()))?;
        let limit = options.max_memory;
        let whole =
            || -> Result<Source, SourceError> { Ok(Source::Spectral(read_enmap(path, &product, limit)?.image)) };
        let source = match options.holding {
            CubeHolding::Whole => whole()?,
            holding => match open_enmap_stream(path, &product, limit)? {
                None => whole()?,
                Some(stream) if holding == CubeHolding::WholeIfItFits && stream.whole_read_bytes() <= limit => whole()?,
                Some(stream) => Self::streamed_tiff(path, stream, limit)?,
            },
        };
        Ok(Opened { source, exposure: Exposure::NONE })
    }

    /// A TIFF left in its file, refused when what streaming holds exceeds `limit`.
    fn streamed_tiff(path: &Path, stream: TiffStream, limit: u64) -> Result<Source, SourceError> {
        OverMemoryLimit::check(stream.streaming_bytes(), limit)
            .map_err(|memory| BandStackError::TooLarge { path: path.to_path_buf(), memory })?;
        Ok(Source::Streamed(StreamedCube::tiff(stream, limit)))
    }

    /// An HDF5 product: read whole, or left in the file as [`OpenOptions::holding`] asks.
    fn open_hdf(path: &Path, options: &OpenOptions) -> Result<Opened, SourceError> {
        let whole = || -> Result<Source, SourceError> { Ok(Source::Spectral(read_hdf(path, &options.hdf())?.image)) };
        let limit = options.max_memory;
        let source = match options.holding {
            CubeHolding::Whole => whole()?,
            holding => {
                let stream = open_hdf_stream(path, &options.hdf())?;
                if holding == CubeHolding::WholeIfItFits && stream.whole_read_bytes() <= limit {
                    whole()?
                } else {
                    OverMemoryLimit::check(stream.streaming_bytes(), limit)
                        .map_err(|memory| HdfError::TooLarge { path: path.to_path_buf(), memory })?;
                    Source::Streamed(StreamedCube::hdf(stream, limit))
                }
            }
        };
        Ok(Opened { source, exposure: Exposure::NONE })
    }
}

/// A file's `EV` attribute as an exposure (0 EV without one).
fn file_exposure(path: &Path, ev: Option<f64>) -> Result<Exposure, SourceError> {
    match ev {
        None => Ok(Exposure::NONE),
        Some(ev) => Exposure::new(ev).map_err(|source| SourceError::Exposure { path: path.to_path_buf(), source }),
    }
}

impl From<ExrContent> for Source {
    /// What the colour stages need of a read EXR: S0 of an emissive file (S1–S3 are polarisation,
    /// not colour: they ride along with S0 for the polarisation views), the reflectance cube, the
    /// bispectral matrix, or the colour image.
    fn from(content: ExrContent) -> Source {
        match content {
            ExrContent::Emissive { s0, stokes } => Source::Spectral(s0.with_stokes(stokes)),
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

    /// The stored spectral cube (a bispectral image's reflective diagonal), if there is one in
    /// memory (a streamed cube stays in its file).
    pub fn cube(&self) -> Option<&SpectralImage> {
        match self {
            Source::Spectral(image) => Some(image),
            Source::Bispectral(image) => Some(image.diagonal()),
            Source::Seed(_) | Source::Colour(_) | Source::Streamed(_) => None,
        }
    }

    /// Where a pixel's spectrum comes from, for the inspector: the cube in memory, or the file
    /// (read on demand); `None` without stored bands (the seed scene, a colour image).
    pub fn spectra_origin(&self) -> Option<&'static str> {
        match self {
            Source::Spectral(_) | Source::Bispectral(_) => Some("spectra from the cube in memory"),
            Source::Streamed(_) => Some("spectra read from the file on demand (the cube is not held in memory)"),
            Source::Seed(_) | Source::Colour(_) => None,
        }
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (usize, usize) {
        match self {
            Source::Seed(s) => (s.width(), s.height()),
            Source::Spectral(s) => (s.width(), s.height()),
            Source::Bispectral(b) => (b.diagonal().width(), b.diagonal().height()),
            Source::Colour(c) => (c.xyz.width(), c.xyz.height()),
            Source::Streamed(s) => s.size(),
        }
    }
}
