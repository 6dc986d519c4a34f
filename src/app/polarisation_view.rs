//! The polarisation view of a polarised file (S0–S3): the degree of polarisation (DoP or linear
//! DoLP) in a sequential colour map (inferno, van der Walt & Smith, matplotlib 2.0, 2015) over a
//! fixed 0–1 scale, or the angle of polarisation in a cyclic one (sinebow, so −90° and +90°, the
//! same orientation, get the same colour), with a legend. Taken in the band the band slider
//! picks, or over the spectrum weighted by luminance (`core::polarisation`). Pixels without
//! light (S0 ≤ 0) are dark grey. Made off the UI thread by [`Derived`](super::derived::Derived).

use egui::{Color32, ColorImage, Rect};
use thiserror::Error;

use super::legend::ColourScaleLegend;
use crate::core::spectral::image::SpectralImage;
use crate::core::spectral::polarisation::{
    polarisation_map, PolarisationError, PolarisationMap, PolarisationQuantity, Spectral,
};

/// Label of the polarisation-view toggle.
pub const POLARISATION_VIEW: &str = "show polarisation";
/// Label of the luminance-weighted switch.
pub const OVER_LUMINANCE: &str = "over the spectrum (luminance-weighted)";

/// Colour of pixels with no light to be polarised.
pub const NO_LIGHT: Color32 = Color32::from_gray(40);

/// What the view shows (transient: a new image starts in colour).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct PolarisationView {
    /// Show a polarisation map instead of the colour image.
    pub on: bool,
    /// DoP, DoLP or AoP.
    pub quantity: PolarisationQuantity,
    /// All bands weighted by luminance instead of the band slider's band.
    pub over_luminance: bool,
}

impl PolarisationView {
    /// Over which light, with the band slider at `band`.
    pub fn spectral(&self, band: usize) -> Spectral {
        if self.over_luminance {
            Spectral::Luminance
        } else {
            Spectral::Band(band)
        }
    }
}

/// A map as a picture, with what its legend says.
#[derive(Debug, Clone)]
pub struct PolarisationImage {
    /// The pixels.
    pub image: ColorImage,
    /// The values.
    pub map: PolarisationMap,
    /// "band 3 of 8: 480.0 nm" or "luminance-weighted".
    pub over: String,
}

/// Why the view has no picture to show; the window prints it under the controls.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum PolarisationViewError {
    /// The image holds no cube (a colour image, or a cube left in its file).
    #[error("this image has no bands in memory")]
    NoBands,
    /// The core made no map.
    #[error(transparent)]
    Map(#[from] PolarisationError),
    /// The map has no pixels to picture.
    #[error("the image is empty")]
    Empty,
}

/// The colour of `value` of `quantity`: DoP/DoLP 0–1 on inferno, AoP −90°…90° on sinebow.
pub fn colour(value: f32, quantity: PolarisationQuantity) -> Color32 {
    if !value.is_finite() {
        return NO_LIGHT;
    }
    let rgb = match quantity {
        PolarisationQuantity::Angle => colorous::SINEBOW.eval_continuous((f64::from(value) + 90.0) / 180.0),
        _ => colorous::INFERNO.eval_continuous(f64::from(value).clamp(0.0, 1.0)),
    };
    let [r, g, b] = rgb.into_array();
    Color32::from_rgb(r, g, b)
}

/// The map `view` asks for of `s0` at band `band`, as a picture; the error says why there is none.
pub fn render(
    s0: &SpectralImage,
    view: PolarisationView,
    band: usize,
) -> Result<PolarisationImage, PolarisationViewError> {
    let spectral = view.spectral(band);
    let map = polarisation_map(s0, view.quantity, spectral)?;
    let pixels = map.values.iter().map(|v| colour(*v, map.quantity)).collect();
    let image = ColorImage {
        size: [map.width, map.height],
        source_size: egui::vec2(map.width as f32, map.height as f32),
        pixels,
    };
    let over = match spectral {
        Spectral::Band(b) => {
            let centre = s0.bins().as_slice().get(b).map_or(f64::NAN, |bin| bin.centre());
            format!("band {} of {}: {centre:.1} nm", b + 1, s0.bins().len())
        }
        Spectral::Luminance => "over the spectrum, luminance-weighted (CIE 1931 ȳ)".to_string(),
    };
    Ok(PolarisationImage { image, map, over })
}

/// The toggle, the quantity and the luminance switch (enabled for a polarised image).
pub fn controls(ui: &mut egui::Ui, view: &mut PolarisationView, polarised: bool) {
    ui.add_enabled_ui(polarised, |ui| {
        ui.checkbox(&mut view.on, POLARISATION_VIEW).on_hover_text("S1–S3 of a polarised file as a false-colour map");
        ui.add_enabled_ui(view.on, |ui| {
            for quantity in PolarisationQuantity::ALL {
                ui.radio_value(&mut view.quantity, quantity, quantity.label());
            }
            ui.checkbox(&mut view.over_luminance, OVER_LUMINANCE).on_hover_text("off: the band the band slider picks");
        });
    });
}

/// The legend in the bottom-left corner of `view`: what is shown, over which light, and its scale.
pub fn legend(ctx: &egui::Context, view: Rect, picture: &PolarisationImage) {
    let quantity = picture.map.quantity;
    let (lo, hi, scale) = match quantity {
        PolarisationQuantity::Angle => (-90.0, 90.0, "−90° … 90° (cyclic)"),
        _ => (0.0, 1.0, "0 … 1"),
    };
    ColourScaleLegend {
        id: "polarisation legend",
        top_above_view_bottom: 84.0,
        title: format!("{}: {}", quantity.label(), picture.over),
        caption: format!("{scale}; grey: no light"),
        colour: &|t| colour(lo + t * (hi - lo), quantity),
    }
    .show(ctx, view);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scales_ends() {
        // matplotlib's inferno runs from #000004 to #fcffa4; sinebow is cyclic: −90° and 90° meet.
        assert_eq!(colour(0.0, PolarisationQuantity::Degree), Color32::from_rgb(0x00, 0x00, 0x04));
        assert_eq!(colour(1.0, PolarisationQuantity::Degree), Color32::from_rgb(0xfc, 0xff, 0xa4));
        assert_eq!(colour(-90.0, PolarisationQuantity::Angle), colour(90.0, PolarisationQuantity::Angle));
        assert_ne!(colour(0.0, PolarisationQuantity::Angle), colour(90.0, PolarisationQuantity::Angle));
        assert_eq!(colour(f32::NAN, PolarisationQuantity::Angle), NO_LIGHT);
    }
}
