//! The right panel: the chromaticity plot of the image with the hovered pixel marked, the pixel
//! inspector below it, then the pinned pixels' spectra and the region's mean spectrum.

use egui::TextureHandle;

use super::chromaticity;
use super::commands::Command;
use super::inspector::{self, PixelReport};
use super::pins::{self, Pins};
use super::region::{self, RegionReport};
use super::worker::Frame;
use crate::core::colorspace::RgbSpace;

/// What the user points at in the image.
pub struct Pointed<'a> {
    /// The pixel under the cursor.
    pub hovered: Option<(usize, usize)>,
    /// The pinned pixels.
    pub pins: &'a Pins,
    /// The shift-dragged region's figures, once computed.
    pub region: Option<&'a RegionReport>,
}

/// Draws the panel for the frame on screen, `space` being the chosen primaries.
pub fn show(
    ui: &mut egui::Ui,
    frame: Option<&Frame>,
    histogram_texture: Option<&TextureHandle>,
    space: &RgbSpace,
    pointed: &Pointed<'_>,
) -> Vec<Command> {
    let mut commands = Vec::new();
    let hovered = pointed.hovered;
    let report = frame.and_then(|f| hovered.and_then(|at| PixelReport::new(&f.xyz.xyz, at, &f.settings)));
    ui.heading("Chromaticity (CIE 1931 xy)");
    if let Some(f) = frame {
        ui.label(format!(
            "{:.1}% of pixels outside the {} triangle (red)",
            100.0 * f.chroma.outside_share(),
            f.settings.primaries
        ));
    }
    let histogram = frame.zip(histogram_texture).map(|(f, t)| (&*f.chroma, t));
    ui.allocate_ui(egui::vec2(ui.available_width(), ui.available_width() * 1.05), |ui| {
        chromaticity::show(ui, space, histogram, report.as_ref().and_then(|r| r.xy));
    });
    ui.separator();
    ui.heading("Pixel");
    if let Some(f) = frame {
        inspector::show(ui, &f.source, report.as_ref());
        ui.separator();
        if pins::show(ui, &f.source, pointed.pins) {
            commands.push(Command::ClearPins);
        }
        ui.separator();
        if region::show(ui, pointed.region) {
            commands.push(Command::ClearRegion);
        }
    }
    commands
}
