//! Spectral → CIE XYZ by precomputed bin weights: XYZ = W·L per pixel.
//!
//! Samples are stored as f32; each pixel's dot product accumulates in f64, so long band lists
//! (hundreds of 1 nm bins) lose no precision. A pixel with any NaN/±∞ sample becomes a NaN XYZ
//! pixel and is counted, so one bad sample never poisons the rest of the image.

use rayon::prelude::*;

use super::method::{Accumulation, XyzWeights};
use crate::core::spectral::image::{SpectralImage, XyzImage};

mod planar;

/// Counts of unusual input samples found while integrating.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SampleReport {
    /// Pixels with at least one NaN or ±∞ sample (they become NaN XYZ).
    pub nonfinite_pixels: usize,
    /// Samples below zero (kept: negative radiance is noise the user may want to see).
    pub negative_samples: usize,
}

/// Integrates every pixel: `XYZ = Σ_b weights[b]·L_b`, accumulated in f64.
pub fn integrate(image: &SpectralImage, weights: &XyzWeights) -> (XyzImage, SampleReport) {
    integrate_with(image, weights, Accumulation::F64)
}

/// Lanes per accumulator: the band loop is split into this many independent partial sums, so the
/// compiler can keep them in SIMD registers (a strict left-to-right sum cannot be vectorised).
const LANES: usize = 8;

/// Integrates every pixel with the chosen accumulator precision.
///
/// Layout (chosen by `benches/xyz.rs`): the cube stays band-interleaved and each pixel's dot
/// product runs over [`LANES`] partial sums per channel; rows are split across threads by rayon.
pub fn integrate_with(
    image: &SpectralImage,
    weights: &XyzWeights,
    accumulation: Accumulation,
) -> (XyzImage, SampleReport) {
    let bands = image.bins().len();
    assert_eq!(weights.weights.len(), bands, "weights were built for this image's bins");
    let width = image.width();
    let integrator = PixelIntegrator::new(weights, accumulation);
    let mut data = vec![[0.0f32; 3]; width * image.height()];
    // About 64 k samples per task: enough work to amortise rayon, small enough to balance 2+ cores.
    let rows_per_task = (65_536 / (width * bands).max(1)).max(1);
    let report = data
        .par_chunks_mut(width * rows_per_task)
        .zip(image.data().par_chunks(width * bands * rows_per_task))
        .map(|(out, input)| integrator.integrate_pixels(input, bands, out))
        .reduce(SampleReport::default, SampleReport::merge);
    let xyz = XyzImage::new(width, image.height(), data).expect("same size as the spectral image");
    (xyz, report)
}

impl SampleReport {
    /// The counts of two parts of an image together.
    pub fn merge(self, other: SampleReport) -> SampleReport {
        SampleReport {
            nonfinite_pixels: self.nonfinite_pixels + other.nonfinite_pixels,
            negative_samples: self.negative_samples + other.negative_samples,
        }
    }
}

/// The one per-pixel kernel `XYZ = Σ_b weights[b]·L_b`, shared by the whole-cube path above and
/// the paths that integrate a file's blocks while they are decoded, so both give the same bits.
///
/// A non-finite sample always makes the sum non-finite (NaN·w, ±∞·w and ±∞·0 = NaN propagate),
/// so the finiteness of each pixel is checked once on its sum, not per sample.
#[derive(Debug, Clone)]
pub struct PixelIntegrator {
    planar: PlanarWeights,
    accumulation: Accumulation,
}

impl PixelIntegrator {
    /// The kernel for these weights and accumulator precision.
    pub fn new(weights: &XyzWeights, accumulation: Accumulation) -> Self {
        Self { planar: PlanarWeights::new(&weights.weights), accumulation }
    }

    /// How many bands each pixel has.
    pub fn bands(&self) -> usize {
        self.planar.f64s[0].len()
    }

    /// Writes the XYZ of `out.len()` pixels; pixel `i` is `pixels[i·stride..]`, whose first
    /// [`Self::bands`] values are its bands (the rest, e.g. bispectral terms, are skipped).
    pub fn integrate_pixels(&self, pixels: &[f32], stride: usize, out: &mut [[f32; 3]]) -> SampleReport {
        let bands = self.bands();
        let mut report = SampleReport::default();
        for (o, pixel) in out.iter_mut().zip(pixels.chunks_exact(stride)) {
            let pixel = &pixel[..bands];
            let (xyz, negative) = match self.accumulation {
                Accumulation::F64 => dot_f64(pixel, &self.planar),
                Accumulation::F32 => dot_f32(pixel, &self.planar),
            };
            report.negative_samples += negative;
            *o = report.checked(xyz);
        }
        report
    }

    /// Writes the XYZ of `out.len()` pixels whose bands are planes, the same bits as
    /// [`Self::integrate_pixels`] of the interleaved pixels: `load(b, x, samples)` writes band
    /// `b` of pixels `x..x + samples.len()` into `samples`.
    pub fn integrate_planes(&self, load: impl FnMut(usize, usize, &mut [f32]), out: &mut [[f32; 3]]) -> SampleReport {
        planar::integrate_planes(&self.planar, self.accumulation, load, out)
    }

    /// [`Self::integrate_planes`] of pixels whose band `b` is `rows[b]`, `out.len()` samples
    /// each: read in place, the same bits.
    pub fn integrate_rows(&self, rows: &[&[f32]], out: &mut [[f32; 3]]) -> SampleReport {
        planar::integrate_rows(&self.planar, self.accumulation, rows, out)
    }
}

impl SampleReport {
    /// `xyz` when it is finite, else a NaN pixel, counted.
    fn checked(&mut self, xyz: [f32; 3]) -> [f32; 3] {
        if xyz.iter().all(|c| c.is_finite()) {
            xyz
        } else {
            self.nonfinite_pixels += 1;
            [f32::NAN; 3]
        }
    }
}

/// What turns one row of decoded pixels into XYZ, for a reader that integrates blocks while it
/// decodes them on several threads: the per-row step and how its totals add up.
pub trait RowKernel: Sync {
    /// What the rows count (sample reports, sums), added up over the image.
    type Totals: Default + Send;

    /// Values per pixel the rows hold.
    fn values_per_pixel(&self) -> usize;

    /// Writes the XYZ of `out.len()` pixels of [`Self::values_per_pixel`] values each.
    fn integrate_row(&self, pixels: &[f32], out: &mut [[f32; 3]]) -> Self::Totals;

    /// The totals of two parts of the image together.
    fn merge(a: Self::Totals, b: Self::Totals) -> Self::Totals;

    /// When the rows are nothing but bands: the band kernel, and the totals of its sample
    /// report. A reader whose blocks hold each band as its own line may then integrate them
    /// with [`PixelIntegrator::integrate_planes`] instead of interleaving pixels first.
    fn bands_only(&self) -> Option<BandKernel<'_, Self::Totals>> {
        None
    }
}

/// The plain band kernel behind a [`RowKernel`] whose rows are nothing but bands, and how its
/// sample report makes that kernel's totals.
pub struct BandKernel<'k, T> {
    /// The band kernel.
    pub integrator: &'k PixelIntegrator,
    /// The totals of a sample report.
    pub totals: fn(SampleReport) -> T,
}

impl RowKernel for PixelIntegrator {
    type Totals = SampleReport;

    fn values_per_pixel(&self) -> usize {
        self.bands()
    }

    fn integrate_row(&self, pixels: &[f32], out: &mut [[f32; 3]]) -> SampleReport {
        self.integrate_pixels(pixels, self.bands(), out)
    }

    fn merge(a: SampleReport, b: SampleReport) -> SampleReport {
        a.merge(b)
    }

    fn bands_only(&self) -> Option<BandKernel<'_, SampleReport>> {
        Some(BandKernel { integrator: self, totals: |report| report })
    }
}

/// The weights split into one contiguous row per channel, in f64 and f32.
#[derive(Debug, Clone)]
struct PlanarWeights {
    f64s: [Vec<f64>; 3],
    f32s: [Vec<f32>; 3],
}

impl PlanarWeights {
    fn new(weights: &[[f64; 3]]) -> Self {
        let f64s = [0, 1, 2].map(|c| weights.iter().map(|w| w[c]).collect::<Vec<f64>>());
        let f32s = [0, 1, 2].map(|c| weights.iter().map(|w| w[c] as f32).collect::<Vec<f32>>());
        Self { f64s, f32s }
    }
}

/// One pixel's XYZ in f64 partial sums, and its count of negative samples.
#[inline]
fn dot_f64(pixel: &[f32], w: &PlanarWeights) -> ([f32; 3], usize) {
    let [wx, wy, wz] = &w.f64s;
    let mut acc = [[0.0f64; LANES]; 3];
    let mut negative = [0u32; LANES];
    let chunks = pixel.len() / LANES * LANES;
    for b in (0..chunks).step_by(LANES) {
        let v: &[f32; LANES] = pixel[b..b + LANES].try_into().expect("b..b + LANES is LANES long");
        for l in 0..LANES {
            let s = f64::from(v[l]);
            negative[l] += u32::from(v[l] < 0.0);
            acc[0][l] += wx[b + l] * s;
            acc[1][l] += wy[b + l] * s;
            acc[2][l] += wz[b + l] * s;
        }
    }
    let mut sum = acc.map(|a| a.iter().sum::<f64>());
    let mut negative: usize = negative.iter().map(|&n| n as usize).sum();
    for b in chunks..pixel.len() {
        let s = f64::from(pixel[b]);
        negative += usize::from(pixel[b] < 0.0);
        sum[0] += wx[b] * s;
        sum[1] += wy[b] * s;
        sum[2] += wz[b] * s;
    }
    (to_f32_keeping_chromaticity(sum), negative)
}

/// One pixel's XYZ in f32 partial sums, and its count of negative samples.
#[inline]
fn dot_f32(pixel: &[f32], w: &PlanarWeights) -> ([f32; 3], usize) {
    let [wx, wy, wz] = &w.f32s;
    let mut acc = [[0.0f32; LANES]; 3];
    let mut negative = [0u32; LANES];
    let chunks = pixel.len() / LANES * LANES;
    for b in (0..chunks).step_by(LANES) {
        let v: &[f32; LANES] = pixel[b..b + LANES].try_into().expect("b..b + LANES is LANES long");
        for l in 0..LANES {
            negative[l] += u32::from(v[l] < 0.0);
            acc[0][l] += wx[b + l] * v[l];
            acc[1][l] += wy[b + l] * v[l];
            acc[2][l] += wz[b + l] * v[l];
        }
    }
    let mut sum = acc.map(|a| a.iter().sum::<f32>());
    let mut negative: usize = negative.iter().map(|&n| n as usize).sum();
    for b in chunks..pixel.len() {
        negative += usize::from(pixel[b] < 0.0);
        sum[0] += wx[b] * pixel[b];
        sum[1] += wy[b] * pixel[b];
        sum[2] += wz[b] * pixel[b];
    }
    (sum, negative)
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
    use crate::core::spectral::bins::Bins;
    use crate::core::spectral::cmf::Observer;
    use crate::core::spectral::image::Quantity;
    use crate::core::spectral::method::IntegrationMethod;

    fn exact(img: &SpectralImage) -> XyzWeights {
        IntegrationMethod::Exact.weights(img, Observer::Cie1931.cmf(), None)
    }

    #[test]
    fn one_bin_of_unit_density_gives_683_times_the_integral() {
        let bins = Bins::from_limits([(550.0, 551.0)]).unwrap();
        let img = SpectralImage::new(1, 1, bins, Quantity::Radiance, vec![2.0]).unwrap();
        let (xyz, report) = integrate(&img, &exact(&img));
        let want = [0.4411226, 0.99583045, 0.0083925995].map(|v| 2.0 * 683.0 * v);
        for (g, w) in xyz.pixel(0, 0).unwrap().iter().zip(want) {
            assert!((f64::from(*g) - w).abs() < 1e-6 * w, "{g} vs {w}");
        }
        assert_eq!(report, SampleReport::default());
    }

    #[test]
    fn bad_samples_are_counted_not_spread() {
        let bins = Bins::from_limits([(500.0, 510.0), (510.0, 520.0)]).unwrap();
        let data = vec![1.0, f32::NAN, 1.0, -1.0, f32::INFINITY, 0.0];
        let img = SpectralImage::new(3, 1, bins, Quantity::Radiance, data).unwrap();
        let (xyz, report) = integrate(&img, &exact(&img));
        assert!(xyz.pixel(0, 0).unwrap()[1].is_nan());
        assert!(xyz.pixel(1, 0).unwrap()[1].is_finite());
        assert!(xyz.pixel(2, 0).unwrap()[1].is_nan());
        assert_eq!(report, SampleReport { nonfinite_pixels: 2, negative_samples: 1 });
    }

    #[test]
    fn sums_beyond_f32_saturate_and_keep_chromaticity() {
        // 3.4e38 in the 550–551 nm bin: Y = 683·0.99583045·3.4e38 ≈ 2.3e41 overflows f32.
        let bins = Bins::from_limits([(550.0, 551.0)]).unwrap();
        let img = SpectralImage::new(1, 1, bins, Quantity::Radiance, vec![3.4e38]).unwrap();
        let (xyz, report) = integrate(&img, &exact(&img));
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
        let d65 = crate::core::spectral::illuminant::Illuminant::D65.spectrum().unwrap();
        let (xyz, _) = integrate(&img, &IntegrationMethod::Exact.weights(&img, Observer::Cie1931.cmf(), Some(&d65)));
        let [x, y, z] = xyz.pixel(0, 0).unwrap();
        assert!((y - 1.0).abs() < 1e-6);
        // D65 white point, textbook (0.95047, 1, 1.08883); our exact integration of the 5 nm table
        // differs from the 5 nm sum in data/SOURCES.md in the 4th decimal.
        assert!((x - 0.95047).abs() < 1e-3, "{x}");
        assert!((z - 1.08883).abs() < 2e-3, "{z}");
    }

    #[test]
    fn accumulations_agree_over_many_bands() {
        // 500 bins of 0.8 nm over 380–780 nm (500 = 62·8 + 4 exercises the remainder loop) at
        // density 1: Y = 683·∫_380^780 ȳ = 683·106.85639928288 (the table's sum, see bins.rs).
        let bins = Bins::uniform(380.0, 780.0, 0.8).unwrap();
        assert_eq!(bins.len(), 500);
        let img = SpectralImage::new(2, 1, bins, Quantity::Radiance, vec![1.0; 2 * 500]).unwrap();
        let weights = exact(&img);
        for (acc, tol) in [(Accumulation::F64, 1e-7), (Accumulation::F32, 1e-5)] {
            let (xyz, report) = integrate_with(&img, &weights, acc);
            let y = f64::from(xyz.pixel(1, 0).unwrap()[1]);
            assert!((y - 683.0 * 106.85639928288).abs() < tol * y, "{acc:?}: {y}");
            assert_eq!(report, SampleReport::default());
        }
    }

    #[test]
    fn f32_accumulation_counts_like_f64() {
        let bins = Bins::from_limits([(500.0, 510.0), (510.0, 520.0)]).unwrap();
        let data = vec![1.0, f32::NAN, 1.0, -1.0, f32::NEG_INFINITY, 0.0];
        let img = SpectralImage::new(3, 1, bins, Quantity::Radiance, data).unwrap();
        let (xyz, report) = integrate_with(&img, &exact(&img), Accumulation::F32);
        assert!(xyz.pixel(0, 0).unwrap()[0].is_nan() && xyz.pixel(2, 0).unwrap()[2].is_nan());
        assert_eq!(report, SampleReport { nonfinite_pixels: 2, negative_samples: 2 }, "−1 and −∞ are negative");
    }
}
