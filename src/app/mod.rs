//! The egui viewer: eframe setup and [`SpectoneApp`], which owns the persisted [`ViewState`], the
//! transient [`UiState`], the conversion [`Worker`] and the image texture, and lays out the areas
//! of the window, one file each: [`menu`], [`controls`] (left), [`viewer`] (centre),
//! [`right_panel`], [`status`], [`messages`], [`overlays`] and [`shortcuts`].
//!
//! Every frame the app compares what the panels chose with the last request and, when it changed,
//! sends the worker a job; replies arrive on a channel with a repaint request and are uploaded
//! into the one texture with `TextureHandle::set`. Panels return [`Command`]s, run after drawing.
//! What else is derived from the frame (the out-of-gamut zebra, a region's mean spectrum, one
//! band as a picture) comes from [`frame_views`], each on its own thread. The UI thread never
//! converts, opens, writes or walks a whole image.

pub mod band_view;
pub mod chromaticity;
pub mod commands;
pub mod compare;
pub mod controls;
pub mod derived;
pub mod export;
pub mod files;
pub mod frame_views;
pub mod gamut_overlay;
pub mod gpu;
pub mod image_texture;
pub mod inspector;
pub mod legend;
pub mod light_controls;
pub mod menu;
pub mod messages;
pub mod metamerism_panel;
pub mod metamerism_view;
pub mod overlays;
pub mod pins;
pub mod polarisation_view;
pub mod region;
pub mod right_panel;
pub mod see_as;
pub mod shortcuts;
pub mod spectrum_export;
pub mod spectrum_reader;
pub mod state;
pub mod status;
pub mod tile_source;
pub mod ui_state;
pub mod viewer;
pub mod watching;
pub mod worker;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use self::band_view::BandView;
use self::chromaticity::{ChromaTextures, Densities};
pub use self::commands::Command;
use self::controls::ImageFacts;
use self::export::RunningExport;
use self::frame_views::{FrameViews, Wanted};
use self::gpu::image_view::GpuImages;
use self::gpu::uniforms::{on_gpu, Look as GpuLook, Uniforms};
use self::image_texture::{ImageTexture, NONFINITE_MARKER};
use self::messages::Messages;
use self::polarisation_view::{PolarisationImage, PolarisationView, PolarisationViewError};
use self::right_panel::Pointed;
use self::spectrum_reader::SpectrumReader;
use self::state::ViewState;
pub use self::status::DisplayPath;
use self::tile_source::TileSource;
use self::ui_state::UiState;
use self::viewer::Marks;
use self::watching::Watching;
use self::worker::compare_job::{Difference, ReferenceFrame};
use self::worker::{Extras, Frame, Reply, Worker};
use crate::core::input::Input;
use crate::core::look::{KChoice, Look};
use crate::core::pipeline::Request;
use crate::core::readable::CauseChain;
use crate::core::render::chromaticity::ChromaHistogram;
use crate::core::render::display::DisplaySettings;
use crate::core::source::OpenOptions;
use crate::core::watch::{newest_spectral_file, WatchTarget};

/// Key of the persisted [`ViewState`].
pub const STATE_KEY: &str = "spectone view state";

/// The viewer application.
pub struct SpectoneApp {
    /// Persisted choices.
    state: ViewState,
    /// What the window holds only while it runs.
    ui: UiState,
    /// The conversion thread.
    worker: Worker,
    /// The image texture, allocated once, updated in place by the worker and by `show_frame`.
    texture: Arc<ImageTexture>,
    /// eframe's wgpu renderer, with the display shader installed: the image is then drawn by it
    /// whenever the settings allow ([`Self::display_path`]).
    gpu: Option<eframe::egui_wgpu::RenderState>,
    /// The chromaticity densities, before and after gamut handling.
    chroma_textures: ChromaTextures,
    /// The frame on screen (texture pixels, cached XYZ, stats).
    frame: Option<Box<Frame>>,
    /// The image requested (becomes the shown image when its frame arrives).
    image: Input,
    /// How files are opened: `--layer`, `--max-memory`, `--wavelengths` from the command line.
    open_options: OpenOptions,
    /// The last request sent, with the comparison and metamerism map it asked for.
    last_request: Option<(Request, Extras)>,
    /// The zebra, region figures and band picture of the frame on screen.
    views: FrameViews,
    /// Spectra of an image left in its file, read on their own thread.
    spectra: SpectrumReader,
    /// The saved state and what a look given for this run made of it ([`Self::with_look`]):
    /// [`eframe::App::save`] puts back every choice the user left at the look's.
    look_start: Option<(ViewState, ViewState)>,
    ctx: egui::Context,
}

impl SpectoneApp {
    /// Creates the app: restores the saved state, starts the worker, opens `file` (or the seed).
    /// Image tiles stay within the GPU's largest texture side (wgpu's limit when eframe runs on
    /// wgpu; egui's conservative 2048 otherwise).
    pub fn new(cc: &eframe::CreationContext<'_>, file: Option<PathBuf>) -> std::io::Result<Self> {
        let state = cc
            .storage
            .and_then(|s| eframe::get_value::<ViewState>(s, STATE_KEY))
            .map(ViewState::sanitised)
            .unwrap_or_default();
        let gpu_limit = cc.wgpu_render_state.as_ref().map(|rs| rs.device.limits().max_texture_dimension_2d as usize);
        let max_side = gpu_limit.unwrap_or_else(|| cc.egui_ctx.input(|i| i.max_texture_side));
        let mut app = Self::with_texture_limit(&cc.egui_ctx, state, file, max_side)?;
        if let Some(render_state) = &cc.wgpu_render_state {
            GpuImages::install(render_state);
            app.gpu = Some(render_state.clone());
        }
        Ok(app)
    }

    /// Creates the app with a given state (tests start from defaults), with egui's idea of the
    /// largest texture side (2048 until a renderer says otherwise).
    pub fn with_state(ctx: &egui::Context, state: ViewState, file: Option<PathBuf>) -> std::io::Result<Self> {
        let max_side = ctx.input(|i| i.max_texture_side);
        Self::with_texture_limit(ctx, state, file, max_side)
    }

    /// Creates the app with image tiles of at most `max_texture_side` texels a side.
    pub fn with_texture_limit(
        ctx: &egui::Context,
        state: ViewState,
        file: Option<PathBuf>,
        max_texture_side: usize,
    ) -> std::io::Result<Self> {
        add_fallback_font(ctx);
        let repaint = ctx.clone();
        let texture = ImageTexture::new(ctx, "image", max_texture_side);
        let worker = Worker::spawn(move || repaint.request_repaint(), Some(Arc::clone(&texture)))?;
        let repaint = ctx.clone();
        let spectra = SpectrumReader::spawn(move || repaint.request_repaint())?;
        let ui = UiState { open_at_auto: file.is_some() && state.auto_k_for_files, ..UiState::default() };
        let image = file.map_or_else(Input::default, Input::file);
        Ok(Self {
            state,
            ui,
            worker,
            texture,
            gpu: None,
            chroma_textures: ChromaTextures::default(),
            frame: None,
            image,
            open_options: OpenOptions::default(),
            last_request: None,
            views: FrameViews::new(ctx, max_texture_side),
            spectra,
            look_start: None,
            ctx: ctx.clone(),
        })
    }

    /// Sets the controls `look` gives, for this run (the command line's look options): saving
    /// keeps the saved choices wherever the user left the look's. `--k auto` opens even the seed
    /// scene at its auto k, a fixed k every file at that k.
    #[must_use]
    pub fn with_look(mut self, look: &Look) -> Self {
        if *look == Look::default() {
            return self;
        }
        let saved = self.state.clone();
        self.state.apply_look(look);
        if let Some(k) = look.k {
            self.ui.open_at_auto = k == KChoice::Auto;
        }
        if let Some(key) = look.key {
            self.worker.set_key(key);
        }
        self.look_start = Some((saved, self.state.clone()));
        self
    }

    /// Opens files with these options (`--layer`, `--max-memory`, `--wavelengths`).
    #[must_use]
    pub fn with_open_options(mut self, options: OpenOptions) -> Self {
        self.open_options = options;
        self
    }

    /// Compares the image with the reference at `path` (`--compare`).
    #[must_use]
    pub fn with_reference(mut self, path: PathBuf) -> Self {
        self.ui.compare.set(path);
        self
    }

    /// Watches `target` and reloads it when it changes; a folder shows its newest spectral file.
    #[must_use]
    pub fn with_watch(mut self, target: WatchTarget) -> Self {
        if let WatchTarget::Folder(folder) = &target {
            if let Ok(Some(newest)) = newest_spectral_file(folder) {
                self.ui.open_at_auto = self.state.auto_k_for_files;
                self.image = Input::file(newest);
            }
        }
        self.watch(Some(target));
        self
    }

    /// Starts watching `target`, or stops watching (`None`); a watch that fails to start is an
    /// error message.
    fn watch(&mut self, target: Option<WatchTarget>) {
        self.ui.watching = None;
        match target.map(|t| Watching::start(t, &self.ctx)).transpose() {
            Ok(watching) => self.ui.watching = watching,
            Err(e) => self.ui.error = Some(CauseChain(&e).to_string()),
        }
    }

    /// The watched file or folder, when watching.
    pub fn watched(&self) -> Option<&WatchTarget> {
        self.ui.watching.as_ref().map(Watching::target)
    }

    /// Asks the worker to read the watched file again when it changed or a retry is due; view,
    /// zoom and settings stay, and k stays fixed (auto k does not jump with every frame).
    fn reload_if_due(&mut self) {
        let Some(path) = self.ui.watching.as_mut().and_then(|w| w.take_due(&self.ctx)) else { return };
        if self.showing_file() {
            self.ui.k_auto = false;
        } else {
            self.ui.open_at_auto = self.state.auto_k_for_files;
        }
        self.image = Input::File { path, options: self.open_options.clone() };
        let (request, extras) = self.wanted();
        self.worker.submit_compared(request.clone(), extras.clone(), true);
        self.last_request = Some((request, extras));
    }

    /// Never tries the native file dialog; the typed-path window says `why` instead.
    #[must_use]
    pub fn without_native_dialogs(mut self, why: String) -> Self {
        self.ui.files.native_disabled = Some(why);
        self
    }

    /// Blocks until the worker answered the newest request and applies the answer, again while
    /// an answer asks for another frame (a file opened at auto k) (tests: makes every step
    /// deterministic). The running app never calls this.
    pub fn wait_for_worker(&mut self) {
        for _ in 0..8 {
            self.submit_if_changed();
            let replies = self.worker.wait(Duration::from_secs(120));
            self.apply(replies);
            if self.last_request.as_ref() == Some(&self.wanted()) {
                break;
            }
        }
        self.want_views();
        self.views.wait(Duration::from_secs(120));
    }

    /// Takes what the worker, the export and the overlay threads sent.
    fn poll_threads(&mut self) {
        let replies = self.worker.poll();
        self.apply(replies);
        self.reload_if_due();
        if let Some(result) = self.ui.export.as_ref().and_then(RunningExport::poll) {
            self.ui.export = None;
            self.finish_export(Some(result));
        }
        self.want_views();
        self.views.poll();
    }

    /// The zebra, region figures and band picture the user switched on.
    fn want_views(&mut self) {
        let wanted = Wanted {
            zebra: self.state.gamut_overlay,
            region: self.ui.region,
            band: self.ui.band_view,
            polarisation: self.ui.polarisation_view,
        };
        self.views.want(self.frame.as_deref(), wanted);
    }

    /// The band view's picture (tests).
    pub fn band_pixels(&self) -> Option<&egui::ColorImage> {
        self.views.band().map(|(_, _, picture)| picture)
    }

    /// The polarisation map's picture and values, or why there is none (tests).
    pub fn polarisation_pixels(&self) -> Option<Result<&PolarisationImage, &PolarisationViewError>> {
        self.views.polarisation().map(|r| r.map(|(_, p, _)| p))
    }

    /// Blocks until the running export finished (tests).
    pub fn wait_for_export(&mut self) {
        if let Some(export) = self.ui.export.take() {
            let result = export.wait(Duration::from_secs(120));
            self.finish_export(result);
        }
    }

    /// The chromaticity histograms of the frame on screen, before and after gamut handling.
    pub fn chroma_histograms(&self) -> Option<(Arc<ChromaHistogram>, Arc<ChromaHistogram>)> {
        self.frame.as_ref().map(|f| (Arc::clone(&f.chroma), Arc::clone(&f.chroma_after)))
    }

    /// The XYZ of the frame on screen (tests: what a vision made of it).
    pub fn frame_xyz(&self) -> Option<&crate::core::spectral::image::XyzImage> {
        self.frame.as_ref().map(|f| &f.xyz.xyz)
    }

    /// The reference image B with the difference, while comparing.
    pub fn reference_frame(&self) -> Option<&ReferenceFrame> {
        self.frame.as_ref()?.reference.as_ref()?.as_ref().ok()
    }

    /// The metamerism view's map of the frame on screen, while the view is on.
    pub fn metamerism_map(&self) -> Option<&Difference> {
        self.frame.as_ref()?.metamerism.as_ref()?.as_ref().ok()
    }

    /// How often the spectra of a streamed image were read from its file (on the reader's
    /// thread; tests: a read spectrum is not read again, and no frame reads the file).
    pub fn spectrum_reads(&self) -> u64 {
        self.spectra.reads()
    }

    /// The pixels last uploaded into the image texture (`None` on the GPU path, which makes none).
    pub fn texture_pixels(&self) -> Option<&egui::ColorImage> {
        self.frame.as_ref()?.texture.as_deref()
    }

    /// The frame on screen (tests: its pipeline counts, its path).
    pub fn frame(&self) -> Option<&Frame> {
        self.frame.as_deref()
    }

    /// Tiles uploaded for the image so far: RGBA tiles into the image texture, and on the GPU
    /// path XYZ tiles into the renderer ([`GpuImages::uploads`]).
    pub fn texture_uploads(&self) -> u64 {
        let renderer = self.gpu.as_ref().map(|rs| rs.renderer.read());
        let xyz = renderer.as_ref().and_then(|r| r.callback_resources.get::<GpuImages>()).map_or(0, GpuImages::uploads);
        self.texture.uploads() + xyz
    }

    /// Who draws the image's display stages now, and why not the shader.
    pub fn display_path(&self) -> DisplayPath {
        if let Some(frames) = self.texture.on_gpu() {
            return DisplayPath::Gpu { frames };
        }
        let why = if self.gpu.is_none() {
            "no wgpu renderer"
        } else if self.ui.compare.request(&self.open_options).is_some() {
            "compare view"
        } else if self.ui.metamerism.request().is_some() {
            "metamerism view"
        } else if !on_gpu(&self.shown_settings()) {
            "k out of the shader's range"
        } else {
            "no image on the GPU yet"
        };
        DisplayPath::Cpu(why)
    }

    /// The settings the controls hold, resolved as the frame on screen resolved them (the file's
    /// exposure, the source white), so the shader draws what the worker would.
    fn shown_settings(&self) -> DisplaySettings {
        let mut settings = self.state.display_settings();
        if let Some(frame) = &self.frame {
            if self.state.exposure_from_file {
                settings.exposure = frame.file_exposure;
            }
            settings.adaptation.source_white = frame.settings.adaptation.source_white;
        }
        settings
    }

    /// Gives the shader the settings the controls hold: on the GPU path the one write a k, gamut,
    /// primaries, transfer or exposure change makes. A k the shader does not take writes nothing
    /// (the worker's CPU frame replaces the image).
    fn update_uniforms(&self) {
        let look = GpuLook { invalid: NONFINITE_MARKER, zebra: None, linear_output: false };
        if let Some(uniforms) = Uniforms::new(&self.shown_settings(), &look) {
            self.texture.set_uniforms(uniforms);
        }
    }

    /// Texture memory the image, the zebra and the band picture hold now, in bytes (tests: it
    /// follows the window, not the image).
    pub fn texture_bytes(&self) -> usize {
        self.texture.texture_bytes() + self.views.texture_bytes()
    }

    /// The out-of-gamut zebra drawn over the image, when switched on.
    pub fn overlay_pixels(&self) -> Option<&egui::ColorImage> {
        self.views.zebra(self.frame.as_deref()).map(|(_, mask)| mask)
    }

    /// Whether a job was sent to the worker whose answer has not been taken yet.
    pub fn converting(&self) -> bool {
        self.worker.busy_since().is_some()
    }

    /// The persisted choices, as [`eframe::App::save`] stores them.
    pub fn view_state(&self) -> &ViewState {
        &self.state
    }

    /// Where the image was drawn in the last frame, in screen points.
    pub fn image_rect(&self) -> Option<egui::Rect> {
        self.ui.viewer.image_rect
    }

    /// The image view's area in the last frame, in screen points.
    pub fn view_rect(&self) -> Option<egui::Rect> {
        self.ui.viewer.view_rect
    }

    /// Where the status bar was drawn in the last frame (tests mask its changing numbers).
    pub fn status_rect(&self) -> Option<egui::Rect> {
        self.ui.status_rect
    }

    /// Whether a file (not the seed scene) is on screen.
    fn showing_file(&self) -> bool {
        matches!(self.shown_image(), Some(Input::File { .. }))
    }

    fn shown_image(&self) -> Option<&Input> {
        self.frame.as_ref().map(|f| f.input())
    }

    /// What the window should show now.
    fn wanted_request(&self) -> Request {
        Request {
            input: self.image.clone(),
            xyz: self.state.xyz_options(),
            settings: self.state.display_settings(),
            exposure_from_file: self.state.exposure_from_file,
        }
    }

    /// What the window should show now, what it compares it with and the second light of the
    /// metamerism view.
    fn wanted(&self) -> (Request, Extras) {
        let compare = self.ui.compare.request(&self.open_options);
        let metamerism = self.ui.metamerism.request();
        // Compare and metamerism show or wipe over the CPU texture: they keep the CPU path.
        let gpu = self.gpu.is_some() && compare.is_none() && metamerism.is_none();
        (self.wanted_request(), Extras { compare, metamerism, gpu })
    }

    fn submit_if_changed(&mut self) {
        if let Input::File { options, .. } = &mut self.image {
            options.clone_from(&self.open_options);
        }
        let want = self.wanted();
        if self.last_request.as_ref() != Some(&want) {
            self.worker.submit_compared(want.0.clone(), want.1.clone(), false);
            self.last_request = Some(want);
        }
    }

    fn apply(&mut self, replies: Vec<Reply>) {
        for reply in replies {
            match reply {
                Reply::Frame(frame) => self.show_frame(frame),
                Reply::Error { job, message } => {
                    match (&mut self.ui.watching, &job.request.input) {
                        // Half-written, most likely: wait for the writer to finish.
                        (Some(w), Input::File { path, .. }) if w.covers(path) => w.open_failed(message),
                        _ => self.ui.error = Some(message),
                    }
                    self.revert_image(&job.request.input);
                }
                Reply::Cancelled(job) => {
                    self.ui.notice = Some(format!("cancelled loading {}", job.request.input));
                    self.revert_image(&job.request.input);
                }
            }
        }
    }

    /// After a failed or cancelled open, go back to the image on screen (the seed if none).
    fn revert_image(&mut self, failed: &Input) {
        if *failed == self.image {
            self.ui.open_at_auto = false;
            self.image = self.shown_image().cloned().unwrap_or_default();
        }
    }

    fn show_frame(&mut self, mut frame: Box<Frame>) {
        if self.frame.as_ref().is_some_and(|f| f.job.id > frame.job.id) {
            return; // an older answer overtaken by a newer one
        }
        // A new frame of the watched image is no new image: the view, pins and region stay.
        let watched_frame = frame.job.reload && self.showing_file();
        let new_image = !watched_frame && self.shown_image() != Some(frame.input());
        if let Some(watching) = self.ui.watching.as_mut().filter(|_| frame.job.reload) {
            watching.reloaded();
            self.ui.error = None;
        }
        if new_image && std::mem::take(&mut self.ui.open_at_auto) {
            self.ui.k_auto = true;
        }
        if self.follow_auto_k(&frame) && new_image {
            return; // a new file at the wrong k: the old image stays until the one at auto k is back
        }
        self.set_texture(&frame);
        self.chroma_textures.update(&self.ctx, self.frame.as_deref(), &frame);
        if new_image {
            self.ui.viewer.fit();
            self.ui.pins.clear();
            self.ui.last_hovered = None;
            self.ui.region = None;
            self.ui.band_view = BandView::default();
            self.ui.polarisation_view = PolarisationView::default();
            if let Input::File { path, .. } = frame.input() {
                self.state.remember_file(path);
            }
            self.ui.error = None;
        }
        self.ui.compare.arrived(&self.texture, &self.ctx, &mut frame, self.frame.as_deref(), &mut self.ui.error);
        self.ui.metamerism.arrived(&self.texture, &self.ctx, &frame);
        self.frame = Some(frame);
    }

    /// Sets the image texture unless the worker did, and notes the times.
    fn set_texture(&mut self, frame: &Frame) {
        let measured = &mut self.ui.measured;
        match frame.timings.upload {
            Some(upload) => {
                measured.upload = upload;
                measured.latency = frame.timings.latency;
            }
            None => {
                let t = Instant::now();
                if let Some(pyramid) = &frame.xyz_pyramid {
                    self.texture.set_xyz_if_newer(frame.job.id, Arc::clone(pyramid));
                } else if let Some(pyramid) = &frame.pyramid {
                    self.texture.set_if_newer(frame.job.id, Arc::clone(pyramid) as Arc<dyn TileSource>);
                } else {
                    self.texture.clear(); // an empty image: nothing to draw
                }
                measured.upload = t.elapsed();
                measured.latency = frame.job.requested.elapsed();
            }
        }
        let t = frame.timings;
        let compute = t.integrate.unwrap_or_default() + t.display + t.pack;
        measured.texture_set(frame.job.requested + measured.latency, compute);
    }

    /// File ▸ Watch this file: starts watching the file on screen, or stops any watch.
    fn toggle_watch(&mut self) {
        let file = match self.shown_image() {
            Some(Input::File { path, .. }) if self.ui.watching.is_none() => Some(path.clone()),
            _ => None,
        };
        self.watch(file.map(WatchTarget::File));
    }

    /// Auto k of the image on screen (computed by the worker), as the slider holds it.
    fn auto_k(&self) -> Option<f64> {
        self.frame.as_ref()?.auto_k.as_ref().ok().map(|a| a.k.get())
    }

    /// While k follows auto, takes `frame`'s auto k; true when that asks for a new frame.
    fn follow_auto_k(&mut self, frame: &Frame) -> bool {
        if !self.ui.k_auto {
            return false;
        }
        match frame.auto_k {
            Ok(chosen) if chosen.k != frame.settings.k => {
                self.state.k = chosen.k;
                if let Some(notice) = chosen.notice() {
                    self.ui.notice = Some(notice.to_string());
                }
                true
            }
            Ok(_) => false,
            Err(_) => {
                self.ui.k_auto = false; // no luminance: nothing to follow
                false
            }
        }
    }

    fn image_name(&self) -> String {
        self.shown_image().map_or_else(|| self.image.name(), Input::name)
    }

    /// Commands from the input of this frame: keys, a dropped file, a native dialog's answer.
    fn input_commands(&mut self, ctx: &egui::Context) -> Vec<Command> {
        let mut commands = shortcuts::read(ctx, self.worker.busy_since().is_some());
        commands.extend(shortcuts::dropped_file(ctx));
        if let Some((purpose, path)) = self.ui.files.poll() {
            commands.push(overlays::path_command(purpose, path));
        }
        commands
    }

    /// The image with the pins and region over it; a click pins or unpins a pixel, a shift-drag
    /// selects a region. While comparing, B, the wipe or the difference replace A.
    fn image_view(&mut self, ui: &mut egui::Ui) -> Vec<Command> {
        self.update_uniforms();
        let pins: Vec<_> = self.ui.pins.coloured().collect();
        let frame = self.frame.as_deref();
        let compared = self.ui.compare.on_screen(frame, &self.texture).or_else(|| self.ui.metamerism.on_screen(frame));
        let polarisation = self.views.polarisation().and_then(Result::ok).filter(|_| compared.is_none());
        let band = self.views.band().filter(|_| polarisation.is_none() && compared.is_none());
        let zebra = self.views.zebra(self.frame.as_deref()).map(|(t, _)| t).filter(|_| compared.is_none());
        let overlay = if band.is_some() || polarisation.is_some() { None } else { zebra };
        let wipe = compared.as_ref().and_then(|c| c.wipe);
        let wiping = wipe.is_some();
        let marks = Marks { pins: &pins, region: self.ui.region, overlay, wipe };
        let picture = polarisation.map(|(t, _, _)| t).or(band.map(|(t, _, _)| t));
        let a = picture.unwrap_or(&*self.texture);
        let texture = self.frame.as_ref().and_then(|_| compared.as_ref().map_or(Some(a), |c| c.texture));
        let events = self.ui.viewer.show(ui, texture, &marks);
        if let Some(view) = self.ui.viewer.view_rect {
            match (polarisation, band) {
                (Some((_, p, _)), _) => polarisation_view::legend(ui.ctx(), view, p),
                (None, Some((_, b, _))) => band_view::legend(ui.ctx(), view, b),
                (None, None) => {}
            }
            if let Some(difference) = compared.as_ref().and_then(|c| c.legend) {
                compare::legend(ui.ctx(), view, difference);
            }
        }
        if let (true, Some(view), Some(image)) = (wiping, self.ui.viewer.view_rect, self.ui.viewer.image_rect) {
            compare::view::wipe_handle(ui, view, image, &mut self.ui.compare.split);
        }
        self.ui.hovered = events.hovered;
        self.ui.last_hovered = events.hovered.or(self.ui.last_hovered);
        let pin =
            events.clicked.map(|at| if self.ui.eyedropper { Command::PickWhite(at) } else { Command::TogglePin(at) });
        pin.into_iter().chain(events.region.map(Command::SelectRegion)).collect()
    }

    /// The left panel: the controls, then the messages.
    fn side_panel(&mut self, ui: &mut egui::Ui) -> Vec<Command> {
        let facts = ImageFacts::of(self.frame.as_deref(), self.auto_k(), self.ui.k_auto);
        let k_before = self.state.k;
        let mut commands = self.ui.controls.show(ui, &mut self.state, &facts, self.ui.eyedropper);
        if self.state.k != k_before {
            self.ui.k_auto = false; // the slider, a seed k or a typed number fixes k
        }
        if let Some(cube) = self.frame.as_ref().and_then(|f| f.source.cube()) {
            let centres: Vec<f64> = cube.bins().as_slice().iter().map(|b| b.centre()).collect();
            ui.separator();
            ui.heading("View");
            let polarisation = self.ui.polarisation_view;
            band_view::controls(ui, &mut self.ui.band_view, &centres, polarisation.on && !polarisation.over_luminance);
            polarisation_view::controls(ui, &mut self.ui.polarisation_view, cube.stokes().is_some());
            if let Some(Err(why)) = self.views.polarisation() {
                ui.colored_label(egui::Color32::LIGHT_RED, why.to_string());
            }
            commands.extend(metamerism_view::controls(ui, &mut self.ui.metamerism, self.frame.as_deref()));
        }
        commands
            .extend(compare::controls(ui, &mut self.ui.compare, self.frame.as_deref()).into_iter().map(Command::from));
        let messages = Messages {
            loading: self.worker.busy_since().map(|since| (since, self.worker.progress())),
            dialog_open: self.ui.files.native_open(),
            exporting: self.ui.export.is_some(),
            error: self.ui.error.as_deref(),
            notice: self.ui.notice.as_deref(),
            worker_running: self.worker.is_running(),
        };
        commands.extend(messages::show(ui, &messages));
        commands
    }
}

impl eframe::App for SpectoneApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let started = Instant::now();
        self.ui.measured.frame_started(started);
        let ctx = ui.ctx().clone();
        self.poll_threads();
        let mut commands = self.input_commands(&ctx);

        egui::Panel::top("menu").show(ui, |ui| {
            let watch = menu::WatchItem { watching: self.ui.watching.is_some(), can_watch: self.showing_file() };
            let name = self.image_name();
            let (recent, vision) = (&self.state.recent, &mut self.state.vision);
            commands.extend(menu::show(ui, recent, vision, self.frame.is_some(), watch, &name));
        });
        egui::Panel::bottom("status").show(ui, |ui| {
            let frame = self.frame.as_deref();
            let figures =
                compare::status_line(frame).or_else(|| metamerism_view::status_line(&self.ui.metamerism, frame));
            if let Some(line) = figures {
                ui.label(line);
            }
            let watch = self.ui.watching.as_ref().map(Watching::status);
            let path = self.display_path();
            self.ui.status_rect = Some(status::show(ui, frame, &self.ui.measured, path, watch.as_deref()));
        });
        egui::Panel::left("controls").resizable(false).exact_size(270.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| commands.extend(self.side_panel(ui)));
        });
        // A control changed: send the job now, not after laying out the rest of the window.
        self.submit_if_changed();
        // Fixed width: hovering or pinning must not widen the panel and move the image.
        egui::Panel::right("inspector").resizable(false).exact_size(340.0).show(ui, |ui| {
            let (space, observer) = (self.state.primaries.space(), self.state.observer);
            let frame = self.frame.as_deref();
            let densities = Densities::of(&self.chroma_textures, !self.ui.hide_after_gamut);
            let (pins, region) = (&self.ui.pins, self.views.region());
            let (hovered, last_hovered, spectra) = (self.ui.hovered, self.ui.last_hovered, &self.spectra);
            let pointed = Pointed { hovered, last_hovered, pins, region, spectra };
            let hide_after = &mut self.ui.hide_after_gamut;
            egui::ScrollArea::both().show(ui, |ui| {
                commands.extend(right_panel::show(ui, frame, &densities, &space, observer, &pointed, hide_after));
            });
        });
        // The spectra this frame did not show are no longer wanted.
        self.spectra.end_frame();
        egui::CentralPanel::no_frame().show(ui, |ui| commands.extend(self.image_view(ui)));
        let ui_state = &mut self.ui;
        commands.extend(overlays::show(
            &ctx,
            ui_state.help,
            ui_state.replace.as_ref(),
            &mut ui_state.files,
            &self.state.recent,
        ));

        for command in commands {
            self.run_command(command);
        }
        self.submit_if_changed();
        self.ui.measured.frame_ended(Instant::now());
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        match &self.look_start {
            Some((saved, started)) => eframe::set_value(storage, STATE_KEY, &self.state.to_save(saved, started)),
            None => eframe::set_value(storage, STATE_KEY, &self.state),
        }
    }
}

/// Adds the embedded Hack ([`crate::core::font`]) after egui's fonts, for the arrows, degree and
/// multiplication signs the default fonts lack.
fn add_fallback_font(ctx: &egui::Context) {
    use egui::epaint::text::{FontData, FontInsert, FontPriority, InsertFontFamily};
    let families = [egui::FontFamily::Proportional, egui::FontFamily::Monospace]
        .map(|family| InsertFontFamily { family, priority: FontPriority::Lowest })
        .to_vec();
    let data = FontData::from_static(crate::core::font::EMBEDDED_FONT);
    ctx.add_font(FontInsert::new("Hack", data, families));
}

/// Opens the viewer window on `file` (or the seed scene), or on the `watch`ed file or folder,
/// compared with `reference` when given, with the controls `look` gives, and runs until it is
/// closed.
pub fn run(
    file: Option<PathBuf>,
    open_options: OpenOptions,
    look: Look,
    watch: Option<WatchTarget>,
    reference: Option<PathBuf>,
) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("spectone")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([800.0, 500.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        ..eframe::NativeOptions::default()
    };
    let watch = watch.map(|target| match target {
        WatchTarget::File(f) => WatchTarget::File(absolute(&f)),
        WatchTarget::Folder(f) => WatchTarget::Folder(absolute(&f)),
    });
    let file = match &watch {
        Some(WatchTarget::File(f)) => Some(f.clone()),
        _ => file.map(|f| absolute(&f)),
    };
    eframe::run_native(
        "spectone",
        options,
        Box::new(move |cc| {
            let mut app = SpectoneApp::new(cc, file)?.with_open_options(open_options).with_look(&look);
            if let Some(target) = watch {
                app = app.with_watch(target);
            }
            if let Some(path) = reference {
                app = app.with_reference(absolute(&path));
            }
            Ok(Box::new(app) as Box<dyn eframe::App>)
        }),
    )
    .map_err(|e| anyhow::anyhow!("the viewer window failed: {e}"))
}

/// `path` made absolute, so recent files work from any folder; unchanged if that fails.
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}
