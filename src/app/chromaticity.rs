//! The chromaticity plot: the xy spectral locus of the image's observer
//! ([`spectral_locus`], from core) with wavelength ticks, the line of purples,
//! the gamut triangle and white point of the current primaries, and the image's chromaticities
//! ([`ChromaHistogram`], computed by the worker's pipeline) in log density — pixels outside the
//! triangle in red. Over it, in cyan, the colours after gamut handling (a second histogram from
//! the worker), and for the hovered pixel a line from its xy before to its xy after.

use egui::{Color32, ColorImage, TextureHandle, TextureOptions};
use egui_plot::{Line, MarkerShape, Plot, PlotImage, PlotPoint, PlotPoints, Points, Polygon, Text};

use std::sync::Arc;

use super::inspector::PixelReport;
use super::worker::Frame;
use crate::core::colour::colorspace::{mul, RgbSpace};
use crate::core::colour::tonemap::chromaticity;
use crate::core::render::chromaticity::{spectral_locus, ChromaHistogram, CELLS, X_MAX, Y_MAX};
use crate::core::spectral::cmf::Observer;

/// Wavelengths labelled on the locus, nm.
const LABELLED_NM: [u32; 11] = [380, 460, 480, 490, 500, 520, 540, 560, 580, 600, 700];

/// The histogram as an image: grey for inside, red for outside, brightness ∝ log(1 + n).
pub fn histogram_image(histogram: &ChromaHistogram) -> ColorImage {
    let max = histogram.counts.iter().copied().max().unwrap_or(0);
    let scale = if max > 0 { 1.0 / f64::from(max).ln_1p() } else { 0.0 };
    let pixels = histogram
        .counts
        .iter()
        .zip(&histogram.outside)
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
    ColorImage::new([CELLS, CELLS], pixels)
}

/// The after-gamut histogram as an image: cyan, half transparent, brightness ∝ log(1 + n).
pub fn after_gamut_image(histogram: &ChromaHistogram) -> ColorImage {
    let max = histogram.counts.iter().copied().max().unwrap_or(0);
    let scale = if max > 0 { 1.0 / f64::from(max).ln_1p() } else { 0.0 };
    let pixels = histogram
        .counts
        .iter()
        .map(|&n| {
            if n == 0 {
                return Color32::TRANSPARENT;
            }
            let v = 0.35 + 0.65 * f64::from(n).ln_1p() * scale;
            let c = (v * 255.0).round() as u8;
            Color32::from_rgba_unmultiplied(0, c, c, 170)
        })
        .collect();
    ColorImage::new([CELLS, CELLS], pixels)
}

/// The label of the checkbox that shows the colours after gamut handling.
pub const SHOW_AFTER_GAMUT: &str = "show colours after gamut handling (cyan)";

/// The two density textures, each set when its histogram changes.
#[derive(Default)]
pub struct ChromaTextures {
    before: Option<TextureHandle>,
    after: Option<TextureHandle>,
}

impl ChromaTextures {
    /// Uploads `new`'s histograms unless `old` (the frame on screen) has the same ones.
    pub fn update(&mut self, ctx: &egui::Context, old: Option<&Frame>, new: &Frame) {
        let options = TextureOptions::NEAREST;
        let set = |texture: &mut Option<TextureHandle>, name: &str, image: ColorImage| match texture {
            Some(t) => t.set(image, options),
            None => *texture = Some(ctx.load_texture(name, image, options)),
        };
        if old.is_none_or(|f| !Arc::ptr_eq(&f.chroma, &new.chroma)) {
            set(&mut self.before, "chromaticity histogram", histogram_image(&new.chroma));
        }
        if old.is_none_or(|f| !Arc::ptr_eq(&f.chroma_after, &new.chroma_after)) {
            set(&mut self.after, "chromaticity after gamut", after_gamut_image(&new.chroma_after));
        }
    }
}

/// What the plot shows of the frame.
pub struct Densities<'a> {
    /// The colours before gamut handling.
    pub before: Option<&'a TextureHandle>,
    /// After, when shown.
    pub after: Option<&'a TextureHandle>,
}

impl<'a> Densities<'a> {
    /// The textures to draw; `after` only when `show_after`.
    pub fn of(textures: &'a ChromaTextures, show_after: bool) -> Self {
        Self { before: textures.before.as_ref(), after: textures.after.as_ref().filter(|_| show_after) }
    }
}

/// The xy of the hovered pixel before gamut handling and after it (`None`: no chromaticity,
/// e.g. black).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoveredXy {
    /// Before.
    pub before: Option<[f64; 2]>,
    /// After.
    pub after: Option<[f64; 2]>,
}

impl HoveredXy {
    /// From the inspector's trace: the xy of the XYZ, and of the mapped RGB taken back to XYZ by
    /// the primaries' matrix.
    pub fn of(report: &PixelReport, space: &RgbSpace) -> Self {
        let after = chromaticity(mul(space.xyz_from_rgb(), report.trace.rgb_mapped));
        Self { before: report.xy, after }
    }

    /// "xy before → after" for the label under the plot.
    pub fn text(&self) -> String {
        let xy = |v: Option<[f64; 2]>| v.map_or("—".to_string(), |p| format!("{:.4} {:.4}", p[0], p[1]));
        format!("hovered pixel xy {} → {} after gamut", xy(self.before), xy(self.after))
    }
}

/// The caption under the plot's heading: which observer's locus is drawn, over which range.
pub fn locus_caption(observer: Observer) -> String {
    let (lo, hi) = observer.cmf().domain();
    format!("spectral locus of the {} observer, {lo}–{hi} nm", observer.label())
}

/// Draws the plot with the locus of `observer`, the one the image's XYZ was integrated with.
/// `hovered` is the xy of the pixel under the cursor in the image view.
pub fn show(
    ui: &mut egui::Ui,
    observer: Observer,
    space: &RgbSpace,
    densities: &Densities<'_>,
    hovered: Option<HoveredXy>,
) {
    let locus = spectral_locus(observer);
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
            let centre = PlotPoint::new(X_MAX / 2.0, Y_MAX / 2.0);
            if let Some(texture) = densities.before {
                plot.image(PlotImage::new("image pixels", texture, centre, [X_MAX as f32, Y_MAX as f32]));
            }
            if let Some(texture) = densities.after {
                plot.image(PlotImage::new("after gamut", texture, centre, [X_MAX as f32, Y_MAX as f32]));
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
            let t = space.primaries_xy();
            plot.polygon(
                Polygon::new("gamut", PlotPoints::from(vec![t[0], t[1], t[2]]))
                    .stroke(egui::Stroke::new(1.5, Color32::WHITE))
                    .fill_color(Color32::TRANSPARENT),
            );
            plot.points(
                Points::new("white point", PlotPoints::from(vec![space.white_xy()]))
                    .shape(MarkerShape::Plus)
                    .radius(5.0)
                    .color(Color32::WHITE),
            );
            if let Some(HoveredXy { before: Some(from), after: Some(to) }) =
                hovered.filter(|_| densities.after.is_some())
            {
                plot.line(Line::new("before → after gamut", PlotPoints::from(vec![from, to])).color(Color32::YELLOW));
                plot.points(
                    Points::new("hovered after gamut", PlotPoints::from(vec![to]))
                        .shape(MarkerShape::Diamond)
                        .radius(4.0)
                        .color(Color32::from_rgb(0, 230, 230)),
                );
            }
            if let Some(xy) = hovered.and_then(|h| h.before) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colour::colorspace::Primaries;
    use crate::core::spectral::image::XyzImage;

    #[test]
    fn the_caption_names_the_observer_and_its_range() {
        assert_eq!(locus_caption(Observer::Cie1964), "spectral locus of the CIE 1964 10° observer, 360–830 nm");
        assert_eq!(locus_caption(Observer::Cie2015), "spectral locus of the CIE 2015 2° observer, 390–830 nm");
    }

    #[test]
    fn cells_outside_the_triangle_are_red() {
        // Two 520 nm-like pixels (outside sRGB) and one white pixel (inside).
        let green = [0.0743f32 / 0.8338, 1.0, (1.0 - 0.0743 - 0.8338) / 0.8338];
        let img = XyzImage::new(3, 1, vec![[1.0; 3], green, green]).unwrap();
        let image = histogram_image(&ChromaHistogram::compute(&img, &Primaries::Srgb.space()));
        // The fullest cell (n = 2) has v = 0.35 + 0.65 = 1 → red 255, green and blue ⌊255/4⌋ = 63.
        assert_eq!(image.pixels[11 * CELLS + 14], Color32::from_rgb(255, 63, 63));
        // n = 1 of max 2: v = 0.35 + 0.65·ln 2/ln 3 = 0.7601 → grey round(193.8) = 194.
        assert_eq!(image.pixels[100 * CELLS + 66], Color32::from_gray(194));
        assert_eq!(image.pixels[0], Color32::TRANSPARENT);
    }
}
