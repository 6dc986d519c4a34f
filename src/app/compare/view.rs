//! The wipe's line over the image: A is drawn left of it and B right of it (by the image view,
//! [`crate::app::viewer::Marks::wipe`]); dragging the line moves where A gives way to B.

use egui::{Align2, Color32, CursorIcon, FontId, Rect, Sense, Stroke};

/// Accessible name of the wipe's line (for tests and screen readers).
pub const WIPE_HANDLE: &str = "wipe position";

/// Half the width of the strip that grabs the line, in points.
const GRAB: f32 = 6.0;

/// Draws the line at `split` (a share of the width) of the image drawn at `image` inside `view`,
/// and moves `split` while the line is dragged.
pub fn wipe_handle(ui: &mut egui::Ui, view: Rect, image: Rect, split: &mut f32) {
    let (top, bottom) = (image.top().max(view.top()), image.bottom().min(view.bottom()));
    let line_x = |split: f32| image.left() + split * image.width();
    let x = line_x(*split);
    let grab = Rect::from_x_y_ranges(x - GRAB..=x + GRAB, top..=bottom);
    let response =
        ui.interact(grab, egui::Id::unique("wipe handle"), Sense::drag()).on_hover_cursor(CursorIcon::ResizeHorizontal);
    let shown = *split;
    response.widget_info(|| egui::WidgetInfo::slider(true, f64::from(shown), WIPE_HANDLE));
    if response.dragged() {
        if let Some(pointer) = response.interact_pointer_pos() {
            *split = ((pointer.x - image.left()) / image.width()).clamp(0.0, 1.0);
        }
    }
    let x = line_x(*split);
    let painter = ui.painter_at(view);
    let shadow = Stroke::new(4.0, Color32::from_black_alpha(120));
    painter.line_segment([egui::pos2(x, top), egui::pos2(x, bottom)], shadow);
    painter.line_segment([egui::pos2(x, top), egui::pos2(x, bottom)], Stroke::new(2.0, Color32::WHITE));
    painter.circle_filled(egui::pos2(x, 0.5 * (top + bottom)), GRAB, Color32::WHITE);
    let font = FontId::proportional(16.0);
    let label_y = top + 6.0;
    for (text, dx, anchor) in [("A", -8.0, Align2::RIGHT_TOP), ("B", 8.0, Align2::LEFT_TOP)] {
        let at = egui::pos2(x + dx, label_y);
        painter.text(at + egui::vec2(1.0, 1.0), anchor, text, font.clone(), Color32::BLACK);
        painter.text(at, anchor, text, font.clone(), Color32::WHITE);
    }
}
