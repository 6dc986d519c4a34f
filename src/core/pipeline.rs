//! The whole conversion with its stage cache: XYZ is computed once per (image, observer,
//! illuminant); a new k, gamut strategy, primaries or transfer reruns only the display stages.

use std::time::{Duration, Instant};

use super::cmf::Observer;
use super::display::{render, DisplayImage, DisplaySettings, DisplayStats};
use super::illuminant::Illuminant;
use super::image::{Quantity, XyzImage};
use super::method::IntegrationMethod;
use super::source::Source;
use super::xyz::{integrate_with, SampleReport};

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
}

/// Computes XYZ, running only the stages this source needs.
pub fn compute_xyz(source: &Source, options: &XyzOptions) -> Result<XyzStage, String> {
    let cmf = options.observer.cmf();
    let mut stages = Vec::new();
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
            let t = Instant::now();
            let method = options.method;
            let weights = match image.quantity() {
                Quantity::Radiance => method.emissive(image, cmf),
                Quantity::Reflectance => method.reflective(image, cmf, &options.illuminant.spectrum()?),
            };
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
        Source::Colour(xyz) => (xyz.clone(), SampleReport::default()),
    };
    Ok(XyzStage { xyz, report, stages })
}

/// Runs the display stages on cached XYZ and times them.
pub fn render_timed(xyz: &XyzImage, settings: &DisplaySettings) -> (DisplayImage, DisplayStats, StageTime) {
    let t = Instant::now();
    let (image, stats) = render(xyz, settings);
    let stage = StageTime {
        stage: format!(
            "tone (k = {}) + matrix ({}) + gamut ({}) + transfer ({})",
            settings.k, settings.primaries, settings.gamut, settings.transfer
        ),
        duration: t.elapsed(),
    };
    (image, stats, stage)
}
