//! The chromaticity plot: CIE 1931 xy spectral locus with wavelength ticks, the line of purples,
//! the gamut triangle and white point of the current primaries, and the image's chromaticities
//! as a 2-D histogram in log density — pixels outside the triangle in red.
//!
//! x = X/(X+Y+Z), y = Y/(X+Y+Z) (CIE 015:2018 eq. 7.3). The tone map divides X, Y, Z by the same
//! 1 + kY, so a pixel's xy does not depend on k: the histogram is recomputed only when the image,
//! observer or primaries change.

use egui::{Color32, ColorImage, TextureHandle, TextureOptions};
use egui_plot::{Line, MarkerShape, Plot, PlotImage, PlotPoint, PlotPoints, Points, Polygon, Text};

use crate::core::cmf::Observer;
use crate::core::colorspace::RgbSpace;
use crate::core::image::XyzImage;

/// Histogram cells per axis.
pub const CELLS: usize = 160;
/// The plotted x range [0, X_MAX].
pub const X_MAX: f64 = 0.8;
/// The plotted y range [0, Y_MAX].
pub const Y_MAX: f64 = 0.9;

/// Shortest and longest wavelength of the drawn locus, nm.
const LOCUS_NM: (u32, u32) = (380, 780);
/// Wavelengths labelled on the locus, nm.
const LABELLED_NM: [u32; 11] = [380, 460, 480, 490, 500, 520, 540, 560, 580, 600, 700];

/// xy of XYZ, or `None` when X+Y+Z is not positive and finite.
///
/// Example: equal-energy XYZ (1, 1, 1) has x = y = 1/3.
pub fn xy_of(xyz: [f64; 3]) -> Option<[f64; 2]> {
    let s = xyz[0] + xyz[1] + xyz[2];
    (s.is_finite() && s > 0.0 && xyz.iter().all(|v| v.is_finite())).then(|| [xyz[0] / s, xyz[1] / s])
}

/// Whether `p` lies inside (or on) the triangle `t`, by the signs of the three edge cross products.
pub fn inside_triangle(p: [f64; 2], t: &[[f64; 2]; 3]) -> bool {
    let cross = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
    let d = [cross(t[0], t[1]), cross(t[1], t[2]), cross(t[2], t[0])];
    d.iter().all(|v| *v >= 0.0) || d.iter().all(|v| *v <= 0.0)
}

/// The image's chromaticities binned on a [`CELLS`]² grid over [0, X_MAX] × [0, Y_MAX].
#[derive(Debug, Clone)]
pub struct ChromaHistogram {
    /// `counts[row·CELLS + col]`, row 0 at y = Y_MAX (top, as textures are stored).
    pub counts: Vec<u32>,
    /// Whether a cell's pixels lie outside the primaries' triangle.
    pub outside: Vec<bool>,
    /// Pixels with a chromaticity (X+Y+Z > 0 and finite).
    pub with_chromaticity: usize,
    /// Of those, pixels outside the triangle.
    pub outside_triangle: usize,
    /// The histogram as an image: grey for inside, red for outside, brightness ∝ log(1 + n).
    pub image: ColorImage,
}

impl ChromaHistogram {
    /// Bins every pixel of `xyz` and classifies it against `space`'s triangle.
    pub fn compute(xyz: &XyzImage, space: &RgbSpace) -> Self {
        let mut counts = vec![0u32; CELLS * CELLS];
        let mut outside = vec![false; CELLS * CELLS];
        let (mut with_chromaticity, mut outside_triangle) = (0, 0);
        for p in xyz.data() {
            let Some(xy) = xy_of(p.map(f64::from)) else { continue };
            with_chromaticity += 1;
            let out = !inside_triangle(xy, &space.primaries_xy);
            outside_triangle += usize::from(out);
            let col = (xy[0] / X_MAX * CELLS as f64).floor();
            let row = ((1.0 - xy[1] / Y_MAX) * CELLS as f64).floor();
            if (0.0..CELLS as f64).contains(&col) && (0.0..CELLS as f64).contains(&row) {
                let i = row as usize * CELLS + col as usize;
                counts[i] = counts[i].saturating_add(1);
                outside[i] |= out;
            }
        }
        let max = counts.iter().copied().max().unwrap_or(0);
        let scale = if max > 0 { 1.0 / f64::from(max).ln_1p() } else { 0.0 };
        let pixels = counts
            .iter()
            .zip(&outside)
            .map(|(&n, &out)| {
                if n == 0 {
                    return Color32::TRANSPARENT;
                }
                let v = 0.35 + 0.65 * f64::from(n).ln_1p() * scale;
                let c = (v * 255.0).round() as u8;
                if out {
                    Color32::from_rgb(255, (c / 4).max(20), (c / 4).max(20))
                } else {
                    Color32::from_gray(c)
                }
            })
            .collect();
        let image = ColorImage::new([CELLS, CELLS], pixels);
        Self { counts, outside, with_chromaticity, outside_triangle, image }
    }

    /// Share of pixels (with a chromaticity) outside the triangle, 0–1.
    pub fn outside_share(&self) -> f64 {
        if self.with_chromaticity == 0 {
            0.0
        } else {
            self.outside_triangle as f64 / self.with_chromaticity as f64
        }
    }
}

/// The spectral locus of the CIE 1931 observer, `LOCUS_NM` at 1 nm: (λ, xy).
pub fn spectral_locus() -> Vec<(u32, [f64; 2])> {
    let cmf = Observer::Cie1931.cmf();
    (LOCUS_NM.0..=LOCUS_NM.1).filter_map(|nm| xy_of(cmf.at(f64::from(nm))).map(|xy| (nm, xy))).collect()
}

/// Draws the plot. `hovered` is the xy of the pixel under the cursor in the image view.
pub fn show(
    ui: &mut egui::Ui,
    space: &RgbSpace,
    histogram: Option<(&ChromaHistogram, &TextureHandle)>,
    hovered: Option<[f64; 2]>,
) {
    let locus = spectral_locus();
    Plot::new("chromaticity")
        .data_aspect(1.0)
        .include_x(0.0)
        .include_x(X_MAX)
        .include_y(0.0)
        .include_y(Y_MAX)
        .x_axis_label("x")
        .y_axis_label("y")
        .allow_scroll(false)
        .show(ui, |plot| {
            let points: Vec<[f64; 2]> = locus.iter().map(|(_, xy)| *xy).collect();
            plot.line(Line::new("spectral locus", PlotPoints::from(points)).color(Color32::LIGHT_BLUE).width(1.0));
            if let (Some(first), Some(last)) = (locus.first(), locus.last()) {
                plot.line(
                    Line::new("line of purples", PlotPoints::from(vec![first.1, last.1]))
                        .color(Color32::from_rgb(200, 120, 255))
                        .style(egui_plot::LineStyle::dashed_loose()),
                );
            }
            // Over the locus: the seed scene's monochromatic pixels lie exactly on it.
            if let Some((_, texture)) = histogram {
                let centre = PlotPoint::new(X_MAX / 2.0, Y_MAX / 2.0);
                plot.image(PlotImage::new("image pixels", texture, centre, [X_MAX as f32, Y_MAX as f32]));
            }
            let ticks: Vec<[f64; 2]> = locus.iter().filter(|(nm, _)| nm % 10 == 0).map(|(_, xy)| *xy).collect();
            plot.points(Points::new("10 nm ticks", PlotPoints::from(ticks)).radius(1.5).color(Color32::LIGHT_BLUE));
            for (nm, xy) in locus.iter().filter(|(nm, _)| LABELLED_NM.contains(nm)) {
                let (dx, dy) = label_offset(*xy);
                plot.text(
                    Text::new("wavelengths", PlotPoint::new(xy[0] + dx, xy[1] + dy), format!("{nm}"))
                        .color(Color32::GRAY),
                );
            }
            let t = space.primaries_xy;
            plot.polygon(
                Polygon::new("gamut", PlotPoints::from(vec![t[0], t[1], t[2]]))
                    .stroke(egui::Stroke::new(1.5, Color32::WHITE))
                    .fill_color(Color32::TRANSPARENT),
            );
            plot.points(
                Points::new("white point", PlotPoints::from(vec![space.white_xy]))
                    .shape(MarkerShape::Plus)
                    .radius(5.0)
                    .color(Color32::WHITE),
            );
            if let Some(xy) = hovered {
                plot.points(
                    Points::new("hovered pixel", PlotPoints::from(vec![xy]))
                        .shape(MarkerShape::Circle)
                        .filled(false)
                        .radius(6.0)
                        .color(Color32::YELLOW),
                );
            }
        });
}

/// Pushes a wavelength label away from the locus' inside (the white point at ≈ (1/3, 1/3)).
fn label_offset(xy: [f64; 2]) -> (f64, f64) {
    let (dx, dy) = (xy[0] - 0.33, xy[1] - 0.33);
    let len = (dx * dx + dy * dy).sqrt().max(1e-9);
    (0.045 * dx / len, 0.035 * dy / len)
}

/// Uploads (or updates) the histogram texture.
pub fn upload(ctx: &egui::Context, texture: &mut Option<TextureHandle>, histogram: &ChromaHistogram) {
    let options = TextureOptions::NEAREST;
    match texture {
        Some(t) => t.set(histogram.image.clone(), options),
        None => *texture = Some(ctx.load_texture("chromaticity histogram", histogram.image.clone(), options)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colorspace::Primaries;

    #[test]
    fn chromaticity_of_reference_whites() {
        // Equal-energy white E: x = y = 1/3. D65 XYZ (0.95047, 1, 1.08883): x = 0.3127, y = 0.3290.
        let e = xy_of([1.0, 1.0, 1.0]).unwrap();
        assert!((e[0] - 1.0 / 3.0).abs() < 1e-12 && (e[1] - 1.0 / 3.0).abs() < 1e-12);
        let d65 = xy_of([0.95047, 1.0, 1.08883]).unwrap();
        assert!((d65[0] - 0.3127).abs() < 1e-4 && (d65[1] - 0.3290).abs() < 1e-4, "{d65:?}");
        assert_eq!(xy_of([0.0; 3]), None);
        assert_eq!(xy_of([f64::NAN, 1.0, 1.0]), None);
    }

    #[test]
    fn triangle_membership() {
        let srgb = Primaries::Srgb.space();
        assert!(inside_triangle([0.3127, 0.3290], &srgb.primaries_xy));
        // 520 nm on the 1931 locus is (0.0743, 0.8338): far outside sRGB.
        assert!(!inside_triangle([0.0743, 0.8338], &srgb.primaries_xy));
        assert!(inside_triangle([0.64, 0.33], &srgb.primaries_xy), "a vertex counts as inside");
    }

    #[test]
    fn locus_passes_through_published_points() {
        // CIE 1931 2° chromaticities (CIE 015:2018 table): 520 nm (0.07430, 0.83380),
        // 600 nm (0.62704, 0.37249).
        let locus = spectral_locus();
        let at = |nm: u32| locus.iter().find(|(l, _)| *l == nm).unwrap().1;
        assert!((at(520)[0] - 0.07430).abs() < 2e-4 && (at(520)[1] - 0.83380).abs() < 2e-4, "{:?}", at(520));
        assert!((at(600)[0] - 0.62704).abs() < 2e-4 && (at(600)[1] - 0.37249).abs() < 2e-4, "{:?}", at(600));
    }

    #[test]
    fn histogram_counts_and_marks_pixels_outside() {
        // One white pixel (inside sRGB), two 520 nm-like pixels (outside), one black (no xy).
        let green = [0.0743f32 / 0.8338, 1.0, (1.0 - 0.0743 - 0.8338) / 0.8338];
        let img = XyzImage::new(4, 1, vec![[1.0; 3], green, green, [0.0; 3]]).unwrap();
        let h = ChromaHistogram::compute(&img, &Primaries::Srgb.space());
        assert_eq!(h.with_chromaticity, 3);
        assert_eq!(h.outside_triangle, 2);
        assert!((h.outside_share() - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(h.counts.iter().sum::<u32>(), 3);
        let cell = |x: f64, y: f64| {
            ((1.0 - y / Y_MAX) * CELLS as f64).floor() as usize * CELLS + (x / X_MAX * CELLS as f64).floor() as usize
        };
        assert_eq!(h.counts[cell(0.0743, 0.8338)], 2);
        assert!(h.outside[cell(0.0743, 0.8338)]);
        assert!(!h.outside[cell(1.0 / 3.0, 1.0 / 3.0)]);
        assert_eq!(h.image.pixels[cell(0.0743, 0.8338)].r(), 255);
    }
}
