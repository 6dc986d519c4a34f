//! The stages themselves, without a cache: XYZ of a source (closed form, bin weights × bands,
//! bispectral, or already colour), and the display stages on XYZ, each timed.

use std::time::{Duration, Instant};

use thiserror::Error;

use crate::core::bispectral::integrate_bispectral;
use crate::core::cmf::Observer;
use crate::core::display::DisplaySettings;
use crate::core::exposure::Exposure;
use crate::core::illuminant::{Illuminant, IlluminantError};
use crate::core::image::{Quantity, SpectralImage, XyzImage};
use crate::core::method::IntegrationMethod;
use crate::core::source::Source;
use crate::core::spectrum::PiecewiseLinear;
use crate::core::xyz::{integrate_with, SampleReport};

/// Why XYZ could not be computed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum XyzError {
    /// Every band lies outside the colour-matching functions: the image would be black.
    #[error(
        "all {bands} bands ({first}–{last} nm) lie outside the {observer} colour-matching functions \
         ({lo}–{hi} nm); the image would be black"
    )]
    BandsOutsideCmf {
        /// Number of bands.
        bands: usize,
        /// Lower edge of the first band, nm.
        first: f64,
        /// Upper edge of the last band, nm.
        last: f64,
        /// The observer's label.
        observer: &'static str,
        /// The CMF table's range, nm.
        lo: f64,
        /// Upper end of that range, nm.
        hi: f64,
    },
    /// The illuminant's spectrum could not be loaded (the message names the file).
    #[error("{0}")]
    Illuminant(IlluminantError),
}

/// Choices that change XYZ (so invalidate the cache).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub struct XyzOptions {
    /// Colour-matching functions.
    pub observer: Observer,
    /// Light for reflectance images (ignored for emissive ones).
    pub illuminant: Illuminant,
    /// How bin weights are computed and accumulated (spectral cubes only; the seed scene is
    /// integrated in closed form).
    pub method: IntegrationMethod,
}

/// How long one stage took.
#[derive(Debug, Clone, PartialEq)]
pub struct StageTime {
    /// What ran, e.g. "integrate 31 bands (exact bin weights)".
    pub stage: String,
    /// Wall time.
    pub duration: Duration,
}

/// XYZ of an input plus what it took to get there.
#[derive(Debug, Clone)]
pub struct XyzStage {
    /// The cached XYZ image.
    pub xyz: XyzImage,
    /// Unusual input samples.
    pub report: SampleReport,
    /// The stages that ran, in order (skipped stages do not appear).
    pub stages: Vec<StageTime>,
    /// Stages this input did not need, with the reason.
    pub skipped: Vec<String>,
}

/// Computes XYZ, running only the stages this source needs.
pub fn compute_xyz(source: &Source, options: &XyzOptions) -> Result<XyzStage, XyzError> {
    let cmf = options.observer.cmf();
    let mut stages = Vec::new();
    let mut skipped = Vec::new();
    let (xyz, report) = match source {
        Source::Seed(scene) => {
            let t = Instant::now();
            let xyz = scene.closed_form_xyz(cmf);
            stages.push(StageTime {
                stage: format!("closed-form XYZ of the seed scene ({})", options.observer.label()),
                duration: t.elapsed(),
            });
            (xyz, SampleReport::default())
        }
        Source::Spectral(image) => {
            check_bins_overlap_cmf(image, options)?;
            match image.quantity() {
                Quantity::Radiance => skipped.push("illuminant (emissive image: radiance is integrated as is)".into()),
                Quantity::Reflectance => skipped.push("fluorescence (no off-diagonal bispectral terms)".into()),
            }
            let t = Instant::now();
            let method = options.method;
            let weights = method.weights(image, cmf, light_for(image, &options.illuminant)?.as_ref());
            let what = match image.quantity() {
                Quantity::Radiance => "K_m·∫c̄".to_string(),
                Quantity::Reflectance => {
                    format!("∫c̄·{} / ∫ȳ·{}, white reflector Y = 1", options.illuminant, options.illuminant)
                }
            };
            stages.push(StageTime {
                stage: format!("bin weights, {} ({what})", options.method.label()),
                duration: t.elapsed(),
            });
            let t = Instant::now();
            let (xyz, report) = integrate_with(image, &weights, options.method.accumulation());
            stages.push(StageTime {
                stage: format!("integrate {} bands ({})", image.bins().len(), options.observer.label()),
                duration: t.elapsed(),
            });
            (xyz, report)
        }
        Source::Bispectral(image) => {
            check_bins_overlap_cmf(image.diagonal(), options)?;
            let t = Instant::now();
            let illuminant = spectrum_of(&options.illuminant)?;
            let (xyz, report, share) = integrate_bispectral(image, cmf, &illuminant);
            stages.push(StageTime {
                stage: format!(
                    "reflectance × {} (white reflector Y = 1) + fluorescence ({} off-diagonal terms, {:.2}% of Y), {} bands ({})",
                    options.illuminant,
                    image.entries().len(),
                    100.0 * share,
                    image.diagonal().bins().len(),
                    options.observer.label()
                ),
                duration: t.elapsed(),
            });
            (xyz, report)
        }
        Source::Colour(xyz) => {
            skipped.push("spectral integration (the image is already colour)".into());
            (xyz.clone(), SampleReport::default())
        }
    };
    Ok(XyzStage { xyz, report, stages, skipped })
}

/// Refuses an image whose bins all lie outside the observer's CMF table: it would be black.
fn check_bins_overlap_cmf(image: &SpectralImage, options: &XyzOptions) -> Result<(), XyzError> {
    let (lo, hi) = options.observer.cmf().domain();
    let bins = image.bins().as_slice();
    if bins.iter().all(|b| b.hi() <= lo || b.lo() >= hi) {
        let first = bins.first().map_or(0.0, |b| b.lo());
        let last = bins.last().map_or(0.0, |b| b.hi());
        return Err(XyzError::BandsOutsideCmf {
            bands: bins.len(),
            first,
            last,
            observer: options.observer.label(),
            lo,
            hi,
        });
    }
    Ok(())
}

/// The light a spectral image is integrated under: none for radiance, the illuminant's spectrum
/// for reflectance (the one place that choice is made; see [`IntegrationMethod::weights`]).
pub fn light_for(image: &SpectralImage, illuminant: &Illuminant) -> Result<Option<PiecewiseLinear>, XyzError> {
    match image.quantity() {
        Quantity::Radiance => Ok(None),
        Quantity::Reflectance => spectrum_of(illuminant).map(Some),
    }
}

fn spectrum_of(illuminant: &Illuminant) -> Result<PiecewiseLinear, XyzError> {
    illuminant.spectrum().map_err(XyzError::Illuminant)
}

/// What the display stages do with `settings`, e.g. "tone (k = 1) + matrix (seed) + …".
pub(super) fn display_stage_name(settings: &DisplaySettings) -> String {
    let exposure = if settings.exposure == Exposure::NONE {
        String::new()
    } else {
        format!("exposure ({} EV, folded into k) + ", settings.exposure)
    };
    format!(
        "{exposure}tone (k = {}) + matrix ({}) + gamut ({}) + transfer ({})",
        settings.k, settings.primaries, settings.gamut, settings.transfer
    )
}
