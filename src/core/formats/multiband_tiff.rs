//! Multi-band TIFF: one greyscale page per band, or one page whose samples per pixel are the
//! bands (chunky or planar); 8-, 16-, 32- and 64-bit integers and 32/64-bit floats, decoded by
//! the `tiff` crate (TIFF 6.0, Adobe 1992).
//!
//! A GeoTIFF that GDAL wrote may describe its bands in GDAL's metadata tags
//! ([`gdal_metadata`](super::gdal_metadata)): then its values are GDAL's, raw × scale + offset,
//! its wavelengths and widths come from the tag, and its `GDAL_NODATA` samples are not finite.
//! Otherwise integer samples are scaled to 0…1 and the wavelengths come from the caller or from
//! `NAME.wavelengths.txt` / `wavelengths.txt` beside the file.

use std::fs::File;
use std::io::BufReader;
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};

use ::tiff::decoder::{BufferLayoutPreference, Decoder, DecodingResult, Limits};
use ::tiff::tags::Tag;

use super::band_stack::{
    check_memory, stack, stack_bins, wavelengths_for, BandStackError, BandStackOptions, DecodeError, LayoutError, Plane,
};
use super::envi::band_plan::{is_no_data, plan_bands, BandPlan};
use super::envi::units::WavelengthUnit;
use super::gdal_metadata::{nodata, GdalMetadata, GDAL_METADATA_TAG, GDAL_NODATA_TAG};
use crate::core::spectral::bins::Bin;
use crate::core::spectral::image::{Quantity, SpectralImage};

/// The sidecars tried for `path`: `x.tif.wavelengths.txt`, `x.wavelengths.txt`, `wavelengths.txt`.
pub fn sidecars(path: &Path) -> Vec<PathBuf> {
    let mut appended = path.as_os_str().to_owned();
    appended.push(".wavelengths.txt");
    let dir = path.parent().unwrap_or(Path::new(""));
    vec![PathBuf::from(appended), path.with_extension("wavelengths.txt"), dir.join("wavelengths.txt")]
}

/// How samples become values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleScale {
    /// Integers ÷ their type's maximum (an image's 0…1), floats as they are.
    UnitRange,
    /// Every sample as stored (a calibrated product's digital numbers).
    AsStored,
}

/// A TIFF's bands as read: their size and one plane per band.
#[derive(Debug, Clone)]
pub struct Planes {
    /// Width and height.
    pub size: (usize, usize),
    /// One plane per band, in file order.
    pub planes: Vec<Plane>,
    /// What each plane's samples were divided by ([`SampleScale::UnitRange`]'s integer maximum
    /// of the plane's page), or `None` where they are as stored.
    pub divisors: Vec<Option<f64>>,
}

/// What reading a TIFF (or a product made of one) found beyond its image, for `info`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TiffReport {
    /// Where the band centres (and widths) came from.
    pub wavelengths: String,
    /// How samples became values.
    pub scaling: String,
    /// The no-data value and where it came from, if there is one.
    pub nodata: Option<(f64, String)>,
    /// Pixels with a no-data sample in a band read: not finite, never a colour.
    pub nodata_pixels: usize,
    /// Bins (nm) of the bands wholly outside the visible range, not read.
    pub invisible_bands: Vec<Bin>,
    /// Neighbouring bands whose ± fwhm/2 overlapped (their edge moved to the midpoint).
    pub overlapping_bands: usize,
    /// A wavelength sidecar beside the file whose list was not used, and whether it agreed.
    pub sidecar_not_used: Option<(PathBuf, bool)>,
}

/// A read TIFF: its image and what reading found.
#[derive(Debug, Clone)]
pub struct TiffImage {
    /// The visible bands as values.
    pub image: SpectralImage,
    /// Where its wavelengths, values and no-data came from.
    pub report: TiffReport,
}

/// One band's gain and offset: value = raw·gain + offset (before a product's unit factor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Per-band gain.
    pub gain: f64,
    /// Per-band offset.
    pub offset: f64,
}

/// Reads every band of the TIFF at `path`.
pub fn read_multiband_tiff(path: &Path, options: &BandStackOptions) -> Result<TiffImage, BandStackError> {
    let (metadata, nodata_text) = gdal_tags(path)?;
    let tag_error = |tag, reason| BandStackError::GdalTag { path: path.to_path_buf(), tag, reason };
    let metadata =
        metadata.map(|xml| GdalMetadata::parse(&xml)).transpose().map_err(|e| tag_error("GDAL_METADATA", e))?;
    let nodata = nodata_text.as_deref().map(nodata).transpose().map_err(|e| tag_error("GDAL_NODATA", e))?;
    match metadata.filter(GdalMetadata::describes_bands) {
        Some(metadata) => read_gdal(path, options, &metadata, nodata),
        None => read_plain(path, options, nodata),
    }
}

/// A TIFF without GDAL's band metadata: samples scaled to 0…1, wavelengths given or in a sidecar.
fn read_plain(path: &Path, options: &BandStackOptions, nodata: Option<f64>) -> Result<TiffImage, BandStackError> {
    let planes = read_planes(path, options.max_memory, SampleScale::UnitRange)?;
    let (wavelengths, source) = listed_wavelengths(path, options.wavelengths.as_deref())?;
    let mut cube = planes.planes;
    // The no-data value, scaled as each plane's samples were (÷ its page's maximum).
    let nodata_pixels = nodata.map_or(0, |v| {
        let scaled: Vec<f32> = planes.divisors.iter().map(|d| (v / d.unwrap_or(1.0)) as f32).collect();
        mark_nodata(&mut cube, &scaled)
    });
    let image = stack(path, planes.size, &cube, &wavelengths, options.quantity)?;
    let scaling = match (planes.divisors.iter().any(|d| d.is_some()), planes.divisors.iter().all(|d| d.is_some())) {
        (_, true) => "integer samples ÷ their type's maximum (0…1)",
        (true, false) => "integer samples ÷ their type's maximum (0…1), float samples as stored",
        (false, _) => "float samples as stored",
    }
    .to_string();
    let nodata = nodata.map(|v| (v, "tag GDAL_NODATA".to_string()));
    Ok(TiffImage {
        image,
        report: TiffReport { wavelengths: source, scaling, nodata, nodata_pixels, ..Default::default() },
    })
}

/// A GeoTIFF with GDAL's band metadata: raw × scale + offset, wavelengths from the tag unless given.
fn read_gdal(
    path: &Path,
    options: &BandStackOptions,
    metadata: &GdalMetadata,
    nodata: Option<f64>,
) -> Result<TiffImage, BandStackError> {
    let planes = read_planes(path, options.max_memory, SampleScale::AsStored)?;
    let conversion = gdal_conversion(path, options, metadata, planes.planes.len())?;
    let (image, nodata_pixels) =
        calibrate(path, planes, &conversion.plan, &conversion.calibrations, 1.0, nodata, options.quantity)?;
    Ok(TiffImage { image, report: conversion.report(nodata, nodata_pixels) })
}

/// How the `bands` of a GeoTIFF with GDAL's band metadata become values: the bands kept, their
/// calibrations, and where they came from, for `info`.
#[derive(Debug, Clone)]
pub struct GdalConversion {
    /// The visible bands and their bins.
    pub plan: BandPlan,
    /// Each file band's scale and offset.
    pub calibrations: Vec<Calibration>,
    wavelengths: String,
    scaling: String,
    sidecar_not_used: Option<(PathBuf, bool)>,
}

impl GdalConversion {
    /// `info`'s report of a read with the no-data value `nodata` found in `nodata_pixels` pixels.
    pub fn report(self, nodata: Option<f64>, nodata_pixels: usize) -> TiffReport {
        TiffReport {
            wavelengths: self.wavelengths,
            scaling: self.scaling,
            nodata: nodata.map(|v| (v, "tag GDAL_NODATA".to_string())),
            nodata_pixels,
            invisible_bands: self.plan.invisible,
            overlapping_bands: self.plan.overlapping,
            sidecar_not_used: self.sidecar_not_used,
        }
    }
}

/// The band plan and calibrations of a GeoTIFF of `bands` bands from GDAL's metadata (its
/// wavelengths unless `--wavelengths` gives them).
pub fn gdal_conversion(
    path: &Path,
    options: &BandStackOptions,
    metadata: &GdalMetadata,
    bands: usize,
) -> Result<GdalConversion, BandStackError> {
    let tag_error = |reason| BandStackError::GdalTag { path: path.to_path_buf(), tag: "GDAL_METADATA", reason };
    let spectra = metadata.spectra(bands).map_err(tag_error)?;
    let scaling = metadata.scaling(bands).map_err(tag_error)?;
    let bands_error = |reason| BandStackError::Bands { path: path.to_path_buf(), reason };
    let (plan, wavelengths, sidecar_not_used) = match (&options.wavelengths, &spectra) {
        (None, Some(s)) => {
            let plan = plan_bands(&s.centres, s.fwhm.as_deref(), s.unit).map_err(bands_error)?;
            let nm: Vec<f64> = s.centres.iter().map(|&c| s.unit.to_nm(c)).collect();
            (plan, s.describe(), sidecar_note(path, &nm))
        }
        (given, _) => {
            let (listed, source) = listed_wavelengths(path, given.as_deref())?;
            (plan_bands(&listed, None, WavelengthUnit::Nanometres).map_err(bands_error)?, source, None)
        }
    };
    let calibrations: Vec<Calibration> = match &scaling {
        Some(pairs) => pairs.iter().map(|&(gain, offset)| Calibration { gain, offset }).collect(),
        None => vec![Calibration { gain: 1.0, offset: 0.0 }; bands],
    };
    let scaling = match scaling {
        Some(_) => "samples × scale + offset (GDAL_METADATA's `scale` and `offset` of each band)".to_string(),
        None => "samples as stored (GDAL_METADATA gives no scale or offset)".to_string(),
    };
    Ok(GdalConversion { plan, calibrations, wavelengths, scaling, sidecar_not_used })
}

/// The band centres (nm) given, else those of the first sidecar beside `path`; and which, for `info`.
fn listed_wavelengths(path: &Path, given: Option<&[f64]>) -> Result<(Vec<f64>, String), BandStackError> {
    let wavelengths = wavelengths_for(path, given, &sidecars(path))?;
    let source = match (given, sidecars(path).into_iter().find(|p| p.is_file())) {
        (Some(_), _) | (None, None) => "--wavelengths".to_string(),
        (None, Some(sidecar)) => format!("{} (nm)", sidecar.display()),
    };
    Ok((wavelengths, source))
}

/// The first wavelength sidecar beside `path`, which the metadata's `nm` centres override, and
/// whether its list agrees with them (an unreadable list does not).
fn sidecar_note(path: &Path, nm: &[f64]) -> Option<(PathBuf, bool)> {
    let sidecar = sidecars(path).into_iter().find(|p| p.is_file())?;
    let listed = wavelengths_for(path, None, std::slice::from_ref(&sidecar)).ok();
    let agrees =
        listed.is_some_and(|l| l.len() == nm.len() && l.iter().zip(nm).all(|(a, b)| (a - b).abs() <= 1e-6 * b.abs()));
    Some((sidecar, agrees))
}

/// The bands `plan` keeps, each sample [`calibrated`], stacked into an image of `quantity`; and
/// the count of pixels with a no-data sample.
pub fn calibrate(
    path: &Path,
    planes: Planes,
    plan: &BandPlan,
    calibrations: &[Calibration],
    factor: f64,
    nodata: Option<f64>,
    quantity: Quantity,
) -> Result<(SpectralImage, usize), BandStackError> {
    let mut all = planes.planes;
    let mut kept: Vec<Plane> = plan.file_bands.iter().map(|&b| std::mem::take(&mut all[b])).collect();
    drop(all);
    let mut marked = vec![false; kept.first().map_or(0, Vec::len)];
    let nodata = nodata.map(|v| v as f32);
    for (plane, &b) in kept.iter_mut().zip(&plan.file_bands) {
        for (v, m) in plane.iter_mut().zip(marked.iter_mut()) {
            let value = calibrated(*v, nodata, calibrations[b], factor);
            *m |= value.is_none();
            *v = value.unwrap_or(f32::NAN);
        }
    }
    let image = stack_bins(path, planes.size, &kept, plan.bins.clone(), quantity)?;
    Ok((image, marked.into_iter().filter(|&m| m).count()))
}

/// One stored sample as a value, `(raw·gain + offset)·factor`; `None` for the no-data value
/// (equal to it, or NaN for a NaN no-data). The one conversion of a calibrated TIFF's samples:
/// the whole read and the streamed one both call it, so they give the same bits.
///
/// ```
/// use spectone::core::formats::multiband_tiff::{calibrated, Calibration};
/// let c = Calibration { gain: 0.5, offset: 1.0 };
/// assert_eq!(calibrated(4.0, Some(-9999.0), c, 2.0), Some(6.0));
/// assert_eq!(calibrated(-9999.0, Some(-9999.0), c, 2.0), None);
/// ```
pub fn calibrated(raw: f32, nodata: Option<f32>, c: Calibration, factor: f64) -> Option<f32> {
    if nodata.is_some_and(|n| is_no_data(f64::from(raw), f64::from(n))) {
        return None;
    }
    Some(((f64::from(raw) * c.gain + c.offset) * factor) as f32)
}

/// Sets every sample of a plane equal to its `nodata` value (or NaN, for a NaN no-data) to NaN;
/// returns how many pixels had one in any band.
fn mark_nodata(planes: &mut [Plane], nodata: &[f32]) -> usize {
    let pixels = planes.first().map_or(0, Vec::len);
    let mut marked = vec![false; pixels];
    for (plane, &nodata) in planes.iter_mut().zip(nodata) {
        for (v, m) in plane.iter_mut().zip(marked.iter_mut()) {
            if is_no_data(f64::from(*v), f64::from(nodata)) {
                *v = f32::NAN;
                *m = true;
            }
        }
    }
    marked.into_iter().filter(|&m| m).count()
}

/// The texts of page 1's `GDAL_METADATA` and `GDAL_NODATA` tags, where present.
pub fn gdal_tags(path: &Path) -> Result<(Option<String>, Option<String>), BandStackError> {
    let decode = |e: ::tiff::TiffError| BandStackError::Decode { path: path.to_path_buf(), reason: e.into() };
    let mut decoder = decoder(path, Limits::default())?;
    let mut text = |tag: u16| -> Result<Option<String>, BandStackError> {
        match decoder.find_tag(Tag::from_u16_exhaustive(tag)).map_err(decode)? {
            None => Ok(None),
            Some(value) => value.into_string().map(Some).map_err(decode),
        }
    };
    Ok((text(GDAL_METADATA_TAG)?, text(GDAL_NODATA_TAG)?))
}

/// A decoder of the TIFF at `path` under `limits`.
pub fn decoder(path: &Path, limits: Limits) -> Result<Decoder<BufReader<File>>, BandStackError> {
    let file = File::open(path).map_err(|source| BandStackError::Io {
        path: path.to_path_buf(),
        action: "cannot open the TIFF file",
        source,
    })?;
    let decode = |e: ::tiff::TiffError| BandStackError::Decode { path: path.to_path_buf(), reason: e.into() };
    Ok(Decoder::new(BufReader::new(file)).map_err(decode)?.with_limits(limits))
}

/// Decodes the current page whole into `result`; a panic inside the `tiff` crate (on a layout
/// it mis-sizes) becomes [`DecodeError::Panicked`], not the end of the program.
fn read_page(
    path: &Path,
    page: usize,
    decoder: &mut Decoder<BufReader<File>>,
    result: &mut DecodingResult,
) -> Result<BufferLayoutPreference, BandStackError> {
    let error = |reason| BandStackError::Decode { path: path.to_path_buf(), reason };
    match std::panic::catch_unwind(AssertUnwindSafe(|| decoder.read_image_to_buffer(result))) {
        Ok(decoded) => decoded.map_err(|e| error(e.into())),
        Err(panic) => {
            let message = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("no message");
            Err(error(DecodeError::Panicked { page, message: message.to_string() }))
        }
    }
}

/// The bands of every page, each page's samples split into planes, converted by `scale`.
pub fn read_planes(path: &Path, max_memory: u64, scale: SampleScale) -> Result<Planes, BandStackError> {
    let decode = |e: ::tiff::TiffError| BandStackError::Decode { path: path.to_path_buf(), reason: e.into() };
    let mut limits = Limits::default();
    limits.decoding_buffer_size = usize::try_from(max_memory).unwrap_or(usize::MAX);
    let mut decoder = decoder(path, limits)?;
    let mut planes: Vec<Plane> = Vec::new();
    let (mut size, mut divisors) = (None, Vec::new());
    for page in 1.. {
        let (w, h) = decoder.dimensions().map_err(decode)?;
        let page_size = (w as usize, h as usize);
        let colour = decoder.colortype().map_err(decode)?;
        let samples = usize::from(colour.num_samples());
        if matches!(colour, ::tiff::ColorType::Palette(_)) {
            return Err(layout(path, LayoutError::Palette(page)));
        }
        match size {
            None => size = Some(page_size),
            Some(first) if first != page_size => {
                return Err(layout(path, LayoutError::PageSize { page, size: (w, h), first_size: first }));
            }
            Some(_) if samples > 1 => {
                return Err(layout(path, LayoutError::SamplesPerPage { page, samples }));
            }
            Some(_) => {}
        }
        check_memory(path, page_size, planes.len() + samples, max_memory)?;
        let mut result = DecodingResult::U8(Vec::new());
        let buffer = read_page(path, page, &mut decoder, &mut result)?;
        if buffer.planes > 1 && result.as_buffer(0).as_bytes().len() < buffer.complete_len {
            return Err(layout(path, LayoutError::PlanesTooLarge(page)));
        }
        let (values, max) = match scale {
            SampleScale::UnitRange => as_unit_floats(result),
            SampleScale::AsStored => (as_stored(result), None),
        };
        divisors.extend(std::iter::repeat_n(max, samples));
        planes.extend(split_samples(&values, page_size.0 * page_size.1, samples, buffer.planes > 1));
        if !decoder.more_images() {
            break;
        }
        decoder.next_image().map_err(decode)?;
    }
    Ok(Planes { size: size.unwrap_or((0, 0)), planes, divisors })
}

fn layout(path: &Path, reason: LayoutError) -> BandStackError {
    BandStackError::Layout { path: path.to_path_buf(), reason }
}

/// Samples as f32: unsigned integers ÷ their maximum, signed ÷ their positive maximum, floats
/// as they are; and the maximum divided by (`None` for floats).
fn as_unit_floats(result: DecodingResult) -> (Vec<f32>, Option<f64>) {
    fn scaled<T: Copy + Into<f64>>(v: Vec<T>, max: f64) -> (Vec<f32>, Option<f64>) {
        (v.into_iter().map(|x| (x.into() / max) as f32).collect(), Some(max))
    }
    match result {
        DecodingResult::U8(v) => scaled(v, u8::MAX.into()),
        DecodingResult::U16(v) => scaled(v, u16::MAX.into()),
        DecodingResult::U32(v) => scaled(v, u32::MAX.into()),
        DecodingResult::U64(v) => {
            (v.into_iter().map(|x| (x as f64 / u64::MAX as f64) as f32).collect(), Some(u64::MAX as f64))
        }
        DecodingResult::I8(v) => scaled(v, i8::MAX.into()),
        DecodingResult::I16(v) => scaled(v, i16::MAX.into()),
        DecodingResult::I32(v) => scaled(v, i32::MAX.into()),
        DecodingResult::I64(v) => {
            (v.into_iter().map(|x| (x as f64 / i64::MAX as f64) as f32).collect(), Some(i64::MAX as f64))
        }
        other => (as_stored(other), None),
    }
}

/// Samples as f32, as stored (exact for 8- and 16-bit integers and floats).
pub fn as_stored(result: DecodingResult) -> Vec<f32> {
    fn cast<T: Copy + Into<f64>>(v: Vec<T>) -> Vec<f32> {
        v.into_iter().map(|x| x.into() as f32).collect()
    }
    match result {
        DecodingResult::U8(v) => cast(v),
        DecodingResult::U16(v) => cast(v),
        DecodingResult::U32(v) => cast(v),
        DecodingResult::U64(v) => v.into_iter().map(|x| x as f32).collect(),
        DecodingResult::I8(v) => cast(v),
        DecodingResult::I16(v) => cast(v),
        DecodingResult::I32(v) => cast(v),
        DecodingResult::I64(v) => v.into_iter().map(|x| x as f32).collect(),
        DecodingResult::F16(v) => v.into_iter().map(f32::from).collect(),
        DecodingResult::F32(v) => v,
        DecodingResult::F64(v) => v.into_iter().map(|x| x as f32).collect(),
    }
}

/// One plane per sample: planar data is already plane after plane; chunky data interleaves them.
fn split_samples(values: &[f32], pixels: usize, samples: usize, planar: bool) -> Vec<Plane> {
    (0..samples)
        .map(|s| {
            if planar {
                values[s * pixels..(s + 1) * pixels].to_vec()
            } else {
                values.iter().skip(s).step_by(samples).copied().collect()
            }
        })
        .collect()
}
