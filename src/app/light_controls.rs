//! The light and white controls of the side panel: the illuminant (the named CIE lights,
//! daylight or a Planckian radiator at a typed temperature, or a CSV file), the chromatic
//! adaptation, and the white balance of emissive images (a light, a typed chromaticity x, y, or a
//! pixel or region picked with the eyedropper). The illuminant list is also the metamerism view's
//! list of its second light ([`illuminant_list`]).

use thiserror::Error;

use super::commands::Command;
use super::files::LightSlot;
use super::state::ViewState;
use crate::core::colour::adaptation::Cat;
use crate::core::colour::white_balance::{BadWhite, SourceWhite, WhiteBalance, WhiteBalanceParseError, WhiteFrom};
use crate::core::readable::CauseChain;
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::illuminant::{Illuminant, DAYLIGHT_CCT_RANGE, PLANCK_RANGE};

/// Accessible label of the illuminant list.
pub const ILLUMINANT_LIST: &str = "illuminant";
/// Accessible label of the temperature field of `d:CCT` and `planck:K`.
pub const CCT_FIELD: &str = "CCT (K)";
/// The list entry that asks for a CSV file.
pub const FROM_FILE: &str = "from file…";
/// Accessible label of the adaptation list.
pub const ADAPT_LIST: &str = "adaptation";
/// Accessible label of the white balance list.
pub const WHITE_BALANCE_LIST: &str = "white balance";
/// The white balance entry of a typed chromaticity.
pub const XY_ENTRY: &str = "x, y (chromaticity)";
/// Accessible label of the typed chromaticity.
pub const XY_FIELD: &str = "white x,y";
/// The eyedropper button's text.
pub const EYEDROPPER: &str = "Pick white…";

/// The daylight a fresh "daylight at CCT" entry starts at (D65's CCT).
const DEFAULT_DAYLIGHT_K: f64 = 6504.0;
/// The Planckian temperature a fresh entry starts at (a tungsten studio lamp).
const DEFAULT_PLANCK_K: f64 = 3200.0;

/// The labels of one illuminant list and its temperature field.
#[derive(Debug, Clone, Copy)]
pub struct ListLabels {
    /// The list's.
    pub list: &'static str,
    /// The temperature field's.
    pub cct: &'static str,
}

/// The text and messages of the controls, kept while the window runs.
#[derive(Debug, Default)]
pub struct LightFields {
    /// The typed chromaticity of the white balance.
    xy_text: String,
    /// The chromaticity the text was last set from.
    xy_shown: Option<[f64; 2]>,
    /// Why the typed text is no white.
    xy_error: Option<String>,
    /// Why the illuminant file chosen last was refused.
    pub file_error: Option<String>,
}

/// Draws the controls; `reflective`: whether the image is lit by the illuminant; `eyedropper`:
/// whether the next click on the image picks the white.
pub fn show(
    ui: &mut egui::Ui,
    state: &mut ViewState,
    fields: &mut LightFields,
    reflective: bool,
    eyedropper: bool,
) -> Vec<Command> {
    let mut commands = Vec::new();
    let labels = ListLabels { list: ILLUMINANT_LIST, cct: CCT_FIELD };
    let row = ui.add_enabled_ui(reflective, |ui| illuminant_list(ui, labels, &mut state.illuminant));
    row.response.on_disabled_hover_text("only reflectance images are lit by an illuminant");
    if row.inner {
        commands.push(Command::LightFileDialog(LightSlot::Illuminant));
    }
    if let Some(why) = &fields.file_error {
        ui.colored_label(ui.visuals().error_fg_color, why);
    }
    egui::ComboBox::from_label(ADAPT_LIST)
        .selected_text(state.adapt.id())
        .show_ui(ui, |ui| {
            for cat in Cat::ALL {
                ui.selectable_value(&mut state.adapt, cat, cat.id());
            }
        })
        .response
        .on_hover_text("from the image's white (its illuminant's, or the white balance) to the primaries' white");
    white_balance_row(ui, state, &mut commands, eyedropper);
    fields.xy_row(ui, state);
    if let Some(why) = state.white_balance_error() {
        ui.colored_label(egui::Color32::LIGHT_RED, why.to_string());
    }
    commands
}

/// The list of lights labelled `labels`, and the temperature of daylight or a Planckian
/// radiator; true when "from file…" was picked (the caller asks for the file).
pub fn illuminant_list(ui: &mut egui::Ui, labels: ListLabels, light: &mut Illuminant) -> bool {
    let daylight = Illuminant::daylight(DEFAULT_DAYLIGHT_K).expect("6504 K is in the D-series range");
    let planck = Illuminant::planck(DEFAULT_PLANCK_K).expect("3200 K is in the Planckian range");
    let mut from_file = false;
    egui::ComboBox::from_label(labels.list).selected_text(light.to_string()).show_ui(ui, |ui| {
        for i in Illuminant::named() {
            let label = i.to_string();
            ui.selectable_value(light, i, label);
        }
        if ui.selectable_label(matches!(light, Illuminant::Daylight(_)), "daylight at CCT (d:K)").clicked() {
            *light = daylight;
        }
        if ui.selectable_label(matches!(light, Illuminant::Planck(_)), "Planckian (planck:K)").clicked() {
            *light = planck;
        }
        from_file = ui
            .selectable_label(matches!(light, Illuminant::File(_)), FROM_FILE)
            .on_hover_text("a wavelength,value CSV, as --illuminant FILE.csv reads it")
            .clicked();
    });
    let (mut kelvin, range) = match light {
        Illuminant::Daylight(t) => (t.kelvin(), DAYLIGHT_CCT_RANGE),
        Illuminant::Planck(t) => (t.kelvin(), PLANCK_RANGE),
        _ => return from_file,
    };
    ui.horizontal(|ui| {
        let label = ui.label(labels.cct);
        let field = egui::DragValue::new(&mut kelvin).range(range.0..=range.1).speed(10.0).suffix(" K");
        if ui.add(field).labelled_by(label.id).changed() {
            let changed = match light {
                Illuminant::Daylight(_) => Illuminant::daylight(kelvin).ok(),
                _ => Illuminant::planck(kelvin).ok(),
            };
            if let Some(changed) = changed {
                *light = changed;
            }
        }
    });
    from_file
}

/// The white balance: none (the illuminant's white), a named light, a typed chromaticity, or a
/// picked pixel or region.
fn white_balance_row(ui: &mut egui::Ui, state: &mut ViewState, commands: &mut Vec<Command>, eyedropper: bool) {
    let shown = match &state.white_balance {
        None => "none".to_string(),
        // The list is narrow: the field below holds the whole text.
        Some(WhiteBalance::Xy([x, y])) => format!("{x:.4}, {y:.4}"),
        Some(w) => w.to_string(),
    };
    let typed = matches!(state.white_balance, Some(WhiteBalance::Xy(_)));
    egui::ComboBox::from_label(WHITE_BALANCE_LIST)
        .selected_text(shown)
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut state.white_balance, None, "none");
            for light in Illuminant::named() {
                let label = light.to_string();
                ui.selectable_value(&mut state.white_balance, Some(WhiteBalance::Illuminant(light)), label);
            }
            if ui.selectable_label(typed, XY_ENTRY).clicked() && !typed {
                // A start the user edits: D65's white for the observer, to four decimals.
                let d65 = WhiteBalance::Illuminant(Illuminant::D65).for_observer(state.observer);
                if let Ok(WhiteFrom::Xy(xy)) = d65 {
                    state.white_balance = Some(WhiteBalance::Xy(xy.map(|v| (v * 1e4).round() / 1e4)));
                }
            }
        })
        .response
        .on_hover_text("what is white in an emissive image; reflective images use their illuminant's white");
    ui.horizontal_wrapped(|ui| {
        let pick = ui.selectable_label(eyedropper, EYEDROPPER);
        if pick.on_hover_text("click a pixel of the image: it becomes white").clicked() {
            commands.push(Command::ToggleEyedropper);
        }
        if ui.button("White from region").on_hover_text("the mean of the shift-dragged region becomes white").clicked()
        {
            commands.push(Command::WhiteFromRegion);
        }
    });
}

impl LightFields {
    /// While the white balance is a chromaticity: its text field, read by the `--white-balance`
    /// parser when it loses focus (so any of that option's forms may be typed), and why a text
    /// was refused.
    fn xy_row(&mut self, ui: &mut egui::Ui, state: &mut ViewState) {
        let Some(WhiteBalance::Xy(xy)) = state.white_balance else {
            self.xy_error = None;
            return;
        };
        let id = egui::Id::unique(XY_FIELD);
        if self.xy_shown != Some(xy) && !ui.memory(|m| m.has_focus(id)) {
            (self.xy_text, self.xy_shown) = (WhiteBalance::Xy(xy).to_string(), Some(xy));
        }
        let edited = ui.horizontal(|ui| {
            let field = egui::TextEdit::singleline(&mut self.xy_text).id(id).desired_width(140.0);
            ui.add(field).labelled_by(ui.label(XY_FIELD).id).on_hover_text("x,y, e.g. 0.3457,0.3585").lost_focus()
        });
        if edited.inner {
            match typed_white(&self.xy_text, state.observer) {
                Ok(balance) => (state.white_balance, self.xy_error) = (Some(balance), None),
                Err(why) => self.xy_error = Some(CauseChain(&why).to_string()),
            }
        }
        if let Some(why) = &self.xy_error {
            ui.colored_label(ui.visuals().error_fg_color, why);
        }
    }
}

/// Why a typed white balance was refused.
#[derive(Debug, Error)]
enum TypedWhiteError {
    /// No text form of `--white-balance`.
    #[error(transparent)]
    Parse(#[from] WhiteBalanceParseError),
    /// Numbers that are no chromaticity.
    #[error(transparent)]
    NotAWhite(#[from] BadWhite),
}

/// A typed white balance, by the parser of `--white-balance`; a chromaticity must be one.
fn typed_white(text: &str, observer: Observer) -> Result<WhiteBalance, TypedWhiteError> {
    let balance: WhiteBalance = text.trim().parse()?;
    if let WhiteBalance::Xy(xy) = balance {
        SourceWhite::new(xy, observer)?;
    }
    Ok(balance)
}
