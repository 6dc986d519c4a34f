//! ENVI Standard images: a text header (`.hdr`, [`header`]) beside a raw data file (`.img`,
//! `.raw`, `.bin`, `.dat`, …), as NASA's EMIT and AVIRIS, Specim cameras, SPy and the EnMAP-Box
//! write them. [`read::read_envi`] maps the data file into memory and reads it once into a
//! [`SpectralImage`]; [`write::write_envi`] writes one.
//!
//! Source: "ENVI Header Files" and "ENVI Raster Data Formats", ENVI documentation
//! (L3Harris Geospatial / NV5).

pub mod band_plan;
pub mod header;
pub mod read;
pub mod units;
pub mod write;

use std::path::{Path, PathBuf};

use thiserror::Error;

pub use header::EnviHeader;
pub use read::{read_envi, EnviImage, EnviOptions, EnviReport};
pub use write::write_envi;

use super::registry::{companions, is_envi_header, ENVI_DATA, ENVI_HEADER};
use crate::core::fix::{Fix, OpenOption};
use crate::core::readable::{OverMemoryLimit, Readable};
use crate::core::spectral::bins::BinError;
use crate::core::spectral::image::{ImageError, SpectralImage};
use crate::core::spectral::units::CMF_RANGE_NM;

/// Why an ENVI image could not be read or written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum EnviError {
    /// A file could not be opened, read or written (the cause is `source()`).
    #[error("{path}: {action}")]
    Io { path: PathBuf, action: &'static str, source: std::io::Error },
    /// The header does not start with `ENVI`.
    #[error("{path}: not an ENVI header (the first line is `{found}`, expected `ENVI`)")]
    NotEnvi { path: PathBuf, found: String },
    /// A header line is not `key = value`, or a brace is not closed.
    #[error("{path}: line {line}: {reason}")]
    Syntax { path: PathBuf, line: usize, reason: SyntaxError },
    /// A field is required and absent.
    #[error("{path}: field `{field}` is missing")]
    Missing { path: PathBuf, field: String },
    /// A field's value is not allowed.
    #[error("{path}: field `{field}`: {reason}")]
    Field { path: PathBuf, field: String, reason: ValueError },
    /// No header beside a data file.
    #[error("{path}: no ENVI header beside it (looked for {tried})")]
    NoHeader { path: PathBuf, tried: String },
    /// No data file beside a header.
    #[error("{path}: no data file beside it (looked for {tried})")]
    NoData { path: PathBuf, tried: String },
    /// The data file's size differs from the header's samples × lines × bands × sample size.
    #[error(
        "{data}: the data file has {found} bytes, but its header {header} describes {expected} bytes \
         ({detail})"
    )]
    Size { data: PathBuf, header: PathBuf, found: u64, expected: String, detail: String },
    /// The image would take more memory than allowed.
    #[error("{path}: {memory}")]
    TooLarge { path: PathBuf, memory: OverMemoryLimit },
    /// `data units` are not a radiance unit spectone knows, and no scale was given.
    #[error(
        "{path}: field `data units`: `{units}` is not a radiance unit spectone can convert to \
         W·m⁻²·sr⁻¹·nm⁻¹ (give the factor to it)"
    )]
    UnknownUnits { path: PathBuf, units: String },
    /// The bands could not become an image (no wavelengths, no band in the visible range, …).
    #[error("{path}: {reason}")]
    Bands { path: PathBuf, reason: BandsError },
    /// An output file exists and overwriting was not allowed.
    #[error("{0} already exists")]
    Exists(PathBuf),
}

/// Why a header line could not be read; [`EnviError::Syntax`] adds the file and the line.
#[derive(Debug, Error, PartialEq, Eq)]
#[non_exhaustive]
pub enum SyntaxError {
    /// A line without `=` (its first 40 characters).
    #[error("`{0}` is not `key = value`")]
    NotKeyValue(String),
    /// The `{` of this key's list is never closed.
    #[error("the `{{` of `{0}` is never closed")]
    Unclosed(String),
    /// Text after the `}` that closes this key's list.
    #[error("text after the `}}` of `{0}`")]
    AfterBrace(String),
}

/// Why one header value was refused; [`EnviError::Field`] adds the file and the field.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum ValueError {
    /// Data type 6 or 9.
    #[error("`{0}` is a complex type, which has no colour; only real types are read")]
    ComplexType(String),
    /// A data type code ENVI does not define.
    #[error("`{0}` is not an ENVI data type (1, 2, 3, 4, 5, 12, 13, 14 or 15)")]
    UnknownDataType(String),
    /// A `wavelength units` word that is not a length or wavenumber.
    #[error(
        "`{0}` is not a wavelength unit (nanometers, micrometers, millimeters, centimeters, meters or wavenumber)"
    )]
    UnknownWavelengthUnit(String),
    /// Not a number.
    #[error("`{0}` is not a number")]
    NotANumber(String),
    /// A number that is NaN or infinite.
    #[error("`{0}` is not finite")]
    NotFinite(String),
    /// Not a whole number above 0.
    #[error("`{0}` is not a positive whole number")]
    NotPositiveWhole(String),
    /// Not a count of bytes.
    #[error("`{0}` is not a byte count")]
    NotByteCount(String),
    /// An `interleave` other than the three ENVI defines.
    #[error("`{0}` is not bsq, bil or bip")]
    UnknownInterleave(String),
    /// A `byte order` other than 0 or 1.
    #[error("`{0}` is not 0 (little-endian) or 1 (big-endian)")]
    UnknownByteOrder(String),
    /// A scale factor of 0 or one that is not finite: values are divided by it.
    #[error("{} cannot scale values", Readable(*.0))]
    CannotScale(f64),
    /// One item of a list (`number` counts from 1).
    #[error("value {number}: {reason}")]
    Item { number: usize, reason: Box<ValueError> },
    /// A per-band list whose length is not the band count.
    #[error("{found} values for {bands} bands")]
    Count { found: usize, bands: usize },
    /// Band centres that do not increase (`band` counts from 1).
    #[error("values must increase, but band {band} is {} after {}", Readable(*.value), Readable(*.previous))]
    NotIncreasing { band: usize, value: f64, previous: f64 },
    /// A band width of 0 or less (`band` counts from 1).
    #[error("band {band} has width {}, not positive", Readable(*.width))]
    NotPositiveWidth { band: usize, width: f64 },
    /// `default bands` that are not band numbers.
    #[error("`{text}` is not band numbers 1–{bands}")]
    NotBandNumbers { text: String, bands: usize },
    /// `default bands` with neither one nor three numbers.
    #[error("{0} band numbers (expected 1 or 3)")]
    BandNumberCount(usize),
}

/// Why the header's bands could not become the image's bins; [`EnviError::Bands`] adds the file.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum BandsError {
    /// `--wavelengths` (or the caller's list) does not have one centre per band.
    #[error("{given} wavelengths were given for {bands} bands")]
    GivenCount { given: usize, bands: usize },
    /// The given centres do not strictly increase.
    #[error("the given wavelengths must strictly increase")]
    GivenNotIncreasing,
    /// Neither the header nor the caller gave band centres.
    #[error("field `wavelength` is missing: the band centres are needed")]
    NoWavelengths,
    /// Band centres that do not strictly increase (`band` counts from 1).
    #[error("band centres must increase, but band {band} is {} after {}", Readable(*.value), Readable(*.previous))]
    NotIncreasing { band: usize, value: f64, previous: f64 },
    /// Not one width per band.
    #[error("{widths} band widths for {bands} bands")]
    WidthCount { widths: usize, bands: usize },
    /// The centres and widths do not make valid bins.
    #[error(transparent)]
    Bins(#[from] BinError),
    /// Every band lies outside the visible range, `lo`–`hi` nm.
    #[error(
        "no band lies in {}–{} nm, where colour is defined (the bands span {lo:.1}–{hi:.1} nm)",
        CMF_RANGE_NM.0, CMF_RANGE_NM.1
    )]
    NoneVisible { lo: f64, hi: f64 },
    /// The decoded bands do not fit the image's size.
    #[error(transparent)]
    Image(#[from] ImageError),
}

impl EnviError {
    /// The option that cures this error, if one does.
    pub fn fix(&self) -> Option<Fix> {
        match self {
            EnviError::TooLarge { .. } => Some(Fix::Open(OpenOption::MaxMemory)),
            EnviError::UnknownUnits { .. } => Some(Fix::Open(OpenOption::UnitsScale)),
            EnviError::Exists(_) => Some(Fix::Overwrite),
            _ => None,
        }
    }
}

/// A header and its data file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EnviPair {
    /// The `.hdr` file.
    pub header: PathBuf,
    /// The raw data.
    pub data: PathBuf,
}

impl EnviPair {
    /// Finds the pair from either file: `x.hdr` pairs with `x` or `x.img` (and the other
    /// [`ENVI_DATA`]); `x.img.hdr` with `x.img`; a data file `x.img` with `x.img.hdr` or
    /// `x.hdr` (`formats::registry::companions`).
    pub fn find(path: &Path) -> Result<Self, EnviError> {
        let tried = |c: &[PathBuf]| c.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ");
        if is_envi_header(path) {
            let stem = path.with_extension("");
            let mut candidates = vec![stem.clone()];
            for ext in ENVI_DATA {
                candidates.extend([stem.with_extension(ext), stem.with_extension(ext.to_uppercase())]);
            }
            let data = candidates.iter().find(|p| p.is_file()).cloned();
            let data = data.ok_or_else(|| EnviError::NoData { path: path.to_path_buf(), tried: tried(&candidates) })?;
            return Ok(Self { header: path.to_path_buf(), data });
        }
        let candidates = companions(path, ENVI_HEADER);
        let header = candidates.iter().find(|p| p.is_file()).cloned();
        let header =
            header.ok_or_else(|| EnviError::NoHeader { path: path.to_path_buf(), tried: tried(&candidates) })?;
        Ok(Self { header, data: path.to_path_buf() })
    }
}

impl From<EnviImage> for SpectralImage {
    fn from(envi: EnviImage) -> SpectralImage {
        envi.image
    }
}
