//! The out-of-gamut overlay: diagonal zebra stripes over the pixels the gamut step changed, i.e.
//! whose tone-mapped linear RGB lies outside [0, 1] in the chosen primaries, so a user sees what
//! clamping or mapping touched. Computed by [`Derived`](super::derived::Derived) off the UI thread.

use egui::{Color32, ColorImage};
use rayon::prelude::*;

use crate::core::colour::gamut::{out_of_gamut, GamutStrategy};
use crate::core::render::display::{trace_pixel, DisplaySettings};
use crate::core::spectral::image::XyzImage;

/// Label of the toggle (for tests and screen readers).
pub const GAMUT_OVERLAY: &str = "zebra on out-of-gamut pixels";

/// Width of one stripe, image pixels.
const STRIPE: usize = 4;

/// The stripe colour: half-transparent magenta, apart from every displayed colour.
const ZEBRA: Color32 = Color32::from_rgba_premultiplied(128, 0, 128, 128);

/// Whether the gamut step changes pixel `xyz` at `settings`: its linear RGB before gamut handling
/// is outside [0, 1] (independent of the strategy, so computed with the cheap clamp mapper).
pub fn changed_by_gamut(xyz: [f32; 3], settings: &DisplaySettings) -> bool {
    let settings = DisplaySettings { gamut: GamutStrategy::Clamp, ..*settings };
    out_of_gamut(trace_pixel(xyz.map(f64::from), &settings, &settings.primaries.space()).rgb_linear)
}

/// The overlay image: stripes where [`changed_by_gamut`], transparent elsewhere.
pub fn zebra(xyz: &XyzImage, settings: &DisplaySettings) -> ColorImage {
    let width = xyz.width();
    let pixels = xyz
        .data()
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let (col, row) = (i % width, i / width);
            let stripe = ((col + row) / STRIPE).is_multiple_of(2);
            if stripe && changed_by_gamut(*p, settings) {
                ZEBRA
            } else {
                Color32::TRANSPARENT
            }
        })
        .collect();
    ColorImage { size: [width, xyz.height()], source_size: egui::vec2(width as f32, xyz.height() as f32), pixels }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colour::tonemap::ToneK;

    #[test]
    fn stripes_cover_only_out_of_gamut_pixels() {
        // Seed primaries, k = 1: XYZ (1, 1, 1) tone-maps to 0.5 grey (in gamut); Y = 0 with X = 1
        // tone-maps to X0 = 1 and the seed matrix's first column makes R > 1 (out of gamut).
        let xyz = XyzImage::new(2, 1, vec![[1.0, 1.0, 1.0], [1.0, 0.0, 0.0]]).unwrap();
        let settings = DisplaySettings::seed_page(ToneK::new(1.0).unwrap());
        assert!(!changed_by_gamut([1.0, 1.0, 1.0], &settings));
        assert!(changed_by_gamut([1.0, 0.0, 0.0], &settings));
        let z = zebra(&xyz, &settings);
        assert_eq!(z.pixels, [Color32::TRANSPARENT, ZEBRA], "(1, 0) is on a stripe: (1 + 0) / 4 is even");
    }
}
