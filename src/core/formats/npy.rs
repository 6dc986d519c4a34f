//! NumPy `.npy` spectral cubes: shape H×W×B (C order), f32 or f64, values are spectral radiance
//! densities per nm; the band wavelengths come from the user (`--wavelengths`).
//!
//! Format: NumPy Enhancement Proposal NEP 1, "A simple file format for NumPy arrays", read with
//! the `npyz` crate.

use std::fs::File;
use std::io::BufReader;
use std::ops::Range;
use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::core::fix::{Fix, OpenOption};
use crate::core::readable::OverMemoryLimit;
use crate::core::spectral::bins::{BinError, Bins};
use crate::core::spectral::image::{ImageError, Quantity, SpectralImage};

/// Why a wavelength list (`start:stop:step` or `a,b,c`) was refused.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum WavelengthsError {
    /// An item is not a finite number.
    #[error("`{0}` is not a wavelength in nm")]
    NotANumber(String),
    /// A range whose stop is below its start or whose step is not positive.
    #[error("`{0}`: expected start:stop:step with stop ≥ start and step > 0")]
    BadRange(String),
    /// A range of more than [`MAX_LISTED_BANDS`] bands.
    #[error("`{0}` gives more than {MAX_LISTED_BANDS} bands")]
    TooMany(String),
    /// Two or more than three `:`-separated parts.
    #[error("`{0}`: expected start:stop:step or a comma-separated list")]
    Form(String),
}

/// The most bands a `start:stop:step` range may give.
pub const MAX_LISTED_BANDS: usize = 100_000;

/// Why a `.npy` cube could not be read.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum NpyError {
    /// The file could not be opened or is not a valid `.npy` file (the cause is `source()`).
    #[error("{path}: cannot read the .npy file")]
    Io { path: PathBuf, source: std::io::Error },
    /// The array is not H×W×B.
    #[error("{path}: expected a 3-dimensional H×W×B array, found shape {shape:?}")]
    Shape { path: PathBuf, shape: Vec<u64> },
    /// Not f32/f64, or Fortran order.
    #[error("{path}: unsupported array: {reason}")]
    Unsupported { path: PathBuf, reason: NpyUnsupported },
    /// The wavelength list does not fit the cube.
    #[error("{path}: {reason}")]
    Wavelengths { path: PathBuf, reason: NpyWavelengthError },
    /// The array cannot be an image (e.g. zero pixels).
    #[error("{path}: {reason}")]
    Invalid { path: PathBuf, reason: NpyInvalid },
    /// The declared size would need more memory than allowed.
    #[error("{path}: {memory}")]
    TooLarge { path: PathBuf, memory: OverMemoryLimit },
    /// The file ends before the samples its header declares (found before any row is read).
    #[error("{path}: the file ends at byte {length}, in row {row} of {rows}; the header declares {needed} bytes")]
    Truncated { path: PathBuf, length: u64, needed: u64, row: usize, rows: usize },
    /// Rows could not be read while streaming (the cause is `source()`).
    #[error("{path}: cannot read rows {first}–{last}")]
    Rows { path: PathBuf, first: usize, last: usize, source: std::io::Error },
}

impl NpyError {
    /// The option that cures this error, if one does.
    pub fn fix(&self) -> Option<Fix> {
        match self {
            NpyError::TooLarge { .. } => Some(Fix::Open(OpenOption::MaxMemory)),
            NpyError::Wavelengths { reason: NpyWavelengthError::Count { .. }, .. } => {
                Some(Fix::Open(OpenOption::Wavelengths))
            }
            _ => None,
        }
    }
}

/// An array layout spectone does not read; [`NpyError::Unsupported`] adds the file.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum NpyUnsupported {
    /// Samples of another width than f32 or f64.
    #[error("{0}-byte floats are not f32 or f64")]
    SampleWidth(u64),
    /// Column-major samples.
    #[error("Fortran-order arrays are not supported")]
    FortranOrder,
    /// Not a float dtype (its NumPy description, e.g. `<i4`).
    #[error("dtype {0} is not f32 or f64")]
    Dtype(String),
}

/// Why the wavelengths do not fit the cube; [`NpyError::Wavelengths`] adds the file.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum NpyWavelengthError {
    /// Another number of wavelengths than the cube has bands.
    #[error("the cube has {bands} bands but {given} wavelengths were given")]
    Count { bands: u64, given: usize },
    /// One band has no width to integrate over.
    #[error("only one band ({0} nm): a single band has no width to integrate over")]
    SingleBand(f64),
    /// Centres that do not increase.
    #[error("wavelengths must strictly increase")]
    NotIncreasing,
    /// The centres make no bins.
    #[error(transparent)]
    Bins(#[from] BinError),
}

/// Why the array cannot be an image; [`NpyError::Invalid`] adds the file.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum NpyInvalid {
    /// A shape whose sizes (or a row's bytes) do not fit the machine's integers.
    #[error("shape {0:?} is too large")]
    ShapeTooLarge(Vec<u64>),
    /// Zero rows or columns.
    #[error("image size {width}×{height} has no pixels")]
    NoPixels { width: usize, height: usize },
    /// The samples make no image of the declared size.
    #[error(transparent)]
    Image(#[from] ImageError),
    /// A region asked of a streamed cube lies (partly) outside it.
    #[error("region {cols:?} × {rows:?} is not inside the {width}×{height} image")]
    RegionOutside { cols: Range<usize>, rows: Range<usize>, width: usize, height: usize },
}

/// Reads an H×W×B cube; `wavelengths` are the B band centres in nm (bins between midpoints).
pub fn read_npy_cube(path: &Path, wavelengths: &[f64], max_memory: u64) -> Result<SpectralImage, NpyError> {
    let p = || path.to_path_buf();
    let (npy, header) = NpyHeader::read(path, wavelengths)?;
    OverMemoryLimit::check(header.whole_read_bytes(), max_memory)
        .map_err(|memory| NpyError::TooLarge { path: p(), memory })?;
    let data: Vec<f32> = match header.sample_bytes {
        4 => npy.into_vec::<f32>().map_err(|source| NpyError::Io { path: p(), source })?,
        8 => npy
            .into_vec::<f64>()
            .map_err(|source| NpyError::Io { path: p(), source })?
            .into_iter()
            .map(|v| v as f32)
            .collect(),
        width => return Err(NpyError::Unsupported { path: p(), reason: NpyUnsupported::SampleWidth(width) }),
    };
    let bins = header.bins(path, wavelengths)?;
    SpectralImage::new(header.width, header.height, bins, Quantity::Radiance, data)
        .map_err(|e| NpyError::Invalid { path: p(), reason: e.into() })
}

/// What a `.npy` header declares, checked against the wavelengths.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NpyHeader {
    pub(crate) height: usize,
    pub(crate) width: usize,
    pub(crate) bands: usize,
    /// Bytes per sample (4 or 8 for the floats spectone reads).
    pub(crate) sample_bytes: u64,
    pub(crate) big_endian: bool,
}

impl NpyHeader {
    /// Opens `path` and checks its header: H×W×B, C order, a float dtype, B = the wavelengths.
    pub(crate) fn read(
        path: &Path,
        wavelengths: &[f64],
    ) -> Result<(npyz::NpyFile<BufReader<File>>, NpyHeader), NpyError> {
        let p = || path.to_path_buf();
        let file = File::open(path).map_err(|source| NpyError::Io { path: p(), source })?;
        let npy = npyz::NpyFile::new(BufReader::new(file)).map_err(|source| NpyError::Io { path: p(), source })?;
        let shape = npy.shape().to_vec();
        let [h, w, b] = shape[..] else {
            return Err(NpyError::Shape { path: p(), shape });
        };
        if npy.order() != npyz::Order::C {
            return Err(NpyError::Unsupported { path: p(), reason: NpyUnsupported::FortranOrder });
        }
        if b as usize != wavelengths.len() {
            let reason = NpyWavelengthError::Count { bands: b, given: wavelengths.len() };
            return Err(NpyError::Wavelengths { path: p(), reason });
        }
        let (sample_bytes, big_endian) = match npy.dtype() {
            npyz::DType::Plain(t) if t.type_char() == npyz::TypeChar::Float => {
                (t.size_field(), t.endianness() == npyz::Endianness::Big)
            }
            other => return Err(NpyError::Unsupported { path: p(), reason: NpyUnsupported::Dtype(other.descr()) }),
        };
        let too_large = |_| NpyError::Invalid { path: p(), reason: NpyInvalid::ShapeTooLarge(shape.clone()) };
        let header = NpyHeader {
            height: usize::try_from(h).map_err(too_large)?,
            width: usize::try_from(w).map_err(too_large)?,
            bands: b as usize,
            sample_bytes,
            big_endian,
        };
        Ok((npy, header))
    }

    fn elements(&self) -> u64 {
        (self.height as u64).saturating_mul(self.width as u64).saturating_mul(self.bands as u64)
    }

    /// Bytes the whole read holds: the samples as stored and as f32.
    pub(crate) fn whole_read_bytes(&self) -> u64 {
        self.elements().saturating_mul(self.sample_bytes.max(4) + 4)
    }

    /// Bins between the midpoints of the band centres; one band, or centres that do not
    /// increase, are refused.
    pub(crate) fn bins(&self, path: &Path, wavelengths: &[f64]) -> Result<Bins, NpyError> {
        let p = || path.to_path_buf();
        if let [only] = wavelengths {
            return Err(NpyError::Wavelengths { path: p(), reason: NpyWavelengthError::SingleBand(*only) });
        }
        if wavelengths.windows(2).any(|w| w[1] <= w[0]) {
            return Err(NpyError::Wavelengths { path: p(), reason: NpyWavelengthError::NotIncreasing });
        }
        Bins::from_centres(wavelengths, None).map_err(|e| NpyError::Wavelengths { path: p(), reason: e.into() })
    }
}

/// Parses `--wavelengths`: `start:stop:step` (inclusive of stop when on the grid) or a comma list.
///
/// Example: `400:700:100` → [400, 500, 600, 700]; `450,550.5` → [450, 550.5].
pub fn parse_wavelengths(s: &str) -> Result<Vec<f64>, WavelengthsError> {
    let number = |t: &str| -> Result<f64, WavelengthsError> {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| WavelengthsError::NotANumber(t.to_string()))
    };
    let parts: Vec<&str> = s.split(':').collect();
    match parts[..] {
        [a, b, c] => {
            let (lo, hi, step) = (number(a)?, number(b)?, number(c)?);
            if !(step > 0.0 && hi >= lo) {
                return Err(WavelengthsError::BadRange(s.to_string()));
            }
            let n = ((hi - lo) / step + 1e-9).floor() as usize;
            if n > MAX_LISTED_BANDS {
                return Err(WavelengthsError::TooMany(s.to_string()));
            }
            Ok((0..=n).map(|i| lo + i as f64 * step).collect())
        }
        [_] => s.split(',').map(number).collect(),
        _ => Err(WavelengthsError::Form(s.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wavelength_lists() {
        assert_eq!(parse_wavelengths("400:700:100"), Ok(vec![400.0, 500.0, 600.0, 700.0]));
        assert_eq!(parse_wavelengths("450, 550.5"), Ok(vec![450.0, 550.5]));
        assert_eq!(
            parse_wavelengths("400:700:0").unwrap_err().to_string(),
            "`400:700:0`: expected start:stop:step with stop ≥ start and step > 0"
        );
        assert_eq!(parse_wavelengths("4x0").unwrap_err().to_string(), "`4x0` is not a wavelength in nm");
        assert_eq!(parse_wavelengths("400:1e9:0.001"), Err(WavelengthsError::TooMany("400:1e9:0.001".into())));
    }
}
