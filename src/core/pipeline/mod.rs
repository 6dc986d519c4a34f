//! The whole conversion with its stage cache, for the command line and the viewer alike.
//!
//! ```text
//! Input ──open──▶ Source ──XYZ stage──▶ XyzImage ──display stages──▶ Rgba8Image (texture)
//!  (cached per input     (cached per observer,   (tone, matrix, gamut,   or DisplayImage (export)
//!   and open options)     illuminant, method)     transfer: never cached)
//!                                  └──▶ chromaticity histogram (per primaries), auto k (per key),
//!                                       histogram after gamut handling (per display settings)
//! ```
//!
//! Each cached value is kept for its own key: a new k, gamut strategy, primaries or transfer
//! reruns only the display stages; a new observer, illuminant or method re-integrates; a new input
//! (or new open options) drops everything — but only once it opened, so a failed open keeps the
//! previous image. [`Pipeline::stats`] counts the work done, so tests (and curious callers) can
//! see what ran.

mod fixes;
mod stages;

use std::ops::ControlFlow;
use std::sync::Arc;
use std::time::{Duration, Instant};

use thiserror::Error;

pub use self::fixes::fix_in_chain;
pub use self::stages::{
    compute_xyz, compute_xyz_with_progress, integrate_xyz, light_for, see_xyz, write_streamed_xyz, IntegrationKey,
    StageTime, WrittenXyz, XyzError, XyzOptions, XyzStage,
};
use super::colour::adaptation::{adapt_image, Adaptation};
use super::colour::colorspace::{Mat3, Primaries};
use super::colour::exposure::Exposure;
use super::colour::gamut::GamutStrategy;
use super::colour::tonemap::{AutoK, ToneError};
use super::colour::transfer::Transfer;
use super::colour::white_balance::{SourceWhite, WhiteBalanceError};
use super::formats::exr::write::{write_xyz_exr, WriteOptions};
use super::formats::exr::ExrError;
use super::input::Input;
use super::render::chromaticity::ChromaHistogram;
use super::render::display::{DisplayImage, DisplaySettings, DisplayStats};
use super::render::export::{encode_xyz, BitDepth, EncodedImage, ExportError};
use super::render::slider::SliderImage;
use super::render::texture::{render_rgba8_into, Rgba8Image};
use super::source::{Opened, Source, SourceError};
use super::spectral::cmf::Observer;
use super::streamed::StreamError;

/// What to show: the image, what decides its XYZ, and the display stages' settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// The image.
    pub input: Input,
    /// Observer, illuminant and method.
    pub xyz: XyzOptions,
    /// The display stages' settings.
    pub settings: DisplaySettings,
    /// Replace `settings.exposure` by the file's `EV` attribute (0 EV without one).
    pub exposure_from_file: bool,
}

/// Where the pipeline is, reported to the progress callback (which may cancel).
#[derive(Debug, Clone, Copy)]
pub enum Progress<'a> {
    /// Opening `input` starts.
    Opening(&'a Input),
    /// This fraction (0…1) of the file is decoded.
    Reading(&'a Input, f64),
    /// XYZ is being computed with these options.
    Integrating(&'a XyzOptions),
    /// The display stages are about to run.
    Displaying,
}

/// Called at every [`Progress`] point; `Break` cancels the call ([`PipelineError::Cancelled`]).
pub type ProgressFn = Box<dyn FnMut(Progress<'_>) -> ControlFlow<()> + Send>;

/// Why the pipeline produced no result.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// The input could not be opened (the previous image stays cached).
    #[error(transparent)]
    Source(#[from] SourceError),
    /// XYZ could not be computed.
    #[error(transparent)]
    Xyz(#[from] XyzError),
    /// Auto k found no luminance to key on.
    #[error(transparent)]
    Tone(#[from] ToneError),
    /// The white balance names no white in this image.
    #[error(transparent)]
    WhiteBalance(#[from] WhiteBalanceError),
    /// The XYZ file could not be written ([`Pipeline::write_xyz_exr`]).
    #[error(transparent)]
    Write(#[from] ExportError),
    /// The progress callback asked to stop.
    #[error("cancelled")]
    Cancelled,
}

/// How often each cached stage really ran (cache hits do not count).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PipelineStats {
    /// Inputs opened (successfully or not).
    pub opens: u64,
    /// XYZ computations (closed form or integration).
    pub integrations: u64,
    /// Colour-vision steps run on an integrated XYZ (see `XyzOptions::vision`).
    pub visions: u64,
    /// Chromaticity histograms computed.
    pub histograms: u64,
    /// Chromaticity histograms after gamut handling computed.
    pub histograms_after_gamut: u64,
    /// Auto k computations.
    pub auto_ks: u64,
    /// CPU display passes: the display stages run per pixel over a whole image (every frame but
    /// [`Pipeline::xyz_frame`]'s, whose display stages the viewer's shader runs).
    pub renders: u64,
    /// Slider caches built (M·XYZ and Y per pixel, once per XYZ and primaries).
    pub slider_caches: u64,
    /// Adapted XYZ images computed (once per XYZ, transform, source white and primaries' white).
    pub adaptations: u64,
}

/// The largest slider cache (with the planes its strategy needs, at their peak while built) the
/// texture path builds. The cache is a speed-up (f32 planes, so a slider move costs a few
/// multiplies a pixel), worth its memory only beside an image that is not huge: a 4K image keeps
/// it for every strategy (3840×2160 × 68 B = 538 MiB at oklch's peak, 127 MiB for clamp), while an
/// 8K one would need 1 GiB even for clamp, which does not fit the viewer's 1.5 GiB goal beside
/// its 768 MiB of XYZ and the frame on screen and the one in the making. Above the limit a frame
/// takes the exact fused path (`texture::render_rgba8_into`, byte-identical to the staged
/// render) from the XYZ: slower per frame, no extra memory.
pub const SLIDER_CACHE_LIMIT: usize = 768 << 20;

/// Why a texture frame went without the slider cache: the cache it needed was over the limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SliderSkipped {
    /// Bytes the cache would have needed ([`SliderImage::bytes_for`]).
    pub needed: usize,
    /// The limit ([`SLIDER_CACHE_LIMIT`] unless set otherwise).
    pub limit: usize,
    /// The gamut strategy it was for.
    pub strategy: GamutStrategy,
}

impl std::fmt::Display for SliderSkipped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mib = |bytes: usize| bytes.div_ceil(1 << 20);
        write!(
            f,
            "slider cache skipped: {} MiB for {} over the {} MiB limit (exact path, slower per frame)",
            mib(self.needed),
            self.strategy,
            mib(self.limit)
        )
    }
}

/// One converted image and how it was made.
#[derive(Debug, Clone)]
pub struct Frame<P> {
    /// The pixels: [`Rgba8Image`] for a texture, [`DisplayImage`] for an export.
    pub image: P,
    /// The display settings used (with the file's exposure when the request asked for it).
    pub settings: DisplaySettings,
    /// The opened input (for the inspector's spectrum).
    pub source: Arc<Source>,
    /// The file's `EV` attribute (0 EV without one).
    pub file_exposure: Exposure,
    /// The cached XYZ with its sample report and the stages that computed it.
    pub xyz: Arc<XyzStage>,
    /// Counts from the display stages.
    pub stats: DisplayStats,
    /// Stages before display that ran for this frame (open, XYZ); empty when all were cached.
    pub stages: Vec<StageTime>,
    /// The display stages' run.
    pub display: StageTime,
    /// Stages this frame did not run, with the reason (not needed by the input, or cached).
    pub skipped: Vec<String>,
    /// For a texture: the slider cache was too large for its limit, so the exact path ran.
    pub slider_skipped: Option<SliderSkipped>,
}

impl<P> Frame<P> {
    /// The same frame with its pixels turned into another type.
    pub fn map<Q>(self, pixels: impl FnOnce(P) -> Q) -> Frame<Q> {
        let Frame { image, settings, source, file_exposure, xyz, stats, stages, display, skipped, slider_skipped } =
            self;
        let image = pixels(image);
        Frame { image, settings, source, file_exposure, xyz, stats, stages, display, skipped, slider_skipped }
    }

    /// Time spent opening and computing XYZ for this frame; `None` when both were cached.
    pub fn before_display(&self) -> Option<Duration> {
        (!self.stages.is_empty()).then(|| self.stages.iter().map(|s| s.duration).sum())
    }
}

/// Which display computation a frame runs.
#[derive(Debug, Clone, Copy)]
enum DisplayPath {
    /// The staged f64 render (exports).
    Staged,
    /// The slider's cached f32 path (the viewer's texture).
    Slider,
    /// None on the CPU: the caller runs them elsewhere (the viewer's shader).
    Elsewhere,
}

/// The opened input and its key.
struct CachedSource {
    input: Input,
    source: Arc<Source>,
    exposure: Exposure,
}

/// The stage cache. See the module documentation.
#[derive(Default)]
pub struct Pipeline {
    progress: Option<ProgressFn>,
    source: Option<CachedSource>,
    xyz: Option<(XyzOptions, Arc<XyzStage>)>,
    /// With a vision on: the integration it was seen from, so a new dichromat (or any vision of
    /// a colour image) reruns only the vision's per-pixel step ([`see_xyz`]).
    integrated: Option<(IntegrationKey, Arc<XyzStage>)>,
    chroma: Option<(Primaries, Arc<ChromaHistogram>)>,
    /// After gamut handling, per display settings (the transfer set to linear: it plays no part)
    /// and number of pixels binned (the whole image, or a pyramid level).
    chroma_after: Option<((DisplaySettings, usize), Arc<ChromaHistogram>)>,
    /// Auto k of the cached XYZ, before exposure, per key (as bits, so it can be compared).
    auto_k: Option<(u64, AutoK)>,
    /// The cached XYZ chromatically adapted by a matrix (`xyz_dst_from_xyz_src`).
    adapted: Option<(Mat3, Arc<XyzStage>)>,
    /// The texture's per-pixel cache of the cached XYZ (identity) for one set of primaries.
    slider: Option<(Arc<XyzStage>, SliderImage)>,
    /// The largest slider cache built, in bytes; `None`: [`SLIDER_CACHE_LIMIT`].
    slider_limit: Option<usize>,
    stats: PipelineStats,
}

impl std::fmt::Debug for Pipeline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pipeline")
            .field("input", &self.source.as_ref().map(|s| &s.input))
            .field("xyz", &self.xyz.as_ref().map(|(o, _)| o))
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

impl Pipeline {
    /// An empty cache without progress reports.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty cache that reports progress to `progress`, which may cancel.
    pub fn with_progress(progress: ProgressFn) -> Self {
        Self { progress: Some(progress), ..Self::default() }
    }

    /// A cache already holding `input`'s opened `source` (with its file `exposure`) and its `xyz`
    /// for `options`, as another pipeline computed them: for a thread that renders again what a
    /// frame showed (the viewer's exports) without opening or integrating. Nothing counts as run.
    pub fn with_stages(
        input: Input,
        source: Arc<Source>,
        exposure: Exposure,
        options: XyzOptions,
        xyz: Arc<XyzStage>,
    ) -> Self {
        Self { source: Some(CachedSource { input, source, exposure }), xyz: Some((options, xyz)), ..Self::default() }
    }

    /// Builds slider caches only up to `bytes` (the default is [`SLIDER_CACHE_LIMIT`]); a cache
    /// held above it goes.
    pub fn set_slider_cache_limit(&mut self, bytes: usize) {
        self.slider_limit = Some(bytes);
        if self.slider.as_ref().is_some_and(|(_, s)| s.bytes_to_render(GamutStrategy::Clamp) > bytes) {
            self.slider = None;
        }
    }

    /// How often each stage ran so far.
    pub fn stats(&self) -> PipelineStats {
        self.stats
    }

    /// The input whose source is cached.
    pub fn input(&self) -> Option<&Input> {
        self.source.as_ref().map(|s| &s.input)
    }

    /// The opened `input` and its file exposure, opening it unless it is the cached one.
    pub fn source(&mut self, input: &Input) -> Result<(Arc<Source>, Exposure), PipelineError> {
        self.ensure_source(input, &mut Vec::new())?;
        let cached = self.source.as_ref().expect("ensure_source caches the source");
        Ok((Arc::clone(&cached.source), cached.exposure))
    }

    /// Caches `opened` as the source of `input`, dropping everything else: for a caller that read
    /// the file itself (`spectone info` prints the EXR header of the same read).
    pub fn adopt(&mut self, input: Input, opened: Opened) {
        self.stats.opens += 1;
        self.source = Some(CachedSource { input, source: Arc::new(opened.source), exposure: opened.exposure });
        self.xyz = None;
        self.integrated = None;
        self.chroma = None;
        self.chroma_after = None;
        self.auto_k = None;
        self.adapted = None;
        self.slider = None;
    }

    /// Writes the XYZ of `input` with `options` to `path` as float X, Y, Z OpenEXR
    /// ([`write_xyz_exr`]). A cube left in its file whose XYZ is not cached is written while the
    /// file is read, without the XYZ image, where it can be ([`write_streamed_xyz`]: the same
    /// file, byte for byte); its XYZ is then not cached.
    pub fn write_xyz_exr(
        &mut self,
        input: &Input,
        options: &XyzOptions,
        path: &std::path::Path,
        write: WriteOptions,
    ) -> Result<WrittenXyz, PipelineError> {
        self.ensure_source(input, &mut Vec::new())?;
        let cached = self.xyz.as_ref().is_some_and(|(cached, _)| cached == options);
        if !cached {
            let source = &self.source.as_ref().expect("a source is opened before XYZ").source;
            if let Some(written) = write_streamed_xyz(source, options, path, write)? {
                self.stats.integrations += 1;
                return Ok(written);
            }
        }
        let xyz = self.ensure_xyz(options, &mut Vec::new())?;
        let bytes = write_xyz_exr(&xyz.xyz, path, write)?;
        Ok(WrittenXyz { bytes, size: (xyz.xyz.width(), xyz.xyz.height()), report: xyz.report })
    }

    /// XYZ of `input` with `options`, integrating unless it is cached.
    pub fn xyz(&mut self, input: &Input, options: &XyzOptions) -> Result<Arc<XyzStage>, PipelineError> {
        self.ensure_source(input, &mut Vec::new())?;
        self.ensure_xyz(options, &mut Vec::new())
    }

    /// k = key / log-average luminance of the image as exposed by `exposure` (Reinhard 2002, see
    /// [`AutoK::of`]), so the log-average lands on `key` whatever the EV; cached per key. A black
    /// image gets k = 1 and says so ([`AutoK::notice`]).
    pub fn auto_k(
        &mut self,
        input: &Input,
        options: &XyzOptions,
        key: f64,
        exposure: Exposure,
    ) -> Result<AutoK, PipelineError> {
        let xyz = self.xyz(input, options)?;
        let chosen = match self.auto_k {
            Some((bits, chosen)) if bits == key.to_bits() => chosen,
            _ => {
                self.stats.auto_ks += 1;
                let chosen = AutoK::of(&xyz.xyz, key)?;
                self.auto_k = Some((key.to_bits(), chosen));
                chosen
            }
        };
        Ok(exposure.unscale_auto(chosen))
    }

    /// The chromaticity histogram of the image against `primaries`; cached per primaries.
    pub fn chromaticity(
        &mut self,
        input: &Input,
        options: &XyzOptions,
        primaries: Primaries,
    ) -> Result<Arc<ChromaHistogram>, PipelineError> {
        let xyz = self.xyz(input, options)?;
        match &self.chroma {
            Some((p, histogram)) if *p == primaries => Ok(Arc::clone(histogram)),
            _ => {
                self.stats.histograms += 1;
                let histogram = Arc::new(ChromaHistogram::compute(&xyz.xyz, &primaries.space()));
                self.chroma = Some((primaries, Arc::clone(&histogram)));
                Ok(histogram)
            }
        }
    }

    /// The histogram after gamut last computed for the cached XYZ, whatever its settings: what
    /// the viewer keeps showing while a newer slider position waits, instead of spending a
    /// whole-image pass on a position that is already out of date.
    pub fn last_chromaticity_after_gamut(&self) -> Option<Arc<ChromaHistogram>> {
        self.chroma_after.as_ref().map(|(_, histogram)| Arc::clone(histogram))
    }

    /// The chromaticity histogram of the image's colours after the display stages of `settings`
    /// (the settings a frame was shown with, exposure resolved); cached per settings, so it is
    /// recomputed for a new k, exposure, primaries or gamut strategy, but not for a new transfer.
    pub fn chromaticity_after_gamut(
        &mut self,
        input: &Input,
        options: &XyzOptions,
        settings: &DisplaySettings,
    ) -> Result<Arc<ChromaHistogram>, PipelineError> {
        let xyz = self.xyz(input, options)?;
        let xyz = self.ensure_adapted(xyz, settings, &mut Vec::new(), &mut Vec::new());
        Ok(self.after_gamut_cached(settings, xyz.xyz.data()))
    }

    /// As [`Self::chromaticity_after_gamut`], of `pixels` instead of the whole image: a level of
    /// the cached (adapted) XYZ's pyramid, so the density is not a whole-image pass per k (the
    /// viewer's GPU path bins the level nearest a megapixel, issue 20). Cached per settings and
    /// pixel count.
    pub fn chromaticity_after_gamut_of(
        &mut self,
        pixels: &[[f32; 3]],
        settings: &DisplaySettings,
    ) -> Arc<ChromaHistogram> {
        self.after_gamut_cached(settings, pixels)
    }

    fn after_gamut_cached(&mut self, settings: &DisplaySettings, pixels: &[[f32; 3]]) -> Arc<ChromaHistogram> {
        let key = (DisplaySettings { transfer: Transfer::Linear, ..*settings }, pixels.len());
        match &self.chroma_after {
            Some((k, histogram)) if *k == key => Arc::clone(histogram),
            _ => {
                self.stats.histograms_after_gamut += 1;
                let histogram = Arc::new(ChromaHistogram::after_gamut(pixels, &key.0));
                self.chroma_after = Some((key, Arc::clone(&histogram)));
                histogram
            }
        }
    }

    /// The 8-bit texture of `request` through the slider's f32 path ([`SliderImage`], cached per
    /// XYZ and primaries): within 1 code value of `display_image(..).to_rgba8(invalid)` (oklch:
    /// within ΔEOK 0.002 of it), or exactly it where the slider takes the exact fused path (a k
    /// beyond f32's range or the tone map's cap, or a cache over its limit:
    /// [`Frame::slider_skipped`]). Non-finite pixels get `invalid`.
    pub fn texture(&mut self, request: &Request, invalid: [u8; 3]) -> Result<Frame<Rgba8Image>, PipelineError> {
        let frame = self.texture_into(request, invalid, |[width, height]| vec![0u8; width * height * 4])?;
        let (width, height) = (frame.xyz.xyz.width(), frame.xyz.xyz.height());
        Ok(frame.map(|bytes| Rgba8Image::new(width, height, bytes).expect("four bytes per XYZ pixel")))
    }

    /// As [`Self::texture`], into the buffer `buffer([width, height])` gives (4 bytes a pixel,
    /// every byte written): for a caller that keeps its pixels in its own type (the viewer's
    /// texture image), so a frame allocates them once, not once here and again for a copy.
    pub fn texture_into<B: AsMut<[u8]>>(
        &mut self,
        request: &Request,
        invalid: [u8; 3],
        buffer: impl FnOnce([usize; 2]) -> B,
    ) -> Result<Frame<B>, PipelineError> {
        self.frame(request, DisplayPath::Slider, |xyz, slider, settings| {
            let mut pixels = buffer([xyz.xyz.width(), xyz.xyz.height()]);
            let out = pixels.as_mut();
            let stats = match slider {
                Some(slider) => slider.render_rgba8_into(&xyz.xyz, settings, invalid, out),
                None => render_rgba8_into(&xyz.xyz, settings, invalid, out),
            };
            (pixels, stats)
        })
    }

    /// The frame of `request` up to its display stages, which the caller runs itself (the
    /// viewer's shader reads [`Frame::xyz`]): opens, integrates and adapts as needed, resolves the
    /// settings (the file's exposure, the source white), and runs no per-pixel pass.
    pub fn xyz_frame(&mut self, request: &Request) -> Result<Frame<()>, PipelineError> {
        self.frame(request, DisplayPath::Elsewhere, |_, _, _| ((), DisplayStats::default()))
    }

    /// The full display image of `request` with every stage's values and ΔE statistics (for
    /// exports at 8 or 16 bits): the staged f64 reference.
    pub fn display_image(&mut self, request: &Request) -> Result<Frame<DisplayImage>, PipelineError> {
        self.frame(request, DisplayPath::Staged, |xyz, _, settings| {
            crate::core::render::display::render(&xyz.xyz, settings)
        })
    }

    /// The image of `request` as the `depth`-bit code values a file stores, by the same staged
    /// f64 render as [`Self::display_image`] and with the same statistics, but without its f32
    /// image: what `spectone render` writes, so a job holds the XYZ image and the file's 3 or 6
    /// bytes a pixel, not 12 more (issue 11 §2).
    pub fn encoded_image(&mut self, request: &Request, depth: BitDepth) -> Result<Frame<EncodedImage>, PipelineError> {
        self.frame(request, DisplayPath::Staged, |xyz, _, settings| encode_xyz(&xyz.xyz, settings, depth))
    }

    /// The slider cache of `xyz` for `settings` (its primaries, and the planes of its gamut
    /// strategy), built unless cached (and timed into `stages`); skipped when it would need more
    /// than the limit, and then any cache held goes too.
    fn ensure_slider(
        &mut self,
        xyz: &Arc<XyzStage>,
        settings: &DisplaySettings,
        stages: &mut Vec<StageTime>,
    ) -> Result<&SliderImage, SliderSkipped> {
        let (primaries, strategy) = (settings.primaries, settings.gamut);
        let limit = self.slider_limit.unwrap_or(SLIDER_CACHE_LIMIT);
        let fits = self.slider.as_ref().is_some_and(|(x, s)| {
            Arc::ptr_eq(x, xyz) && s.primaries() == primaries && s.bytes_to_render(strategy) <= limit
        });
        if !fits {
            self.slider = None; // the old cache's memory goes before the new one is built
            let needed = SliderImage::bytes_for(xyz.xyz.data().len(), strategy);
            if needed > limit {
                return Err(SliderSkipped { needed, limit, strategy });
            }
            let started = Instant::now();
            let image = SliderImage::new(&xyz.xyz, primaries);
            stages.push(StageTime {
                stage: format!("slider cache (M·XYZ and Y for {primaries})"),
                duration: started.elapsed(),
            });
            self.stats.slider_caches += 1;
            self.slider = Some((Arc::clone(xyz), image));
        }
        Ok(&self.slider.as_ref().expect("the slider cache was filled just above when absent or stale").1)
    }

    /// `xyz` adapted as `settings` say (to the primaries' white), computed unless cached; `xyz`
    /// itself where nothing is adapted.
    fn ensure_adapted(
        &mut self,
        xyz: Arc<XyzStage>,
        settings: &DisplaySettings,
        stages: &mut Vec<StageTime>,
        skipped: &mut Vec<String>,
    ) -> Arc<XyzStage> {
        let Some(matrix) = settings.adaptation.matrix_to(&settings.primaries.space()) else {
            skipped.push(match settings.adaptation.source_white {
                None => "chromatic adaptation (no source white: an emissive image without a white balance)".into(),
                Some(_) => "chromatic adaptation (--adapt none)".into(),
            });
            return xyz;
        };
        if let Some((m, adapted)) = &self.adapted {
            if *m == matrix {
                skipped.push("chromatic adaptation (cached)".into());
                return Arc::clone(adapted);
            }
        }
        let started = Instant::now();
        let adapted = XyzStage {
            xyz: adapt_image(&xyz.xyz, &matrix),
            report: xyz.report,
            stages: xyz.stages.clone(),
            skipped: xyz.skipped.clone(),
            light_white: xyz.light_white,
        };
        let white = settings.adaptation.source_white.map_or([0.0; 2], |w| w.xy);
        stages.push(StageTime {
            stage: format!(
                "chromatic adaptation ({}, white ({:.4}, {:.4}) to the {} white)",
                settings.adaptation.cat, white[0], white[1], settings.primaries
            ),
            duration: started.elapsed(),
        });
        self.stats.adaptations += 1;
        self.slider = None; // it was built for other XYZ
        let adapted = Arc::new(adapted);
        self.adapted = Some((matrix, Arc::clone(&adapted)));
        adapted
    }

    /// Opens and integrates as needed (and builds the slider cache for [`DisplayPath::Slider`]),
    /// then runs `display` and times it.
    fn frame<P>(
        &mut self,
        request: &Request,
        path: DisplayPath,
        display: impl FnOnce(&XyzStage, Option<&SliderImage>, &DisplaySettings) -> (P, DisplayStats),
    ) -> Result<Frame<P>, PipelineError> {
        let mut stages = Vec::new();
        let mut skipped = Vec::new();
        if !self.ensure_source(&request.input, &mut stages)? {
            skipped.push("open (cached)".to_string());
        }
        let integrated = self.stats.integrations;
        let xyz = self.ensure_xyz(&request.xyz, &mut stages)?;
        if self.stats.integrations == integrated {
            skipped.push(format!("XYZ (cached for {})", request.xyz.observer.label()));
        }
        skipped.extend(xyz.skipped.iter().cloned());
        self.report(Progress::Displaying)?;
        let cached = self.source.as_ref().expect("ensure_source caches the source");
        let (source, file_exposure) = (Arc::clone(&cached.source), cached.exposure);
        let mut settings = request.settings;
        if request.exposure_from_file {
            settings.exposure = file_exposure;
        }
        settings.adaptation.source_white = source_white(&xyz, &settings.adaptation, request.xyz.observer)?;
        let xyz = self.ensure_adapted(xyz, &settings, &mut stages, &mut skipped);
        let (slider, slider_skipped) = match path {
            DisplayPath::Slider => match self.ensure_slider(&xyz, &settings, &mut stages) {
                Ok(slider) => (Some(slider), None),
                Err(skipped) => (None, Some(skipped)),
            },
            DisplayPath::Staged | DisplayPath::Elsewhere => (None, None),
        };
        let mut name = stages::display_stage_name(&settings);
        if slider.is_some_and(|s| s.takes_f32_path(&settings)) {
            name.push_str(" (f32 slider path)");
        }
        if let Some(why) = slider_skipped {
            name.push_str(&format!(" ({why})"));
            skipped.push(why.to_string());
        }
        if matches!(path, DisplayPath::Elsewhere) {
            name.push_str(" (in the viewer's shader)");
        }
        let started = Instant::now();
        let (image, stats) = display(&xyz, slider, &settings);
        let display = StageTime { stage: name, duration: started.elapsed() };
        self.stats.renders += u64::from(!matches!(path, DisplayPath::Elsewhere));
        Ok(Frame { image, settings, source, file_exposure, xyz, stats, stages, display, skipped, slider_skipped })
    }

    /// Makes `input` the cached source; says whether it had to open it. On failure the cache is
    /// left as it was.
    fn ensure_source(&mut self, input: &Input, stages: &mut Vec<StageTime>) -> Result<bool, PipelineError> {
        if self.source.as_ref().is_some_and(|s| s.input == *input) {
            return Ok(false);
        }
        self.report(Progress::Opening(input))?;
        self.stats.opens += 1;
        let started = Instant::now();
        let progress = &mut self.progress;
        let mut on_progress = |fraction: f64| match progress.as_mut() {
            Some(report) => report(Progress::Reading(input, fraction)),
            None => ControlFlow::Continue(()),
        };
        let opened = match input.open(&mut on_progress) {
            Ok(opened) => opened,
            Err(SourceError::Exr(ExrError::Cancelled { .. }) | SourceError::Stream(StreamError::Cancelled(_))) => {
                return Err(PipelineError::Cancelled)
            }
            Err(e) => return Err(e.into()),
        };
        stages.push(StageTime { stage: format!("open {input}"), duration: started.elapsed() });
        self.stats.opens -= 1; // counted above, before the open that may fail
        self.adopt(input.clone(), opened);
        Ok(true)
    }

    /// XYZ of the cached source with `options`, integrating unless cached.
    fn ensure_xyz(
        &mut self,
        options: &XyzOptions,
        stages: &mut Vec<StageTime>,
    ) -> Result<Arc<XyzStage>, PipelineError> {
        if let Some((cached, xyz)) = &self.xyz {
            if cached == options {
                return Ok(Arc::clone(xyz));
            }
        }
        self.report(Progress::Integrating(options))?;
        let cached = self.source.as_ref().expect("a source is opened before XYZ");
        // A cube left in its file is read now: its progress is the file's.
        let progress = &mut self.progress;
        let mut on_progress = |fraction: f64| match progress.as_mut() {
            Some(report) => report(Progress::Reading(&cached.input, fraction)),
            None => ControlFlow::Continue(()),
        };
        let key = IntegrationKey::new(&cached.source, options);
        let integrated = match &self.integrated {
            Some((k, xyz)) if *k == key => Arc::clone(xyz),
            _ => {
                self.integrated = None; // its memory goes before the new integration
                let xyz = match integrate_xyz(&cached.source, options, &mut on_progress) {
                    Ok(xyz) => Arc::new(xyz),
                    Err(XyzError::Stream(StreamError::Cancelled(_))) => return Err(PipelineError::Cancelled),
                    Err(e) => return Err(e.into()),
                };
                self.stats.integrations += 1;
                stages.extend(xyz.stages.iter().cloned());
                xyz
            }
        };
        let xyz = match options.vision {
            None => {
                self.integrated = None;
                integrated
            }
            Some(_) => {
                let seen = Arc::new(see_xyz(&cached.source, options, &integrated)?);
                self.stats.visions += 1;
                stages.extend(seen.stages.last().cloned());
                self.integrated = Some((key, integrated));
                seen
            }
        };
        self.xyz = Some((options.clone(), Arc::clone(&xyz)));
        self.chroma = None;
        self.chroma_after = None;
        self.auto_k = None;
        self.adapted = None;
        self.slider = None;
        Ok(xyz)
    }

    fn report(&mut self, progress: Progress<'_>) -> Result<(), PipelineError> {
        match self.progress.as_mut().map(|report| report(progress)) {
            Some(ControlFlow::Break(())) => Err(PipelineError::Cancelled),
            _ => Ok(()),
        }
    }
}

/// The white `adaptation` starts from in `xyz`: its white balance's, else the illuminant's white
/// of a reflective or bispectral image, else none.
fn source_white(
    xyz: &XyzStage,
    adaptation: &Adaptation,
    observer: Observer,
) -> Result<Option<SourceWhite>, WhiteBalanceError> {
    match adaptation.white_balance {
        Some(balance) => balance.source_white(&xyz.xyz, observer).map(Some),
        None => Ok(xyz.light_white.and_then(|white| SourceWhite::of_xyz(white, observer).ok())),
    }
}

#[cfg(test)]
mod tests;
