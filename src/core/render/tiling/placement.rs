//! Where an image sits on screen, and the mapping between screen points and image pixels, in
//! f64: at 256 points per pixel a 20000-pixel image spans 5.1 million points, where an f32 has a
//! resolution of half a point.

/// A rectangle on screen, in points: `min` inclusive, `max` exclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenRect {
    /// Top-left corner.
    pub min: [f64; 2],
    /// Bottom-right corner.
    pub max: [f64; 2],
}

impl ScreenRect {
    /// The overlap of two rectangles, if they overlap.
    pub fn intersect(&self, other: &ScreenRect) -> Option<ScreenRect> {
        let min = [0, 1].map(|i| self.min[i].max(other.min[i]));
        let max = [0, 1].map(|i| self.max[i].min(other.max[i]));
        (min[0] < max[0] && min[1] < max[1]).then_some(ScreenRect { min, max })
    }

    /// Width and height.
    pub fn size(&self) -> [f64; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }
}

/// An image of `size` pixels drawn with its top-left corner at `min` (screen points), `scale`
/// points per image pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Screen position of the image's top-left corner.
    pub min: [f64; 2],
    /// Points per image pixel.
    pub scale: f64,
    /// Width and height in pixels.
    pub size: [usize; 2],
}

impl Placement {
    /// The image scaled to fit `view` and centred in it.
    pub fn fit(view: ScreenRect, size: [usize; 2]) -> Self {
        let [vw, vh] = view.size();
        let scale = (vw / size[0] as f64).min(vh / size[1] as f64).max(f64::MIN_POSITIVE);
        let min = [0, 1].map(|i| (view.min[i] + view.max[i]) / 2.0 - size[i] as f64 * scale / 2.0);
        Self { min, scale, size }
    }

    /// Where the image is drawn.
    pub fn rect(&self) -> ScreenRect {
        ScreenRect { min: self.min, max: self.to_screen([self.size[0] as f64, self.size[1] as f64]) }
    }

    /// The screen point of image point `p` (pixel units; pixel (c, r) spans `[c, c + 1)`).
    pub fn to_screen(&self, p: [f64; 2]) -> [f64; 2] {
        [self.min[0] + p[0] * self.scale, self.min[1] + p[1] * self.scale]
    }

    /// The image point (pixel units) under screen point `p`.
    pub fn to_image(&self, p: [f64; 2]) -> [f64; 2] {
        [(p[0] - self.min[0]) / self.scale, (p[1] - self.min[1]) / self.scale]
    }

    /// The pixel (column, row) under screen point `p`, if it is on the image; the right and
    /// bottom edges belong to the last column and row.
    pub fn pixel_at(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        let u = self.to_image(p);
        let inside = |i: usize| u[i] >= 0.0 && u[i] <= self.size[i] as f64;
        if !(inside(0) && inside(1)) {
            return None;
        }
        let index = |i: usize| (u[i].floor() as usize).min(self.size[i] - 1);
        Some((index(0), index(1)))
    }

    /// The screen rectangle of pixels `start..=end` (corners included).
    pub fn pixels_on_screen(&self, start: (usize, usize), end: (usize, usize)) -> ScreenRect {
        let min = self.to_screen([start.0 as f64, start.1 as f64]);
        let max = self.to_screen([(end.0 + 1) as f64, (end.1 + 1) as f64]);
        ScreenRect { min, max }
    }

    /// The part of the image inside `view`, in image pixel units, if any.
    pub fn visible(&self, view: ScreenRect) -> Option<ScreenRect> {
        let on_screen = self.rect().intersect(&view)?;
        Some(ScreenRect { min: self.to_image(on_screen.min), max: self.to_image(on_screen.max) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view() -> ScreenRect {
        ScreenRect { min: [10.0, 20.0], max: [410.0, 220.0] }
    }

    #[test]
    fn fitting_a_wide_image_scales_by_the_width() {
        // 17000×600 in 400×200: scale min(400/17000, 200/600) = 0.0235…, 14.1 points tall.
        let p = Placement::fit(view(), [17000, 600]);
        assert!((p.scale - 400.0 / 17000.0).abs() < 1e-15);
        let r = p.rect();
        assert!((r.min[0] - 10.0).abs() < 1e-9 && (r.max[0] - 410.0).abs() < 1e-9);
        assert!(((r.min[1] + r.max[1]) / 2.0 - 120.0).abs() < 1e-9, "centred vertically");
        assert_eq!(p.pixel_at([10.0, 120.0]), Some((0, 300)));
        assert_eq!(p.pixel_at([409.999, 120.0]), Some((16999, 300)), "the last column at the right edge");
        assert_eq!(p.pixel_at([200.0, 30.0]), None, "above the image");
    }

    #[test]
    fn a_pixel_far_into_a_zoomed_image_is_found_exactly() {
        // 256 points per pixel: pixel 19999 starts 5 119 744 points right of the image's corner,
        // where an f32 could not tell points apart (its step there is 0.5).
        let p = Placement { min: [-5_119_744.0 + 100.0, 0.0], scale: 256.0, size: [20000, 20000] };
        assert_eq!(p.pixel_at([100.0, 0.0]), Some((19999, 0)));
        assert_eq!(p.pixel_at([99.9, 0.0]), Some((19998, 0)));
        assert_eq!(p.pixel_at([100.0 + 255.9, 511.9]), Some((19999, 1)));
        let r = p.pixels_on_screen((19999, 1), (19999, 1));
        assert_eq!((r.min, r.max), ([100.0, 256.0], [356.0, 512.0]));
    }

    #[test]
    fn the_visible_part_is_cut_to_the_view() {
        let p = Placement { min: [-90.0, 20.0], scale: 2.0, size: [1000, 50] };
        let v = p.visible(view()).unwrap();
        assert_eq!((v.min, v.max), ([50.0, 0.0], [250.0, 50.0]), "points 10..410 are pixels 50..250");
        let off = Placement { min: [500.0, 20.0], ..p };
        assert_eq!(off.visible(view()), None);
    }
}
