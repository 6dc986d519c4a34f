//! The central image view: fit to the window by default, wheel zoom around the cursor, drag to
//! pan, `0` fit and `1` one image pixel per screen pixel. The texture magnifies with nearest-
//! neighbour sampling, so pixels stay visible when zoomed in, and minifies linearly. A click
//! reports the pixel (to pin it) and a shift-drag a rectangle of pixels (a region); pins and the
//! region are drawn over the image.

use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2};

use super::image_texture::ImageTexture;
use crate::core::render::tiling::placement::{Placement, ScreenRect};

/// Zoom limits, screen points per image pixel (zooming out stops at 1/64 or at fit, whichever
/// is smaller, so a 100000-pixel strip can still be seen whole).
const ZOOM_RANGE: (f64, f64) = (1.0 / 64.0, 256.0);

/// How the image sits in the view.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Zoom {
    /// Scaled to fit, centred.
    #[default]
    Fit,
    /// `scale` points per image pixel, image top-left at `origin` relative to the view's top-left
    /// (f64: far into a zoomed huge image, f32 points are half a point apart).
    Fixed {
        /// Points per image pixel.
        scale: f64,
        /// Offset of the image's top-left corner from the view's.
        origin: [f64; 2],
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
    /// Where the image was placed last frame (for marks, in f64).
    placed: Option<Placement>,
    /// Where a shift-drag (region selection) started.
    region_start: Option<Pos2>,
}

/// `rect` in f64.
fn screen(rect: Rect) -> ScreenRect {
    ScreenRect { min: [rect.min.x, rect.min.y].map(f64::from), max: [rect.max.x, rect.max.y].map(f64::from) }
}

/// `p` in f64.
fn point(p: Pos2) -> [f64; 2] {
    [f64::from(p.x), f64::from(p.y)]
}

/// A rectangle in f64 as egui's (on screen, so within f32's exact range).
fn egui_rect(r: ScreenRect) -> Rect {
    Rect::from_min_max(Pos2::new(r.min[0] as f32, r.min[1] as f32), Pos2::new(r.max[0] as f32, r.max[1] as f32))
}

impl Viewer {
    /// Back to fit-to-window.
    pub fn fit(&mut self) {
        self.zoom = Zoom::Fit;
    }

    /// One image pixel per physical screen pixel, centred on the current view centre.
    pub fn actual_size(&mut self, view: Rect, image: [usize; 2], pixels_per_point: f32) {
        let scale = 1.0 / f64::from(pixels_per_point);
        let [vw, vh] = screen(view).size();
        let origin = [(vw - image[0] as f64 * scale) / 2.0, (vh - image[1] as f64 * scale) / 2.0];
        self.zoom = Zoom::Fixed { scale, origin };
    }

    /// Where the image of `image` pixels sits in `view`.
    pub fn placement(&self, view: Rect, image: [usize; 2]) -> Placement {
        match self.zoom {
            Zoom::Fit => Placement::fit(screen(view), image),
            Zoom::Fixed { scale, origin } => {
                let min = [f64::from(view.min.x) + origin[0], f64::from(view.min.y) + origin[1]];
                Placement { min, scale, size: image }
            }
        }
    }

    /// Zooms by `factor` keeping the image point under `anchor` fixed.
    pub fn zoom_around(&mut self, view: Rect, image: [usize; 2], anchor: Pos2, factor: f32) {
        let placed = self.placement(view, image);
        let smallest = ZOOM_RANGE.0.min(Placement::fit(screen(view), image).scale);
        let new_scale = (placed.scale * f64::from(factor)).clamp(smallest, ZOOM_RANGE.1);
        let under = placed.to_image(point(anchor));
        let min = [0, 1].map(|i| point(anchor)[i] - under[i] * new_scale);
        self.zoom =
            Zoom::Fixed { scale: new_scale, origin: [min[0] - f64::from(view.min.x), min[1] - f64::from(view.min.y)] };
    }

    /// Moves the image by `delta` points.
    pub fn pan(&mut self, view: Rect, image: [usize; 2], delta: Vec2) {
        let placed = self.placement(view, image);
        let origin = [
            placed.min[0] - f64::from(view.min.x) + f64::from(delta.x),
            placed.min[1] - f64::from(view.min.y) + f64::from(delta.y),
        ];
        self.zoom = Zoom::Fixed { scale: placed.scale, origin };
    }

    /// The image pixel (column, row) under a screen position, if any.
    pub fn pixel_at(&self, view: Rect, image: [usize; 2], pos: Pos2) -> Option<(usize, usize)> {
        self.placement(view, image).pixel_at(point(pos))
    }

    /// Draws the image with `marks` on it and handles zoom, pan, clicks and shift-drags.
    pub fn show(&mut self, ui: &mut egui::Ui, texture: Option<&ImageTexture>, marks: &Marks<'_>) -> ViewEvents {
        let (view, response) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        self.view_rect = Some(view);
        let painter = ui.painter_at(view);
        painter.rect_filled(view, 0.0, Color32::from_gray(24));
        let Some((texture, image)) = texture.and_then(|t| Some((t, t.size()?))) else {
            self.image_rect = None;
            self.placed = None;
            return ViewEvents::default();
        };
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
        let placed = self.placement(view, image);
        texture.paint(&painter, &placed, Color32::WHITE);
        self.image_rect = Some(egui_rect(placed.rect()));
        self.placed = Some(placed);
        if let Some((second, split)) = marks.wipe.filter(|(s, _)| s.size() == Some(image)) {
            let rect = egui_rect(placed.rect());
            let right = Rect::from_min_max(egui::pos2(rect.left() + split * rect.width(), rect.top()), rect.max);
            second.paint(&painter.with_clip_rect(right.intersect(painter.clip_rect())), &placed, Color32::WHITE);
        }
        if let Some(overlay) = marks.overlay.filter(|o| o.size() == Some(image)) {
            overlay.paint(&painter, &placed, Color32::WHITE);
        }
        self.paint_marks(&painter, marks, response.interact_pointer_pos());
        events.hovered = hover.and_then(|p| self.pixel_at(view, image, p));
        events
    }

    /// The pixels (corners included) of the rectangle dragged from `a` to `b`, clamped to the image.
    fn pixel_rect(&self, view: Rect, image: [usize; 2], a: Pos2, b: Pos2) -> Option<PixelRect> {
        let placed = self.placement(view, image);
        let r = placed.rect();
        let clamp = |p: Pos2| [0, 1].map(|i| point(p)[i].clamp(r.min[i], r.max[i]));
        let (a, b) = (placed.pixel_at(clamp(a))?, placed.pixel_at(clamp(b))?);
        Some(PixelRect { start: (a.0.min(b.0), a.1.min(b.1)), end: (a.0.max(b.0), a.1.max(b.1)) })
    }

    /// The screen rectangle of image pixels `start..=end`, cut to a margin around the view (so
    /// a huge rectangle's corners stay where f32 is exact).
    fn screen_rect(&self, start: (usize, usize), end: (usize, usize)) -> Option<Rect> {
        let (placed, view) = (self.placed?, self.view_rect?);
        let margin = ScreenRect {
            min: [f64::from(view.min.x) - 1e4, f64::from(view.min.y) - 1e4],
            max: [f64::from(view.max.x) + 1e4, f64::from(view.max.y) + 1e4],
        };
        placed.pixels_on_screen(start, end).intersect(&margin).map(egui_rect)
    }

    /// Pins as rings, the region as a rectangle, and the rectangle being dragged.
    fn paint_marks(&self, painter: &egui::Painter, marks: &Marks<'_>, pointer: Option<Pos2>) {
        for (at, colour) in marks.pins {
            if let Some(r) = self.screen_rect(*at, *at) {
                painter.circle_stroke(r.center(), (r.width() / 2.0).max(5.0), Stroke::new(2.0, *colour));
            }
        }
        if let Some(region) = marks.region.and_then(|g| self.screen_rect(g.start, g.end)) {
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
    /// An image of the image's size drawn over it (the out-of-gamut zebra).
    pub overlay: Option<&'a ImageTexture>,
    /// A second image of the same size drawn right of this share of the width (the wipe).
    pub wipe: Option<(&'a ImageTexture, f32)>,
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
        let r = egui_rect(v.placement(view(), [100, 100]).rect());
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
        let r = v.placement(view(), [100, 100]).rect();
        assert!((r.size()[0] - 800.0).abs() < 1e-3, "scale 2 × 4 = 8 points per pixel");
    }

    #[test]
    fn zooming_out_of_a_long_strip_stops_at_fit() {
        // 1×100000 in 200 points tall: fit is 0.002 points per pixel, below 1/64; zooming out
        // from fit stays at fit instead of jumping to 1/64.
        let mut v = Viewer::default();
        let fit = v.placement(view(), [1, 100_000]).scale;
        v.zoom_around(view(), [1, 100_000], Pos2::new(200.0, 100.0), 0.5);
        assert!((v.placement(view(), [1, 100_000]).scale - fit).abs() < 1e-12);
    }

    #[test]
    fn actual_size_and_pan() {
        let mut v = Viewer::default();
        v.actual_size(view(), [100, 50], 2.0);
        let r = v.placement(view(), [100, 50]).rect();
        assert_eq!(r.size(), [50.0, 25.0], "one image pixel per physical pixel at 2 px/pt");
        v.pan(view(), [100, 50], Vec2::new(5.0, -3.0));
        assert_eq!(v.placement(view(), [100, 50]).min, [r.min[0] + 5.0, r.min[1] - 3.0]);
        v.fit();
        assert_eq!(v.zoom, Zoom::Fit);
    }
}
