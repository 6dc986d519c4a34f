//! The conversion worker: a named thread around a [`Pipeline`] that takes [`Job`]s and sends
//! back [`Reply`]s.
//!
//! Latest request wins: before working, the thread drains its queue and keeps only the newest
//! job, so while the k slider is dragged stale requests are dropped, not queued. The pipeline
//! keeps the stage cache (a k, gamut, primaries or transfer change reruns only the display
//! stages); the worker adds what a window needs: texture pixels, the chromaticity histogram, auto
//! k, progress text and cancellation. Updates of the image on screen go straight into the image
//! texture ([`ImageTexture`]; egui uploads the delta with the next frame it paints), so a slider
//! change reaches the texture without waiting for the UI thread to finish painting the frame it
//! is in. Every reply wakes the UI with `request_repaint`. A panic in the pipeline is caught and
//! reported as an error; the pipeline is then replaced so the next job starts clean.

use std::ops::ControlFlow;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use egui::Color32;

pub mod compare_job;
pub mod metamerism_job;

use self::compare_job::{CompareRequest, Difference, ReferenceError, ReferenceFrame};
use self::metamerism_job::{MetamerismRefused, MetamerismRequest};
use super::gpu::uniforms::on_gpu;
use super::image_texture::{ImageTexture, NONFINITE_MARKER};
use super::tile_source::{ImagePyramid, TileSource};
use crate::core::colour::exposure::Exposure;
use crate::core::colour::tonemap::{AutoK, ToneError, DEFAULT_KEY};
use crate::core::fix::Fix;
use crate::core::input::Input;
use crate::core::pipeline::{
    fix_in_chain, Pipeline, PipelineError, PipelineStats, Progress, Request, SliderSkipped, XyzStage,
};
use crate::core::readable::CauseChain;
use crate::core::render::chromaticity::ChromaHistogram;
use crate::core::render::display::{DisplaySettings, DisplayStats};
use crate::core::render::tiling::grid::MAX_TILE_SIDE;
use crate::core::render::tiling::xyz_pyramid::{FullXyz, XyzPyramid};
use crate::core::source::Source;

/// Pixels the after-gamut density bins on the GPU path: a megapixel, which resolves its 160×160
/// cells at 39 pixels a cell on average (issue 20, point 5).
pub const DENSITY_PIXELS: usize = 1 << 20;

/// One request, numbered.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// Increasing id; replies carry it.
    pub id: u64,
    /// What the UI asked for.
    pub request: Request,
    /// When the UI asked (for the change-to-texture latency).
    pub requested: Instant,
    /// Open the file again although the pipeline has it cached: it changed on disk (a watch).
    pub reload: bool,
    /// The reference image to show and compare with, through the second pipeline.
    pub compare: Option<CompareRequest>,
    /// The metamerism view's second light, through the third pipeline.
    pub metamerism: Option<MetamerismRequest>,
    /// The key auto k maps the log-average luminance to (`--key`).
    pub key: f64,
    /// The window draws the display stages with its shader when the settings allow
    /// ([`on_gpu`]): the worker then sends the XYZ pyramid and runs no per-pixel display pass.
    pub gpu: bool,
}

/// What a job asks for beside the image: a comparison, a metamerism map.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Extras {
    /// The reference image to compare with.
    pub compare: Option<CompareRequest>,
    /// The metamerism view's second light.
    pub metamerism: Option<MetamerismRequest>,
    /// The window can draw the display stages with its shader ([`Job::gpu`]).
    pub gpu: bool,
}

/// How long each stage of one frame took.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Opening the file and computing XYZ; `None` when the cache was used.
    pub integrate: Option<Duration>,
    /// Tone map + matrix + gamut + transfer.
    pub display: Duration,
    /// Packing into the texture's pixel type and its halvings (on the GPU path: building the XYZ
    /// pyramid, once per XYZ; zero when it was cached).
    pub pack: Duration,
    /// Setting the texture, when the worker did (`None`: a new image's first frame, which the UI
    /// sets while fitting the view, or a worker without a texture, as in tests).
    pub upload: Option<Duration>,
    /// From the request to the end of the job (the texture set, when `upload` is `Some`).
    pub latency: Duration,
}

/// A converted image, ready to upload, with the whole-image facts the panels show.
#[derive(Debug, Clone)]
pub struct Frame {
    /// The job this answers.
    pub job: Job,
    /// The display settings used (with the file's exposure when the request asked for it).
    pub settings: DisplaySettings,
    /// Texture pixels (shared with the texture itself); `None` on the GPU path, which makes none.
    pub texture: Option<Arc<egui::ColorImage>>,
    /// The same pixels and their halvings, cut into the texture's tiles (`None`: an empty image,
    /// or the GPU path).
    pub pyramid: Option<Arc<ImagePyramid>>,
    /// On the GPU path: the (adapted) XYZ and its halvings in the texture's tiles, built once per
    /// XYZ, which the window's shader draws with the current settings.
    pub xyz_pyramid: Option<Arc<XyzPyramid>>,
    /// What the image's pipeline had run by the end of this frame (tests: a k change on the GPU
    /// path runs no CPU display pass).
    pub pipeline_stats: PipelineStats,
    /// Cached XYZ, for the inspector.
    pub xyz: Arc<XyzStage>,
    /// The opened source, for the inspector's spectrum.
    pub source: Arc<Source>,
    /// The file's `EV` attribute (0 without one).
    pub file_exposure: Exposure,
    /// Chromaticities of the image against the current primaries.
    pub chroma: Arc<ChromaHistogram>,
    /// Chromaticities after the display stages of `settings` (gamut handling included).
    pub chroma_after: Arc<ChromaHistogram>,
    /// k that maps the log-average luminance of the exposed image to the default key (as the
    /// slider holds it, before exposure), or why the image has none.
    pub auto_k: Result<AutoK, ToneError>,
    /// Counts from the display stages (all zero on the GPU path, which counts nothing).
    pub stats: DisplayStats,
    /// The slider cache was over its limit, so the frame took the exact path (slower).
    pub slider_skipped: Option<SliderSkipped>,
    /// Stage times.
    pub timings: Timings,
    /// The reference B with the difference, when the job asked for a comparison, or why not.
    pub reference: Option<Result<ReferenceFrame, Arc<ReferenceError>>>,
    /// The metamerism map under the job's second light, when it asked for one, or why not.
    pub metamerism: Option<Result<Difference, Arc<MetamerismRefused>>>,
}

impl Frame {
    /// The image shown.
    pub fn input(&self) -> &Input {
        &self.job.request.input
    }

    /// The image's width and height, pixels.
    pub fn size(&self) -> [usize; 2] {
        [self.xyz.xyz.width(), self.xyz.xyz.height()]
    }
}

/// What the worker sends back.
#[derive(Debug)]
pub enum Reply {
    /// A finished frame.
    Frame(Box<Frame>),
    /// The job failed; the previous image stays.
    Error {
        /// The job that failed.
        job: Job,
        /// What went wrong, for the window.
        message: String,
    },
    /// The job was cancelled by the user.
    Cancelled(Job),
}

impl Reply {
    /// The id of the job this answers.
    pub fn id(&self) -> u64 {
        match self {
            Reply::Frame(f) => f.job.id,
            Reply::Error { job, .. } | Reply::Cancelled(job) => job.id,
        }
    }
}

/// Shared between the UI and the worker thread.
#[derive(Debug, Default)]
struct Shared {
    cancel: AtomicBool,
    progress: Mutex<Option<String>>,
}

impl Shared {
    fn set_progress(&self, what: Option<String>) {
        *self.progress.lock().unwrap_or_else(PoisonError::into_inner) = what;
    }
}

/// The worker's stack: the 2 MiB default of spawned threads overflowed while decoding hostile EXR
/// headers in a debug build (tests/header_attributes.rs runs on 64 MiB for the same reason); the
/// memory is reserved, not committed, so the size costs nothing until used.
const WORKER_STACK_BYTES: usize = 64 * 1024 * 1024;

/// The UI's handle on the worker thread.
pub struct Worker {
    jobs: Option<Sender<Job>>,
    replies: Receiver<Reply>,
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
    next_id: u64,
    /// Id of the newest job sent whose reply has not arrived.
    pending: Option<u64>,
    pending_since: Option<Instant>,
    /// The key of every job's auto k.
    key: f64,
}

impl Worker {
    /// Starts the thread; `repaint` is called after every reply and progress change. Updates of
    /// the image on screen are written into `texture` when given.
    pub fn spawn(
        repaint: impl Fn() + Send + Sync + 'static,
        texture: Option<Arc<ImageTexture>>,
    ) -> std::io::Result<Self> {
        let (job_tx, job_rx) = mpsc::channel();
        let (reply_tx, reply_rx) = mpsc::channel();
        let shared = Arc::new(Shared::default());
        let thread_shared = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("spectone-worker".into())
            .stack_size(WORKER_STACK_BYTES)
            .spawn(move || run(&job_rx, &reply_tx, thread_shared, Arc::new(repaint), texture))?;
        Ok(Self {
            jobs: Some(job_tx),
            replies: reply_rx,
            shared,
            thread: Some(thread),
            next_id: 0,
            pending: None,
            pending_since: None,
            key: DEFAULT_KEY,
        })
    }

    /// Computes auto k for `key` from the next job on (Reinhard 2002's 0.18 until set).
    pub fn set_key(&mut self, key: f64) {
        self.key = key;
    }

    /// Sends a request; any older request not yet started is dropped by the worker.
    pub fn submit(&mut self, request: Request) -> u64 {
        self.submit_compared(request, Extras::default(), false)
    }

    /// Sends a request compared with a reference or lit by a second light when `extras` says so;
    /// with `reload` the file is read again from disk (on failure the cached image stays).
    pub fn submit_compared(&mut self, request: Request, extras: Extras, reload: bool) -> u64 {
        self.next_id += 1;
        let Extras { compare, metamerism, gpu } = extras;
        let (requested, key) = (Instant::now(), self.key);
        let job = Job { id: self.next_id, request, requested, reload, compare, metamerism, key, gpu };
        self.shared.cancel.store(false, Ordering::SeqCst);
        let sent = self.jobs.as_ref().is_some_and(|tx| tx.send(job).is_ok());
        if sent {
            self.pending = Some(self.next_id);
            self.pending_since.get_or_insert_with(Instant::now);
        }
        self.next_id
    }

    /// Replies that have arrived, without waiting.
    pub fn poll(&mut self) -> Vec<Reply> {
        let replies: Vec<Reply> = self.replies.try_iter().collect();
        self.note_received(&replies);
        replies
    }

    /// Waits (up to `timeout`) until the newest submitted job has been answered; returns every
    /// reply received meanwhile. For tests and for shutdown; the UI itself only polls.
    pub fn wait(&mut self, timeout: Duration) -> Vec<Reply> {
        let deadline = Instant::now() + timeout;
        let mut replies = Vec::new();
        while self.pending.is_some() {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.replies.recv_timeout(left) {
                Ok(reply) => {
                    self.note_received(std::slice::from_ref(&reply));
                    replies.push(reply);
                }
                Err(RecvTimeoutError::Timeout | RecvTimeoutError::Disconnected) => break,
            }
        }
        replies
    }

    fn note_received(&mut self, replies: &[Reply]) {
        if replies.iter().any(|r| Some(r.id()) == self.pending) {
            self.pending = None;
            self.pending_since = None;
        }
    }

    /// Whether a request is outstanding, and since when.
    pub fn busy_since(&self) -> Option<Instant> {
        self.pending.and(self.pending_since)
    }

    /// The stage the worker is in, while busy.
    pub fn progress(&self) -> Option<String> {
        self.shared.progress.lock().unwrap_or_else(PoisonError::into_inner).clone()
    }

    /// Asks the worker to abandon the current job at the next stage boundary.
    pub fn cancel(&self) {
        self.shared.cancel.store(true, Ordering::SeqCst);
    }

    /// Whether the worker thread is still alive.
    pub fn is_running(&self) -> bool {
        self.thread.as_ref().is_some_and(|t| !t.is_finished())
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.cancel();
        self.jobs = None; // closes the channel: the thread's loop ends
        if let Some(thread) = self.thread.take() {
            // A panic was already reported as an error reply; nothing left to do with it here.
            let _ = thread.join();
        }
    }
}

/// The worker thread's loop: newest job first, one reply per job.
fn run(
    jobs: &Receiver<Job>,
    replies: &Sender<Reply>,
    shared: Arc<Shared>,
    repaint: Arc<dyn Fn() + Send + Sync>,
    texture: Option<Arc<ImageTexture>>,
) {
    let mut pipeline = new_pipeline(&shared, &repaint);
    // The reference image of a comparison keeps its own stage cache.
    let mut reference = new_pipeline(&shared, &repaint);
    // The metamerism view's second light: the window's source, lit again.
    let mut lit_b = Pipeline::new();
    let mut on_screen = OnScreen::default();
    // A job that arrived while the previous one ran (seen by `newer_job_waiting`).
    let mut pending: Option<Job> = None;
    while let Some(mut job) = pending.take().or_else(|| jobs.recv().ok()) {
        // Latest request wins: skip everything that queued up behind this one.
        // A dropped reload is kept as the newer job's.
        while let Ok(newer) = jobs.try_recv() {
            let reload = job.reload || newer.reload;
            job = Job { reload, ..newer };
        }
        let mut newer_job_waiting = || {
            if pending.is_none() {
                pending = jobs.try_recv().ok();
            }
            pending.is_some()
        };
        let pipelines = (&mut pipeline, &mut reference, &mut lit_b);
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            process(&job, pipelines, texture.as_deref(), &mut on_screen, &mut newer_job_waiting)
        }));
        shared.set_progress(None);
        let reply = match outcome {
            Ok(Ok(frame)) => Reply::Frame(Box::new(frame)),
            Ok(Err(PipelineError::Cancelled)) => Reply::Cancelled(job),
            Ok(Err(e)) => Reply::Error { job, message: in_the_window(&e) },
            Err(panic) => {
                pipeline = new_pipeline(&shared, &repaint);
                reference = new_pipeline(&shared, &repaint);
                lit_b = Pipeline::new();
                let what = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "unknown cause".to_string());
                Reply::Error { job, message: format!("the conversion worker panicked: {what}") }
            }
        };
        if replies.send(reply).is_err() {
            return; // the UI is gone
        }
        repaint();
    }
}

/// The error as the window says it: the whole cause chain (an I/O error keeps its operating
/// system's reason), and the core's fix in the viewer's words: an open option is a start option
/// (the window has no control for it). Opening never ends in [`Fix::Overwrite`]: the viewer's
/// exports ask before replacing a file.
fn in_the_window(e: &PipelineError) -> String {
    let text = CauseChain(e).to_string();
    match fix_in_chain(e) {
        Some(Fix::Open(option)) => {
            let flag = format!("--{}", option.name());
            if text.contains(&flag) {
                text
            } else {
                format!("{text} (start spectone with {flag})")
            }
        }
        _ => text,
    }
}

/// A pipeline that shows its stage as progress text and stops when the user cancels.
fn new_pipeline(shared: &Arc<Shared>, repaint: &Arc<dyn Fn() + Send + Sync>) -> Pipeline {
    let (shared, repaint) = (Arc::clone(shared), Arc::clone(repaint));
    Pipeline::with_progress(Box::new(move |progress| {
        if shared.cancel.load(Ordering::SeqCst) {
            return ControlFlow::Break(());
        }
        let what = match progress {
            Progress::Opening(input) => format!("opening {input}"),
            Progress::Reading(input, fraction) => format!("reading {input}: {:.0}%", 100.0 * fraction),
            Progress::Integrating(options) => format!("computing XYZ ({})", options.observer.label()),
            Progress::Displaying => return ControlFlow::Continue(()),
        };
        shared.set_progress(Some(what));
        repaint();
        ControlFlow::Continue(())
    }))
}

/// A texture image as the 4 bytes a pixel [`Pipeline::texture_into`] writes.
struct TexturePixels(egui::ColorImage);

impl AsMut<[u8]> for TexturePixels {
    fn as_mut(&mut self) -> &mut [u8] {
        self.0.as_raw_mut()
    }
}

/// What the worker keeps of the image on screen: which input it is, and its XYZ pyramid with the
/// XYZ stage it was built from (a k change reuses it; a new XYZ stage builds another).
#[derive(Default)]
struct OnScreen {
    input: Option<Input>,
    pyramid: Option<(Arc<XyzStage>, Arc<XyzPyramid>)>,
}

/// A job's image as the window gets it: CPU texture pixels, or the XYZ pyramid for the shader.
struct Displayed {
    frame: crate::core::pipeline::Frame<()>,
    texture: Option<Arc<egui::ColorImage>>,
    pyramid: Option<Arc<ImagePyramid>>,
    xyz_pyramid: Option<Arc<XyzPyramid>>,
    pack: Duration,
    upload: Option<Duration>,
}

/// Runs one job: the image first (straight into the texture for an image already on screen, or
/// the XYZ pyramid for the window's shader), then the histograms and auto k, both cached by the
/// pipeline, then the reference and the metamerism map, if asked for.
fn process(
    job: &Job,
    (pipeline, reference, lit_b): (&mut Pipeline, &mut Pipeline, &mut Pipeline),
    texture: Option<&ImageTexture>,
    on_screen: &mut OnScreen,
    newer_job_waiting: &mut dyn FnMut() -> bool,
) -> Result<Frame, PipelineError> {
    let request = &job.request;
    if job.reload {
        // Read before dropping the cache, so a half-written file leaves the last good image.
        let opened = request.input.open(&mut |_| ControlFlow::Continue(()))?;
        pipeline.adopt(request.input.clone(), opened);
    }
    let tile_side = texture.map_or(MAX_TILE_SIDE, ImageTexture::tile_side);
    let shown = match display_on_gpu(job, pipeline, on_screen, tile_side)? {
        Some(shown) => shown,
        None => display_on_cpu(job, pipeline, texture, on_screen)?,
    };
    let latency = job.requested.elapsed();
    on_screen.input = Some(request.input.clone());
    let Displayed { frame, texture: image, pyramid, xyz_pyramid, pack, upload } = shown;
    let chroma = pipeline.chromaticity(&request.input, &request.xyz, frame.settings.primaries)?;
    let chroma_after = chroma_after(job, pipeline, &frame.settings, xyz_pyramid.as_deref(), newer_job_waiting)?;
    let auto_k = match pipeline.auto_k(&request.input, &request.xyz, job.key, frame.settings.exposure) {
        Ok(chosen) => Ok(chosen),
        Err(PipelineError::Tone(e)) => Err(e),
        Err(e) => return Err(e),
    };
    let timings = Timings { integrate: frame.before_display(), display: frame.display.duration, pack, upload, latency };
    let compared = job.compare.as_ref();
    let reference =
        compared.map(|c| compare_job::process(c, (request, frame.settings), (&mut *pipeline, reference), tile_side));
    let pipeline_stats = pipeline.stats();
    let metamerism = job.metamerism.as_ref().map(|m| metamerism_job::process(m, request, (pipeline, lit_b), tile_side));
    Ok(Frame {
        job: job.clone(),
        settings: frame.settings,
        texture: image,
        pyramid,
        xyz_pyramid,
        pipeline_stats,
        xyz: frame.xyz,
        source: frame.source,
        file_exposure: frame.file_exposure,
        chroma,
        chroma_after,
        auto_k,
        stats: frame.stats,
        slider_skipped: frame.slider_skipped,
        timings,
        reference,
        metamerism,
    })
}

/// The job's image for the window's shader, when it asked for that and the settings (exposure
/// resolved) allow: the XYZ stage and its pyramid, reused while the XYZ stays, and no per-pixel
/// pass. `None`: the CPU path draws it.
fn display_on_gpu(
    job: &Job,
    pipeline: &mut Pipeline,
    on_screen: &mut OnScreen,
    tile_side: usize,
) -> Result<Option<Displayed>, PipelineError> {
    if !job.gpu {
        return Ok(None);
    }
    let frame = pipeline.xyz_frame(&job.request)?;
    if !on_gpu(&frame.settings) {
        return Ok(None);
    }
    let t = Instant::now();
    let pyramid = match &on_screen.pyramid {
        Some((xyz, pyramid)) if Arc::ptr_eq(xyz, &frame.xyz) => Arc::clone(pyramid),
        _ => {
            let Some(built) = XyzPyramid::build(Arc::clone(&frame.xyz) as FullXyz, tile_side) else {
                return Ok(None); // an empty image: the CPU path says so
            };
            let built = Arc::new(built);
            on_screen.pyramid = Some((Arc::clone(&frame.xyz), Arc::clone(&built)));
            built
        }
    };
    let pack = t.elapsed();
    let xyz_pyramid = Some(pyramid);
    Ok(Some(Displayed { frame, texture: None, pyramid: None, xyz_pyramid, pack, upload: None }))
}

/// The job's image on the CPU, rendered straight into the texture's image (opaque, so
/// unmultiplied and premultiplied RGBA are the same bytes, and no copy of the frame is made); an
/// update of the image on screen goes straight into the texture, a new image's first frame is
/// left to the UI, which fits the view to it in the same frame.
fn display_on_cpu(
    job: &Job,
    pipeline: &mut Pipeline,
    texture: Option<&ImageTexture>,
    on_screen: &mut OnScreen,
) -> Result<Displayed, PipelineError> {
    let request = &job.request;
    let frame = pipeline
        .texture_into(request, NONFINITE_MARKER, |size| TexturePixels(egui::ColorImage::filled(size, Color32::BLACK)))?
        .map(|pixels| Arc::new(pixels.0));
    on_screen.pyramid = None; // the CPU path holds its frame instead
    let t = Instant::now();
    let image = Arc::clone(&frame.image);
    let tile_side = texture.map_or(MAX_TILE_SIDE, ImageTexture::tile_side);
    let pyramid = ImagePyramid::build(Arc::clone(&image), tile_side).map(Arc::new);
    let pack = t.elapsed();
    let t = Instant::now();
    let same_image = on_screen.input.as_ref() == Some(&request.input);
    let uploaded = same_image
        && texture
            .zip(pyramid.as_ref())
            .is_some_and(|(texture, p)| texture.set_if_newer(job.id, Arc::clone(p) as Arc<dyn TileSource>));
    let upload = uploaded.then(|| t.elapsed());
    let frame = frame.map(|_| ());
    Ok(Displayed { frame, texture: Some(image), pyramid, xyz_pyramid: None, pack, upload })
}

/// The chromaticities after gamut handling. On the GPU path from the pyramid level nearest
/// [`DENSITY_PIXELS`] (the plot says so), so a k change is no whole-image pass; on the CPU path
/// from every pixel, except that while the user drags and a newer job already waits, the last
/// one stands in (the texture is already up to date).
fn chroma_after(
    job: &Job,
    pipeline: &mut Pipeline,
    settings: &DisplaySettings,
    xyz_pyramid: Option<&XyzPyramid>,
    newer_job_waiting: &mut dyn FnMut() -> bool,
) -> Result<Arc<ChromaHistogram>, PipelineError> {
    if let Some(pyramid) = xyz_pyramid {
        let (_, level) = pyramid.level_nearest(DENSITY_PIXELS);
        return Ok(pipeline.chromaticity_after_gamut_of(level, settings));
    }
    Ok(match pipeline.last_chromaticity_after_gamut().filter(|_| newer_job_waiting()) {
        Some(stand_in) => stand_in,
        None => pipeline.chromaticity_after_gamut(&job.request.input, &job.request.xyz, settings)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::core::colour::tonemap::ToneK;
    use crate::core::pipeline::XyzOptions;
    use crate::core::spectral::scene::SeedScene;

    fn settings(k: f64) -> DisplaySettings {
        DisplaySettings::seed_page(ToneK::new(k).unwrap())
    }

    fn request(input: Input, settings: DisplaySettings) -> Request {
        Request { input, xyz: XyzOptions::default(), settings, exposure_from_file: true }
    }

    fn seed(width: usize, height: usize) -> Input {
        Input::Seed { size: SeedScene::new(width, height).unwrap() }
    }

    #[test]
    fn latest_request_wins_and_xyz_is_cached() {
        let mut worker = Worker::spawn(|| {}, None).unwrap();
        let first = worker.submit(request(seed(256, 256), settings(1.0)));
        let replies = worker.wait(Duration::from_secs(60));
        let Some(Reply::Frame(frame)) = replies.last() else { panic!("a frame") };
        assert_eq!(frame.job.id, first);
        assert!(frame.timings.integrate.is_some(), "first job computes XYZ");

        let ids: Vec<u64> = (1..=50).map(|i| worker.submit(request(seed(256, 256), settings(f64::from(i))))).collect();
        let replies = worker.wait(Duration::from_secs(60));
        assert!(replies.len() < ids.len(), "stale requests are dropped: {} replies for 50 jobs", replies.len());
        let Some(Reply::Frame(last)) = replies.last() else { panic!("a frame") };
        assert_eq!(last.job.id, *ids.last().unwrap());
        assert_eq!(last.settings.k.get(), 50.0);
        assert_eq!(last.timings.integrate, None, "a k change reuses the cached XYZ");
        assert!(Arc::ptr_eq(&last.xyz, &frame.xyz));
        assert_eq!(worker.busy_since(), None);
    }

    #[test]
    fn a_panic_is_reported_and_the_worker_keeps_going() {
        // The core's inputs are all checked now, so the panic is injected: the first progress
        // repaint, which runs inside the job, panics.
        let fired = std::sync::atomic::AtomicBool::new(false);
        let repaint = move || assert!(fired.swap(true, Ordering::SeqCst), "injected panic");
        let mut worker = Worker::spawn(repaint, None).unwrap();
        worker.submit(request(seed(8, 8), settings(1.0)));
        let replies = worker.wait(Duration::from_secs(60));
        match replies.last() {
            Some(Reply::Error { message, .. }) => assert!(message.contains("panicked: injected panic"), "{message}"),
            other => panic!("expected an error reply, got {other:?}"),
        }
        worker.submit(request(seed(8, 8), settings(1.0)));
        assert!(matches!(worker.wait(Duration::from_secs(60)).last(), Some(Reply::Frame(_))));
        assert!(worker.is_running());
    }

    #[test]
    fn the_files_ev_is_used_unless_the_user_typed_an_exposure() {
        use exr::prelude::*;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ev.exr");
        let band = |name: &str| AnyChannel::new(Text::from(name), FlatSamples::F32(vec![1e-3]));
        let mut attributes = LayerAttributes::default();
        attributes.other.insert(Text::from("EV"), AttributeValue::F32(3.0));
        let layer = Layer::new(
            (1, 1),
            attributes,
            Encoding::UNCOMPRESSED,
            AnyChannels::sort(SmallVec::from_vec(vec![band("S0.540,0nm"), band("S0.560,0nm")])),
        );
        Image::from_layer(layer).write().to_file(&path).unwrap();

        let mut worker = Worker::spawn(|| {}, None).unwrap();
        let image = Input::file(path);
        let typed = DisplaySettings { exposure: Exposure::new(-1.0).unwrap(), ..settings(1e-3) };
        worker.submit(request(image.clone(), typed));
        let reply = worker.wait(Duration::from_secs(60)).pop();
        let Some(Reply::Frame(from_file)) = reply else { panic!("a frame, got {reply:?}") };
        assert_eq!(from_file.file_exposure.stops(), 3.0);
        assert_eq!(from_file.settings.exposure.stops(), 3.0, "the file's EV replaces the typed one");
        worker.submit(Request { exposure_from_file: false, ..request(image, typed) });
        let Some(Reply::Frame(own)) = worker.wait(Duration::from_secs(60)).pop() else { panic!("a frame") };
        assert_eq!(own.settings.exposure.stops(), -1.0);
        // 16× less light on screen: the exposed pixel is darker.
        let green = |f: &Frame| f.texture.as_ref().unwrap().pixels[0].g();
        assert!(green(&own) < green(&from_file));
    }

    #[test]
    fn a_bad_file_is_an_error_naming_it() {
        let mut worker = Worker::spawn(|| {}, None).unwrap();
        worker.submit(request(Input::file("/nonexistent/x.tiff"), settings(1.0)));
        match worker.wait(Duration::from_secs(60)).last() {
            Some(Reply::Error { message, .. }) => {
                assert!(message.contains("/nonexistent/x.tiff"), "{message}");
                // The whole chain: the operating system's reason is not lost.
                let reason = std::fs::File::open("/nonexistent/x.tiff").unwrap_err().to_string();
                assert!(message.ends_with(&reason), "{message}");
            }
            other => panic!("expected an error reply, got {other:?}"),
        }
    }

    #[test]
    fn the_window_names_the_start_option_that_cures_an_error_once() {
        use crate::core::formats::band_stack::BandStackError;
        use crate::core::readable::OverMemoryLimit;
        use crate::core::source::SourceError;
        let missing = PipelineError::Source(SourceError::MissingWavelengths("c.npy".into()));
        assert_eq!(
            in_the_window(&missing),
            "c.npy: a .npy cube needs its band wavelengths (start spectone with --wavelengths)"
        );
        let memory = OverMemoryLimit { needed: 10, limit: 5 };
        let stack =
            PipelineError::Source(SourceError::BandStack(BandStackError::TooLarge { path: "t.tif".into(), memory }));
        assert!(
            in_the_window(&stack).ends_with("5 bytes (start spectone with --max-memory)"),
            "{}",
            in_the_window(&stack)
        );
        let none = PipelineError::Source(SourceError::UnsupportedFormat("a.txt".into()));
        assert!(!in_the_window(&none).contains("start spectone"));
    }
}
