//! Comparing two images pixel by pixel: one error value per pixel ([`ErrorMap`]) by one of five
//! metrics, on the displayed colours, on XYZ, or on the spectra themselves.
//!
//! Both images must have the same size (and, for the spectral metrics, the same bins); the
//! caller runs both through the same pipeline with the same settings. A pixel that is not finite
//! in either image, or whose metric is undefined there, is NaN in the map: it is counted apart
//! by [`self::error_stats`] and never enters a statistic.

pub mod error_stats;
pub mod heatmap;
pub mod metamerism;

use rayon::prelude::*;
use thiserror::Error;

use super::choice::named_choice;
use super::colour::colorspace::{mul, RgbSpace};
use super::colour::delta_e::{delta_e_2000, lab_from_xyz};
use super::colour::transfer::{srgb_decode, Transfer};
use super::input::Input;
use super::pipeline::{Frame, Request};
use super::render::display::{DisplayImage, DisplaySettings, EXPORT_INVALID};
use super::source::Source;
use super::spectral::bins::Bins;
use super::spectral::image::Quantity;
use super::spectral::image::{SpectralImage, XyzImage};

/// Why two images cannot be compared.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum CompareError {
    /// The images differ in width or height.
    #[error("the images differ in size: A is {}×{}, B is {}×{}", a.0, a.1, b.0, b.1)]
    SizeMismatch { a: (usize, usize), b: (usize, usize) },
    /// A spectral metric on two cubes with different bins.
    #[error("the spectral bands differ: A has {a}, B has {b}")]
    BinsMismatch { a: String, b: String },
    /// A spectral metric on a radiance cube and a reflectance cube.
    #[error("the cubes measure different things: A is {a}, B is {b}")]
    QuantityMismatch { a: &'static str, b: &'static str },
    /// An image too large for the FLIP library (u32 sizes).
    #[error("the images ({width}×{height}) are too large for FLIP")]
    TooLargeForFlip { width: usize, height: usize },
    /// A spectral metric on an image that has no spectra.
    #[error("{metric} needs two spectral cubes, but {which} is {what}")]
    NotSpectral { metric: Metric, which: &'static str, what: &'static str },
    /// Metamerism (one scene under two lights) of an image that is not lit by an illuminant.
    #[error("metamerism needs a reflectance image, but this is {what}")]
    NotReflective { what: &'static str },
}

/// Per-pixel error measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Metric {
    /// CIEDE2000 between the displayed colours as rendered, before 8-bit rounding (CIE
    /// 142-2001). The default: a regression check sees a change smaller than one code, and its
    /// figures move continuously with the input instead of by rounding steps.
    #[default]
    De2000,
    /// CIEDE2000 between the 8-bit codes a PNG or JPEG stores (what FLIP reads, what a monitor
    /// shows): a change that rounds to the same codes is 0.
    De2000Codes,
    /// NVIDIA's ꟻLIP (LDR) between the two displayed 8-bit images.
    Flip,
    /// ‖XYZ_B − XYZ_A‖ / (‖XYZ_A‖ + ε), before tone mapping.
    XyzRel,
    /// Root-mean-square difference of the band values.
    SpectralRmse,
    /// Spectral angle between the two spectra, radians.
    Sam,
}

impl Metric {
    /// Every metric, in help order.
    pub const ALL: [Metric; 6] =
        [Metric::De2000, Metric::De2000Codes, Metric::Flip, Metric::XyzRel, Metric::SpectralRmse, Metric::Sam];

    /// Command-line name.
    pub fn id(self) -> &'static str {
        match self {
            Metric::De2000 => "de2000",
            Metric::De2000Codes => "de2000-8bit",
            Metric::Flip => "flip",
            Metric::XyzRel => "xyz-rel",
            Metric::SpectralRmse => "spectral-rmse",
            Metric::Sam => "sam",
        }
    }

    /// What a value of the metric is, for legends and reports.
    pub fn label(self) -> &'static str {
        match self {
            Metric::De2000 => "ΔE2000 of the displayed colours before 8-bit rounding",
            Metric::De2000Codes => "ΔE2000 of the displayed 8-bit codes",
            Metric::Flip => "FLIP error (0–1) of the displayed images",
            Metric::XyzRel => "relative XYZ error",
            Metric::SpectralRmse => "spectral RMSE (band units)",
            Metric::Sam => "spectral angle (rad)",
        }
    }

    /// Whether the metric reads the spectra (and so needs two cubes with the same bins).
    pub fn is_spectral(self) -> bool {
        matches!(self, Metric::SpectralRmse | Metric::Sam)
    }

    /// The just-noticeable difference, where one is published: ΔE2000 = 1 (the unit the formula
    /// was scaled to, CIE 142-2001; Sharma et al. 2005 pairs 4–6 and 21–24 are ΔE00 = 1 by
    /// design), and 1 % for relative XYZ (Weber's fraction for luminance, Wyszecki & Stiles,
    /// "Color Science", 2nd ed., §7.10). FLIP and the spectral metrics have none.
    pub fn published_jnd(self) -> Option<f64> {
        match self {
            Metric::De2000 | Metric::De2000Codes => Some(1.0),
            Metric::XyzRel => Some(0.01),
            Metric::Flip | Metric::SpectralRmse | Metric::Sam => None,
        }
    }
}

named_choice!(Metric, "metric");

/// One error value per pixel, row-major; NaN where the pixel could not be compared.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorMap {
    width: usize,
    height: usize,
    values: Vec<f32>,
}

impl ErrorMap {
    /// Builds from row-major values; `None` unless there are `width × height` of them.
    pub fn new(width: usize, height: usize, values: Vec<f32>) -> Option<Self> {
        (width.checked_mul(height) == Some(values.len()) && !values.is_empty()).then_some(Self {
            width,
            height,
            values,
        })
    }
    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }
    /// The values, row-major (NaN: not compared).
    pub fn values(&self) -> &[f32] {
        &self.values
    }
}

/// FLIP's default viewing condition: 67 pixels per degree (a 0.7 m view of a 24" 4K monitor).
pub const FLIP_PIXELS_PER_DEGREE: f32 = nv_flip::DEFAULT_PIXELS_PER_DEGREE;

/// The error map of `metric` between two frames of the same pipeline settings, `a` the reference:
/// the displayed colours for ΔE2000 (before or after 8-bit rounding) and FLIP (with `a`'s transfer
/// and primaries), XYZ for the
/// relative error, the opened cubes for the spectral metrics.
pub fn compare_frames(
    metric: Metric,
    a: &Frame<DisplayImage>,
    b: &Frame<DisplayImage>,
) -> Result<ErrorMap, CompareError> {
    check_sizes(a.source.size(), b.source.size())?;
    match metric {
        Metric::De2000 | Metric::De2000Codes => {
            let reading = if metric == Metric::De2000 { Reading::Encoded } else { Reading::Codes8 };
            delta_e_2000_map(&a.image, &b.image, reading, a.settings.transfer, &a.settings.primaries.space())
        }
        Metric::Flip => flip_map(&a.image, &b.image, FLIP_PIXELS_PER_DEGREE),
        Metric::XyzRel => xyz_relative_map(&a.xyz.xyz, &b.xyz.xyz),
        Metric::SpectralRmse | Metric::Sam => {
            let (ca, cb) = (cube(metric, &a.source, "A")?, cube(metric, &b.source, "B")?);
            if metric == Metric::Sam {
                spectral_angle_map(ca, cb)
            } else {
                spectral_rmse_map(ca, cb)
            }
        }
    }
}

/// Whether the spectral metrics can compare `a` with `b`: two cubes of the same size, kind and
/// bins; the error says why not (what A or B is, or both bin lists).
pub fn spectral_metrics_apply(a: &Source, b: &Source) -> Result<(), CompareError> {
    let metric = Metric::SpectralRmse;
    check_spectral_match(cube(metric, a, "A")?, cube(metric, b, "B")?)
}

/// The request for B when A is shown by `a` with the resolved `settings` (A's k, auto or not,
/// and A's exposure, from its file or typed): B's own `EV` attribute is not read, so both
/// images go through exactly the same display stages.
pub fn reference_request(a: &Request, settings: DisplaySettings, b: Input) -> Request {
    Request { input: b, xyz: a.xyz.clone(), settings, exposure_from_file: false }
}

/// The spectral cube of a source, or why a spectral metric cannot read it.
fn cube<'s>(metric: Metric, source: &'s Source, which: &'static str) -> Result<&'s SpectralImage, CompareError> {
    let what = match source {
        Source::Spectral(image) => return Ok(image),
        Source::Seed(_) => "the seed scene (a closed form with no stored bands)",
        Source::Bispectral(_) => "a bispectral image (its fluorescence has no single spectrum per pixel)",
        Source::Colour(_) => "a colour image (RGB or XYZ, no bands)",
        Source::Streamed(_) => "a cube left in its file (open it whole to compare spectra)",
    };
    Err(CompareError::NotSpectral { metric, which, what })
}

/// Whether `source` is lit by the chosen illuminant (a reflectance or bispectral cube, whole or
/// left in its file), so that another light changes it: what metamerism needs.
pub fn reflective(source: &Source) -> Result<(), CompareError> {
    let what = match source {
        Source::Spectral(image) if image.quantity() == Quantity::Reflectance => return Ok(()),
        Source::Bispectral(_) => return Ok(()),
        Source::Streamed(cube) if cube.entries().is_some() || cube.quantity() == Quantity::Reflectance => return Ok(()),
        Source::Spectral(_) | Source::Streamed(_) => "a radiance image (it emits its own light)",
        Source::Seed(_) => "the seed scene (emissive)",
        Source::Colour(_) => "a colour image (RGB or XYZ: no spectra to light)",
    };
    Err(CompareError::NotReflective { what })
}

/// Refuses two images of different sizes, naming both.
pub fn check_sizes(a: (usize, usize), b: (usize, usize)) -> Result<(), CompareError> {
    if a == b {
        Ok(())
    } else {
        Err(CompareError::SizeMismatch { a, b })
    }
}

/// Which values of a displayed image a colour difference reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reading {
    /// The encoded values as rendered (f32, before rounding).
    Encoded,
    /// The 8-bit codes an export stores (`DisplayImage::to_rgb8`), read back as code / 255.
    Codes8,
}

/// CIEDE2000 between the displayed colours of `a` and `b` (both encoded with `transfer` in the
/// RGB space `space`), read as `reading` says: each pixel is decoded to linear RGB, converted to
/// XYZ and to CIELAB relative to the display white (RGB = 1, 1, 1), as
/// [`super::colour::delta_e::mapping_delta_e`] does.
pub fn delta_e_2000_map(
    a: &DisplayImage,
    b: &DisplayImage,
    reading: Reading,
    transfer: Transfer,
    space: &RgbSpace,
) -> Result<ErrorMap, CompareError> {
    check_sizes((a.width(), a.height()), (b.width(), b.height()))?;
    let white = mul(space.xyz_from_rgb(), [1.0; 3]);
    let lab = |encoded: [f64; 3]| {
        let linear = encoded.map(|c| match transfer {
            Transfer::Linear => c,
            Transfer::Srgb => srgb_decode(c),
        });
        lab_from_xyz(mul(space.xyz_from_rgb(), linear), white)
    };
    let read = |image: &DisplayImage| -> Vec<[f64; 3]> {
        match reading {
            Reading::Encoded => image.rgb().iter().map(|p| p.map(f64::from)).collect(),
            Reading::Codes8 => image
                .to_rgb8(EXPORT_INVALID)
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]].map(|v| f64::from(v) / 255.0))
                .collect(),
        }
    };
    let (read_a, read_b) = (read(a), read(b));
    let values = a
        .rgb()
        .par_iter()
        .zip(b.rgb())
        .zip(read_a.par_iter().zip(&read_b))
        .map(|((pa, pb), (va, vb))| {
            if pa.iter().chain(pb).any(|c| !c.is_finite()) {
                f32::NAN
            } else {
                delta_e_2000(lab(*va), lab(*vb)) as f32
            }
        })
        .collect();
    Ok(ErrorMap { width: a.width(), height: a.height(), values })
}

/// FLIP (Andersson et al., "FLIP: A Difference Evaluator for Alternating Images", Proc. ACM
/// Comput. Graph. Interact. Tech. 3(2), 2020) between the 8-bit codes of the two displayed
/// images, through NVIDIA's reference implementation (the `nv-flip` crate), with `a` as the
/// reference and `pixels_per_degree` of visual angle (67: a 0.7 m view of a 24" 4K monitor).
///
/// FLIP reads the codes as sRGB, as a monitor shows them. It filters spatially, so a non-finite
/// pixel (written black, as in exports) also colours its neighbours' errors; it is itself NaN.
pub fn flip_map(a: &DisplayImage, b: &DisplayImage, pixels_per_degree: f32) -> Result<ErrorMap, CompareError> {
    check_sizes((a.width(), a.height()), (b.width(), b.height()))?;
    let too_large = || CompareError::TooLargeForFlip { width: a.width(), height: a.height() };
    let (w, h) =
        (u32::try_from(a.width()).map_err(|_| too_large())?, u32::try_from(a.height()).map_err(|_| too_large())?);
    let reference = nv_flip::FlipImageRgb8::with_data(w, h, &a.to_rgb8(EXPORT_INVALID));
    let test = nv_flip::FlipImageRgb8::with_data(w, h, &b.to_rgb8(EXPORT_INVALID));
    let mut values = nv_flip::flip(reference, test, pixels_per_degree).to_vec();
    for ((v, pa), pb) in values.iter_mut().zip(a.rgb()).zip(b.rgb()) {
        if pa.iter().chain(pb).any(|c| !c.is_finite()) {
            *v = f32::NAN;
        }
    }
    Ok(ErrorMap { width: a.width(), height: a.height(), values })
}

/// Relative XYZ error ‖XYZ_B − XYZ_A‖₂ / (‖XYZ_A‖₂ + ε), with ε = 1 % of A's mean Y over its
/// finite pixels, so that black reference pixels do not divide by zero (the same guard as tev's
/// relative error, there 0.01 in display units). A is the reference.
///
/// Example: A = (1, 1, 1) everywhere, B = (1, 2, 1): ε = 0.01, error = 1 / (√3 + 0.01) = 0.5741.
pub fn xyz_relative_map(a: &XyzImage, b: &XyzImage) -> Result<ErrorMap, CompareError> {
    check_sizes((a.width(), a.height()), (b.width(), b.height()))?;
    let finite = |p: &[f32; 3]| p.iter().all(|c| c.is_finite());
    let (sum, count) =
        a.data().iter().filter(|p| finite(p)).fold((0.0, 0usize), |(s, n), p| (s + f64::from(p[1]), n + 1));
    let epsilon = if count == 0 { 0.0 } else { 0.01 * (sum / count as f64).max(0.0) };
    let values = a
        .data()
        .par_iter()
        .zip(b.data())
        .map(|(pa, pb)| {
            if !finite(pa) || !finite(pb) {
                return f32::NAN;
            }
            let norm = |v: [f64; 3]| v.iter().map(|c| c * c).sum::<f64>().sqrt();
            let (pa, pb) = (pa.map(f64::from), pb.map(f64::from));
            let diff = norm([pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]]);
            let denominator = norm(pa) + epsilon;
            if diff == 0.0 {
                0.0
            } else if denominator > 0.0 {
                (diff / denominator) as f32
            } else {
                f32::NAN
            }
        })
        .collect();
    Ok(ErrorMap { width: a.width(), height: a.height(), values })
}

/// Refuses two cubes that a spectral metric cannot compare: other sizes, other bins (both lists
/// named), or radiance against reflectance.
pub fn check_spectral_match(a: &SpectralImage, b: &SpectralImage) -> Result<(), CompareError> {
    check_sizes((a.width(), a.height()), (b.width(), b.height()))?;
    if a.bins() != b.bins() {
        return Err(CompareError::BinsMismatch { a: describe_bins(a.bins()), b: describe_bins(b.bins()) });
    }
    if a.quantity() != b.quantity() {
        return Err(CompareError::QuantityMismatch { a: a.quantity().wording(), b: b.quantity().wording() });
    }
    Ok(())
}

/// "3 bands [400, 410], [410, 420], [420, 430] nm"; long lists show their first and last three.
pub fn describe_bins(bins: &Bins) -> String {
    let text = |b: &super::spectral::bins::Bin| format!("[{}, {}]", b.lo(), b.hi());
    let all = bins.as_slice();
    let list = if all.len() <= 8 {
        all.iter().map(text).collect::<Vec<_>>().join(", ")
    } else {
        let head: Vec<String> = all[..3].iter().map(text).collect();
        let tail: Vec<String> = all[all.len() - 3..].iter().map(text).collect();
        format!("{}, …, {}", head.join(", "), tail.join(", "))
    };
    format!("{} bands {list} nm", all.len())
}

/// Per-pixel root-mean-square difference of the band values, √(Σᵢ (bᵢ − aᵢ)² / B), in the
/// cubes' own unit (per nm, as stored).
///
/// Example: a = (1, 2, 3), b = (1, 2, 6): √(9 / 3) = √3 = 1.7321.
pub fn spectral_rmse_map(a: &SpectralImage, b: &SpectralImage) -> Result<ErrorMap, CompareError> {
    per_spectrum(a, b, |sa, sb| {
        let sum: f64 = sa.iter().zip(sb).map(|(x, y)| (f64::from(*y) - f64::from(*x)).powi(2)).sum();
        (sum / sa.len() as f64).sqrt()
    })
}

/// Per-pixel spectral angle (Kruse et al., "The spectral image processing system (SIPS)",
/// Remote Sens. Environ. 44, 1993): the angle between the two spectra as vectors, in radians,
/// computed as 2·asin(‖â − b̂‖ / 2) with â, b̂ the unit vectors, which unlike acos(â·b̂) keeps its
/// precision for nearly equal spectra. 0 for two zero spectra; undefined (NaN) when only one is
/// zero.
///
/// Example: a = (1, 0), b = (1, 1): π/4 = 0.7854.
pub fn spectral_angle_map(a: &SpectralImage, b: &SpectralImage) -> Result<ErrorMap, CompareError> {
    per_spectrum(a, b, |sa, sb| {
        let norm = |s: &[f32]| s.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>().sqrt();
        let (na, nb) = (norm(sa), norm(sb));
        match (na == 0.0, nb == 0.0) {
            (true, true) => 0.0,
            (true, false) | (false, true) => f64::NAN,
            (false, false) => {
                let chord: f64 = sa
                    .iter()
                    .zip(sb)
                    .map(|(x, y)| (f64::from(*x) / na - f64::from(*y) / nb).powi(2))
                    .sum::<f64>()
                    .sqrt();
                2.0 * (0.5 * chord).min(1.0).asin()
            }
        }
    })
}

/// Applies `metric` to each pair of pixel spectra; a pixel with a non-finite band is NaN.
fn per_spectrum(
    a: &SpectralImage,
    b: &SpectralImage,
    metric: impl Fn(&[f32], &[f32]) -> f64 + Sync,
) -> Result<ErrorMap, CompareError> {
    check_spectral_match(a, b)?;
    let bands = a.bins().len();
    let values = a
        .data()
        .par_chunks(bands)
        .zip(b.data().par_chunks(bands))
        .map(|(sa, sb)| if sa.iter().chain(sb).any(|v| !v.is_finite()) { f32::NAN } else { metric(sa, sb) as f32 })
        .collect();
    Ok(ErrorMap { width: a.width(), height: a.height(), values })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colour::colorspace::Primaries;
    use crate::core::spectral::image::Quantity;

    fn cube(width: usize, bins: &[(f64, f64)], data: Vec<f32>) -> SpectralImage {
        let bins = Bins::from_limits(bins.iter().copied()).unwrap();
        let height = data.len() / width / bins.len();
        SpectralImage::new(width, height, bins, Quantity::Radiance, data).unwrap()
    }

    const THREE: [(f64, f64); 3] = [(400.0, 410.0), (410.0, 420.0), (420.0, 430.0)];

    #[test]
    fn rmse_and_angle_match_hand_values() {
        // Pixel 0: (1,2,3) vs (1,2,6) → √3. Pixel 1: (1,0,0) vs (1,1,0) → angle π/4, RMSE √(1/3).
        let a = cube(2, &THREE, vec![1.0, 2.0, 3.0, 1.0, 0.0, 0.0]);
        let b = cube(2, &THREE, vec![1.0, 2.0, 6.0, 1.0, 1.0, 0.0]);
        let rmse = spectral_rmse_map(&a, &b).unwrap();
        assert!((f64::from(rmse.values()[0]) - 3f64.sqrt()).abs() < 1e-6);
        assert!((f64::from(rmse.values()[1]) - (1.0f64 / 3.0).sqrt()).abs() < 1e-6);
        let sam = spectral_angle_map(&a, &b).unwrap();
        assert!((f64::from(sam.values()[1]) - std::f64::consts::FRAC_PI_4).abs() < 1e-6);
        // (1,2,3)·(1,2,6) = 23, norms √14 and √41: acos(23/√574) = 0.28386 rad.
        assert!((f64::from(sam.values()[0]) - (23.0 / 574f64.sqrt()).acos()).abs() < 1e-6);
    }

    #[test]
    fn identical_images_give_zero_everywhere() {
        let a = cube(2, &THREE, vec![1.0, 2.0, 3.0, 0.0, 0.0, 0.0]);
        for map in [spectral_rmse_map(&a, &a).unwrap(), spectral_angle_map(&a, &a).unwrap()] {
            assert_eq!(map.values(), [0.0, 0.0]);
        }
        // A scaled spectrum has the same direction: angle 0 to f32 precision.
        let b = cube(2, &THREE, vec![2.0, 4.0, 6.0, 0.0, 0.0, 0.0]);
        assert!(spectral_angle_map(&a, &b).unwrap().values()[0].abs() < 1e-7);
    }

    #[test]
    fn undefined_and_nonfinite_pixels_are_nan() {
        let a = cube(2, &THREE, vec![0.0, 0.0, 0.0, f32::NAN, 1.0, 1.0]);
        let b = cube(2, &THREE, vec![1.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
        assert!(spectral_angle_map(&a, &b).unwrap().values().iter().all(|v| v.is_nan()));
        let rmse = spectral_rmse_map(&a, &b).unwrap();
        assert!((rmse.values()[0] - (1.0f32 / 3.0).sqrt()).abs() < 1e-6 && rmse.values()[1].is_nan());
    }

    #[test]
    fn mismatches_are_refused_naming_both_sides() {
        let a = cube(1, &THREE, vec![1.0; 3]);
        let b = cube(1, &[(400.0, 410.0), (410.0, 420.0)], vec![1.0; 2]);
        assert_eq!(
            spectral_rmse_map(&a, &b).unwrap_err().to_string(),
            "the spectral bands differ: A has 3 bands [400, 410], [410, 420], [420, 430] nm, \
             B has 2 bands [400, 410], [410, 420] nm"
        );
        let wide = cube(3, &THREE, vec![1.0; 9]);
        assert_eq!(
            spectral_angle_map(&a, &wide).unwrap_err().to_string(),
            "the images differ in size: A is 1×1, B is 3×1"
        );
        let reflectance = SpectralImage::new(1, 1, a.bins().clone(), Quantity::Reflectance, vec![1.0; 3]).unwrap();
        assert_eq!(
            check_spectral_match(&a, &reflectance).unwrap_err().to_string(),
            "the cubes measure different things: A is radiance (emissive), B is reflectance (reflective)"
        );
    }

    #[test]
    fn spectral_metrics_need_two_matching_cubes() {
        let a = Source::Spectral(cube(1, &THREE, vec![1.0; 3]));
        assert_eq!(spectral_metrics_apply(&a, &a), Ok(()));
        let two = Source::Spectral(cube(1, &[(400.0, 410.0), (410.0, 420.0)], vec![1.0; 2]));
        assert!(matches!(spectral_metrics_apply(&a, &two), Err(CompareError::BinsMismatch { .. })));
        let seed = Source::Seed(crate::core::spectral::scene::SeedScene::new(1, 1).unwrap());
        assert_eq!(
            spectral_metrics_apply(&a, &seed).unwrap_err().to_string(),
            "spectral-rmse needs two spectral cubes, but B is the seed scene (a closed form with no stored bands)"
        );
    }

    #[test]
    fn the_reference_takes_a_s_settings_and_never_its_own_exposure() {
        use crate::core::colour::exposure::Exposure;
        use crate::core::colour::tonemap::ToneK;
        let a = Request {
            input: Input::default(),
            xyz: Default::default(),
            settings: DisplaySettings::seed_page(ToneK::new(1.0).unwrap()),
            exposure_from_file: true,
        };
        let resolved = DisplaySettings { exposure: Exposure::new(2.0).unwrap(), ..a.settings };
        let b = reference_request(&a, resolved, Input::file("b.exr"));
        assert_eq!((b.input, b.settings, b.exposure_from_file), (Input::file("b.exr"), resolved, false));
        assert_eq!(b.xyz, a.xyz);
    }

    #[test]
    fn long_bin_lists_are_shortened() {
        let bins = Bins::uniform(400.0, 500.0, 10.0).unwrap();
        assert_eq!(
            describe_bins(&bins),
            "10 bands [400, 410], [410, 420], [420, 430], …, [470, 480], [480, 490], [490, 500] nm"
        );
    }

    #[test]
    fn xyz_relative_error_matches_the_hand_value() {
        // ε = 0.01 × mean Y of A = 0.01 × (1 + 0)/2 = 0.005.
        let a = XyzImage::new(3, 1, vec![[1.0; 3], [0.0; 3], [f32::NAN; 3]]).unwrap();
        let b = XyzImage::new(3, 1, vec![[1.0, 2.0, 1.0], [0.0, 0.5, 0.0], [1.0; 3]]).unwrap();
        let map = xyz_relative_map(&a, &b).unwrap();
        assert!((f64::from(map.values()[0]) - 1.0 / (3f64.sqrt() + 0.005)).abs() < 1e-6);
        assert!((f64::from(map.values()[1]) - 0.5 / 0.005).abs() < 1e-3);
        assert!(map.values()[2].is_nan());
        assert_eq!(xyz_relative_map(&a, &a).unwrap().values()[..2], [0.0, 0.0]);
    }

    fn display(rgb: Vec<[f32; 3]>) -> DisplayImage {
        DisplayImage::new(rgb.len(), 1, rgb).unwrap()
    }

    #[test]
    fn delta_e_reads_the_displayed_colours() {
        // sRGB-encoded white vs mid grey code 0.5 (linear 0.21404): L* 100 vs 53.389 (the grey's
        // Y is 0.21404, L* = 116·Y^(1/3) − 16); neutral, so ΔE2000 is the weighted ΔL only:
        // S_L = 1 + 0.015·(76.69 − 50)² / √(20 + (76.69 − 50)²) = 1.3902, ΔE = 46.611 / 1.3902.
        let space = Primaries::Srgb.space();
        let a = display(vec![[1.0; 3], [0.5; 3], [f32::NAN; 3]]);
        let b = display(vec![[0.5; 3], [0.5; 3], [0.5; 3]]);
        let map = delta_e_2000_map(&a, &b, Reading::Encoded, Transfer::Srgb, &space).unwrap();
        let neutral = |grey: f64| {
            let l_grey = 116.0 * srgb_decode(grey).cbrt() - 16.0;
            let l_mean: f64 = 0.5 * (100.0 + l_grey);
            let s_l = 1.0 + 0.015 * (l_mean - 50.0).powi(2) / (20.0 + (l_mean - 50.0).powi(2)).sqrt();
            (100.0 - l_grey) / s_l
        };
        assert!((f64::from(map.values()[0]) - neutral(0.5)).abs() < 1e-3, "{}", map.values()[0]);
        assert_eq!(map.values()[1], 0.0);
        assert!(map.values()[2].is_nan());
        // The 8-bit reading sees 0.5 as code 128, 128/255 = 0.50196.
        let codes = delta_e_2000_map(&a, &b, Reading::Codes8, Transfer::Srgb, &space).unwrap();
        assert!((f64::from(codes.values()[0]) - neutral(128.0 / 255.0)).abs() < 1e-3, "{}", codes.values()[0]);
        assert!(codes.values()[2].is_nan());
    }

    #[test]
    fn a_change_below_one_code_is_seen_only_before_rounding() {
        let space = Primaries::Srgb.space();
        let (a, b) = (display(vec![[0.5; 3]]), display(vec![[0.501; 3]]));
        let encoded = delta_e_2000_map(&a, &b, Reading::Encoded, Transfer::Srgb, &space).unwrap();
        assert!(encoded.values()[0] > 0.05, "{}", encoded.values()[0]);
        let codes = delta_e_2000_map(&a, &b, Reading::Codes8, Transfer::Srgb, &space).unwrap();
        assert_eq!(codes.values()[0], 0.0, "0.5 and 0.501 are both code 128");
    }

    #[test]
    fn flip_of_equal_images_is_zero_and_grows_with_the_difference() {
        let a = DisplayImage::new(8, 8, vec![[0.5; 3]; 64]).unwrap();
        let map = flip_map(&a, &a, 67.0).unwrap();
        assert!(map.values().iter().all(|v| *v == 0.0));
        let mut changed = a.rgb().to_vec();
        changed[27] = [1.0, 0.0, 0.0];
        let b = DisplayImage::new(8, 8, changed).unwrap();
        let map = flip_map(&a, &b, 67.0).unwrap();
        let worst = map.values().iter().copied().fold(0.0f32, f32::max);
        assert!(worst > 0.1 && worst <= 1.0, "{worst}");
        assert!(map.values()[27] == worst, "the changed pixel has the largest error");
        let small = display(vec![[0.0; 3]; 2]);
        assert!(matches!(flip_map(&a, &small, 67.0), Err(CompareError::SizeMismatch { .. })));
    }
}
