//! The light and white controls of the side panel: the illuminant (the named CIE lights, and
//! daylight or a Planckian radiator at a typed temperature), the chromatic adaptation, and the
//! white balance of emissive images (a light, or a pixel or region picked with the eyedropper).

use super::commands::Command;
use super::state::ViewState;
use crate::core::colour::adaptation::Cat;
use crate::core::colour::white_balance::WhiteBalance;
use crate::core::spectral::illuminant::{Illuminant, DAYLIGHT_CCT_RANGE, PLANCK_RANGE};

/// Accessible label of the illuminant list.
pub const ILLUMINANT_LIST: &str = "illuminant";
/// Accessible label of the temperature field of `d:CCT` and `planck:K`.
pub const CCT_FIELD: &str = "CCT (K)";
/// Accessible label of the adaptation list.
pub const ADAPT_LIST: &str = "adaptation";
/// Accessible label of the white balance list.
pub const WHITE_BALANCE_LIST: &str = "white balance";
/// The eyedropper button's text.
pub const EYEDROPPER: &str = "Pick white…";

/// The daylight a fresh "daylight at CCT" entry starts at (D65's CCT).
const DEFAULT_DAYLIGHT_K: f64 = 6504.0;
/// The Planckian temperature a fresh entry starts at (a tungsten studio lamp).
const DEFAULT_PLANCK_K: f64 = 3200.0;

/// Draws the controls; `reflective`: whether the image is lit by the illuminant; `eyedropper`:
/// whether the next click on the image picks the white.
pub fn show(ui: &mut egui::Ui, state: &mut ViewState, reflective: bool, eyedropper: bool) -> Vec<Command> {
    let mut commands = Vec::new();
    ui.add_enabled_ui(reflective, |ui| illuminant_row(ui, state))
        .response
        .on_disabled_hover_text("only reflectance images are lit by an illuminant");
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
    if let Some(why) = state.white_balance_error() {
        ui.colored_label(egui::Color32::LIGHT_RED, why.to_string());
    }
    commands
}

/// The illuminant list, and the temperature of daylight or a Planckian radiator.
fn illuminant_row(ui: &mut egui::Ui, state: &mut ViewState) {
    let daylight = Illuminant::daylight(DEFAULT_DAYLIGHT_K).expect("6504 K is in the D-series range");
    let planck = Illuminant::planck(DEFAULT_PLANCK_K).expect("3200 K is in the Planckian range");
    egui::ComboBox::from_label(ILLUMINANT_LIST).selected_text(state.illuminant.to_string()).show_ui(ui, |ui| {
        for i in Illuminant::named() {
            let label = i.to_string();
            ui.selectable_value(&mut state.illuminant, i, label);
        }
        if ui.selectable_label(matches!(state.illuminant, Illuminant::Daylight(_)), "daylight at CCT (d:K)").clicked() {
            state.illuminant = daylight;
        }
        if ui.selectable_label(matches!(state.illuminant, Illuminant::Planck(_)), "Planckian (planck:K)").clicked() {
            state.illuminant = planck;
        }
    });
    let (mut kelvin, range) = match &state.illuminant {
        Illuminant::Daylight(t) => (t.kelvin(), DAYLIGHT_CCT_RANGE),
        Illuminant::Planck(t) => (t.kelvin(), PLANCK_RANGE),
        _ => return,
    };
    ui.horizontal(|ui| {
        let label = ui.label(CCT_FIELD);
        let field = egui::DragValue::new(&mut kelvin).range(range.0..=range.1).speed(10.0).suffix(" K");
        if ui.add(field).labelled_by(label.id).changed() {
            let changed = match state.illuminant {
                Illuminant::Daylight(_) => Illuminant::daylight(kelvin).ok(),
                _ => Illuminant::planck(kelvin).ok(),
            };
            if let Some(light) = changed {
                state.illuminant = light;
            }
        }
    });
}

/// The white balance: none (the illuminant's white), a named light, or a picked pixel or region.
fn white_balance_row(ui: &mut egui::Ui, state: &mut ViewState, commands: &mut Vec<Command>, eyedropper: bool) {
    let shown = state.white_balance.as_ref().map_or_else(|| "none".to_string(), |w| w.to_string());
    egui::ComboBox::from_label(WHITE_BALANCE_LIST)
        .selected_text(shown)
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut state.white_balance, None, "none");
            for light in Illuminant::named() {
                let label = light.to_string();
                ui.selectable_value(&mut state.white_balance, Some(WhiteBalance::Illuminant(light)), label);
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
