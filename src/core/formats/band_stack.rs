//! Spectral images stored as ordinary greyscale rasters, one per band: a multi-band TIFF (one
//! page per band, or one page with a sample per band) or a folder of PNG/TIFF band images
//! (`*_01.png … *_31.png`, as the CAVE multispectral dataset ships). Neither format records
//! wavelengths, so they come from the caller or from a `wavelengths.txt` sidecar.
//!
//! Integer samples are scaled to 0…1 by the type's maximum (255, 65535, 2³²−1), as image
//! formats mean them; float samples are used as they are.

use std::path::{Path, PathBuf};

use thiserror::Error;

use super::envi::BandsError;
use super::gdal_metadata::GdalMetadataError;
use super::npy::{parse_wavelengths, WavelengthsError};
use crate::core::fix::{Fix, OpenOption};
use crate::core::readable::OverMemoryLimit;
use crate::core::spectral::bins::{BinError, Bins};
use crate::core::spectral::image::{ImageError, Quantity, SpectralImage};

/// Why a TIFF or band folder could not be read.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum BandStackError {
    /// A file or folder could not be read (the cause is `source()`).
    #[error("{path}: {action}")]
    Io { path: PathBuf, action: &'static str, source: std::io::Error },
    /// A raster could not be decoded.
    #[error("{path}: {reason}")]
    Decode { path: PathBuf, reason: DecodeError },
    /// The rasters do not form one cube (sizes differ, not greyscale, …).
    #[error("{path}: {reason}")]
    Layout { path: PathBuf, reason: LayoutError },
    /// The wavelengths are missing or do not fit the bands.
    #[error("{path}: {reason}")]
    Wavelengths { path: PathBuf, reason: BandWavelengthError },
    /// The image would take more memory than allowed.
    #[error("{path}: {memory}")]
    TooLarge { path: PathBuf, memory: OverMemoryLimit },
    /// GDAL's metadata or no-data tag was refused.
    #[error("{path}: tag {tag}: {reason}")]
    GdalTag { path: PathBuf, tag: &'static str, reason: GdalMetadataError },
    /// The bands' centres and widths do not make bins with a visible one.
    #[error("{path}: {reason}")]
    Bands { path: PathBuf, reason: BandsError },
    /// The file ends before the strips or tiles its tags place in it.
    #[error("{path}: the file ends at byte {length}, but its strips or tiles run to byte {needed} (truncated)")]
    Truncated { path: PathBuf, length: u64, needed: u64 },
    /// A strip or tile of a streamed TIFF could not be decoded.
    #[error("{path}: strip or tile {chunk}: {reason}")]
    Chunk { path: PathBuf, chunk: usize, reason: DecodeError },
}

impl BandStackError {
    /// The option that cures this error, if one does.
    pub fn fix(&self) -> Option<Fix> {
        use BandWavelengthError::{Count, ImageCount, Missing};
        match self {
            BandStackError::TooLarge { .. } => Some(Fix::Open(OpenOption::MaxMemory)),
            BandStackError::Wavelengths { reason: Missing(_) | Count { .. } | ImageCount { .. }, .. } => {
                Some(Fix::Open(OpenOption::Wavelengths))
            }
            _ => None,
        }
    }
}

/// Why a raster could not be decoded, in its decoder's words; [`BandStackError::Decode`] adds
/// the file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DecodeError {
    /// The `tiff` crate refused the file.
    #[error(transparent)]
    Tiff(#[from] ::tiff::TiffError),
    /// The `image` crate refused a band PNG (or TIFF).
    #[error(transparent)]
    Image(#[from] image::ImageError),
    /// The `tiff` crate panicked decoding a page whole (0.11.3 does on planar tiles whose width
    /// is not a whole number of tiles); `spectone xyz` and `render` stream such a file.
    #[error("the tiff crate failed on page {page} ({message}); `spectone xyz` and `render` read it tile by tile")]
    Panicked { page: usize, message: String },
}

/// Why band rasters do not form one cube; [`BandStackError::Layout`] adds the file.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum LayoutError {
    /// A band image's file name holds no number to order it by.
    #[error("a band image's name must hold its band number (like name_01.png)")]
    Unnumbered,
    /// Two band images carry the same number.
    #[error("{} and {} have the same band number {number}", .first.display(), .second.display())]
    SameNumber { first: PathBuf, second: PathBuf, number: u64 },
    /// A folder without band images.
    #[error("no PNG or TIFF band images")]
    NoBandImages,
    /// A band image whose size differs from the first one's.
    #[error("it is {}×{}, but {} is {}×{}", .size.0, .size.1, .first.display(), .first_size.0, .first_size.1)]
    SizeDiffers { size: (usize, usize), first: PathBuf, first_size: (usize, usize) },
    /// A band TIFF with several samples or pages.
    #[error("{0} samples or pages; a band image must be greyscale")]
    NotOneBand(usize),
    /// A band PNG in colour or at another bit depth.
    #[error("a band image must be 8- or 16-bit greyscale, not {0:?}")]
    NotGrey(image::ColorType),
    /// A palette page: indices, not samples.
    #[error("page {0} is a palette image, not band samples")]
    Palette(usize),
    /// A page whose size differs from page 1's.
    #[error("page {page} is {}×{}, but page 1 is {}×{}", .size.0, .size.1, .first_size.0, .first_size.1)]
    PageSize { page: usize, size: (u32, u32), first_size: (usize, usize) },
    /// Several pages, one of which holds several samples.
    #[error("page {page} has {samples} samples per pixel; several pages must each hold one band")]
    SamplesPerPage { page: usize, samples: usize },
    /// Planar samples the decoder could not hold within the memory limit.
    #[error("page {0}: the planes do not fit the memory limit")]
    PlanesTooLarge(usize),
    /// A decoded strip or tile holds fewer samples than its size needs.
    #[error("strip or tile {chunk} holds {found} samples, {needed} expected")]
    ShortChunk { chunk: usize, found: usize, needed: usize },
    /// A region asked of a streamed image that does not lie in it.
    #[error("columns {cols:?} × rows {rows:?} do not lie in the {width}×{height} image")]
    RegionOutside { cols: std::ops::Range<usize>, rows: std::ops::Range<usize>, width: usize, height: usize },
    /// A TIFF of no pixels, or whose strips or tiles have none.
    #[error("{width}×{height} pixels in chunks of {chunk_width}×{chunk_height}: no pixels to read")]
    NoPixels { width: u32, height: u32, chunk_width: u32, chunk_height: u32 },
    /// The stacked samples do not fit the image's size.
    #[error(transparent)]
    Image(#[from] ImageError),
}

/// Why the wavelengths do not fit the bands; [`BandStackError::Wavelengths`] adds the file.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum BandWavelengthError {
    /// None given and no sidecar found (the sidecars tried, joined).
    #[error("the band wavelengths are needed: none were given and there is no {0}")]
    Missing(String),
    /// Not one wavelength per band.
    #[error("{given} wavelengths for {bands} bands")]
    Count { given: usize, bands: usize },
    /// Not one wavelength per band image of a folder.
    #[error("{given} wavelengths for {images} band images")]
    ImageCount { given: usize, images: usize },
    /// The centres do not strictly increase.
    #[error("wavelengths must strictly increase")]
    NotIncreasing,
    /// The centres do not make valid bins.
    #[error(transparent)]
    Bins(#[from] BinError),
    /// The sidecar's text was refused.
    #[error(transparent)]
    List(#[from] WavelengthListError),
}

/// Why a wavelength sidecar's text was refused.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum WavelengthListError {
    /// Only comments and blank lines.
    #[error("no wavelengths in the file")]
    Empty,
    /// A token that is not a finite number.
    #[error("`{0}` is not a wavelength in nm")]
    NotAWavelength(String),
    /// A single `start:stop:step` range that was refused.
    #[error(transparent)]
    Range(#[from] WavelengthsError),
}

/// Choices for reading band rasters.
#[derive(Debug, Clone, PartialEq)]
pub struct BandStackOptions {
    /// Band centres in nm; without them, a `wavelengths.txt` sidecar is read.
    pub wavelengths: Option<Vec<f64>>,
    /// Radiance (default) or reflectance.
    pub quantity: Quantity,
    /// Refuse images whose decoded size would exceed this many bytes.
    pub max_memory: u64,
}

/// One band's samples as 0…1 (integers) or as stored (floats), row-major.
pub type Plane = Vec<f32>;

/// Band planes of equal size into a band-interleaved [`SpectralImage`], with bins between the
/// midpoints of the band centres.
pub fn stack(
    path: &Path,
    (width, height): (usize, usize),
    planes: &[Plane],
    wavelengths: &[f64],
    quantity: Quantity,
) -> Result<SpectralImage, BandStackError> {
    let wavelengths_error = |reason| BandStackError::Wavelengths { path: path.to_path_buf(), reason };
    if wavelengths.len() != planes.len() {
        return Err(wavelengths_error(BandWavelengthError::Count { given: wavelengths.len(), bands: planes.len() }));
    }
    if wavelengths.windows(2).any(|w| w[1] <= w[0]) {
        return Err(wavelengths_error(BandWavelengthError::NotIncreasing));
    }
    let bins = Bins::from_centres(wavelengths, None).map_err(|e| wavelengths_error(e.into()))?;
    stack_bins(path, (width, height), planes, bins, quantity)
}

/// Band planes of equal size, one per bin of `bins`, into a band-interleaved [`SpectralImage`].
pub fn stack_bins(
    path: &Path,
    (width, height): (usize, usize),
    planes: &[Plane],
    bins: Bins,
    quantity: Quantity,
) -> Result<SpectralImage, BandStackError> {
    let bands = planes.len();
    let mut data = vec![0.0f32; width * height * bands];
    for (b, plane) in planes.iter().enumerate() {
        for (pixel, &v) in data.chunks_exact_mut(bands).zip(plane) {
            pixel[b] = v;
        }
    }
    SpectralImage::new(width, height, bins, quantity, data)
        .map_err(|e| BandStackError::Layout { path: path.to_path_buf(), reason: e.into() })
}

/// The wavelengths to use: `given`, else the first sidecar of `sidecars` that exists.
///
/// A sidecar holds numbers in nm separated by commas, spaces or new lines (`#` starts a
/// comment), or one `start:stop:step` range.
pub fn wavelengths_for(path: &Path, given: Option<&[f64]>, sidecars: &[PathBuf]) -> Result<Vec<f64>, BandStackError> {
    if let Some(given) = given {
        return Ok(given.to_vec());
    }
    let Some(sidecar) = sidecars.iter().find(|p| p.is_file()) else {
        let tried = sidecars.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ");
        return Err(BandStackError::Wavelengths {
            path: path.to_path_buf(),
            reason: BandWavelengthError::Missing(tried),
        });
    };
    let text = std::fs::read_to_string(sidecar).map_err(|source| BandStackError::Io {
        path: sidecar.clone(),
        action: "cannot read the wavelength list",
        source,
    })?;
    parse_wavelength_list(&text).map_err(|e| BandStackError::Wavelengths { path: sidecar.clone(), reason: e.into() })
}

/// Parses a sidecar's text (see [`wavelengths_for`]).
///
/// Example: "400\n410 # second\n420" → [400, 410, 420]; "400:420:10" → the same.
pub fn parse_wavelength_list(text: &str) -> Result<Vec<f64>, WavelengthListError> {
    let tokens: Vec<&str> = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .flat_map(|l| l.split(|c: char| c == ',' || c.is_whitespace()))
        .filter(|t| !t.is_empty())
        .collect();
    if let [range] = tokens[..] {
        if range.contains(':') {
            return Ok(parse_wavelengths(range)?);
        }
    }
    if tokens.is_empty() {
        return Err(WavelengthListError::Empty);
    }
    tokens
        .iter()
        .map(|t| {
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| WavelengthListError::NotAWavelength(t.to_string()))
        })
        .collect()
}

/// Refuses `width`×`height`×`bands` f32 samples (plus the XYZ image) beyond `limit` bytes.
pub fn check_memory(
    path: &Path,
    (width, height): (usize, usize),
    bands: usize,
    limit: u64,
) -> Result<(), BandStackError> {
    let pixels = (width as u64).saturating_mul(height as u64);
    // The planes and the stacked cube both exist while stacking.
    let needed = pixels.saturating_mul(bands as u64).saturating_mul(8).saturating_add(pixels.saturating_mul(12));
    OverMemoryLimit::check(needed, limit)
        .map_err(|memory| BandStackError::TooLarge { path: path.to_path_buf(), memory })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sidecar_lists() {
        assert_eq!(parse_wavelength_list("400\n410 # second\n420\n"), Ok(vec![400.0, 410.0, 420.0]));
        assert_eq!(parse_wavelength_list("400:420:10"), Ok(vec![400.0, 410.0, 420.0]));
        assert_eq!(parse_wavelength_list("400, 4x0"), Err(WavelengthListError::NotAWavelength("4x0".to_string())));
        assert_eq!(parse_wavelength_list("# none\n"), Err(WavelengthListError::Empty));
    }
}
