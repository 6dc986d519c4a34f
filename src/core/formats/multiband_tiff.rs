//! Multi-band TIFF: one greyscale page per band, or one page whose samples per pixel are the
//! bands (chunky or planar); 8-, 16-, 32- and 64-bit integers and 32/64-bit floats, decoded by
//! the `tiff` crate (TIFF 6.0, Adobe 1992). Wavelengths come from the caller or from
//! `NAME.wavelengths.txt` / `wavelengths.txt` beside the file.

use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use ::tiff::decoder::{Decoder, DecodingResult, Limits};

use super::band_stack::{check_memory, stack, wavelengths_for, BandStackError, BandStackOptions, LayoutError, Plane};
use crate::core::spectral::image::SpectralImage;

/// The sidecars tried for `path`: `x.tif.wavelengths.txt`, `x.wavelengths.txt`, `wavelengths.txt`.
pub fn sidecars(path: &Path) -> Vec<PathBuf> {
    let mut appended = path.as_os_str().to_owned();
    appended.push(".wavelengths.txt");
    let dir = path.parent().unwrap_or(Path::new(""));
    vec![PathBuf::from(appended), path.with_extension("wavelengths.txt"), dir.join("wavelengths.txt")]
}

/// Reads every band of the TIFF at `path`.
pub fn read_multiband_tiff(path: &Path, options: &BandStackOptions) -> Result<SpectralImage, BandStackError> {
    let (size, planes) = read_planes(path, options.max_memory)?;
    let wavelengths = wavelengths_for(path, options.wavelengths.as_deref(), &sidecars(path))?;
    stack(path, size, &planes, &wavelengths, options.quantity)
}

/// The bands of every page, each page's samples split into planes.
pub fn read_planes(path: &Path, max_memory: u64) -> Result<((usize, usize), Vec<Plane>), BandStackError> {
    let decode = |e: ::tiff::TiffError| BandStackError::Decode { path: path.to_path_buf(), reason: e.into() };
    let file = File::open(path).map_err(|source| BandStackError::Io {
        path: path.to_path_buf(),
        action: "cannot open the TIFF file",
        source,
    })?;
    let mut limits = Limits::default();
    limits.decoding_buffer_size = usize::try_from(max_memory).unwrap_or(usize::MAX);
    let mut decoder = Decoder::new(BufReader::new(file)).map_err(decode)?.with_limits(limits);
    let mut planes: Vec<Plane> = Vec::new();
    let mut size = None;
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
        let buffer = decoder.read_image_to_buffer(&mut result).map_err(decode)?;
        if buffer.planes > 1 && result.as_buffer(0).as_bytes().len() < buffer.complete_len {
            return Err(layout(path, LayoutError::PlanesTooLarge(page)));
        }
        let values = as_unit_floats(result);
        planes.extend(split_samples(&values, page_size.0 * page_size.1, samples, buffer.planes > 1));
        if !decoder.more_images() {
            break;
        }
        decoder.next_image().map_err(decode)?;
    }
    Ok((size.unwrap_or((0, 0)), planes))
}

fn layout(path: &Path, reason: LayoutError) -> BandStackError {
    BandStackError::Layout { path: path.to_path_buf(), reason }
}

/// Samples as f32: unsigned integers ÷ their maximum, signed ÷ their positive maximum, floats
/// as they are.
fn as_unit_floats(result: DecodingResult) -> Vec<f32> {
    fn scaled<T: Copy + Into<f64>>(v: Vec<T>, max: f64) -> Vec<f32> {
        v.into_iter().map(|x| (x.into() / max) as f32).collect()
    }
    match result {
        DecodingResult::U8(v) => scaled(v, u8::MAX.into()),
        DecodingResult::U16(v) => scaled(v, u16::MAX.into()),
        DecodingResult::U32(v) => scaled(v, u32::MAX.into()),
        DecodingResult::U64(v) => v.into_iter().map(|x| (x as f64 / u64::MAX as f64) as f32).collect(),
        DecodingResult::I8(v) => scaled(v, i8::MAX.into()),
        DecodingResult::I16(v) => scaled(v, i16::MAX.into()),
        DecodingResult::I32(v) => scaled(v, i32::MAX.into()),
        DecodingResult::I64(v) => v.into_iter().map(|x| (x as f64 / i64::MAX as f64) as f32).collect(),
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
