//! The spectrum of a rectangle of pixels: per band, the mean and the standard deviation over the
//! pixels whose bands are all finite (the others are counted apart). One pixel is a 1×1 region.

use thiserror::Error;

use crate::core::spectral::image::SpectralImage;

/// Why a region was refused.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum RegionError {
    /// A corner lies outside the image.
    #[error("region ({x0}, {y0})–({x1}, {y1}) reaches outside the {width}×{height} image (columns 0–{}, rows 0–{})", width.saturating_sub(1), height.saturating_sub(1))]
    Outside { x0: usize, y0: usize, x1: usize, y1: usize, width: usize, height: usize },
    /// The second corner is left of or above the first.
    #[error("region ({x0}, {y0})–({x1}, {y1}) is reversed: the second corner must not be left of or above the first")]
    Reversed { x0: usize, y0: usize, x1: usize, y1: usize },
}

/// A rectangle of pixels, corners included: columns `x0..=x1`, rows `y0..=y1` (row 0 at the top),
/// inside the image it was checked against.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Region {
    x0: usize,
    y0: usize,
    x1: usize,
    y1: usize,
}

impl Region {
    /// Checks the corners against an image of `width` × `height`.
    pub fn new(
        (x0, y0): (usize, usize),
        (x1, y1): (usize, usize),
        (width, height): (usize, usize),
    ) -> Result<Self, RegionError> {
        if x1 < x0 || y1 < y0 {
            return Err(RegionError::Reversed { x0, y0, x1, y1 });
        }
        if x1 >= width || y1 >= height {
            return Err(RegionError::Outside { x0, y0, x1, y1, width, height });
        }
        Ok(Self { x0, y0, x1, y1 })
    }

    /// The single pixel (`x`, `y`).
    pub fn pixel((x, y): (usize, usize), size: (usize, usize)) -> Result<Self, RegionError> {
        Self::new((x, y), (x, y), size)
    }

    /// Top-left corner (column, row).
    pub fn start(&self) -> (usize, usize) {
        (self.x0, self.y0)
    }

    /// Bottom-right corner (column, row), included.
    pub fn end(&self) -> (usize, usize) {
        (self.x1, self.y1)
    }

    /// Number of pixels.
    pub fn pixels(&self) -> usize {
        (self.x1 - self.x0 + 1) * (self.y1 - self.y0 + 1)
    }
}

/// Mean and spread of a region's spectra, one entry per band of the image.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionSpectrum {
    /// Pixels that entered the figures.
    pub pixels: usize,
    /// Pixels left out because a band was NaN or infinite.
    pub nonfinite: usize,
    /// Mean value per band, in the image's unit (NaN when no pixel entered).
    pub mean: Vec<f64>,
    /// Population standard deviation per band, √(Σ(v − mean)² / n) (NaN when no pixel entered).
    pub sigma: Vec<f64>,
}

/// The mean spectrum of `region` of `image` with its standard deviation per band, in two passes
/// in f64 (mean first, then squared deviations: no cancellation for large offsets).
///
/// Example: two pixels (1, 10) and (3, 10) → mean (2, 10), σ (1, 0).
pub fn region_spectrum(image: &SpectralImage, region: &Region) -> RegionSpectrum {
    let bands = image.bins().len();
    let finite: Vec<&[f32]> = (region.y0..=region.y1)
        .flat_map(|row| (region.x0..=region.x1).map(move |col| (col, row)))
        .filter_map(|(col, row)| image.pixel(col, row))
        .filter(|s| s.iter().all(|v| v.is_finite()))
        .collect();
    let n = finite.len();
    let mut mean = vec![0.0; bands];
    for s in &finite {
        for (m, v) in mean.iter_mut().zip(*s) {
            *m += f64::from(*v);
        }
    }
    mean.iter_mut().for_each(|m| *m /= n as f64);
    let mut sigma = vec![0.0; bands];
    for s in &finite {
        for ((d, v), m) in sigma.iter_mut().zip(*s).zip(&mean) {
            *d += (f64::from(*v) - m).powi(2);
        }
    }
    sigma.iter_mut().for_each(|d| *d = (*d / n as f64).sqrt());
    RegionSpectrum { pixels: n, nonfinite: region.pixels() - n, mean, sigma }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectral::bins::Bins;
    use crate::core::spectral::image::Quantity;

    fn image() -> SpectralImage {
        // 3×2, two bands: pixel (c, r) = (c + 3r, 10), with (2, 1) NaN.
        let mut data = Vec::new();
        for r in 0..2 {
            for c in 0..3 {
                data.extend([(c + 3 * r) as f32, 10.0]);
            }
        }
        data[10] = f32::NAN;
        SpectralImage::new(3, 2, Bins::from_centres(&[500.0, 600.0], None).unwrap(), Quantity::Radiance, data).unwrap()
    }

    #[test]
    fn mean_and_sigma_match_hand_values() {
        let img = image();
        let two = Region::new((0, 0), (1, 0), (3, 2)).unwrap();
        let s = region_spectrum(&img, &two);
        assert_eq!((s.pixels, s.nonfinite, s.mean.clone(), s.sigma.clone()), (2, 0, vec![0.5, 10.0], vec![0.5, 0.0]));
        // Whole image: values 0, 1, 2, 3, 4 (5 is NaN) → mean 2, σ = √2.
        let all = region_spectrum(&img, &Region::new((0, 0), (2, 1), (3, 2)).unwrap());
        assert_eq!((all.pixels, all.nonfinite), (5, 1));
        assert_eq!(all.mean, [2.0, 10.0]);
        assert!((all.sigma[0] - 2f64.sqrt()).abs() < 1e-12 && all.sigma[1] == 0.0);
    }

    #[test]
    fn one_pixel_has_its_own_values_and_no_spread() {
        let s = region_spectrum(&image(), &Region::pixel((1, 1), (3, 2)).unwrap());
        assert_eq!((s.mean, s.sigma, s.pixels), (vec![4.0, 10.0], vec![0.0, 0.0], 1));
        let nan = region_spectrum(&image(), &Region::pixel((2, 1), (3, 2)).unwrap());
        assert_eq!((nan.pixels, nan.nonfinite), (0, 1));
        assert!(nan.mean.iter().all(|m| m.is_nan()));
    }

    #[test]
    fn bad_regions_are_refused_by_their_corners() {
        assert_eq!(
            Region::new((0, 0), (3, 1), (3, 2)).unwrap_err().to_string(),
            "region (0, 0)–(3, 1) reaches outside the 3×2 image (columns 0–2, rows 0–1)"
        );
        assert_eq!(
            Region::new((2, 0), (1, 1), (3, 2)).unwrap_err().to_string(),
            "region (2, 0)–(1, 1) is reversed: the second corner must not be left of or above the first"
        );
        assert_eq!(Region::new((0, 0), (2, 1), (3, 2)).unwrap().pixels(), 6);
    }
}
