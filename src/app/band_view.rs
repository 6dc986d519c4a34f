//! The band view: one band of a spectral cube in grey or false colour (viridis, van der Walt &
//! Smith, matplotlib 2.0, 2015, through `colorous`), stretched from the band's lowest to its
//! highest finite value, with a legend bar giving that range and the wavelength. It answers
//! "where is the energy at 650 nm?". The image is made off the UI thread by
//! [`Derived`](super::derived::Derived).

use egui::{Color32, ColorImage, Rect};
use rayon::prelude::*;

use super::image_texture::NONFINITE_MARKER;
use super::legend::ColourScaleLegend;
use crate::core::spectral::image::SpectralImage;

/// Label of the band-view toggle (for tests and screen readers).
pub const BAND_VIEW: &str = "show one band";
/// Accessible label of the band slider (unique, so tests can find it).
pub const BAND_SLIDER: &str = "band index";
/// Label of the false-colour toggle.
pub const FALSE_COLOUR: &str = "false colour (viridis)";

/// Which band is shown, and how (transient: a new image starts in colour).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BandView {
    /// Show one band instead of the colour image.
    pub on: bool,
    /// Its index.
    pub band: usize,
    /// Viridis instead of grey.
    pub false_colour: bool,
}

/// One band as a picture, with what its legend says.
#[derive(Debug, Clone)]
pub struct BandImage {
    /// The pixels.
    pub image: ColorImage,
    /// The band's index and centre (nm).
    pub band: (usize, f64),
    /// How many bands the cube has.
    pub bands: usize,
    /// Lowest and highest finite value, mapped to the ends of the scale.
    pub range: (f64, f64),
    /// What the values are.
    pub unit: &'static str,
    /// Grey or viridis.
    pub false_colour: bool,
}

/// The colour of `t` in [0, 1] on the chosen scale.
fn scale_colour(t: f64, false_colour: bool) -> Color32 {
    if false_colour {
        let [r, g, b] = colorous::VIRIDIS.eval_continuous(t.clamp(0.0, 1.0)).into_array();
        Color32::from_rgb(r, g, b)
    } else {
        let v = (t.clamp(0.0, 1.0) * 255.0).round() as u8;
        Color32::from_gray(v)
    }
}

/// Band `view.band` of `cube` as a picture; `None` when the cube has no such band. Non-finite
/// values are magenta, as in the colour view.
pub fn render(cube: &SpectralImage, view: BandView) -> Option<BandImage> {
    let bins = cube.bins().as_slice();
    let centre = bins.get(view.band)?.centre();
    let (w, h) = (cube.width(), cube.height());
    let value = |i: usize| cube.pixel(i % w, i / w).map_or(f32::NAN, |s| s[view.band]);
    let (lo, hi) = (0..w * h)
        .into_par_iter()
        .map(value)
        .filter(|v| v.is_finite())
        .map(|v| (f64::from(v), f64::from(v)))
        .reduce(|| (f64::INFINITY, f64::NEG_INFINITY), |a, b| (a.0.min(b.0), a.1.max(b.1)));
    let span = hi - lo;
    let [mr, mg, mb] = NONFINITE_MARKER;
    let pixels = (0..w * h)
        .into_par_iter()
        .map(|i| {
            let v = f64::from(value(i));
            match (v.is_finite(), span > 0.0) {
                (false, _) => Color32::from_rgb(mr, mg, mb),
                (true, true) => scale_colour((v - lo) / span, view.false_colour),
                (true, false) => scale_colour(0.0, view.false_colour),
            }
        })
        .collect();
    let unit = cube.quantity().unit();
    Some(BandImage {
        image: ColorImage { size: [w, h], source_size: egui::vec2(w as f32, h as f32), pixels },
        band: (view.band, centre),
        bands: bins.len(),
        range: (lo, hi),
        unit,
        false_colour: view.false_colour,
    })
}

/// The toggle, the band slider (showing the wavelength) and the false-colour switch; the slider
/// is live also while `slider_in_use` (the polarisation view takes its band from it).
pub fn controls(ui: &mut egui::Ui, view: &mut BandView, centres: &[f64], slider_in_use: bool) {
    ui.checkbox(&mut view.on, BAND_VIEW).on_hover_text("one band instead of the colour image");
    ui.add_enabled_ui((view.on || slider_in_use) && !centres.is_empty(), |ui| {
        let last = centres.len().saturating_sub(1);
        view.band = view.band.min(last);
        let band = view.band as f64;
        let slider = egui::Slider::new(&mut view.band, 0..=last)
            .custom_formatter(|v, _| centres.get(v as usize).map_or(String::new(), |c| format!("{c:.1} nm")))
            .text("band");
        ui.add(slider).widget_info(|| egui::WidgetInfo::slider(true, band, BAND_SLIDER));
        ui.add_enabled(view.on, egui::Checkbox::new(&mut view.false_colour, FALSE_COLOUR));
    });
}

/// The legend in the bottom-left corner of `view`: the scale from its lowest to its highest value.
pub fn legend(ctx: &egui::Context, view: Rect, band: &BandImage) {
    let (index, centre) = band.band;
    ColourScaleLegend {
        id: "band legend",
        top_above_view_bottom: 64.0,
        title: format!("band {} of {}: {centre:.1} nm", index + 1, band.bands),
        caption: format!("{} … {} {}", short(band.range.0), short(band.range.1), band.unit),
        colour: &|t| scale_colour(f64::from(t), band.false_colour),
    }
    .show(ctx, view);
}

/// A number in at most four significant digits (`0.0123`, `1.5e4`).
fn short(v: f64) -> String {
    if v != 0.0 && !(1e-3..1e4).contains(&v.abs()) {
        format!("{v:.3e}")
    } else {
        format!("{}", (v * 1e4).round() / 1e4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_ends_are_black_white_and_viridis_ends() {
        assert_eq!(scale_colour(0.0, false), Color32::from_gray(0));
        assert_eq!(scale_colour(1.0, false), Color32::from_gray(255));
        // matplotlib's viridis runs from #440154 to #fde725.
        assert_eq!(scale_colour(0.0, true), Color32::from_rgb(0x44, 0x01, 0x54));
        assert_eq!(scale_colour(1.0, true), Color32::from_rgb(0xfd, 0xe7, 0x25));
        assert_eq!(short(15.0), "15");
        assert_eq!(short(12346.0), "1.235e4");
    }
}
