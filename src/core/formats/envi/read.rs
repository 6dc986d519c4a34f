//! Reading an ENVI image into a [`SpectralImage`]: header checked against the data file's size
//! before anything is allocated, the data memory-mapped and read once, row by row in parallel,
//! into band-interleaved densities of the visible bands.

use std::fs::File;
use std::path::Path;

use rayon::prelude::*;

use super::band_plan::{is_no_data, plan_bands, BandPlan};
use super::header::{ByteOrder, DataType, EnviHeader, Interleave};
use super::units::{RadianceUnits, WavelengthUnit};
use super::{BandsError, EnviError, EnviPair};
use crate::core::formats::memory_limit::default_max_memory;
use crate::core::readable::OverMemoryLimit;
use crate::core::spectral::bins::Bin;
use crate::core::spectral::image::{Quantity, SpectralImage};

/// Headers larger than this are refused before being read (real ones are a few KiB; a band-name
/// list for 10 000 bands is under 1 MiB).
const MAX_HEADER_BYTES: u64 = 64 << 20;

/// Choices for reading an ENVI image.
#[derive(Debug, Clone, PartialEq)]
pub struct EnviOptions {
    /// Refuse images whose decoded size would exceed this many bytes.
    pub max_memory: u64,
    /// Radiance or reflectance, overriding what the header says.
    pub quantity: Option<Quantity>,
    /// Factor from the data's values (after gain and offset) to W·m⁻²·sr⁻¹·nm⁻¹, overriding
    /// `data units`.
    pub units_scale: Option<f64>,
    /// Band centres in nm, overriding (or standing in for) the header's `wavelength`.
    pub wavelengths: Option<Vec<f64>>,
}

impl Default for EnviOptions {
    fn default() -> Self {
        Self { max_memory: default_max_memory(), quantity: None, units_scale: None, wavelengths: None }
    }
}

/// What reading found beyond the image itself.
#[derive(Debug, Clone, PartialEq)]
pub struct EnviReport {
    /// Pixels with a band equal to `data ignore value`: NaN in the image, never integrated.
    pub ignored_pixels: usize,
    /// Bins (nm) of the bands wholly outside [`CMF_RANGE_NM`](crate::core::spectral::units::CMF_RANGE_NM), which carry no colour and were not read.
    pub invisible_bands: Vec<Bin>,
    /// Pairs of neighbouring bands whose wavelength ± fwhm/2 overlapped; their shared edge was
    /// put at the midpoint of their centres.
    pub overlapping_bands: usize,
    /// How the values were scaled, e.g. `÷ 10000 (reflectance scale factor)`.
    pub scaling: String,
}

/// A read ENVI image.
#[derive(Debug, Clone)]
pub struct EnviImage {
    /// The header and data files.
    pub pair: EnviPair,
    /// The checked header.
    pub header: EnviHeader,
    /// The visible bands as densities (radiance in W·m⁻²·sr⁻¹·nm⁻¹, or reflectance 0…1).
    pub image: SpectralImage,
    /// What was ignored or converted.
    pub report: EnviReport,
}

/// How raw values become densities: `(raw·gain + offset)·scale`.
struct ValueMap {
    gains: Vec<f64>,
    offsets: Vec<f64>,
    scale: f64,
    ignore: Option<f64>,
}

/// Reads the ENVI image named by `path` (its header, or its data file).
pub fn read_envi(path: &Path, options: &EnviOptions) -> Result<EnviImage, EnviError> {
    let pair = EnviPair::find(path)?;
    let header = read_header(&pair.header)?;
    let data_len = file_len(&pair.data)?;
    check_size(&pair, &header, data_len)?;
    let plan = header_bands(&pair.header, &header, options)?;
    let (quantity, scale, scaling) = value_scale(&pair.header, &header, options)?;
    let (width, height) = (header.samples(), header.lines());
    let pixels = (width as u64).saturating_mul(height as u64);
    let needed = pixels.saturating_mul(plan.file_bands.len() as u64 * 4 + 12);
    OverMemoryLimit::check(needed, options.max_memory)
        .map_err(|memory| EnviError::TooLarge { path: pair.data.clone(), memory })?;
    let pick = |v: Option<&[f64]>, default: f64| -> Vec<f64> {
        plan.file_bands.iter().map(|&b| v.map_or(default, |v| v[b])).collect()
    };
    let map = ValueMap {
        gains: pick(header.gains(), 1.0),
        offsets: pick(header.offsets(), 0.0),
        scale,
        ignore: header.data_ignore_value(),
    };
    let file = File::open(&pair.data).map_err(|source| io(&pair.data, "cannot open the data file", source))?;
    // SAFETY: the map is only read, and its length was checked against the header above. As with
    // every memory-mapped reader, a file truncated by another process while it is read would fault.
    let mmap =
        unsafe { memmap2::Mmap::map(&file) }.map_err(|source| io(&pair.data, "cannot map the data file", source))?;
    let samples = &mmap[header.header_offset() as usize..];
    let (data, ignored_pixels) = decode(samples, &header, &plan.file_bands, &map);
    let image = SpectralImage::new(width, height, plan.bins, quantity, data)
        .map_err(|e| EnviError::Bands { path: pair.data.clone(), reason: e.into() })?;
    let report =
        EnviReport { ignored_pixels, invisible_bands: plan.invisible, overlapping_bands: plan.overlapping, scaling };
    Ok(EnviImage { pair, header, image, report })
}

fn io(path: &Path, action: &'static str, source: std::io::Error) -> EnviError {
    EnviError::Io { path: path.to_path_buf(), action, source }
}

fn file_len(path: &Path) -> Result<u64, EnviError> {
    Ok(std::fs::metadata(path).map_err(|source| io(path, "cannot read the file's size", source))?.len())
}

/// Reads and parses the header text (refusing huge or non-UTF-8 files first).
pub fn read_header(path: &Path) -> Result<EnviHeader, EnviError> {
    let len = file_len(path)?;
    if len > MAX_HEADER_BYTES {
        return Err(EnviError::NotEnvi { path: path.to_path_buf(), found: format!("a {len}-byte file") });
    }
    let bytes = std::fs::read(path).map_err(|source| io(path, "cannot read the header", source))?;
    let text = String::from_utf8_lossy(&bytes);
    EnviHeader::parse(path, &text)
}

/// The data file must hold exactly header offset + samples·lines·bands·size bytes.
fn check_size(pair: &EnviPair, header: &EnviHeader, found: u64) -> Result<(), EnviError> {
    let expected = header.data_bytes();
    if expected == Some(found) {
        return Ok(());
    }
    let detail = format!(
        "header offset {} + {} samples × {} lines × {} bands × {} bytes",
        header.header_offset(),
        header.samples(),
        header.lines(),
        header.bands(),
        header.data_type().size()
    );
    Err(EnviError::Size {
        data: pair.data.clone(),
        header: pair.header.clone(),
        found,
        expected: expected.map_or_else(|| "more than 2⁶⁴".to_string(), |e| e.to_string()),
        detail,
    })
}

/// The band centres and widths to read, the caller's (`--wavelengths`, in nm) or the header's,
/// planned by [`plan_bands`].
fn header_bands(path: &Path, header: &EnviHeader, options: &EnviOptions) -> Result<BandPlan, EnviError> {
    let bands_error = |reason: BandsError| EnviError::Bands { path: path.to_path_buf(), reason };
    let (centres, fwhm, unit) = match (&options.wavelengths, header.wavelengths()) {
        (Some(given), _) => {
            if given.len() != header.bands() {
                return Err(bands_error(BandsError::GivenCount { given: given.len(), bands: header.bands() }));
            }
            if given.windows(2).any(|w| w[1] <= w[0]) {
                return Err(bands_error(BandsError::GivenNotIncreasing));
            }
            (given.as_slice(), None, WavelengthUnit::Nanometres)
        }
        (None, Some((values, unit))) => (values, header.fwhm(), unit),
        (None, None) => return Err(bands_error(BandsError::NoWavelengths)),
    };
    plan_bands(centres, fwhm, unit).map_err(bands_error)
}

/// The quantity, the factor to densities, and a line saying how it was chosen.
fn value_scale(path: &Path, header: &EnviHeader, options: &EnviOptions) -> Result<(Quantity, f64, String), EnviError> {
    let units = header.data_units();
    let says_reflectance = header.reflectance_scale_factor().is_some()
        || units.is_some_and(|u| u.to_ascii_lowercase().contains("reflectance"));
    let quantity =
        options.quantity.unwrap_or(if says_reflectance { Quantity::Reflectance } else { Quantity::Radiance });
    Ok(match (quantity, options.units_scale, units) {
        (Quantity::Reflectance, _, _) => match header.reflectance_scale_factor() {
            Some(f) => (quantity, 1.0 / f, format!("reflectance: ÷ {f} (reflectance scale factor)")),
            None => (quantity, 1.0, "reflectance: values used as they are".to_string()),
        },
        (Quantity::Radiance, Some(s), _) => (quantity, s, format!("radiance: × {s} (the given units scale)")),
        (Quantity::Radiance, None, None) => {
            (quantity, 1.0, "radiance: no `data units`, taken as W·m⁻²·sr⁻¹·nm⁻¹".to_string())
        }
        (Quantity::Radiance, None, Some(u)) => {
            let units = RadianceUnits::parse(u)
                .ok_or_else(|| EnviError::UnknownUnits { path: path.to_path_buf(), units: u.to_string() })?;
            let f = units.to_si_nm();
            (quantity, f, format!("radiance: × {f} from {u} to W·m⁻²·sr⁻¹·nm⁻¹"))
        }
    })
}

/// A sample type read from raw bytes.
trait Sample {
    const SIZE: usize;
    fn read(bytes: &[u8], big_endian: bool) -> f64;
}

macro_rules! sample {
    ($($t:ty),*) => {$(
        impl Sample for $t {
            const SIZE: usize = std::mem::size_of::<$t>();
            fn read(bytes: &[u8], big_endian: bool) -> f64 {
                let array = bytes.try_into().expect("the caller slices exactly SIZE bytes");
                (if big_endian { <$t>::from_be_bytes(array) } else { <$t>::from_le_bytes(array) }) as f64
            }
        }
    )*};
}
sample!(u8, i16, i32, f32, f64, u16, u32, i64, u64);

/// Band-interleaved densities of `file_bands`, and the count of ignored pixels.
fn decode(samples: &[u8], header: &EnviHeader, file_bands: &[usize], map: &ValueMap) -> (Vec<f32>, usize) {
    match header.data_type() {
        DataType::U8 => decode_as::<u8>(samples, header, file_bands, map),
        DataType::I16 => decode_as::<i16>(samples, header, file_bands, map),
        DataType::I32 => decode_as::<i32>(samples, header, file_bands, map),
        DataType::F32 => decode_as::<f32>(samples, header, file_bands, map),
        DataType::F64 => decode_as::<f64>(samples, header, file_bands, map),
        DataType::U16 => decode_as::<u16>(samples, header, file_bands, map),
        DataType::U32 => decode_as::<u32>(samples, header, file_bands, map),
        DataType::I64 => decode_as::<i64>(samples, header, file_bands, map),
        DataType::U64 => decode_as::<u64>(samples, header, file_bands, map),
    }
}

fn decode_as<T: Sample>(
    samples: &[u8],
    header: &EnviHeader,
    file_bands: &[usize],
    map: &ValueMap,
) -> (Vec<f32>, usize) {
    let (width, lines, bands) = (header.samples(), header.lines(), header.bands());
    let (interleave, big): (Interleave, bool) = (header.interleave(), header.byte_order() == ByteOrder::Big);
    let kept = file_bands.len();
    let mut data = vec![0.0f32; width * lines * kept];
    let is_ignored = |raw: f64| map.ignore.is_some_and(|v| is_no_data(raw, v));
    let ignored = data
        .par_chunks_mut(width * kept)
        .enumerate()
        .map(|(row, out)| {
            let mut ignored = 0;
            for (col, pixel) in out.chunks_exact_mut(kept).enumerate() {
                let mut skip = false;
                for (k, (v, &band)) in pixel.iter_mut().zip(file_bands).enumerate() {
                    let at = interleave.index((row, col, band), width, lines, bands) * T::SIZE;
                    let raw = T::read(&samples[at..at + T::SIZE], big);
                    skip |= is_ignored(raw);
                    *v = ((raw * map.gains[k] + map.offsets[k]) * map.scale) as f32;
                }
                if skip {
                    pixel.fill(f32::NAN);
                    ignored += 1;
                }
            }
            ignored
        })
        .sum();
    (data, ignored)
}
