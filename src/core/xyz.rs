//! Spectral → CIE XYZ by precomputed bin weights: XYZ = W·L per pixel.
//!
//! Samples are stored as f32; each pixel's dot product accumulates in f64, so long band lists
//! (hundreds of 1 nm bins) lose no precision. A pixel with any NaN/±∞ sample becomes a NaN XYZ
//! pixel and is counted, so one bad sample never poisons the rest of the image.

use rayon::prelude::*;

use super::bins::bin_weights;
use super::cmf::Cmf;
use super::image::{Quantity, SpectralImage, XyzImage};
use super::spectrum::PiecewiseLinear;
use super::units::K_M;

/// Counts of unusual input samples found while integrating.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SampleReport {
    /// Pixels with at least one NaN or ±∞ sample (they become NaN XYZ).
    pub nonfinite_pixels: usize,
    /// Samples below zero (kept: negative radiance is noise the user may want to see).
    pub negative_samples: usize,
}

/// The 3×B matrix that turns one pixel's band densities into XYZ.
#[derive(Debug, Clone, PartialEq)]
pub struct XyzWeights {
    /// `weights[b] = [w_X, w_Y, w_Z]` for band `b`.
    pub weights: Vec<[f64; 3]>,
}

impl XyzWeights {
    /// Exact-integration weights for an emissive image: `K_M·∫_bin c̄ dλ`.
    pub fn emissive(image: &SpectralImage, cmf: &Cmf) -> Self {
        Self { weights: bin_weights(image.bins(), cmf, None, K_M) }
    }

    /// Exact weights for a reflectance image under `illuminant`, normalised so that a perfect
    /// white reflector (reflectance 1 at every wavelength of the CMF) has Y = 1:
    /// `w = ∫_bin c̄·I dλ / ∫ ȳ·I dλ` (CIE 015:2018 eq. 7.3 with k = 1/∫ȳI).
    pub fn reflective(image: &SpectralImage, cmf: &Cmf, illuminant: &PiecewiseLinear) -> Self {
        let (lo, hi) = cmf.domain();
        let white_y = super::spectrum::integrate_product(&cmf.xyz[1], Some(illuminant), lo, hi);
        let scale = if white_y > 0.0 { 1.0 / white_y } else { 0.0 };
        Self { weights: bin_weights(image.bins(), cmf, Some(illuminant), scale) }
    }

    /// The weights that apply to `image`: emissive or reflective by its quantity.
    pub fn for_image(image: &SpectralImage, cmf: &Cmf, illuminant: &PiecewiseLinear) -> Self {
        match image.quantity() {
            Quantity::Radiance => Self::emissive(image, cmf),
            Quantity::Reflectance => Self::reflective(image, cmf, illuminant),
        }
    }
}

/// Integrates every pixel: `XYZ = Σ_b weights[b]·L_b`, accumulated in f64.
pub fn integrate(image: &SpectralImage, weights: &XyzWeights) -> (XyzImage, SampleReport) {
    let bands = image.bins().len();
    assert_eq!(weights.weights.len(), bands, "weights were built for this image's bins");
    let rows: Vec<(Vec<[f32; 3]>, SampleReport)> = image
        .data()
        .par_chunks(image.width() * bands)
        .map(|row| {
            let mut report = SampleReport::default();
            let out =
                row.chunks_exact(bands).map(|pixel| integrate_pixel(pixel, &weights.weights, &mut report)).collect();
            (out, report)
        })
        .collect();
    let mut report = SampleReport::default();
    let mut data = Vec::with_capacity(image.width() * image.height());
    for (row, r) in rows {
        data.extend(row);
        report.nonfinite_pixels += r.nonfinite_pixels;
        report.negative_samples += r.negative_samples;
    }
    let xyz = XyzImage::new(image.width(), image.height(), data).expect("same size as the spectral image");
    (xyz, report)
}

/// One pixel's XYZ; NaN in all channels when a sample is not finite.
fn integrate_pixel(pixel: &[f32], weights: &[[f64; 3]], report: &mut SampleReport) -> [f32; 3] {
    let mut acc = [0.0f64; 3];
    let mut finite = true;
    for (&v, w) in pixel.iter().zip(weights) {
        finite &= v.is_finite();
        report.negative_samples += usize::from(v < 0.0);
        let v = f64::from(v);
        acc[0] += w[0] * v;
        acc[1] += w[1] * v;
        acc[2] += w[2] * v;
    }
    if finite {
        to_f32_keeping_chromaticity(acc)
    } else {
        report.nonfinite_pixels += 1;
        [f32::NAN; 3]
    }
}

/// Stores an f64 XYZ as f32. A finite sum beyond f32's range (e.g. samples near 3.4e38 times
/// 683·∫c̄) would round to ±∞ and turn a valid pixel into a bad one; instead all three channels
/// are scaled by one factor so the largest magnitude is `f32::MAX`, which keeps x, y.
fn to_f32_keeping_chromaticity(xyz: [f64; 3]) -> [f32; 3] {
    let largest = xyz.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let limit = f64::from(f32::MAX);
    let scale = if largest > limit { limit / largest } else { 1.0 };
    xyz.map(|c| ((c * scale) as f32).clamp(-f32::MAX, f32::MAX))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::bins::{Bin, Bins};
    use crate::core::cmf::Observer;

    #[test]
    fn one_bin_of_unit_density_gives_683_times_the_integral() {
        let bins = Bins::new(vec![Bin { lo: 550.0, hi: 551.0 }]).unwrap();
        let img = SpectralImage::new(1, 1, bins, Quantity::Radiance, vec![2.0]).unwrap();
        let cmf = Observer::Cie1931.cmf();
        let (xyz, report) = integrate(&img, &XyzWeights::emissive(&img, cmf));
        let want = [0.4411226, 0.99583045, 0.0083925995].map(|v| 2.0 * 683.0 * v);
        for (g, w) in xyz.pixel(0, 0).unwrap().iter().zip(want) {
            assert!((f64::from(*g) - w).abs() < 1e-6 * w, "{g} vs {w}");
        }
        assert_eq!(report, SampleReport::default());
    }

    #[test]
    fn bad_samples_are_counted_not_spread() {
        let bins = Bins::new(vec![Bin { lo: 500.0, hi: 510.0 }, Bin { lo: 510.0, hi: 520.0 }]).unwrap();
        let data = vec![1.0, f32::NAN, 1.0, -1.0, f32::INFINITY, 0.0];
        let img = SpectralImage::new(3, 1, bins, Quantity::Radiance, data).unwrap();
        let (xyz, report) = integrate(&img, &XyzWeights::emissive(&img, Observer::Cie1931.cmf()));
        assert!(xyz.pixel(0, 0).unwrap()[1].is_nan());
        assert!(xyz.pixel(1, 0).unwrap()[1].is_finite());
        assert!(xyz.pixel(2, 0).unwrap()[1].is_nan());
        assert_eq!(report, SampleReport { nonfinite_pixels: 2, negative_samples: 1 });
    }

    #[test]
    fn sums_beyond_f32_saturate_and_keep_chromaticity() {
        // 3.4e38 in the 550–551 nm bin: Y = 683·0.99583045·3.4e38 ≈ 2.3e41 overflows f32.
        let bins = Bins::new(vec![Bin { lo: 550.0, hi: 551.0 }]).unwrap();
        let img = SpectralImage::new(1, 1, bins, Quantity::Radiance, vec![3.4e38]).unwrap();
        let (xyz, report) = integrate(&img, &XyzWeights::emissive(&img, Observer::Cie1931.cmf()));
        let p = xyz.pixel(0, 0).unwrap();
        assert_eq!(report.nonfinite_pixels, 0);
        assert_eq!(p[1], f32::MAX);
        // x̄/ȳ over the bin is 0.4411226/0.99583045, kept to f32 precision.
        assert!((f64::from(p[0]) / f64::from(p[1]) - 0.4411226 / 0.99583045).abs() < 1e-6);
    }

    #[test]
    fn perfect_white_reflector_has_y_one() {
        let bins = Bins::from_edges(&[360.0, 500.0, 830.0]).unwrap();
        let img = SpectralImage::new(1, 1, bins, Quantity::Reflectance, vec![1.0, 1.0]).unwrap();
        let d65 = crate::core::illuminant::Illuminant::D65.spectrum().unwrap();
        let (xyz, _) = integrate(&img, &XyzWeights::reflective(&img, Observer::Cie1931.cmf(), &d65));
        let [x, y, z] = xyz.pixel(0, 0).unwrap();
        assert!((y - 1.0).abs() < 1e-6);
        // D65 white point, textbook (0.95047, 1, 1.08883); our exact integration of the 5 nm table
        // differs from the 5 nm sum in data/SOURCES.md in the 4th decimal.
        assert!((x - 0.95047).abs() < 1e-3, "{x}");
        assert!((z - 1.08883).abs() < 2e-3, "{z}");
    }
}
