//! Bispectral (fluorescent) reflectance: a reradiation matrix T(λi, λo) per pixel.
//!
//! Light absorbed at λi is re-emitted at λo. Under an illuminant I the reflected spectrum is
//! o(λo) = Σᵢ T(λi, λo)·I(λi) (Fichet, Pacanowski, Wilkie, JCGT 10(3) 2021, §3.3; Hullin et al.,
//! "Fluorescent immersion range scanning", SIGGRAPH 2008, eq. 1). The diagonal T(λ, λ) is ordinary
//! reflectance and goes through the exact reflective weights of [`IntegrationMethod::weights`]; only
//! the off-diagonal (fluorescent) terms are added here, so an image without them costs nothing.
//!
//! With bins, input bin i delivers the energy Eᵢ = ∫_bin i I dλ; the share T(i, o) of it leaves
//! spread uniformly over output bin o (density T·Eᵢ/wₒ), so its XYZ is
//! T(i, o)·Eᵢ·∫_bin o c̄ dλ / (wₒ·∫ȳI dλ), with the same white normalisation as reflectance.

use thiserror::Error;

use super::cmf::Cmf;
use super::image::{Quantity, SpectralImage, XyzImage};
use super::method::IntegrationMethod;
use super::spectrum::{integrate_product, PiecewiseLinear};
use super::xyz::{integrate, SampleReport};

/// Why a bispectral image was refused.
#[derive(Debug, Error, PartialEq)]
pub enum BispectralError {
    /// The diagonal must be a reflectance image.
    #[error("the bispectral diagonal must be a reflectance image")]
    NotReflectance,
    /// An entry names a band the diagonal does not have.
    #[error("reradiation entry {index} names band {band}, but there are only {bands} bands")]
    BandOutOfRange { index: usize, band: usize, bands: usize },
    /// The values do not fill pixels × entries.
    #[error("reradiation data has {found} values, expected {expected}")]
    DataLength { expected: usize, found: usize },
}

/// A reflectance image plus its off-diagonal reradiation terms.
#[derive(Debug, Clone, PartialEq)]
pub struct BispectralImage {
    diagonal: SpectralImage,
    /// (input band, output band) of each off-diagonal term, indices into the diagonal's bins.
    entries: Vec<(usize, usize)>,
    /// `values[pixel·entries + e]`, unitless.
    values: Vec<f32>,
}

impl BispectralImage {
    /// Validates sizes and band indices.
    pub fn new(
        diagonal: SpectralImage,
        entries: Vec<(usize, usize)>,
        values: Vec<f32>,
    ) -> Result<Self, BispectralError> {
        if diagonal.quantity() != Quantity::Reflectance {
            return Err(BispectralError::NotReflectance);
        }
        let bands = diagonal.bins().len();
        for (index, &(i, o)) in entries.iter().enumerate() {
            if let Some(band) = [i, o].into_iter().find(|&b| b >= bands) {
                return Err(BispectralError::BandOutOfRange { index, band, bands });
            }
        }
        let expected = diagonal.width() * diagonal.height() * entries.len();
        if values.len() != expected {
            return Err(BispectralError::DataLength { expected, found: values.len() });
        }
        Ok(Self { diagonal, entries, values })
    }

    /// The plain reflectance part T(λ, λ).
    pub fn diagonal(&self) -> &SpectralImage {
        &self.diagonal
    }

    /// (input band, output band) of each off-diagonal term.
    pub fn entries(&self) -> &[(usize, usize)] {
        &self.entries
    }

    /// Off-diagonal values, pixel-interleaved.
    pub fn values(&self) -> &[f32] {
        &self.values
    }
}

/// XYZ under `illuminant` (white reflector Y = 1) and the share of the image's total Y that
/// fluorescence contributes (0 when the total is 0).
pub fn integrate_bispectral(
    image: &BispectralImage,
    cmf: &Cmf,
    illuminant: &PiecewiseLinear,
) -> (XyzImage, SampleReport, f64) {
    let diag = &image.diagonal;
    let (mut xyz, mut report) = integrate(diag, &IntegrationMethod::Exact.weights(diag, cmf, Some(illuminant)));
    let weights = fluorescence_weights(image, cmf, illuminant);
    let e = image.entries.len();
    let mut total_y = 0.0f64;
    let mut fluorescent_y = 0.0f64;
    let mut data: Vec<[f32; 3]> = xyz.data().to_vec();
    for (pixel, out) in data.iter_mut().enumerate() {
        let terms = &image.values[pixel * e..(pixel + 1) * e];
        let mut acc = [0.0f64; 3];
        let mut finite = true;
        for (&t, w) in terms.iter().zip(&weights) {
            finite &= t.is_finite();
            report.negative_samples += usize::from(t < 0.0);
            for c in 0..3 {
                acc[c] += f64::from(t) * w[c];
            }
        }
        if !finite {
            if out[1].is_finite() {
                report.nonfinite_pixels += 1;
            }
            *out = [f32::NAN; 3];
            continue;
        }
        if out[1].is_finite() {
            total_y += f64::from(out[1]) + acc[1];
            fluorescent_y += acc[1];
            for c in 0..3 {
                out[c] = (f64::from(out[c]) + acc[c]) as f32;
            }
        }
    }
    xyz = XyzImage::new(xyz.width(), xyz.height(), data).expect("same size as before");
    let share = if total_y != 0.0 { fluorescent_y / total_y } else { 0.0 };
    (xyz, report, share)
}

/// Per off-diagonal term: Eᵢ·∫_bin o c̄ dλ / (wₒ·∫ȳI dλ) (module doc).
fn fluorescence_weights(image: &BispectralImage, cmf: &Cmf, illuminant: &PiecewiseLinear) -> Vec<[f64; 3]> {
    let bins = image.diagonal.bins().as_slice();
    let (lo, hi) = cmf.domain();
    let white_y = integrate_product(&cmf.functions()[1], Some(illuminant), lo, hi);
    let scale = if white_y > 0.0 { 1.0 / white_y } else { 0.0 };
    image
        .entries
        .iter()
        .map(|&(i, o)| {
            let energy = illuminant.integral(bins[i].lo(), bins[i].hi());
            let out = &bins[o];
            cmf.functions().each_ref().map(|f| scale * energy * f.integral(out.lo(), out.hi()) / out.width())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::bins::Bins;
    use crate::core::cmf::Observer;
    use crate::core::illuminant::Illuminant;

    #[test]
    fn a_single_term_matches_a_hand_computation() {
        // Equal-energy light (1 per nm), bins [400, 500] and [500, 600]; T(0 → 1) = 0.5, no diagonal.
        // Energy in bin 0: 100. Output density 0.5·100/100 = 0.5 over [500, 600], so
        // Y = 0.5·∫_500^600 ȳ / ∫_360^830 ȳ.
        let cmf = Observer::Cie1931.cmf();
        let bins = Bins::from_edges(&[400.0, 500.0, 600.0]).unwrap();
        let diag = SpectralImage::new(1, 1, bins, Quantity::Reflectance, vec![0.0, 0.0]).unwrap();
        let img = BispectralImage::new(diag, vec![(0, 1)], vec![0.5]).unwrap();
        let e = Illuminant::E.spectrum().unwrap();
        let (xyz, _, share) = integrate_bispectral(&img, cmf, &e);
        let want = 0.5 * cmf.integral(500.0, 600.0)[1] / cmf.integral(360.0, 830.0)[1];
        assert!((f64::from(xyz.pixel(0, 0).unwrap()[1]) - want).abs() < 1e-6, "{want}");
        assert_eq!(share, 1.0);
    }

    #[test]
    fn bad_entries_are_refused() {
        let bins = Bins::from_edges(&[400.0, 500.0, 600.0]).unwrap();
        let diag = SpectralImage::new(1, 1, bins, Quantity::Reflectance, vec![0.0, 0.0]).unwrap();
        assert_eq!(
            BispectralImage::new(diag.clone(), vec![(0, 2)], vec![0.5]).unwrap_err().to_string(),
            "reradiation entry 0 names band 2, but there are only 2 bands"
        );
        assert_eq!(
            BispectralImage::new(diag, vec![(0, 1)], vec![]).unwrap_err().to_string(),
            "reradiation data has 0 values, expected 1"
        );
    }
}
