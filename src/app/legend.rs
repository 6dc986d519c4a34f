//! The legend of a false-colour view (the band view, the polarisation view): a popup in the
//! bottom-left corner of the image view with a title, the colour bar of its scale and a caption
//! giving the scale's ends.

use egui::{Color32, Rect};

/// The colour bar's size in points.
const BAR_SIZE: egui::Vec2 = egui::vec2(200.0, 10.0);
/// How many cells the colour bar is drawn in (each a flat colour sampled at its left edge).
const BAR_CELLS: usize = 64;

/// What a false-colour legend shows.
pub struct ColourScaleLegend<'a> {
    /// Names the popup (egui keeps one area per name).
    pub id: &'static str,
    /// How far above the bottom of the view its top-left corner is, in points.
    pub top_above_view_bottom: f32,
    /// The line above the bar: what is shown.
    pub title: String,
    /// The line below the bar: the scale's ends.
    pub caption: String,
    /// The colour at `t` in [0, 1) along the bar.
    pub colour: &'a dyn Fn(f32) -> Color32,
}

impl ColourScaleLegend<'_> {
    /// Draws the legend in the bottom-left corner of `view`.
    pub fn show(&self, ctx: &egui::Context, view: Rect) {
        egui::Area::new(egui::Id::unique(self.id))
            .fixed_pos(view.left_bottom() + egui::vec2(12.0, -self.top_above_view_bottom))
            .show(ctx, |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.label(self.title.as_str());
                    let (bar, _) = ui.allocate_exact_size(BAR_SIZE, egui::Sense::hover());
                    for cell in 0..BAR_CELLS {
                        let t = cell as f32 / BAR_CELLS as f32;
                        let x0 = bar.left() + t * bar.width();
                        let rect = Rect::from_min_max(
                            egui::pos2(x0, bar.top()),
                            egui::pos2(x0 + bar.width() / BAR_CELLS as f32 + 0.5, bar.bottom()),
                        );
                        ui.painter().rect_filled(rect, 0.0, (self.colour)(t));
                    }
                    ui.label(self.caption.as_str());
                });
            });
    }
}
