//! The side panel: k (log slider, typed value, the seed's seven values, auto), the gamut toggle
//! clamp ↔ mapping with the mapping strategy, primaries, transfer, observer, the light and white
//! (`light_controls`), and the open/export buttons. Edits [`ViewState`]; actions that do I/O are
//! returned as [`Command`]s and run by the app after drawing.

use super::commands::Command;
use super::gamut_overlay::GAMUT_OVERLAY;
use super::light_controls;
use super::state::{mapping_strategies, GamutMode, ViewState};
use super::worker::Frame;
use crate::core::colour::colorspace::Primaries;
use crate::core::colour::exposure::{Exposure, MAX_STOPS};
use crate::core::colour::tonemap::{ToneError, ToneK};
use crate::core::colour::transfer::Transfer;
use crate::core::render::export::{BitDepth, SEED_KS};
use crate::core::source::Source;
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::image::Quantity;
use crate::core::spectral::method::IntegrationMethod;

/// The slider's default range; it widens to include a file's auto k.
pub const K_RANGE: (f64, f64) = (0.001, 100.0);

/// Accessible label of the k slider (unique, so tests can find it).
pub const K_SLIDER: &str = "k (log scale)";
/// Accessible label of the typed k field.
pub const K_FIELD: &str = "k value";

/// What the typed k field says while k follows the image's auto k (typing it picks auto k).
pub const K_AUTO_TEXT: &str = "auto";
/// Accessible label of the checkbox that makes newly opened files start at auto k.
pub const AUTO_K_FOR_FILES: &str = "open files at auto k";

/// Label of the exposure field (unique, for tests and screen readers).
pub const EXPOSURE_FIELD: &str = "exposure";

/// The slider range for an image whose auto k is `auto`: [`K_RANGE`], widened by a factor 2
/// beyond `auto` when it lies outside. Example: auto 1e-4 → (5e-5, 100).
pub fn k_range(auto: Option<f64>) -> (f64, f64) {
    let (mut lo, mut hi) = K_RANGE;
    if let Some(a) = auto.filter(|a| a.is_finite() && *a > 0.0) {
        lo = lo.min(a / 2.0);
        hi = hi.max(a * 2.0);
    }
    (lo, hi)
}

/// Transient text of the typed k field.
#[derive(Debug, Default)]
pub struct Controls {
    k_text: String,
    k_text_error: Option<String>,
    /// The k (and whether it was auto) the text was last synchronised with.
    k_shown: Option<(ToneK, bool)>,
    /// The light controls' typed white and messages.
    pub lights: light_controls::LightFields,
}

/// What the panel needs to know about the current image.
pub struct ImageFacts {
    /// The image's auto k, when it has one.
    pub auto_k: Option<f64>,
    /// Whether k follows the auto k (else the user fixed it).
    pub k_auto: bool,
    /// Whether the image is a reflectance cube (so the illuminant matters).
    pub reflective: bool,
    /// Whether the image is a binned spectrum (so the integration method matters).
    pub binned: bool,
    /// Measured time of the current image's XYZ stages, in ms.
    pub integrate_ms: Option<f64>,
    /// Whether there is an image to export.
    pub exportable: bool,
    /// The shown file's `EV` attribute (0 without one).
    pub file_exposure: Exposure,
}

impl ImageFacts {
    /// The facts of the frame on screen; `auto_k` is its auto k before exposure.
    pub fn of(frame: Option<&Frame>, auto_k: Option<f64>, k_auto: bool) -> Self {
        let source = frame.map(|f| &*f.source);
        Self {
            auto_k,
            k_auto,
            reflective: source.is_some_and(|s| match s {
                Source::Spectral(s) => s.quantity() == Quantity::Reflectance,
                Source::Bispectral(_) => true,
                Source::Streamed(s) => s.quantity() == Quantity::Reflectance,
                Source::Seed(_) | Source::Colour(_) => false,
            }),
            binned: source
                .is_some_and(|s| matches!(s, Source::Spectral(_) | Source::Bispectral(_) | Source::Streamed(_))),
            integrate_ms: frame.map(|f| f.xyz.stages.iter().map(|s| s.duration.as_secs_f64() * 1e3).sum::<f64>()),
            exportable: frame.is_some(),
            file_exposure: frame.map_or(Exposure::NONE, |f| f.file_exposure),
        }
    }
}

impl Controls {
    /// Draws the panel, one section after the other.
    /// `eyedropper`: whether the next click on the image picks the white balance.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        state: &mut ViewState,
        facts: &ImageFacts,
        eyedropper: bool,
    ) -> Vec<Command> {
        let mut commands = Vec::new();
        ui.heading("Tone map");
        k_slider(ui, state, facts.auto_k);
        seed_k_buttons(ui, state);
        commands.extend(self.k_field_row(ui, state, facts));
        ui.checkbox(&mut state.auto_k_for_files, AUTO_K_FOR_FILES)
            .on_hover_text("a newly opened file starts at its auto k; the seed scene always opens at k = 1");
        exposure_row(ui, state, facts.file_exposure);
        ui.separator();
        ui.heading("Gamut");
        gamut_section(ui, state);
        ui.separator();
        ui.heading("Colour");
        colour_section(ui, state);
        spectral_section(ui, state, facts);
        ui.separator();
        ui.heading("Light and white");
        commands.extend(light_controls::show(ui, state, &mut self.lights, facts.reflective, eyedropper));
        ui.separator();
        ui.heading("File");
        commands.extend(file_section(ui, state, facts.exportable));
        commands
    }

    /// The typed k (applied when the field loses focus; `auto` picks auto k), its error, the auto
    /// button, and, while k follows auto, the k it picked.
    fn k_field_row(&mut self, ui: &mut egui::Ui, state: &mut ViewState, facts: &ImageFacts) -> Option<Command> {
        let mut command = None;
        ui.horizontal(|ui| {
            let shown = (state.k, facts.k_auto);
            if self.k_shown != Some(shown) && !ui.memory(|m| m.has_focus(egui::Id::unique(K_FIELD))) {
                self.k_text = if facts.k_auto { K_AUTO_TEXT.to_string() } else { format!("{}", state.k) };
                self.k_shown = Some(shown);
            }
            let field = egui::TextEdit::singleline(&mut self.k_text).id(egui::Id::unique(K_FIELD)).desired_width(90.0);
            let r = ui.add(field).labelled_by(ui.label(K_FIELD).id);
            if r.lost_focus() {
                match parse_k(&self.k_text) {
                    Ok(Some(k)) => {
                        state.k = k;
                        self.k_text_error = None;
                    }
                    Ok(None) => {
                        command = Some(Command::AutoK);
                        self.k_text_error = None;
                    }
                    Err(e) => self.k_text_error = Some(format!("`{}`: {e}", self.k_text.trim())),
                }
            }
            let auto = ui.add_enabled(facts.auto_k.is_some(), egui::Button::new("auto").selected(facts.k_auto));
            let auto = match facts.auto_k {
                Some(a) => auto.on_hover_text(format!("k = 0.18 / log-average luminance = {a:.4e} (Reinhard 2002)")),
                None => auto.on_disabled_hover_text("this image has no positive luminance"),
            };
            if auto.clicked() {
                command = Some(Command::AutoK);
            }
        });
        if let (true, Some(a)) = (facts.k_auto, facts.auto_k) {
            ui.label(format!("auto picked k = {a:.4e}"));
        }
        if let Some(e) = &self.k_text_error {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
        command
    }
}

/// Why a typed k was refused; the field's message puts the text before it.
#[derive(Debug, thiserror::Error)]
enum TypedKError {
    /// Not a number (nor `auto`).
    #[error(transparent)]
    NotANumber(#[from] std::num::ParseFloatError),
    /// A number that is no k.
    #[error(transparent)]
    NotAK(#[from] ToneError),
}

/// A typed k: `Some(k)`, or `None` for `auto`.
fn parse_k(text: &str) -> Result<Option<ToneK>, TypedKError> {
    let text = text.trim();
    if text.eq_ignore_ascii_case(K_AUTO_TEXT) {
        return Ok(None);
    }
    Ok(Some(ToneK::new(text.parse::<f64>()?)?))
}

/// The log slider over [`k_range`].
fn k_slider(ui: &mut egui::Ui, state: &mut ViewState, auto_k: Option<f64>) {
    let (lo, hi) = k_range(auto_k);
    let mut k = state.k.get();
    let slider = egui::Slider::new(&mut k, lo..=hi).logarithmic(true).smallest_positive(lo).text("k");
    let response = ui.add(slider);
    response.widget_info(|| egui::WidgetInfo::slider(true, k, K_SLIDER));
    if response.changed() {
        set_k(state, k);
    }
}

/// One button per k of the seed page.
fn seed_k_buttons(ui: &mut egui::Ui, state: &mut ViewState) {
    ui.horizontal_wrapped(|ui| {
        for v in SEED_KS {
            if ui.selectable_label(state.k.get() == v, format!("{v}")).clicked() {
                set_k(state, v);
            }
        }
    });
}

/// The clamp ↔ mapping toggle and the mapping strategy.
fn gamut_section(ui: &mut egui::Ui, state: &mut ViewState) {
    let have_mapping = mapping_strategies().next().is_some();
    ui.horizontal(|ui| {
        ui.selectable_value(&mut state.gamut_mode, GamutMode::Clamp, "clamp");
        ui.add_enabled_ui(have_mapping, |ui| {
            ui.selectable_value(&mut state.gamut_mode, GamutMode::Map, "mapping")
                .on_disabled_hover_text("this build of the core offers no mapping strategy");
        });
    });
    ui.checkbox(&mut state.gamut_overlay, GAMUT_OVERLAY)
        .on_hover_text("stripes where the linear RGB before gamut handling is outside [0, 1]");
    if have_mapping {
        let current = state.mapping.map_or("—".to_string(), |m| m.to_string());
        ui.add_enabled_ui(state.gamut_mode == GamutMode::Map, |ui| {
            egui::ComboBox::from_label("strategy").selected_text(current).show_ui(ui, |ui| {
                for s in mapping_strategies() {
                    ui.selectable_value(&mut state.mapping, Some(s), s.to_string());
                }
            });
        });
    }
}

/// Primaries, transfer and observer.
fn colour_section(ui: &mut egui::Ui, state: &mut ViewState) {
    egui::ComboBox::from_label("primaries").selected_text(state.primaries.to_string()).show_ui(ui, |ui| {
        for p in Primaries::ALL {
            ui.selectable_value(&mut state.primaries, p, p.to_string());
        }
    });
    egui::ComboBox::from_label("transfer").selected_text(state.transfer.to_string()).show_ui(ui, |ui| {
        for t in Transfer::ALL {
            ui.selectable_value(&mut state.transfer, t, t.to_string());
        }
    });
    egui::ComboBox::from_label("observer").selected_text(state.observer.label()).show_ui(ui, |ui| {
        for o in Observer::ALL {
            ui.selectable_value(&mut state.observer, o, o.label());
        }
    });
}

/// The integration method (binned spectra only) with its measured cost.
fn spectral_section(ui: &mut egui::Ui, state: &mut ViewState, facts: &ImageFacts) {
    ui.add_enabled_ui(facts.binned, |ui| {
        egui::ComboBox::from_label("method")
            .selected_text(state.method.id())
            .show_ui(ui, |ui| {
                for m in IntegrationMethod::ALL {
                    ui.selectable_value(&mut state.method, m, m.label());
                }
            })
            .response
            .on_hover_text(state.method.label())
            .on_disabled_hover_text("the seed scene is integrated in closed form; colour images have no spectrum");
    });
    if let (true, Some(ms)) = (facts.binned, facts.integrate_ms) {
        ui.label(format!("cost: {ms:.1} ms to integrate this image"));
    }
}

/// Open, seed scene, PNG bit depth and the exports.
fn file_section(ui: &mut egui::Ui, state: &mut ViewState, exportable: bool) -> Vec<Command> {
    let mut commands = Vec::new();
    ui.horizontal_wrapped(|ui| {
        if ui.button("Open…").on_hover_text("Ctrl+O").clicked() {
            commands.push(Command::OpenDialog);
        }
        if ui.button("Seed scene").clicked() {
            commands.push(Command::OpenSeed);
        }
    });
    ui.horizontal(|ui| {
        ui.label("PNG bits");
        ui.selectable_value(&mut state.bit_depth, BitDepth::Eight, "8");
        ui.selectable_value(&mut state.bit_depth, BitDepth::Sixteen, "16");
    });
    ui.add_enabled_ui(exportable, |ui| {
        ui.horizontal_wrapped(|ui| {
            if ui.button("Export PNG…").on_hover_text("Ctrl+S").clicked() {
                commands.push(Command::ExportDialog);
            }
            if ui.button("Export k-table…").on_hover_text("Ctrl+T").clicked() {
                commands.push(Command::ExportTableDialog);
            }
        });
    });
    commands
}

/// The exposure before the tone map: the file's `EV`, or a typed number of stops.
fn exposure_row(ui: &mut egui::Ui, state: &mut ViewState, file: Exposure) {
    ui.horizontal(|ui| {
        let mut stops = if state.exposure_from_file { file.stops() } else { state.exposure.stops() };
        let value = egui::DragValue::new(&mut stops).range(-MAX_STOPS..=MAX_STOPS).speed(0.05).suffix(" EV");
        let label = ui.label(EXPOSURE_FIELD);
        let r = ui.add_enabled(!state.exposure_from_file, value).labelled_by(label.id);
        if r.changed() {
            if let Ok(e) = Exposure::new(stops) {
                state.exposure = e;
            }
        }
        let from_file = ui.checkbox(&mut state.exposure_from_file, "from file");
        if from_file.changed() && !state.exposure_from_file {
            state.exposure = file; // start typing from what is on screen
        }
        from_file.on_hover_text(format!(
            "the EV attribute of a spectral EXR (Fichet et al. 2021), here {file} EV: XYZ × 2^EV before the tone map"
        ));
    });
}

fn set_k(state: &mut ViewState, v: f64) {
    if let Ok(k) = ToneK::new(v) {
        state.k = k;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slider_range_widens_to_cover_auto_k() {
        assert_eq!(k_range(None), (0.001, 100.0));
        assert_eq!(k_range(Some(0.5)), (0.001, 100.0));
        assert_eq!(k_range(Some(1e-4)), (5e-5, 100.0));
        assert_eq!(k_range(Some(1e3)), (0.001, 2e3));
        assert_eq!(k_range(Some(f64::NAN)), (0.001, 100.0));
    }
}
