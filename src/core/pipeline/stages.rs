//! The stages themselves, without a cache: XYZ of a source (closed form, bin weights × bands,
//! bispectral, or already colour), and the display stages on XYZ, each timed.

use std::ops::ControlFlow;
use std::path::Path;
use std::time::{Duration, Instant};

use thiserror::Error;

use super::PipelineError;
use crate::core::colour::exposure::Exposure;
use crate::core::colour::vision::{Vision, VisionStep};
use crate::core::formats::exr::write::WriteOptions;
use crate::core::formats::exr::XyzFileError;
use crate::core::render::display::DisplaySettings;
use crate::core::source::Source;
use crate::core::spectral::bins::Bins;
use crate::core::spectral::bispectral::{integrate_bispectral, BispectralKernel};
use crate::core::spectral::cmf::{Cmf, Observer};
use crate::core::spectral::cone::ConeShift;
use crate::core::spectral::illuminant::{Illuminant, IlluminantError};
use crate::core::spectral::image::{Quantity, SpectralImage, XyzImage};
use crate::core::spectral::method::{IntegrationMethod, XyzWeights};
use crate::core::spectral::spectrum::PiecewiseLinear;
use crate::core::spectral::xyz::{integrate_with, PixelIntegrator, SampleReport};
use crate::core::streamed::{StreamError, StreamedCube};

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
    /// A cube left in its file could not be read while integrating (the message names the file
    /// and the block).
    #[error(transparent)]
    Stream(StreamError),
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
    /// Seen as a colour-deficient observer (`None`: the observer above). For spectra it replaces
    /// the observer by the CIE 2006 cone fundamentals (one cone shifted for an anomalous L or M
    /// cone: a new integration), then a per-pixel step ([`see_xyz`]).
    pub vision: Option<Vision>,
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
    /// The XYZ a perfect white reflector has in this image (Σ of the bin weights under the
    /// illuminant, so exactly what a reflectance of 1 in every band integrates to): the white
    /// chromatic adaptation starts from. `None` for an emissive or colour image.
    pub light_white: Option<[f64; 3]>,
}

impl XyzStage {
    /// A stage that has not integrated yet: a 1×1 black image, nothing ran.
    fn before_integration() -> Self {
        XyzStage {
            xyz: XyzImage::new(1, 1, vec![[0.0; 3]]).expect("a 1×1 image with one triple is valid"),
            report: SampleReport::default(),
            stages: Vec::new(),
            skipped: Vec::new(),
            light_white: None,
        }
    }
}

/// What [`write_streamed_xyz`] wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WrittenXyz {
    /// The file's size in bytes.
    pub bytes: u64,
    /// Width and height of the image.
    pub size: (usize, usize),
    /// Unusual input samples.
    pub report: SampleReport,
}

/// [`integrate_xyz`] of a cube left in its file, written to `path` as an XYZ EXR while the file
/// is read, without the XYZ image ([`StreamedCube::write_xyz`]: the same file
/// [`crate::core::formats::exr::write::write_xyz_exr`] writes from the image, byte for byte),
/// for an emissive or reflective cube seen without a vision; `None`, with nothing read or
/// written, where it cannot be (the image is then integrated and written whole).
pub fn write_streamed_xyz(
    source: &Source,
    options: &XyzOptions,
    path: &Path,
    write: WriteOptions,
) -> Result<Option<WrittenXyz>, PipelineError> {
    let Source::Streamed(cube) = source else { return Ok(None) };
    if options.vision.is_some() || cube.entries().is_some() {
        return Ok(None);
    }
    let kernel = band_kernel(cube, options.observer.cmf(), options, &mut XyzStage::before_integration())?;
    let written = cube.write_xyz(&kernel, path, write).map_err(|e| match e {
        XyzFileError::Read(e) => PipelineError::Xyz(XyzError::Stream(e.into())),
        XyzFileError::Write(e) => PipelineError::Write(e),
    })?;
    Ok(written.map(|(bytes, report)| WrittenXyz { bytes, size: cube.size(), report }))
}

/// The stage's image, so a viewer's XYZ pyramid shares it instead of copying it.
impl AsRef<XyzImage> for XyzStage {
    fn as_ref(&self) -> &XyzImage {
        &self.xyz
    }
}

/// Computes XYZ, running only the stages this source needs.
pub fn compute_xyz(source: &Source, options: &XyzOptions) -> Result<XyzStage, XyzError> {
    compute_xyz_with_progress(source, options, &mut |_| ControlFlow::Continue(()))
}

/// [`compute_xyz`], reporting the fraction of a streamed file read to `on_progress`, which may
/// cancel ([`StreamError::Cancelled`]): [`integrate_xyz`], then [`see_xyz`].
pub fn compute_xyz_with_progress(
    source: &Source,
    options: &XyzOptions,
    on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<XyzStage, XyzError> {
    let integrated = integrate_xyz(source, options, on_progress)?;
    match options.vision {
        None => Ok(integrated),
        Some(_) => see_xyz(source, options, &integrated),
    }
}

/// What decides [`integrate_xyz`]: the options with the vision reduced to the observer it
/// integrates with. Two options with one key share their integration, so a new dichromat, a
/// tritan's severity or any vision of a colour image reruns only [`see_xyz`].
#[derive(Debug, Clone, PartialEq)]
pub struct IntegrationKey {
    observer: Observer,
    illuminant: Illuminant,
    method: IntegrationMethod,
    /// `None`: the observer above; `Some(shift)`: the cone fundamentals, `shift` applied.
    cones: Option<Option<ConeShift>>,
}

impl IntegrationKey {
    /// The key of `options` for `source`.
    pub fn new(source: &Source, options: &XyzOptions) -> Self {
        let cones = match source {
            Source::Colour(_) => None,
            _ => options.vision.map(|v| v.cone_shift()),
        };
        Self { observer: options.observer, illuminant: options.illuminant.clone(), method: options.method, cones }
    }
}

/// XYZ by integration (or closed form, or as stored), with the observer of `options`: the CIE
/// 2006 cone fundamentals when a vision is on, one cone shifted for an anomalous trichromat. The
/// vision's per-pixel step is left to [`see_xyz`].
pub fn integrate_xyz(
    source: &Source,
    options: &XyzOptions,
    on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<XyzStage, XyzError> {
    let seen = seen_by(source, options)?;
    let cmf = seen.observer.as_ref().unwrap_or(options.observer.cmf());
    let mut stage = XyzStage::before_integration();
    match source {
        Source::Seed(scene) => {
            let t = Instant::now();
            stage.xyz = scene.closed_form_xyz(cmf);
            let what = format!("closed-form XYZ of the seed scene ({})", observer_label(options));
            stage.stages.push(StageTime { stage: what, duration: t.elapsed() });
        }
        Source::Spectral(image) => {
            let weights = spectral_weights(image.bins(), image.quantity(), cmf, options, &mut stage)?;
            let t = Instant::now();
            (stage.xyz, stage.report) = integrate_with(image, &weights, options.method.accumulation());
            stage.stages.push(integrate_stage(image.bins().len(), options, "", t));
        }
        Source::Bispectral(image) => {
            check_bins_overlap_cmf(image.diagonal().bins(), cmf, options)?;
            let t = Instant::now();
            let illuminant = spectrum_of(&options.illuminant)?;
            stage.light_white = Some(diagonal_white(image.diagonal().bins(), options, &illuminant));
            let (xyz, report, share) = integrate_bispectral(image, cmf, &illuminant);
            (stage.xyz, stage.report) = (xyz, report);
            let (bands, terms) = (image.diagonal().bins().len(), image.entries().len());
            stage.stages.push(bispectral_stage(bands, terms, share, options, "", t));
        }
        Source::Colour(colour) => {
            stage.skipped.push("spectral integration (the image is already colour)".into());
            stage.xyz = colour.xyz.clone();
        }
        Source::Streamed(cube) => streamed_xyz(cube, cmf, options, &mut stage, on_progress)?,
    }
    Ok(stage)
}

/// The vision's per-pixel step (Brettel's or Viénot's projection, the tritan blend, or the
/// matrix path of a colour image) on `integrated`, which [`integrate_xyz`] made for the same
/// options; its stages are `integrated`'s and this one. Without a vision, a copy of `integrated`.
pub fn see_xyz(source: &Source, options: &XyzOptions, integrated: &XyzStage) -> Result<XyzStage, XyzError> {
    let Some(vision) = options.vision else { return Ok(integrated.clone()) };
    let t = Instant::now();
    let xyz = seen_by(source, options)?.step.apply_image(&integrated.xyz);
    let spectral = !matches!(source, Source::Colour(_));
    let mut stages = integrated.stages.clone();
    stages.push(StageTime { stage: format!("seen as {}", vision.describe(spectral)), duration: t.elapsed() });
    Ok(XyzStage {
        xyz,
        report: integrated.report,
        stages,
        skipped: integrated.skipped.clone(),
        light_white: integrated.light_white,
    })
}

/// How a vision changes this source's XYZ stage: the observer to integrate with (spectra) and
/// the per-pixel step after it.
struct Seen {
    observer: Option<Cmf>,
    step: VisionStep,
}

/// The vision of `options` made ready for `source`: a spectral source gets the cone observer
/// for its white (the illuminant for reflectance, E for radiance); a colour image the matrix path.
fn seen_by(source: &Source, options: &XyzOptions) -> Result<Seen, XyzError> {
    let Some(vision) = options.vision else {
        return Ok(Seen { observer: None, step: VisionStep::None });
    };
    let reflective = match source {
        Source::Colour(_) => return Ok(Seen { observer: None, step: vision.for_colour() }),
        Source::Seed(_) => false,
        Source::Spectral(image) => image.quantity() == Quantity::Reflectance,
        Source::Bispectral(_) => true,
        Source::Streamed(cube) => cube.entries().is_some() || cube.quantity() == Quantity::Reflectance,
    };
    let white = if reflective { Some(spectrum_of(&options.illuminant)?) } else { None };
    let prepared = vision.for_spectra(white.as_ref());
    Ok(Seen { observer: Some(prepared.observer), step: prepared.step })
}

/// The observer's name in stage names and errors: the cone fundamentals when a vision is on.
fn observer_label(options: &XyzOptions) -> &'static str {
    match options.vision {
        Some(_) => "CIE 2006 2° cone fundamentals",
        None => options.observer.label(),
    }
}

/// XYZ of a cube left in its file, integrated while it is read (no cube is ever held).
fn streamed_xyz(
    cube: &StreamedCube,
    cmf: &Cmf,
    options: &XyzOptions,
    stage: &mut XyzStage,
    on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<(), XyzError> {
    let bands = cube.bins().len();
    let streamed = " while reading the file";
    match cube.entries() {
        None => {
            let kernel = band_kernel(cube, cmf, options, stage)?;
            let t = Instant::now();
            (stage.xyz, stage.report) = cube.integrate(&kernel, on_progress).map_err(XyzError::Stream)?;
            stage.stages.push(integrate_stage(bands, options, streamed, t));
        }
        Some(entries) => {
            check_bins_overlap_cmf(cube.bins(), cmf, options)?;
            let t = Instant::now();
            let illuminant = spectrum_of(&options.illuminant)?;
            stage.light_white = Some(diagonal_white(cube.bins(), options, &illuminant));
            let kernel = BispectralKernel::new(cube.bins(), entries, cmf, &illuminant);
            let (xyz, (report, y)) = cube.integrate(&kernel, on_progress).map_err(XyzError::Stream)?;
            (stage.xyz, stage.report) = (xyz, report);
            stage.stages.push(bispectral_stage(bands, entries.len(), y.share(), options, streamed, t));
        }
    }
    Ok(())
}

/// The kernel of a streamed emissive or reflective cube: its bin weights ([`spectral_weights`],
/// which adds their stage to `stage`) in the options' accumulation.
fn band_kernel(
    cube: &StreamedCube,
    cmf: &Cmf,
    options: &XyzOptions,
    stage: &mut XyzStage,
) -> Result<PixelIntegrator, XyzError> {
    let weights = spectral_weights(cube.bins(), cube.quantity(), cmf, options, stage)?;
    Ok(PixelIntegrator::new(&weights, options.method.accumulation()))
}

/// The bin weights of a spectral cube (emissive: as is; reflective: under the illuminant), with
/// their stage and what the cube skips.
fn spectral_weights(
    bins: &Bins,
    quantity: Quantity,
    cmf: &Cmf,
    options: &XyzOptions,
    stage: &mut XyzStage,
) -> Result<XyzWeights, XyzError> {
    check_bins_overlap_cmf(bins, cmf, options)?;
    match quantity {
        Quantity::Radiance => stage.skipped.push("illuminant (emissive image: radiance is integrated as is)".into()),
        Quantity::Reflectance => stage.skipped.push("fluorescence (no off-diagonal bispectral terms)".into()),
    }
    let t = Instant::now();
    let weights = options.method.weights_for_bins(bins, cmf, light_of(quantity, &options.illuminant)?.as_ref());
    let what = match quantity {
        Quantity::Radiance => "K_m·∫c̄".to_string(),
        Quantity::Reflectance => {
            format!("∫c̄·{} / ∫ȳ·{}, white reflector Y = 1", options.illuminant, options.illuminant)
        }
    };
    stage
        .stages
        .push(StageTime { stage: format!("bin weights, {} ({what})", options.method.label()), duration: t.elapsed() });
    if quantity == Quantity::Reflectance {
        stage.light_white = Some(weights.of_ones());
    }
    Ok(weights)
}

/// The white of a bispectral image: its diagonal of 1 with no fluorescence, by the exact weights
/// its diagonal is integrated with (`bispectral::integrate_bispectral`).
fn diagonal_white(bins: &Bins, options: &XyzOptions, illuminant: &PiecewiseLinear) -> [f64; 3] {
    IntegrationMethod::Exact.weights_for_bins(bins, options.observer.cmf(), Some(illuminant)).of_ones()
}

/// The integration stage of `bands` bands since `t`; `how` tells a streamed file apart.
fn integrate_stage(bands: usize, options: &XyzOptions, how: &str, t: Instant) -> StageTime {
    StageTime { stage: format!("integrate {bands} bands ({}){how}", observer_label(options)), duration: t.elapsed() }
}

/// The bispectral stage since `t`: reflectance plus fluorescence and its share of Y.
fn bispectral_stage(bands: usize, terms: usize, share: f64, options: &XyzOptions, how: &str, t: Instant) -> StageTime {
    StageTime {
        stage: format!(
            "reflectance × {} (white reflector Y = 1) + fluorescence ({terms} off-diagonal terms, {:.2}% of Y), {bands} bands ({}){how}",
            options.illuminant,
            100.0 * share,
            observer_label(options)
        ),
        duration: t.elapsed(),
    }
}

/// Refuses an image whose bins all lie outside the observer's CMF table: it would be black.
fn check_bins_overlap_cmf(bins: &Bins, cmf: &Cmf, options: &XyzOptions) -> Result<(), XyzError> {
    let (lo, hi) = cmf.domain();
    let bins = bins.as_slice();
    if bins.iter().all(|b| b.hi() <= lo || b.lo() >= hi) {
        let first = bins.first().map_or(0.0, |b| b.lo());
        let last = bins.last().map_or(0.0, |b| b.hi());
        return Err(XyzError::BandsOutsideCmf {
            bands: bins.len(),
            first,
            last,
            observer: observer_label(options),
            lo,
            hi,
        });
    }
    Ok(())
}

/// The light a spectral image is integrated under: none for radiance, the illuminant's spectrum
/// for reflectance (the one place that choice is made; see [`IntegrationMethod::weights`]).
pub fn light_for(image: &SpectralImage, illuminant: &Illuminant) -> Result<Option<PiecewiseLinear>, XyzError> {
    light_of(image.quantity(), illuminant)
}

/// [`light_for`] by the quantity alone.
fn light_of(quantity: Quantity, illuminant: &Illuminant) -> Result<Option<PiecewiseLinear>, XyzError> {
    match quantity {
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
