//! The egui viewer: eframe setup and [`SpectoneApp`], which owns the persisted [`ViewState`], the
//! conversion [`Worker`] and the image texture, and lays out the panels (one file each).
//!
//! Every frame the app compares what the panels chose with the last request and, when it changed,
//! sends the worker a job; replies arrive on a channel with a repaint request and are uploaded
//! into the one texture with `TextureHandle::set`. The UI thread never converts, opens or writes.

pub mod chromaticity;
pub mod controls;
pub mod export;
pub mod files;
pub mod image_texture;
pub mod inspector;
pub mod state;
pub mod viewer;
pub mod worker;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use egui::{Key, KeyboardShortcut, Modifiers, TextureHandle};

use self::controls::{Controls, ImageFacts};
use self::export::{ExportJob, RunningExport};
use self::files::{FileDialogs, Purpose};
use self::image_texture::ImageTexture;
use self::inspector::PixelReport;
use self::state::{mapping_strategies, GamutMode, ViewState};
use self::viewer::Viewer;
use self::worker::{Frame, ImageRef, Reply, Request, Worker};
use crate::core::exposure::Exposure;
use crate::core::image::Quantity;
use crate::core::scene::SeedScene;
use crate::core::source::{OpenOptions, Source};
use crate::core::tonemap::{auto_k, DEFAULT_KEY};

/// Key of the persisted [`ViewState`].
const STATE_KEY: &str = "spectone view state";

/// Shortcuts, as listed in the help overlay.
pub const SHORTCUTS: [(&str, &str); 11] = [
    ("Ctrl+O", "open a file (or drop one onto the window)"),
    ("Ctrl+S", "export the image as PNG"),
    ("Ctrl+T", "export the k-table"),
    ("0", "fit the image to the window"),
    ("1", "one image pixel per screen pixel"),
    ("wheel / drag", "zoom around the cursor / pan"),
    ("A", "auto k"),
    ("M", "toggle clamp ↔ mapping"),
    ("Esc", "cancel loading, close dialogs"),
    ("F1 or ?", "this help"),
    ("double-click", "fit"),
];

/// An action a panel asks for; applied after drawing.
#[derive(Debug, Clone, PartialEq)]
#[must_use]
pub enum Command {
    /// Ask for a file to open.
    OpenDialog,
    /// Open this file.
    Open(PathBuf),
    /// Show the built-in scene.
    OpenSeed,
    /// Ask where to export the PNG.
    ExportDialog,
    /// Export the PNG here.
    Export(PathBuf),
    /// Ask for the k-table folder.
    ExportTableDialog,
    /// Export the k-table into this folder.
    ExportTable(PathBuf),
    /// k = key / log-average luminance.
    AutoK,
    /// Stop the running load.
    Cancel,
}

/// Measured times of the UI thread, for the status bar (the worker's are in [`Frame::timings`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Measured {
    /// Setting the image texture for the last frame (by the worker, or here for a new image).
    pub upload: Duration,
    /// From the settings change to the new texture being set.
    pub latency: Duration,
    /// CPU time of the last UI frame (layout only; painting follows).
    pub frame: Duration,
    /// Time from one frame's start to the next while frames follow each other: the paint
    /// cadence, the most a new texture waits to be on screen.
    pub interval: Option<Duration>,
    /// Start of the last frame.
    last_start: Option<Instant>,
}

impl Measured {
    /// Notes the start of a frame.
    fn frame_started(&mut self, now: Instant) {
        if let Some(gap) = self.last_start.map(|t| now - t).filter(|gap| *gap < CONTINUOUS_FRAMES) {
            self.interval = Some(gap);
        }
        self.last_start = Some(now);
    }
}

/// Frames closer than this count as one stream of repaints (an idle gap is not a frame interval).
const CONTINUOUS_FRAMES: Duration = Duration::from_millis(250);

/// The viewer application.
pub struct SpectoneApp {
    /// Persisted choices.
    pub state: ViewState,
    /// The conversion thread.
    pub worker: Worker,
    /// The image texture, allocated once, updated in place by the worker and by `show_frame`.
    pub texture: Arc<ImageTexture>,
    /// The chromaticity histogram texture.
    pub chroma_texture: Option<TextureHandle>,
    /// The frame on screen (texture pixels, cached XYZ, stats).
    pub frame: Option<Box<Frame>>,
    /// The image requested (becomes the shown image when its frame arrives).
    pub image: ImageRef,
    /// Last error, shown in the window until dismissed.
    pub error: Option<String>,
    /// Last export result.
    pub notice: Option<String>,
    /// Zoom and pan.
    pub viewer: Viewer,
    /// Side-panel text fields.
    pub controls: Controls,
    /// Dialogs.
    pub files: FileDialogs,
    /// Export waiting for the user to confirm replacing files.
    pub confirm: Option<ExportJob>,
    /// Export in progress.
    pub export: Option<RunningExport>,
    /// Help overlay visible.
    pub help: bool,
    /// The pixel under the cursor.
    pub hovered: Option<(usize, usize)>,
    /// Times shown in the status bar.
    pub measured: Measured,
    /// How files are opened: `--layer`, `--max-memory`, `--wavelengths` from the command line.
    pub open_options: OpenOptions,
    /// Where the status bar was drawn (tests mask its changing numbers).
    pub status_rect: Option<egui::Rect>,
    last_request: Option<Request>,
    ctx: egui::Context,
}

impl SpectoneApp {
    /// Creates the app: restores the saved state, starts the worker, opens `file` (or the seed).
    pub fn new(cc: &eframe::CreationContext<'_>, file: Option<PathBuf>) -> std::io::Result<Self> {
        let state = cc
            .storage
            .and_then(|s| eframe::get_value::<ViewState>(s, STATE_KEY))
            .map(ViewState::sanitised)
            .unwrap_or_default();
        Self::with_state(&cc.egui_ctx, state, file)
    }

    /// Creates the app with a given state (tests start from defaults).
    pub fn with_state(ctx: &egui::Context, state: ViewState, file: Option<PathBuf>) -> std::io::Result<Self> {
        add_fallback_font(ctx);
        let repaint = ctx.clone();
        let texture = ImageTexture::new(ctx);
        let worker = Worker::spawn(move || repaint.request_repaint(), Some(Arc::clone(&texture)))?;
        let image = file.map_or(ImageRef::Seed(SeedScene::default()), ImageRef::File);
        Ok(Self {
            state,
            worker,
            texture,
            chroma_texture: None,
            frame: None,
            image,
            error: None,
            notice: None,
            viewer: Viewer::default(),
            controls: Controls::default(),
            files: FileDialogs::default(),
            confirm: None,
            export: None,
            help: false,
            hovered: None,
            measured: Measured::default(),
            open_options: OpenOptions::default(),
            status_rect: None,
            last_request: None,
            ctx: ctx.clone(),
        })
    }

    /// Blocks until the worker answered the newest request and applies the answer (tests: makes
    /// every step deterministic). The running app never calls this.
    pub fn wait_for_worker(&mut self) {
        self.submit_if_changed();
        let replies = self.worker.wait(Duration::from_secs(120));
        self.apply(replies);
    }

    /// Blocks until the running export finished (tests).
    pub fn wait_for_export(&mut self) {
        if let Some(export) = self.export.take() {
            let result = export.wait(Duration::from_secs(120));
            self.finish_export(result);
        }
    }

    /// The pixels last uploaded into the image texture.
    pub fn texture_pixels(&self) -> Option<&egui::ColorImage> {
        self.frame.as_ref().map(|f| &*f.texture)
    }

    /// The image on screen.
    pub fn shown_image(&self) -> Option<&ImageRef> {
        self.frame.as_ref().map(|f| &f.job.image)
    }

    fn submit_if_changed(&mut self) {
        let want = Request {
            image: self.image.clone(),
            open: self.open_options.clone(),
            xyz: self.state.xyz_options(),
            settings: self.state.display_settings(),
            exposure_from_file: self.state.exposure_from_file,
        };
        if self.last_request.as_ref() != Some(&want) {
            self.worker.submit(want.clone());
            self.last_request = Some(want);
        }
    }

    fn apply(&mut self, replies: Vec<Reply>) {
        for reply in replies {
            match reply {
                Reply::Frame(frame) => self.show_frame(frame),
                Reply::Error { job, message } => {
                    self.error = Some(message);
                    self.revert_image(&job.image);
                }
                Reply::Cancelled(job) => {
                    self.notice = Some(format!("cancelled loading {}", job.image.name()));
                    self.revert_image(&job.image);
                }
            }
        }
    }

    /// After a failed or cancelled open, go back to the image on screen (the seed if none).
    fn revert_image(&mut self, failed: &ImageRef) {
        if *failed == self.image {
            self.image = self.shown_image().cloned().unwrap_or(ImageRef::Seed(SeedScene::default()));
        }
    }

    fn show_frame(&mut self, frame: Box<Frame>) {
        if self.frame.as_ref().is_some_and(|f| f.job.id > frame.job.id) {
            return; // an older answer overtaken by a newer one
        }
        match frame.timings.upload {
            Some(upload) => {
                self.measured.upload = upload;
                self.measured.latency = frame.timings.latency;
            }
            None => {
                let t = Instant::now();
                self.texture.set_if_newer(frame.job.id, &frame.texture);
                self.measured.upload = t.elapsed();
                self.measured.latency = frame.job.requested.elapsed();
            }
        }
        let new_histogram = self.frame.as_ref().is_none_or(|f| !Arc::ptr_eq(&f.chroma, &frame.chroma));
        if new_histogram {
            chromaticity::upload(&self.ctx, &mut self.chroma_texture, &frame.chroma);
        }
        let new_image = self.shown_image() != Some(&frame.job.image);
        if new_image {
            self.viewer.fit();
            if let ImageRef::File(path) = &frame.job.image {
                self.state.remember_file(path);
            }
            self.error = None;
        }
        self.frame = Some(frame);
    }

    fn auto_k(&self) -> Option<f64> {
        let frame = self.frame.as_ref()?;
        // Chosen on the exposed image; the slider holds the k before exposure.
        auto_k(&frame.xyz.xyz, DEFAULT_KEY).ok().map(|k| frame.job.settings.exposure.unscale_k(k).get())
    }

    fn image_name(&self) -> String {
        self.shown_image().map_or_else(|| self.image.name(), ImageRef::name)
    }

    fn suggested_png(&self) -> String {
        let stem = match self.shown_image() {
            Some(ImageRef::File(p)) => p.file_stem().map_or("image".into(), |s| s.to_string_lossy().into_owned()),
            _ => "seed".to_string(),
        };
        format!("{stem}_k{}_{}.png", self.state.k, self.state.gamut())
    }

    /// Runs one command.
    pub fn run_command(&mut self, command: Command) {
        match command {
            Command::OpenDialog => self.files.ask(Purpose::Open, self.state.last_folder.clone(), String::new()),
            Command::Open(path) => {
                self.notice = None;
                self.image = ImageRef::File(path);
            }
            Command::OpenSeed => self.image = ImageRef::Seed(SeedScene::default()),
            Command::ExportDialog => {
                let name = self.suggested_png();
                self.files.ask(Purpose::ExportPng, self.state.last_folder.clone(), name);
            }
            Command::ExportTableDialog => {
                self.files.ask(Purpose::ExportTable, self.state.last_folder.clone(), "k-table".into());
            }
            Command::Export(path) => {
                let Some(frame) = &self.frame else { return };
                self.state.remember_folder(&path);
                let job = ExportJob::Png {
                    path,
                    xyz: Arc::clone(&frame.xyz),
                    settings: frame.job.settings,
                    source: frame.job.image.name(),
                    depth: self.state.bit_depth,
                };
                self.start_export(job);
            }
            Command::ExportTable(folder) => {
                let Some(frame) = &self.frame else { return };
                self.state.last_folder = Some(folder.clone());
                let job = ExportJob::Table {
                    folder,
                    xyz: Arc::new(frame.xyz.xyz.clone()),
                    settings: frame.job.settings,
                    source: frame.job.image.name(),
                    depth: self.state.bit_depth,
                };
                self.start_export(job);
            }
            Command::AutoK => {
                match self.frame.as_ref().map(|f| (auto_k(&f.xyz.xyz, DEFAULT_KEY), f.job.settings.exposure)) {
                    Some((Ok(k), exposure)) => self.state.k = exposure.unscale_k(k),
                    Some((Err(e), _)) => self.error = Some(e.to_string()),
                    None => {}
                }
            }
            Command::Cancel => self.worker.cancel(),
        }
    }

    fn start_export(&mut self, job: ExportJob) {
        if job.existing().is_empty() {
            self.launch_export(job, false);
        } else {
            self.confirm = Some(job);
        }
    }

    fn launch_export(&mut self, job: ExportJob, force: bool) {
        match RunningExport::start(job, force) {
            Ok(running) => self.export = Some(running),
            Err(e) => self.error = Some(e),
        }
    }

    fn finish_export(&mut self, result: Option<Result<String, String>>) {
        match result {
            Some(Ok(line)) => self.notice = Some(line),
            Some(Err(e)) => self.error = Some(e),
            None => self.error = Some("the export did not finish".into()),
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context) -> Vec<Command> {
        let mut commands = Vec::new();
        let shortcut = |key| ctx.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, key)));
        if shortcut(Key::O) {
            commands.push(Command::OpenDialog);
        }
        if shortcut(Key::S) {
            commands.push(Command::ExportDialog);
        }
        if shortcut(Key::T) {
            commands.push(Command::ExportTableDialog);
        }
        if ctx.input(|i| i.key_pressed(Key::Escape)) {
            if self.worker.busy_since().is_some() {
                commands.push(Command::Cancel);
            }
            self.help = false;
            self.confirm = None;
            self.files.typed = None;
        }
        if ctx.egui_wants_keyboard_input() {
            return commands;
        }
        let pressed = |key| ctx.input(|i| i.key_pressed(key) && i.modifiers.is_none());
        if pressed(Key::Num0) {
            self.viewer.fit();
        }
        if pressed(Key::Num1) {
            if let (Some(view), Some(frame)) = (self.viewer.view_rect, &self.frame) {
                self.viewer.actual_size(view, frame.texture.size, ctx.pixels_per_point());
            }
        }
        if pressed(Key::A) {
            commands.push(Command::AutoK);
        }
        if pressed(Key::M) && mapping_strategies().next().is_some() {
            self.state.gamut_mode = match self.state.gamut_mode {
                GamutMode::Clamp => GamutMode::Map,
                GamutMode::Map => GamutMode::Clamp,
            };
        }
        if pressed(Key::F1) || ctx.input(|i| i.events.iter().any(|e| matches!(e, egui::Event::Text(t) if t == "?"))) {
            self.help = !self.help;
        }
        commands
    }

    fn dropped_file(ctx: &egui::Context) -> Option<PathBuf> {
        ctx.input(|i| i.raw.dropped_files.first().map(|f| f.path().to_path_buf()))
    }

    fn menu_bar(&mut self, ui: &mut egui::Ui) -> Vec<Command> {
        let mut commands = Vec::new();
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open…  Ctrl+O").clicked() {
                    commands.push(Command::OpenDialog);
                }
                if ui.button("Seed scene").clicked() {
                    commands.push(Command::OpenSeed);
                }
                ui.menu_button("Recent files", |ui| {
                    if self.state.recent.is_empty() {
                        ui.weak("none yet");
                    }
                    for p in &self.state.recent {
                        if ui.button(p.display().to_string()).clicked() {
                            commands.push(Command::Open(p.clone()));
                        }
                    }
                });
                ui.separator();
                let exportable = self.frame.is_some();
                if ui.add_enabled(exportable, egui::Button::new("Export PNG…  Ctrl+S")).clicked() {
                    commands.push(Command::ExportDialog);
                }
                if ui.add_enabled(exportable, egui::Button::new("Export k-table…  Ctrl+T")).clicked() {
                    commands.push(Command::ExportTableDialog);
                }
            });
            ui.menu_button("View", |ui| {
                if ui.button("Fit  0").clicked() {
                    self.viewer.fit();
                }
                if ui.button("Reset settings").clicked() {
                    let recent = std::mem::take(&mut self.state.recent);
                    self.state = ViewState { recent, ..ViewState::default() };
                }
            });
            if ui.button("Help").clicked() {
                self.help = !self.help;
            }
            ui.separator();
            ui.label(self.image_name());
        });
        commands
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        let response = ui.horizontal_wrapped(|ui| {
            let Some(frame) = &self.frame else {
                ui.label("no image yet");
                return;
            };
            let (w, h) = frame.source.size();
            let bands = match &*frame.source {
                Source::Spectral(s) => format!("{} bands", s.bins().len()),
                Source::Bispectral(b) => format!("{} bands, bispectral", b.diagonal().bins().len()),
                Source::Seed(_) => "closed form (deltas)".to_string(),
                Source::Colour(_) => "colour".to_string(),
            };
            ui.label(format!("{w}×{h}, {bands}"));
            ui.separator();
            let ms = |d: Duration| d.as_secs_f64() * 1e3;
            let integrate = frame.timings.integrate.map_or("cached".to_string(), |d| format!("{:.1} ms", ms(d)));
            ui.label(format!(
                "integrate {integrate} · tone+matrix+gamut {:.1} ms · pack {:.1} ms · upload {:.1} ms",
                ms(frame.timings.display),
                ms(frame.timings.pack),
                ms(self.measured.upload)
            ))
            .on_hover_text(
                "tone map, matrix and gamut run as one fused pass per pixel (core::texture), so they \
                 are timed together; pack = into the texture's pixel format; upload = TextureHandle::set",
            );
            ui.separator();
            ui.label(format!("change → texture {:.1} ms", ms(self.measured.latency))).on_hover_text(
                "from the settings change to the new texture being set, measured (by the worker \
                 thread for updates of the image on screen); it is on screen with the next frame painted",
            );
            ui.separator();
            ui.label(format!("out of gamut {:.1}%", 100.0 * frame.stats.out_of_gamut_share()));
            if frame.stats.nonfinite > 0 {
                ui.label(format!("· {} non-finite pixels (magenta)", frame.stats.nonfinite));
            }
            ui.separator();
            let interval = self.measured.interval.map_or("–".to_string(), |d| format!("{:.1} ms", ms(d)));
            ui.label(format!("frame {:.1} ms · interval {interval}", ms(self.measured.frame)))
                .on_hover_text("UI layout time of the last frame · time between frames while repainting");
        });
        self.status_rect = Some(response.response.rect);
    }

    fn right_panel(&mut self, ui: &mut egui::Ui) {
        let space = self.state.primaries.space();
        let hovered_report = self
            .frame
            .as_ref()
            .and_then(|f| self.hovered.and_then(|at| PixelReport::new(&f.xyz.xyz, at, &f.job.settings)));
        ui.heading("Chromaticity (CIE 1931 xy)");
        if let Some(f) = &self.frame {
            let c = &f.chroma;
            ui.label(format!(
                "{:.1}% of pixels outside the {} triangle (red)",
                100.0 * c.outside_share(),
                f.job.settings.primaries
            ));
        }
        let histogram = match (&self.frame, &self.chroma_texture) {
            (Some(f), Some(t)) => Some((&*f.chroma, t)),
            _ => None,
        };
        ui.allocate_ui(egui::vec2(ui.available_width(), ui.available_width() * 1.05), |ui| {
            chromaticity::show(ui, &space, histogram, hovered_report.as_ref().and_then(|r| r.xy));
        });
        ui.separator();
        ui.heading("Pixel");
        if let Some(f) = &self.frame {
            inspector::show(ui, &f.source, hovered_report.as_ref());
        }
    }

    fn overlays(&mut self, ctx: &egui::Context) -> Vec<Command> {
        let mut commands = Vec::new();
        if let Some((purpose, path)) = self.files.show_typed(ctx, &self.state.recent) {
            commands.push(path_command(purpose, path));
        }
        if self.help {
            egui::Window::new("Keyboard shortcuts").open(&mut self.help).collapsible(false).show(ctx, |ui| {
                egui::Grid::new("shortcuts").num_columns(2).show(ui, |ui| {
                    for (key, what) in SHORTCUTS {
                        ui.strong(key);
                        ui.label(what);
                        ui.end_row();
                    }
                });
            });
        }
        if let Some(job) = &self.confirm {
            let existing = job.existing();
            let mut decision = None;
            egui::Modal::new(egui::Id::unique("confirm overwrite")).show(ctx, |ui| {
                ui.heading("Replace existing files?");
                for p in existing.iter().take(8) {
                    ui.monospace(p.display().to_string());
                }
                ui.horizontal(|ui| {
                    if ui.button("Replace").clicked() {
                        decision = Some(true);
                    }
                    if ui.button("Cancel").clicked() {
                        decision = Some(false);
                    }
                });
            });
            match decision {
                Some(true) => {
                    if let Some(job) = self.confirm.take() {
                        self.launch_export(job, true);
                    }
                }
                Some(false) => self.confirm = None,
                None => {}
            }
        }
        let hovering_files = ctx.input(|i| !i.raw.hovered_files.is_empty());
        if hovering_files {
            let screen = ctx.content_rect();
            let painter = ctx.layer_painter(egui::LayerId::new(egui::Order::Foreground, egui::Id::unique("drop")));
            painter.rect_filled(screen, 0.0, egui::Color32::from_black_alpha(160));
            painter.text(
                screen.center(),
                egui::Align2::CENTER_CENTER,
                "Drop to open",
                egui::FontId::proportional(28.0),
                egui::Color32::WHITE,
            );
        }
        commands
    }
}

fn path_command(purpose: Purpose, path: PathBuf) -> Command {
    match purpose {
        Purpose::Open => Command::Open(path),
        Purpose::ExportPng => Command::Export(path),
        Purpose::ExportTable => Command::ExportTable(path),
    }
}

impl eframe::App for SpectoneApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let started = Instant::now();
        self.measured.frame_started(started);
        let ctx = ui.ctx().clone();
        let replies = self.worker.poll();
        self.apply(replies);
        if let Some(result) = self.export.as_ref().and_then(RunningExport::poll) {
            self.export = None;
            self.finish_export(Some(result));
        }
        let mut commands = self.shortcuts(&ctx);
        if let Some(path) = Self::dropped_file(&ctx) {
            commands.push(Command::Open(path));
        }
        if let Some((purpose, path)) = self.files.poll() {
            commands.push(path_command(purpose, path));
        }

        egui::Panel::top("menu").show(ui, |ui| commands.extend(self.menu_bar(ui)));
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        egui::Panel::left("controls").resizable(false).exact_size(270.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                let facts = ImageFacts {
                    auto_k: self.auto_k(),
                    reflective: self.frame.as_ref().is_some_and(|f| match &*f.source {
                        Source::Spectral(s) => s.quantity() == Quantity::Reflectance,
                        Source::Bispectral(_) => true,
                        Source::Seed(_) | Source::Colour(_) => false,
                    }),
                    binned: self
                        .frame
                        .as_ref()
                        .is_some_and(|f| matches!(&*f.source, Source::Spectral(_) | Source::Bispectral(_))),
                    integrate_ms: self
                        .frame
                        .as_ref()
                        .map(|f| f.xyz.stages.iter().map(|s| s.duration.as_secs_f64() * 1e3).sum::<f64>()),
                    exportable: self.frame.is_some(),
                    file_exposure: self.frame.as_ref().map_or(Exposure::NONE, |f| f.file_exposure),
                };
                commands.extend(self.controls.show(ui, &mut self.state, &facts));
                self.messages(ui, &mut commands);
            });
        });
        // A control changed: send the job now, not after laying out the rest of the window.
        self.submit_if_changed();
        egui::Panel::right("inspector").resizable(true).default_size(340.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.right_panel(ui));
        });
        egui::CentralPanel::no_frame().show(ui, |ui| {
            self.hovered = self.viewer.show(ui, self.frame.as_ref().map(|_| self.texture.handle()));
        });
        commands.extend(self.overlays(&ctx));

        for command in commands {
            self.run_command(command);
        }
        self.submit_if_changed();
        self.measured.frame = started.elapsed();
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, STATE_KEY, &self.state);
    }
}

impl SpectoneApp {
    /// Progress, errors and notices at the bottom of the side panel.
    fn messages(&mut self, ui: &mut egui::Ui, commands: &mut Vec<Command>) {
        if let Some(since) = self.worker.busy_since() {
            if since.elapsed() > Duration::from_millis(200) {
                ui.separator();
                ui.horizontal(|ui| {
                    ui.spinner();
                    ui.label(self.worker.progress().unwrap_or_else(|| "converting".into()));
                    if ui.button("Cancel").clicked() {
                        commands.push(Command::Cancel);
                    }
                });
            } else {
                ui.ctx().request_repaint_after(Duration::from_millis(220));
            }
        }
        if self.files.native_open() {
            ui.label("waiting for the file dialog…");
        }
        if self.export.is_some() {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("exporting…");
            });
        }
        if let Some(e) = self.error.clone() {
            ui.separator();
            ui.colored_label(ui.visuals().error_fg_color, format!("Error: {e}"));
            if ui.small_button("dismiss").clicked() {
                self.error = None;
            }
        }
        if let Some(n) = &self.notice {
            ui.separator();
            ui.label(n);
        }
        if !self.worker.is_running() {
            ui.colored_label(ui.visuals().error_fg_color, "The conversion worker stopped; restart the viewer.");
        }
    }
}

/// Adds Hack (`assets/fonts`, MIT/Bitstream Vera licence) after egui's fonts, for the arrows,
/// degree and multiplication signs the default fonts lack.
fn add_fallback_font(ctx: &egui::Context) {
    use egui::epaint::text::{FontData, FontInsert, FontPriority, InsertFontFamily};
    let families = [egui::FontFamily::Proportional, egui::FontFamily::Monospace]
        .map(|family| InsertFontFamily { family, priority: FontPriority::Lowest })
        .to_vec();
    let data = FontData::from_static(include_bytes!("../../assets/fonts/Hack-Regular.ttf"));
    ctx.add_font(FontInsert::new("Hack", data, families));
}

/// Opens the viewer window on `file` (or the seed scene) and runs until it is closed.
pub fn run(file: Option<PathBuf>, open_options: OpenOptions) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("spectone")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([800.0, 500.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        ..eframe::NativeOptions::default()
    };
    let file = file.map(|f| absolute(&f));
    eframe::run_native(
        "spectone",
        options,
        Box::new(move |cc| {
            let mut app = SpectoneApp::new(cc, file)?;
            app.open_options = open_options;
            Ok(Box::new(app) as Box<dyn eframe::App>)
        }),
    )
    .map_err(|e| anyhow::anyhow!("the viewer window failed: {e}"))
}

/// `path` made absolute, so recent files work from any folder; unchanged if that fails.
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}
