//! A folder of greyscale band images (PNG or TIFF, 8 or 16 bit), one per band, ordered by the
//! last number in each file name: `balloons_ms_01.png … balloons_ms_31.png` (the CAVE
//! multispectral database, Yasuma et al., "Generalized Assorted Pixel Camera", IEEE TIP 2010).
//! Wavelengths come from the caller or from `wavelengths.txt` in the folder.

use std::path::{Path, PathBuf};

use super::band_stack::{
    check_memory, stack, wavelengths_for, BandStackError, BandStackOptions, BandWavelengthError, LayoutError, Plane,
};
use super::multiband_tiff::{read_planes, SampleScale};
use super::registry::{is_band_image, is_named, Reader};
use crate::core::spectral::image::SpectralImage;

/// A read folder: the image and the files in band order.
#[derive(Debug, Clone)]
pub struct BandFolder {
    /// The bands stacked.
    pub image: SpectralImage,
    /// The band files, in the order used (shortest wavelength first).
    pub order: Vec<PathBuf>,
}

/// The band images in `dir`, ordered by the last number in their names.
pub fn band_files(dir: &Path) -> Result<Vec<PathBuf>, BandStackError> {
    let io = |source| BandStackError::Io { path: dir.to_path_buf(), action: "cannot list the folder", source };
    let mut numbered = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        if !is_band_image(&path) || !path.is_file() {
            continue;
        }
        let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("").to_string();
        let number = last_number(&name)
            .ok_or_else(|| BandStackError::Layout { path: path.clone(), reason: LayoutError::Unnumbered })?;
        numbered.push((number, path));
    }
    numbered.sort();
    if let Some(w) = numbered.windows(2).find(|w| w[0].0 == w[1].0) {
        let reason = LayoutError::SameNumber { first: w[0].1.clone(), second: w[1].1.clone(), number: w[0].0 };
        return Err(BandStackError::Layout { path: dir.to_path_buf(), reason });
    }
    if numbered.is_empty() {
        return Err(BandStackError::Layout { path: dir.to_path_buf(), reason: LayoutError::NoBandImages });
    }
    Ok(numbered.into_iter().map(|(_, p)| p).collect())
}

/// The last run of digits in `name`: `balloons_ms_07` → 7.
fn last_number(name: &str) -> Option<u64> {
    let end = name.rfind(|c: char| c.is_ascii_digit())? + 1;
    let start = name[..end].rfind(|c: char| !c.is_ascii_digit()).map_or(0, |i| i + 1);
    name[start..end].parse().ok()
}

/// Reads the folder `dir`.
pub fn read_band_folder(dir: &Path, options: &BandStackOptions) -> Result<BandFolder, BandStackError> {
    let order = band_files(dir)?;
    let wavelengths = wavelengths_for(dir, options.wavelengths.as_deref(), &[dir.join("wavelengths.txt")])?;
    if wavelengths.len() != order.len() {
        let reason = BandWavelengthError::ImageCount { given: wavelengths.len(), images: order.len() };
        return Err(BandStackError::Wavelengths { path: dir.to_path_buf(), reason });
    }
    let mut planes: Vec<Plane> = Vec::with_capacity(order.len());
    let mut size = None;
    for file in &order {
        let (file_size, plane) = read_grey(file, options.max_memory)?;
        let first = *size.get_or_insert(file_size);
        if file_size != first {
            let reason = LayoutError::SizeDiffers { size: file_size, first: order[0].clone(), first_size: first };
            return Err(BandStackError::Layout { path: file.clone(), reason });
        }
        check_memory(dir, first, order.len(), options.max_memory)?;
        planes.push(plane);
    }
    let image = stack(dir, size.unwrap_or((0, 0)), &planes, &wavelengths, options.quantity)?;
    Ok(BandFolder { image, order })
}

/// One greyscale band image as 0…1 samples.
fn read_grey(path: &Path, max_memory: u64) -> Result<((usize, usize), Plane), BandStackError> {
    let layout = |reason| BandStackError::Layout { path: path.to_path_buf(), reason };
    if is_named(path, Reader::MultibandTiff) {
        let mut read = read_planes(path, max_memory, SampleScale::UnitRange)?;
        if read.planes.len() != 1 {
            return Err(layout(LayoutError::NotOneBand(read.planes.len())));
        }
        return Ok((read.size, read.planes.remove(0)));
    }
    let decoded = image::ImageReader::open(path)
        .map_err(|source| BandStackError::Io {
            path: path.to_path_buf(),
            action: "cannot open the band image",
            source,
        })?
        .decode()
        .map_err(|e| BandStackError::Decode { path: path.to_path_buf(), reason: e.into() })?;
    let size = (decoded.width() as usize, decoded.height() as usize);
    let plane = match decoded {
        image::DynamicImage::ImageLuma8(g) => g.into_raw().into_iter().map(|v| f32::from(v) / 255.0).collect(),
        image::DynamicImage::ImageLuma16(g) => g.into_raw().into_iter().map(|v| f32::from(v) / 65535.0).collect(),
        other => return Err(layout(LayoutError::NotGrey(other.color()))),
    };
    Ok((size, plane))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_names() {
        assert_eq!(last_number("balloons_ms_07"), Some(7));
        assert_eq!(last_number("band12x"), Some(12));
        assert_eq!(last_number("cam2_450"), Some(450));
        assert_eq!(last_number("none"), None);
    }
}
