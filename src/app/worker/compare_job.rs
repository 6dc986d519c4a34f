//! The worker's half of a comparison: the reference image B runs through its own [`Pipeline`]
//! (its own stage cache, so a slider move re-renders both images without integrating either
//! again) with A's resolved settings (`core::compare::reference_request`), and the error map of
//! the chosen metric between the two becomes a heat-map texture and its statistics.
//!
//! Whatever goes wrong with B (it does not open, its size differs, it was cancelled) is an error
//! of the reference only: A's frame still arrives, and the window keeps the previous reference.

use std::sync::Arc;
use std::time::{Duration, Instant};

use egui::{Color32, ColorImage};
use rayon::prelude::*;
use thiserror::Error;

use crate::app::image_texture::NONFINITE_MARKER;
use crate::app::tile_source::ImagePyramid;
use crate::core::compare::error_stats::{error_stats, ErrorStats};
use crate::core::compare::heatmap::HeatScale;
use crate::core::compare::{
    check_sizes, compare_frames, reference_request, spectral_metrics_apply, CompareError, ErrorMap, Metric,
};
use crate::core::input::Input;
use crate::core::pipeline::{Frame, Pipeline, PipelineError, PipelineStats, Request, XyzStage};
use crate::core::render::display::{DisplayImage, DisplaySettings};
use crate::core::source::Source;

/// What a job compares its image A with.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareRequest {
    /// The reference image B.
    pub reference: Input,
    /// The metric of the difference view and the statistics.
    pub metric: Metric,
}

/// B as the worker sends it with A's frame.
#[derive(Debug, Clone)]
pub struct ReferenceFrame {
    /// The image B.
    pub input: Input,
    /// The settings B was shown with: A's.
    pub settings: DisplaySettings,
    /// B's texture pixels (non-finite pixels magenta, as A's).
    pub texture: Arc<ColorImage>,
    /// The same pixels and their halvings, in the texture's tiles (`None`: an empty image).
    pub pyramid: Option<Arc<ImagePyramid>>,
    /// B's cached XYZ, for the inspector.
    pub xyz: Arc<XyzStage>,
    /// B's opened source, for the inspector's spectrum.
    pub source: Arc<Source>,
    /// Opening and integrating B for this frame; `None` when its cache was used.
    pub integrate: Option<Duration>,
    /// The reference pipeline's counts after this frame.
    pub pipeline_stats: PipelineStats,
    /// The difference of A and B, or why the metric cannot compare them.
    pub difference: Result<Difference, Arc<MetricRefused>>,
}

/// Why there is no reference frame: an error of B only (A's frame still arrives).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReferenceError {
    /// The user cancelled while B was loading.
    #[error("cancelled loading the reference {0}")]
    Cancelled(Input),
    /// B (or A's display image) could not be made.
    #[error("cannot compare with {reference}")]
    Pipeline { reference: Input, source: PipelineError },
    /// A and B have different sizes.
    #[error("cannot compare {image} with the reference {reference}")]
    Sizes { image: Input, reference: Input, source: CompareError },
}

/// Why the chosen metric cannot compare A and B (the images themselves are shown).
#[derive(Debug, Error)]
#[error("{}", .metric.label())]
pub struct MetricRefused {
    /// The metric asked for.
    pub metric: Metric,
    /// Why it does not apply.
    pub source: CompareError,
}

/// The error map of A against B by one metric, as a picture and as figures.
#[derive(Debug, Clone)]
pub struct Difference {
    /// The metric.
    pub metric: Metric,
    /// What the map shows, as the legend and the status bar name it (the metric's label, or
    /// the metamerism view's two lights).
    pub title: String,
    /// One value per pixel (NaN: not compared), for the inspector.
    pub map: Arc<ErrorMap>,
    /// Mean, median, p95, p99, max and the share above the metric's published JND.
    pub stats: ErrorStats,
    /// The colour scale: 0 to the largest error (1 when every error is 0).
    pub scale: HeatScale,
    /// The map in viridis, white where not compared.
    pub texture: Arc<ColorImage>,
    /// The same pixels and their halvings, in the texture's tiles.
    pub pyramid: Option<Arc<ImagePyramid>>,
    /// Computing the display images, the map, its figures and its picture.
    pub duration: Duration,
}

/// Renders B for `compare` as A was rendered by `a_request` with the resolved `a_settings`,
/// and the difference, both cut in tiles of `tile_side`. The error is shared, as the frame that
/// carries it is (and it stays one pointer wide).
pub fn process(
    compare: &CompareRequest,
    (a_request, a_settings): (&Request, DisplaySettings),
    (a, b): (&mut Pipeline, &mut Pipeline),
    tile_side: usize,
) -> Result<ReferenceFrame, Arc<ReferenceError>> {
    let reference = &compare.reference;
    let failed = |source: PipelineError| {
        Arc::new(match source {
            PipelineError::Cancelled => ReferenceError::Cancelled(reference.clone()),
            source => ReferenceError::Pipeline { reference: reference.clone(), source },
        })
    };
    let (a_source, _) = a.source(&a_request.input).map_err(failed)?;
    let (opens, opening) = (b.stats().opens, Instant::now());
    let (b_source, _) = b.source(reference).map_err(failed)?;
    let open = (b.stats().opens != opens).then(|| opening.elapsed());
    check_sizes(a_source.size(), b_source.size()).map_err(|source| {
        Arc::new(ReferenceError::Sizes { image: a_request.input.clone(), reference: reference.clone(), source })
    })?;
    let b_request = reference_request(a_request, a_settings, reference.clone());
    let started = Instant::now();
    let frame_a = a.display_image(a_request).map_err(failed)?;
    let frame_b = b.display_image(&b_request).map_err(failed)?;
    let integrate = frame_b.before_display().into_iter().chain(open).reduce(|x, y| x + y);
    let rgba = frame_b.image.to_rgba8(NONFINITE_MARKER);
    let texture = Arc::new(ColorImage::from_rgba_unmultiplied([frame_b.image.width(), frame_b.image.height()], &rgba));
    let difference = error_map(compare.metric, &frame_a, &frame_b)
        .map_err(|source| Arc::new(MetricRefused { metric: compare.metric, source }))
        .map(|map| difference(compare.metric, compare.metric.label().to_string(), map, started, tile_side));
    let pyramid = ImagePyramid::build(Arc::clone(&texture), tile_side).map(Arc::new);
    Ok(ReferenceFrame {
        input: reference.clone(),
        settings: frame_b.settings,
        texture,
        pyramid,
        xyz: frame_b.xyz,
        integrate,
        source: frame_b.source,
        pipeline_stats: b.stats(),
        difference,
    })
}

/// The error map of `metric` between the image `a` and the reference `b`. The reference is the
/// metric's reference (FLIP's, and the denominator of the relative XYZ error); refusals name A
/// and B as the window does.
fn error_map(metric: Metric, a: &Frame<DisplayImage>, b: &Frame<DisplayImage>) -> Result<ErrorMap, CompareError> {
    if metric.is_spectral() {
        spectral_metrics_apply(&a.source, &b.source)?;
    }
    compare_frames(metric, b, a)
}

/// The figures and the picture of `map`, a map of `metric` showing `title`: every heat map the
/// window draws (a comparison's, the metamerism view's) is made here.
pub(super) fn difference(
    metric: Metric,
    title: String,
    map: ErrorMap,
    started: Instant,
    tile_side: usize,
) -> Difference {
    let stats = error_stats(&map, metric.published_jnd());
    let scale = HeatScale::new(stats.max).or_else(|_| HeatScale::new(1.0)).expect("1 is a positive finite scale");
    let texture = Arc::new(heat_texture(&map, scale));
    let pyramid = ImagePyramid::build(Arc::clone(&texture), tile_side).map(Arc::new);
    Difference { metric, title, map: Arc::new(map), stats, scale, texture, pyramid, duration: started.elapsed() }
}

/// `map` in the colours of `scale` (viridis; white where not compared).
pub fn heat_texture(map: &ErrorMap, scale: HeatScale) -> ColorImage {
    let pixels = map
        .values()
        .par_iter()
        .map(|v| {
            let [r, g, b] = scale.colour(f64::from(*v));
            Color32::from_rgb(r, g, b)
        })
        .collect();
    let (w, h) = (map.width(), map.height());
    ColorImage { size: [w, h], source_size: egui::vec2(w as f32, h as f32), pixels }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::core::colour::tonemap::ToneK;
    use crate::core::compare::heatmap::NOT_COMPARED;
    use crate::core::pipeline::XyzOptions;
    use crate::core::readable::CauseChain;
    use crate::core::spectral::scene::SeedScene;

    fn seed(width: usize, height: usize) -> Input {
        Input::Seed { size: SeedScene::new(width, height).unwrap() }
    }

    fn request(input: Input) -> Request {
        Request {
            input,
            xyz: XyzOptions::default(),
            settings: DisplaySettings::seed_page(ToneK::new(1.0).unwrap()),
            exposure_from_file: true,
        }
    }

    #[test]
    fn a_against_itself_is_zero_and_a_new_k_integrates_neither() {
        let (mut a, mut b) = (Pipeline::new(), Pipeline::new());
        let compare = CompareRequest { reference: seed(16, 8), metric: Metric::De2000 };
        let first = request(seed(16, 8));
        let frame = process(&compare, (&first, first.settings), (&mut a, &mut b), 64).unwrap();
        let difference = frame.difference.as_ref().unwrap();
        assert_eq!((difference.stats.mean, difference.stats.max, difference.stats.invalid), (0.0, 0.0, 0));
        assert!(frame.integrate.is_some(), "B opened and integrated once");
        let k = DisplaySettings::seed_page(ToneK::new(0.01).unwrap());
        let again = process(&compare, (&Request { settings: k, ..first }, k), (&mut a, &mut b), 64).unwrap();
        assert_eq!(again.integrate, None, "a k change reuses B's XYZ");
        assert_eq!((again.pipeline_stats.opens, again.pipeline_stats.integrations), (1, 1));
        assert_eq!((a.stats().opens, a.stats().integrations), (1, 1));
        assert_eq!(again.settings.k.get(), 0.01, "B follows A's k");
    }

    #[test]
    fn a_reference_of_another_size_is_refused_naming_both_sizes() {
        let (mut a, mut b) = (Pipeline::new(), Pipeline::new());
        let compare = CompareRequest { reference: seed(4, 2), metric: Metric::De2000 };
        let a_request = request(seed(8, 8));
        let error = process(&compare, (&a_request, a_request.settings), (&mut a, &mut b), 64).unwrap_err();
        assert!(matches!(*error, ReferenceError::Sizes { .. }), "{error:?}");
        let text = CauseChain(&*error).to_string();
        assert!(
            text.starts_with("cannot compare seed scene 8x8 with the reference seed scene 4x2: ")
                && text.contains("A is 8×8, B is 4×2"),
            "{text}"
        );
        assert_eq!(b.stats().integrations, 0, "refused before integrating B");
    }

    #[test]
    fn the_heat_texture_is_viridis_and_white_where_not_compared() {
        let map = ErrorMap::new(3, 1, vec![0.0, 2.0, f32::NAN]).unwrap();
        let image = heat_texture(&map, HeatScale::new(2.0).unwrap());
        let rgb = |c: Color32| [c.r(), c.g(), c.b()];
        // matplotlib's viridis runs from #440154 to #fde725.
        assert_eq!(
            image.pixels.iter().map(|c| rgb(*c)).collect::<Vec<_>>(),
            [[0x44, 0x01, 0x54], [0xfd, 0xe7, 0x25], NOT_COMPARED]
        );
    }
}
