//! Comparing the image on screen (A) with a reference image (B): "Compare with…" or Ctrl+drop
//! sets B; the view shows A, B, a wipe (A left of the line, B right of it) or the difference as
//! a heat map with its legend; the status bar gives the difference's figures. B goes through the
//! worker's second pipeline with A's settings ([`super::worker::compare_job`]), so it follows every
//! display control.
//!
//! A reference that fails (it does not open, its size differs) is an error message, and the
//! previous reference, or none, stays.

use std::path::PathBuf;
use std::sync::Arc;

pub mod inspector;
pub mod mode;
pub mod view;

use self::mode::CompareMode;
use super::image_texture::ImageTexture;
use super::tile_source::{ImagePyramid, TileSource};
use super::worker::compare_job::{CompareRequest, Difference, ReferenceFrame};
use super::worker::Frame;
use crate::core::compare::error_stats::short_figure;
use crate::core::compare::{spectral_metrics_apply, Metric};
use crate::core::input::Input;
use crate::core::readable::CauseChain;
use crate::core::source::OpenOptions;

/// What the compare controls ask for; `app::commands` turns each into its `Command` (so this
/// folder does not name the commands, which name its [`CompareMode`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Asked {
    /// Show A or B.
    ToggleAB,
    /// Choose another reference.
    Dialog,
    /// End the comparison.
    Stop,
}

/// Label of the menu entry and the button that ask for a reference.
pub const COMPARE_WITH: &str = "Compare with…";
/// Label of the A/B toggle button.
pub const AB_TOGGLE: &str = "A ⇄ B";
/// Label of the button that ends the comparison.
pub const STOP_COMPARING: &str = "stop comparing";
/// Label of the metric selector.
pub const METRIC_LABEL: &str = "metric";

/// The comparison the window holds (transient: a new run compares nothing).
pub struct Comparison {
    /// The reference asked for.
    wanted: Option<PathBuf>,
    /// The reference last shown, which a failed one goes back to.
    shown: Option<PathBuf>,
    /// What the view shows.
    pub mode: CompareMode,
    /// Where the wipe's line is, as a share of the image width from its left edge.
    pub split: f32,
    /// The metric of the difference and the figures.
    pub metric: Metric,
    /// B's texture and the heat map's, set when a frame arrives.
    b_texture: Option<Arc<ImageTexture>>,
    heat_texture: Option<Arc<ImageTexture>>,
}

impl Default for Comparison {
    fn default() -> Self {
        Self {
            wanted: None,
            shown: None,
            mode: CompareMode::A,
            split: 0.5,
            metric: Metric::De2000,
            b_texture: None,
            heat_texture: None,
        }
    }
}

/// What the image view draws instead of A while comparing.
pub struct OnScreen<'a> {
    /// The texture drawn over the whole image (B or the heat map; A for the wipe).
    pub texture: Option<&'a ImageTexture>,
    /// The wipe: B's texture right of this share of the width.
    pub wipe: Option<(&'a ImageTexture, f32)>,
    /// The difference whose legend is drawn.
    pub legend: Option<&'a Difference>,
}

impl Comparison {
    /// Compares with `path` from now on, starting with the wipe.
    pub fn set(&mut self, path: PathBuf) {
        if self.wanted.is_none() {
            self.mode = CompareMode::Wipe;
            self.split = 0.5;
        }
        self.wanted = Some(path);
    }

    /// Ends the comparison.
    pub fn stop(&mut self) {
        *self = Self { b_texture: self.b_texture.take(), heat_texture: self.heat_texture.take(), ..Self::default() };
    }

    /// B shows A and anything else shows B (the key and the button).
    pub fn toggle_ab(&mut self) {
        self.mode = if self.mode == CompareMode::B { CompareMode::A } else { CompareMode::B };
    }

    /// Shows `mode`, or A when it is already shown (the keys of the wipe and the difference).
    pub fn toggle_mode(&mut self, mode: CompareMode) {
        self.mode = if self.mode == mode { CompareMode::A } else { mode };
    }

    /// What the worker should compare A with, B opened with `options` as A is.
    pub fn request(&self, options: &OpenOptions) -> Option<CompareRequest> {
        let path = self.wanted.clone()?;
        Some(CompareRequest { reference: Input::File { path, options: options.clone() }, metric: self.metric })
    }

    /// Takes the reference of a frame that arrived and sets its textures (in the tiles of A's
    /// texture `a`). A failed reference is `error`; the previous reference, when A is still the
    /// image `previous` showed, is kept.
    pub fn arrived(
        &mut self,
        a: &ImageTexture,
        ctx: &egui::Context,
        frame: &mut Frame,
        previous: Option<&Frame>,
        error: &mut Option<String>,
    ) {
        match frame.reference.take() {
            Some(Ok(reference)) => {
                let shown = input_path(&reference.input);
                if shown != self.shown {
                    *error = None; // a new reference: what went wrong before is over
                }
                self.shown = shown;
                frame.reference = Some(Ok(reference));
            }
            Some(Err(why)) => {
                *error = Some(CauseChain(&*why).to_string());
                let failed = frame.job.compare.as_ref().and_then(|c| input_path(&c.reference));
                if failed == self.wanted {
                    // Back to the reference shown, unless that one failed (A changed its size).
                    self.wanted = self.shown.clone().filter(|shown| Some(shown) != failed.as_ref());
                }
                let same_image = previous.is_some_and(|p| p.input() == frame.input());
                match &self.wanted {
                    None => self.stop(),
                    Some(_) if same_image => frame.reference = previous.and_then(|p| p.reference.clone()),
                    Some(_) => {}
                }
            }
            None => {}
        }
        if let Some(Ok(reference)) = &frame.reference {
            set_texture(ctx, a, &mut self.b_texture, "reference", reference.pyramid.as_ref());
            if let Ok(difference) = &reference.difference {
                set_texture(ctx, a, &mut self.heat_texture, "difference", difference.pyramid.as_ref());
            }
        }
    }

    /// What the view shows instead of A alone, when comparing in another mode than A.
    pub fn on_screen<'a>(&'a self, frame: Option<&'a Frame>, a: &'a ImageTexture) -> Option<OnScreen<'a>> {
        let reference = frame?.reference.as_ref()?.as_ref().ok()?;
        let difference = reference.difference.as_ref().ok();
        match self.mode {
            CompareMode::A => None,
            CompareMode::B => Some(OnScreen { texture: self.b_texture.as_deref(), wipe: None, legend: None }),
            CompareMode::Wipe => {
                let wipe = self.b_texture.as_deref().map(|b| (b, self.split));
                Some(OnScreen { texture: Some(a), wipe, legend: None })
            }
            CompareMode::Difference => Some(OnScreen {
                texture: self.heat_texture.as_deref().filter(|_| difference.is_some()),
                wipe: None,
                legend: difference,
            }),
        }
    }
}

/// Sets `texture` to `pyramid` (or clears it), allocating it named `name` in `a`'s tiles the
/// first time (the comparison's textures and the metamerism view's heat map).
pub fn set_texture(
    ctx: &egui::Context,
    a: &ImageTexture,
    texture: &mut Option<Arc<ImageTexture>>,
    name: &'static str,
    pyramid: Option<&Arc<ImagePyramid>>,
) {
    let texture = texture.get_or_insert_with(|| ImageTexture::new(ctx, name, a.tile_side()));
    match pyramid {
        Some(p) => texture.set(Arc::clone(p) as Arc<dyn TileSource>),
        None => texture.clear(),
    }
}

/// The path of a file input.
fn input_path(input: &Input) -> Option<PathBuf> {
    match input {
        Input::File { path, .. } => Some(path.clone()),
        Input::Seed { .. } => None,
    }
}

/// The Compare section of the left panel while a reference is set (File ▸ Compare with… or
/// Ctrl+drop sets one): the reference, the view mode, the A/B toggle and the metric.
pub fn controls(ui: &mut egui::Ui, comparison: &mut Comparison, frame: Option<&Frame>) -> Vec<Asked> {
    let mut commands = Vec::new();
    let Some(wanted) = comparison.wanted.clone() else { return commands };
    ui.separator();
    ui.heading("Compare");
    let reference = frame.and_then(|f| f.reference.as_ref()?.as_ref().ok());
    let loading = reference.is_none_or(|r| input_path(&r.input).as_ref() != Some(&wanted));
    let name = wanted.file_name().map_or_else(|| wanted.display().to_string(), |n| n.to_string_lossy().into_owned());
    ui.label(format!("B: {name}{}", if loading { " (loading…)" } else { "" }))
        .on_hover_text(wanted.display().to_string());
    ui.horizontal(|ui| {
        for mode in CompareMode::ALL {
            ui.selectable_value(&mut comparison.mode, mode, mode.label());
        }
    });
    ui.horizontal(|ui| {
        if ui.button(AB_TOGGLE).on_hover_text("show A or B (key B)").clicked() {
            commands.push(Asked::ToggleAB);
        }
        if ui.button(COMPARE_WITH).clicked() {
            commands.push(Asked::Dialog);
        }
    });
    metric_choice(ui, &mut comparison.metric, frame.zip(reference));
    if let Some(Err(why)) = reference.map(|r| &r.difference) {
        ui.colored_label(ui.visuals().error_fg_color, CauseChain(&**why).to_string());
    }
    if ui.button(STOP_COMPARING).clicked() {
        commands.push(Asked::Stop);
    }
    commands
}

/// The metric selector; the spectral metrics only for two cubes with the same bins.
fn metric_choice(ui: &mut egui::Ui, metric: &mut Metric, images: Option<(&Frame, &ReferenceFrame)>) {
    let spectral = images.map(|(a, b)| spectral_metrics_apply(&a.source, &b.source));
    egui::ComboBox::from_label(METRIC_LABEL).selected_text(metric.label()).width(200.0).show_ui(ui, |ui| {
        for m in Metric::ALL {
            let enabled = !m.is_spectral() || matches!(spectral, Some(Ok(())));
            let item = ui.add_enabled(enabled, egui::Button::selectable(*metric == m, m.label()));
            if item.clicked() {
                *metric = m;
            }
            if let Some(Err(why)) = spectral.as_ref().filter(|_| m.is_spectral()) {
                item.on_disabled_hover_text(why.to_string());
            }
        }
    });
}

/// The difference's figures for the status bar, while comparing.
pub fn status_line(frame: Option<&Frame>) -> Option<String> {
    let reference = frame?.reference.as_ref()?.as_ref().ok()?;
    Some(figures_line("A vs B", reference.difference.as_ref().ok()?))
}

/// The figures of the heat map `d` for the status bar, after `what` it compares.
pub fn figures_line(what: &str, d: &Difference) -> String {
    let share = match d.stats.share_line() {
        Some(share) => format!("{share} (JND)"),
        None => format!("{} pixels (no published JND)", d.stats.compared()),
    };
    let invalid = if d.stats.invalid > 0 {
        format!("; {} not compared (NaN or infinite)", d.stats.invalid)
    } else {
        String::new()
    };
    format!("{what}, {}: {}; {share}{invalid}", d.title, d.stats.figures_line())
}

/// The heat map's legend in the bottom-left corner of `view`: the metric, the colour bar from 0
/// to the scale's top with five ticks, and what white means.
pub fn legend(ctx: &egui::Context, view: egui::Rect, difference: &Difference) {
    let at = view.left_bottom() + egui::vec2(12.0, -96.0);
    egui::Area::new(egui::Id::unique("difference legend")).fixed_pos(at).show(ctx, |ui| {
        egui::Frame::popup(ui.style()).show(ui, |ui| {
            let top = difference.scale.max();
            ui.label(format!("{}, 0 to {}", difference.title, short_figure(top)));
            let (bar, _) = ui.allocate_exact_size(egui::vec2(260.0, 12.0), egui::Sense::hover());
            let steps = 64;
            for s in 0..steps {
                let (t0, t1) = (s as f32 / steps as f32, (s + 1) as f32 / steps as f32);
                let cell = egui::Rect::from_x_y_ranges(
                    bar.left() + t0 * bar.width()..=bar.left() + t1 * bar.width() + 0.5,
                    bar.y_range(),
                );
                let [r, g, b] = difference.scale.colour(top * f64::from(t0 + t1) / 2.0);
                ui.painter().rect_filled(cell, 0.0, egui::Color32::from_rgb(r, g, b));
            }
            let (ticks, _) = ui.allocate_exact_size(egui::vec2(260.0, 16.0), egui::Sense::hover());
            for i in 0..=4 {
                let x = ticks.left() + ticks.width() * i as f32 / 4.0;
                let anchor = match i {
                    0 => egui::Align2::LEFT_TOP,
                    4 => egui::Align2::RIGHT_TOP,
                    _ => egui::Align2::CENTER_TOP,
                };
                let colour = ui.visuals().text_color();
                ui.painter()
                    .line_segment([egui::pos2(x, bar.bottom()), egui::pos2(x, bar.bottom() + 3.0)], (1.0, colour));
                let value = short_figure(top * f64::from(i) / 4.0);
                ui.painter().text(
                    egui::pos2(x, ticks.top() + 3.0),
                    anchor,
                    value,
                    egui::FontId::proportional(11.0),
                    colour,
                );
            }
            if difference.stats.invalid > 0 {
                ui.label(format!("white: not compared ({} px)", difference.stats.invalid));
            }
        });
    });
}
