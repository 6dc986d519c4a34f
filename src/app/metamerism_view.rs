//! The metamerism view (the side panel's View section): for a reflectance image, the view shows
//! instead of the image the per-pixel ΔE2000 between the image under its illuminant (light A)
//! and under a second light B picked from the same list, B adapted to A's white, as the heat map
//! and legend a comparison draws; the status bar gives its figures and the inspector the hovered
//! pixel's value. The worker computes it ([`super::worker::metamerism_job`]); an image no light
//! changes greys the control out and says why.

use std::sync::Arc;

use super::commands::Command;
use super::compare::{self, OnScreen};
use super::files::LightSlot;
use super::image_texture::ImageTexture;
use super::light_controls::{illuminant_list, ListLabels};
use super::worker::metamerism_job::MetamerismRequest;
use super::worker::Frame;
use crate::core::compare::error_stats::short_figure;
use crate::core::compare::reflective;
use crate::core::readable::CauseChain;
use crate::core::spectral::illuminant::{CieTable, Fluorescent, Illuminant};

/// The checkbox that switches the view on.
pub const METAMERISM_VIEW: &str = "metamerism under a second light";
/// Accessible label of light B's list.
pub const LIGHT_B_LIST: &str = "light B";
/// Accessible label of light B's temperature field.
pub const LIGHT_B_CCT: &str = "light B CCT (K)";

/// Whether the view is on, its light B, and its heat map's texture (transient).
pub struct MetamerismView {
    /// The view replaces the image.
    pub on: bool,
    /// The second light.
    pub light_b: Illuminant,
    /// Why the CSV chosen last for light B was refused.
    pub file_error: Option<String>,
    texture: Option<Arc<ImageTexture>>,
}

impl Default for MetamerismView {
    /// F11, the narrow-band tri-phosphor lamp under which metamers part most.
    fn default() -> Self {
        Self { on: false, light_b: Illuminant::Cie(CieTable::F(Fluorescent::F11)), file_error: None, texture: None }
    }
}

impl MetamerismView {
    /// What the worker should compute while the view is on.
    pub fn request(&self) -> Option<MetamerismRequest> {
        self.on.then(|| MetamerismRequest { light_b: self.light_b.clone() })
    }

    /// Takes the map of a frame that arrived into the texture (in the tiles of A's texture `a`).
    pub fn arrived(&mut self, a: &ImageTexture, ctx: &egui::Context, frame: &Frame) {
        if let Some(Ok(map)) = &frame.metamerism {
            compare::set_texture(ctx, a, &mut self.texture, "metamerism", map.pyramid.as_ref());
        }
    }

    /// The heat map and its legend, while the view is on and `frame` has its map.
    pub fn on_screen<'a>(&'a self, frame: Option<&'a Frame>) -> Option<OnScreen<'a>> {
        let map = frame?.metamerism.as_ref()?.as_ref().ok().filter(|_| self.on)?;
        Some(OnScreen { texture: self.texture.as_deref(), wipe: None, legend: Some(map) })
    }
}

/// The view's controls for the image of `frame`: the switch and light B, greyed out with the
/// reason for an image that is not lit by a light.
pub fn controls(ui: &mut egui::Ui, view: &mut MetamerismView, frame: Option<&Frame>) -> Vec<Command> {
    let mut commands = Vec::new();
    let refused = frame.and_then(|f| reflective(&f.source).err());
    let row = ui.add_enabled_ui(refused.is_none(), |ui| {
        ui.checkbox(&mut view.on, METAMERISM_VIEW).on_hover_text(
            "ΔE2000 of each pixel between the illuminant (A) and light B, adapted to A's white (Bradford)",
        );
        view.on && illuminant_list(ui, ListLabels { list: LIGHT_B_LIST, cct: LIGHT_B_CCT }, &mut view.light_b)
    });
    if let Some(why) = &refused {
        row.response.on_disabled_hover_text(why.to_string());
        ui.weak(format!("metamerism view: {why}"));
    } else if row.inner {
        commands.push(Command::LightFileDialog(LightSlot::MetamerismB));
    }
    if let Some(why) = &view.file_error {
        ui.colored_label(ui.visuals().error_fg_color, why);
    }
    if let Some(Err(why)) = frame.and_then(|f| f.metamerism.as_ref()).filter(|_| refused.is_none()) {
        ui.colored_label(ui.visuals().error_fg_color, CauseChain(&**why).to_string());
    }
    commands
}

/// The status bar's figures while the view shows its map.
pub fn status_line(view: &MetamerismView, frame: Option<&Frame>) -> Option<String> {
    view.on_screen(frame)?.legend.map(|d| compare::figures_line("metamerism", d))
}

/// The inspector's line for the pixel `at` while `frame` carries a map, e.g. "metamerism ΔE2000
/// d65 vs f11 here: 4.752".
pub fn pixel_line(frame: &Frame, at: (usize, usize)) -> Option<String> {
    let map = frame.metamerism.as_ref()?.as_ref().ok()?;
    let width = map.map.width();
    let value = *map.map.values().get(at.1 * width + at.0).filter(|_| at.0 < width)?;
    let text = if value.is_finite() { short_figure(f64::from(value)) } else { "not compared".into() };
    Some(format!("metamerism here: {text} ({})", map.title))
}
