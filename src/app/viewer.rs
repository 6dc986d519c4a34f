//! The central image view: fit to the window by default, wheel zoom around the cursor, drag to
//! pan, `0` fit and `1` one image pixel per screen pixel. The texture magnifies with nearest-
//! neighbour sampling, so pixels stay visible when zoomed in, and minifies linearly. A click
//! reports the pixel (to pin it) and a shift-drag a rectangle of pixels (a region); pins and the
//! region are drawn over the image.

use egui::{Color32, Pos2, Rect, Sense, Stroke, TextureHandle, TextureOptions, Vec2};

/// Sampling of the image texture: nearest when zoomed in, linear when zoomed out.
pub const IMAGE_SAMPLING: TextureOptions = TextureOptions {
    magnification: egui::TextureFilter::Nearest,
    minification: egui::TextureFilter::Linear,
    wrap_mode: egui::TextureWrapMode::ClampToEdge,
    mipmap_mode: None,
};

/// Zoom limits, screen points per image pixel.
const ZOOM_RANGE: (f32, f32) = (1.0 / 64.0, 256.0);

/// How the image sits in the view.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Zoom {
    /// Scaled to fit, centred.
    #[default]
    Fit,
    /// `scale` points per image pixel, image top-left at `origin` relative to the view's top-left.
    Fixed {
        /// Points per image pixel.
        scale: f32,
        /// Offset of the image's top-left corner from the view's.
        origin: Vec2,
    },
}

/// Transient view state (not persisted: a new image starts fitted).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Viewer {
    /// Current zoom.
    pub zoom: Zoom,
    /// Where the image was drawn last frame, in screen points.
    pub image_rect: Option<Rect>,
    /// The view area last frame, in screen points.
    pub view_rect: Option<Rect>,
    /// Where a shift-drag (region selection) started.
    region_start: Option<Pos2>,
}

impl Viewer {
    /// Back to fit-to-window.
    pub fn fit(&mut self) {
        self.zoom = Zoom::Fit;
    }

    /// One image pixel per physical screen pixel, centred on the current view centre.
    pub fn actual_size(&mut self, view: Rect, image: [usize; 2], pixels_per_point: f32) {
        let scale = 1.0 / pixels_per_point;
        let size = Vec2::new(image[0] as f32, image[1] as f32) * scale;
        self.zoom = Zoom::Fixed { scale, origin: (view.size() - size) / 2.0 };
    }

    /// The rectangle the image occupies in `view`.
    pub fn placement(&self, view: Rect, image: [usize; 2]) -> Rect {
        let size = Vec2::new(image[0] as f32, image[1] as f32);
        match self.zoom {
            Zoom::Fit => {
                let scale = (view.width() / size.x).min(view.height() / size.y).max(f32::MIN_POSITIVE);
                Rect::from_center_size(view.center(), size * scale)
            }
            Zoom::Fixed { scale, origin } => Rect::from_min_size(view.min + origin, size * scale),
        }
    }

    /// Zooms by `factor` keeping the image point under `anchor` fixed.
    pub fn zoom_around(&mut self, view: Rect, image: [usize; 2], anchor: Pos2, factor: f32) {
        let rect = self.placement(view, image);
        let scale = rect.width() / image[0] as f32;
        let new_scale = (scale * factor).clamp(ZOOM_RANGE.0, ZOOM_RANGE.1);
        let under = (anchor - rect.min) / scale;
        let new_min = anchor - under * new_scale;
        self.zoom = Zoom::Fixed { scale: new_scale, origin: new_min - view.min };
    }

    /// Moves the image by `delta` points.
    pub fn pan(&mut self, view: Rect, image: [usize; 2], delta: Vec2) {
        let rect = self.placement(view, image);
        let scale = rect.width() / image[0] as f32;
        self.zoom = Zoom::Fixed { scale, origin: rect.min - view.min + delta };
    }

    /// The image pixel (column, row) under a screen position, if any.
    pub fn pixel_at(&self, view: Rect, image: [usize; 2], pos: Pos2) -> Option<(usize, usize)> {
        let rect = self.placement(view, image);
        if !rect.contains(pos) {
            return None;
        }
        let u = (pos - rect.min) / rect.size();
        let col = ((u.x * image[0] as f32).floor() as usize).min(image[0] - 1);
        let row = ((u.y * image[1] as f32).floor() as usize).min(image[1] - 1);
        Some((col, row))
    }

    /// Draws the image with `marks` on it and handles zoom, pan, clicks and shift-drags.
    pub fn show(&mut self, ui: &mut egui::Ui, texture: Option<&TextureHandle>, marks: &Marks<'_>) -> ViewEvents {
        let (view, response) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        self.view_rect = Some(view);
        let painter = ui.painter_at(view);
        painter.rect_filled(view, 0.0, Color32::from_gray(24));
        let Some(texture) = texture else {
            self.image_rect = None;
            return ViewEvents::default();
        };
        let image = texture.size();
        let mut events = ViewEvents::default();
        let shift = ui.input(|i| i.modifiers.shift);
        if response.drag_started() && shift {
            self.region_start = response.interact_pointer_pos();
        }
        match self.region_start {
            Some(start) if response.drag_stopped() => {
                let end = response.interact_pointer_pos().unwrap_or(start);
                events.region = self.pixel_rect(view, image, start, end);
                self.region_start = None;
            }
            Some(_) => {}
            None if response.dragged() => self.pan(view, image, response.drag_delta()),
            None => {}
        }
        if response.double_clicked() {
            self.fit();
        }
        let hover = response.hover_pos();
        if let Some(anchor) = hover {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            let pinch = ui.input(|i| i.zoom_delta());
            let factor = (scroll * 0.0025).exp() * pinch;
            if (factor - 1.0).abs() > 1e-4 {
                self.zoom_around(view, image, anchor, factor);
            }
        }
        if response.clicked() {
            events.clicked = response.interact_pointer_pos().and_then(|p| self.pixel_at(view, image, p));
        }
        let rect = self.placement(view, image);
        painter.image(texture.id(), rect, Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)), Color32::WHITE);
        self.image_rect = Some(rect);
        if let Some(overlay) = marks.overlay {
            painter.image(overlay, rect, Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)), Color32::WHITE);
        }
        self.paint_marks(&painter, image, marks, response.interact_pointer_pos());
        events.hovered = hover.and_then(|p| self.pixel_at(view, image, p));
        events
    }

    /// The pixels (corners included) of the rectangle dragged from `a` to `b`, clamped to the image.
    fn pixel_rect(&self, view: Rect, image: [usize; 2], a: Pos2, b: Pos2) -> Option<PixelRect> {
        let rect = self.placement(view, image);
        let clamp = |p: Pos2| p.clamp(rect.min, rect.max - Vec2::splat(1e-3));
        let (a, b) = (self.pixel_at(view, image, clamp(a))?, self.pixel_at(view, image, clamp(b))?);
        Some(PixelRect { start: (a.0.min(b.0), a.1.min(b.1)), end: (a.0.max(b.0), a.1.max(b.1)) })
    }

    /// The screen rectangle of image pixels `start..=end`.
    fn screen_rect(&self, image: [usize; 2], start: (usize, usize), end: (usize, usize)) -> Option<Rect> {
        let rect = self.image_rect?;
        let scale = rect.width() / image[0] as f32;
        let at = |(c, r): (usize, usize)| rect.min + Vec2::new(c as f32, r as f32) * scale;
        Some(Rect::from_min_max(at(start), at((end.0 + 1, end.1 + 1))))
    }

    /// Pins as rings, the region as a rectangle, and the rectangle being dragged.
    fn paint_marks(&self, painter: &egui::Painter, image: [usize; 2], marks: &Marks<'_>, pointer: Option<Pos2>) {
        for (at, colour) in marks.pins {
            if let Some(r) = self.screen_rect(image, *at, *at) {
                painter.circle_stroke(r.center(), (r.width() / 2.0).max(5.0), Stroke::new(2.0, *colour));
            }
        }
        if let Some(region) = marks.region.and_then(|g| self.screen_rect(image, g.start, g.end)) {
            painter.rect_stroke(region, 0.0, Stroke::new(1.5, Color32::WHITE), egui::StrokeKind::Outside);
        }
        if let (Some(start), Some(now)) = (self.region_start, pointer) {
            let dragging = Rect::from_two_pos(start, now);
            painter.rect_stroke(dragging, 0.0, Stroke::new(1.0, Color32::YELLOW), egui::StrokeKind::Middle);
        }
    }
}

/// A rectangle of image pixels, corners included.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelRect {
    /// Top-left (column, row).
    pub start: (usize, usize),
    /// Bottom-right (column, row), included.
    pub end: (usize, usize),
}

/// What is drawn over the image.
#[derive(Debug, Default)]
pub struct Marks<'a> {
    /// Pinned pixels and their colours.
    pub pins: &'a [((usize, usize), Color32)],
    /// The selected region.
    pub region: Option<PixelRect>,
    /// A texture of the image's size drawn over it (the out-of-gamut zebra).
    pub overlay: Option<egui::TextureId>,
}

/// What the user did in the image this frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ViewEvents {
    /// The pixel under the cursor.
    pub hovered: Option<(usize, usize)>,
    /// The pixel clicked (pin or unpin it).
    pub clicked: Option<(usize, usize)>,
    /// A rectangle shift-dragged and released.
    pub region: Option<PixelRect>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view() -> Rect {
        Rect::from_min_size(Pos2::new(10.0, 20.0), Vec2::new(400.0, 200.0))
    }

    #[test]
    fn fit_scales_the_long_side_and_centres() {
        let v = Viewer::default();
        // 100×100 image in a 400×200 view: scale 2, so 200×200 centred at (210, 120).
        let r = v.placement(view(), [100, 100]);
        assert_eq!(r, Rect::from_center_size(Pos2::new(210.0, 120.0), Vec2::splat(200.0)));
        assert_eq!(v.pixel_at(view(), [100, 100], Pos2::new(110.0, 20.0)), Some((0, 0)));
        assert_eq!(v.pixel_at(view(), [100, 100], Pos2::new(309.9, 219.9)), Some((99, 99)));
        assert_eq!(v.pixel_at(view(), [100, 100], Pos2::new(50.0, 50.0)), None);
    }

    #[test]
    fn zoom_keeps_the_point_under_the_cursor() {
        let mut v = Viewer::default();
        let anchor = Pos2::new(150.0, 70.0);
        let before = v.pixel_at(view(), [100, 100], anchor);
        v.zoom_around(view(), [100, 100], anchor, 4.0);
        assert_eq!(v.pixel_at(view(), [100, 100], anchor), before);
        let r = v.placement(view(), [100, 100]);
        assert!((r.width() - 800.0).abs() < 1e-3, "scale 2 × 4 = 8 points per pixel");
    }

    #[test]
    fn actual_size_and_pan() {
        let mut v = Viewer::default();
        v.actual_size(view(), [100, 50], 2.0);
        let r = v.placement(view(), [100, 50]);
        assert_eq!(r.size(), Vec2::new(50.0, 25.0), "one image pixel per physical pixel at 2 px/pt");
        v.pan(view(), [100, 50], Vec2::new(5.0, -3.0));
        assert_eq!(v.placement(view(), [100, 50]).min, r.min + Vec2::new(5.0, -3.0));
        v.fit();
        assert_eq!(v.zoom, Zoom::Fit);
    }
}
