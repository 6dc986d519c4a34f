//! View ▸ See as: normal vision, or a protan, deutan or tritan observer at a severity from 0 to
//! 1, with the dichromat's model. It edits `ViewState::vision`; the worker does the rest
//! (`core::colour::vision`), so the image, the chromaticity plot and the inspector follow.

use crate::core::colour::dichromacy::{Deficiency, DichromacyModel};
use crate::core::colour::vision::{Severity, Vision};
use crate::core::source::Source;

/// The submenu's label.
pub const SEE_AS: &str = "See as";
/// The entry for normal vision.
pub const NORMAL: &str = "Normal vision";
/// The severity slider's label.
pub const SEVERITY: &str = "severity";

/// The menu entry of a deficiency.
pub fn entry(deficiency: Deficiency) -> &'static str {
    match deficiency {
        Deficiency::Protan => "Protan (L cones)",
        Deficiency::Deutan => "Deutan (M cones)",
        Deficiency::Tritan => "Tritan (S cones)",
    }
}

/// Draws the submenu's contents into `ui`, changing `vision` in place.
pub fn show(ui: &mut egui::Ui, vision: &mut Option<Vision>) {
    if ui.radio(vision.is_none(), NORMAL).clicked() {
        *vision = None;
    }
    for deficiency in Deficiency::ALL {
        let ticked = vision.is_some_and(|v| v.deficiency == deficiency);
        if ui.radio(ticked, entry(deficiency)).clicked() {
            // The severity and model stay when switching between deficiencies.
            let base = vision.unwrap_or_else(|| Vision::dichromat(deficiency));
            *vision = Some(Vision { deficiency, ..base });
        }
    }
    let Some(v) = vision.as_mut() else {
        ui.weak("pick a deficiency for its severity");
        return;
    };
    ui.separator();
    let mut severity = v.severity.value();
    let slider = egui::Slider::new(&mut severity, 0.0..=1.0).text(SEVERITY).fixed_decimals(2);
    let response = ui.add(slider).on_hover_text(
        "0: normal; 1: dichromat. L or M: the cone moves toward the other by up to 20 nm \
         (Machado et al. 2009); S: a blend toward the tritanope",
    );
    if response.changed() {
        // The slider keeps its value within 0–1, so this only fails on a NaN it never gives.
        if let Ok(s) = Severity::new(severity) {
            v.severity = s;
        }
    }
    ui.label("dichromat model:");
    for model in DichromacyModel::ALL {
        ui.radio_value(&mut v.model, model, model.label());
    }
}

/// What the plot and the inspector say when a vision is on, e.g. "seen as deutan (dichromat,
/// Brettel, Viénot & Mollon 1997; from the spectra)": the matrix path is named as such.
pub fn caption(vision: &Vision, source: &Source) -> String {
    format!("seen as {}", vision.describe(!matches!(source, Source::Colour(_))))
}
