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

use super::bins::Bins;
use super::cmf::Cmf;
use super::method::{Accumulation, IntegrationMethod};
use super::spectrum::{integrate_product, PiecewiseLinear};
use super::xyz::{integrate, PixelIntegrator, RowKernel, SampleReport};
use crate::core::spectral::image::{Quantity, SpectralImage, XyzImage};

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
    let (xyz, mut report) = integrate(diag, &IntegrationMethod::Exact.weights(diag, cmf, Some(illuminant)));
    let weights = fluorescence_weights(diag.bins(), &image.entries, cmf, illuminant);
    let e = image.entries.len();
    let mut y = FluorescentY::default();
    let mut data: Vec<[f32; 3]> = xyz.data().to_vec();
    for (pixel, out) in data.iter_mut().enumerate() {
        add_fluorescence(out, &image.values[pixel * e..(pixel + 1) * e], &weights, &mut report, &mut y);
    }
    let xyz = XyzImage::new(xyz.width(), xyz.height(), data)
        .expect("the same width, height and pixel count as the XYZ image it copies");
    (xyz, report, y.share())
}

/// The total Y of finite pixels and fluorescence's part of it, summed while integrating.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FluorescentY {
    /// Σ Y (reflected + reradiated).
    pub total: f64,
    /// Σ Y of the reradiated light.
    pub fluorescent: f64,
}

impl FluorescentY {
    /// The share of the total that fluorescence contributes (0 when the total is 0).
    pub fn share(self) -> f64 {
        if self.total != 0.0 {
            self.fluorescent / self.total
        } else {
            0.0
        }
    }

    /// The sums of two parts of an image together.
    pub fn merge(self, other: FluorescentY) -> FluorescentY {
        FluorescentY { total: self.total + other.total, fluorescent: self.fluorescent + other.fluorescent }
    }
}

/// Adds one pixel's reradiated light (its off-diagonal `terms`) to its reflected XYZ `out`: the
/// one per-pixel step of the whole-image path above and of a bispectral file integrated while
/// it is decoded. A non-finite term makes the pixel NaN.
pub fn add_fluorescence(
    out: &mut [f32; 3],
    terms: &[f32],
    weights: &[[f64; 3]],
    report: &mut SampleReport,
    y: &mut FluorescentY,
) {
    let mut acc = [0.0f64; 3];
    let mut finite = true;
    for (&t, w) in terms.iter().zip(weights) {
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
        return;
    }
    if out[1].is_finite() {
        y.total += f64::from(out[1]) + acc[1];
        y.fluorescent += acc[1];
        for c in 0..3 {
            out[c] = (f64::from(out[c]) + acc[c]) as f32;
        }
    }
}

/// The per-row step of a bispectral file integrated while it is decoded: each pixel holds its
/// diagonal bands, then its off-diagonal terms; the diagonal goes through the exact reflective
/// weights and the terms through [`add_fluorescence`], as in [`integrate_bispectral`].
#[derive(Debug, Clone)]
pub struct BispectralKernel {
    diagonal: PixelIntegrator,
    weights: Vec<[f64; 3]>,
}

impl BispectralKernel {
    /// The kernel for a diagonal of `bins` with off-diagonal `entries` under `illuminant`.
    pub fn new(bins: &Bins, entries: &[(usize, usize)], cmf: &Cmf, illuminant: &PiecewiseLinear) -> Self {
        let weights = IntegrationMethod::Exact.weights_for_bins(bins, cmf, Some(illuminant));
        let diagonal = PixelIntegrator::new(&weights, Accumulation::F64);
        Self { diagonal, weights: fluorescence_weights(bins, entries, cmf, illuminant) }
    }
}

impl RowKernel for BispectralKernel {
    type Totals = (SampleReport, FluorescentY);

    fn values_per_pixel(&self) -> usize {
        self.diagonal.bands() + self.weights.len()
    }

    fn integrate_row(&self, pixels: &[f32], out: &mut [[f32; 3]]) -> (SampleReport, FluorescentY) {
        let (bands, stride) = (self.diagonal.bands(), self.values_per_pixel());
        let mut report = self.diagonal.integrate_pixels(pixels, stride, out);
        let mut y = FluorescentY::default();
        for (o, pixel) in out.iter_mut().zip(pixels.chunks_exact(stride)) {
            add_fluorescence(o, &pixel[bands..], &self.weights, &mut report, &mut y);
        }
        (report, y)
    }

    fn merge(a: Self::Totals, b: Self::Totals) -> Self::Totals {
        (a.0.merge(b.0), a.1.merge(b.1))
    }
}

/// Per off-diagonal term `(i, o)` of `entries`: Eᵢ·∫_bin o c̄ dλ / (wₒ·∫ȳI dλ) (module doc).
pub fn fluorescence_weights(
    bins: &Bins,
    entries: &[(usize, usize)],
    cmf: &Cmf,
    illuminant: &PiecewiseLinear,
) -> Vec<[f64; 3]> {
    let bins = bins.as_slice();
    let (lo, hi) = cmf.domain();
    let white_y = integrate_product(&cmf.functions()[1], Some(illuminant), lo, hi);
    let scale = if white_y > 0.0 { 1.0 / white_y } else { 0.0 };
    entries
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
    use crate::core::spectral::bins::Bins;
    use crate::core::spectral::cmf::Observer;
    use crate::core::spectral::illuminant::Illuminant;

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
