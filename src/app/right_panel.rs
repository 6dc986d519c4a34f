//! The right panel: the chromaticity plot of the image with the hovered pixel marked, the pixel
//! inspector below it (both say which vision they are seen with), then the pinned pixels'
//! spectra, the region's mean spectrum, the metamerism of two of them and the spectra export.

use super::chromaticity::{self, Densities, HoveredXy};
use super::commands::Command;
use super::compare::inspector as compare_inspector;
use super::inspector::{self, PixelReport};
use super::metamerism_panel;
use super::metamerism_view;
use super::pins::{self, Pins};
use super::region::{self, RegionReport};
use super::see_as;
use super::spectrum_export::{self, Chosen, SpectraAction};
use super::spectrum_reader::SpectrumReader;
use super::worker::{Frame, DENSITY_PIXELS};
use crate::core::colour::colorspace::RgbSpace;
use crate::core::spectral::cmf::Observer;

/// What the user points at in the image.
pub struct Pointed<'a> {
    /// The pixel under the cursor.
    pub hovered: Option<(usize, usize)>,
    /// The pixel last under the cursor.
    pub last_hovered: Option<(usize, usize)>,
    /// The pinned pixels.
    pub pins: &'a Pins,
    /// The shift-dragged region's figures, once computed.
    pub region: Option<&'a RegionReport>,
    /// Spectra of an image left in its file, read off the UI thread.
    pub spectra: &'a SpectrumReader,
}

/// Draws the panel for the frame on screen, `space` being the chosen primaries and `observer` the
/// chosen observer (the frame's own, once there is a frame); the checkbox under the plot sets
/// `hide_after_gamut`.
pub fn show(
    ui: &mut egui::Ui,
    frame: Option<&Frame>,
    densities: &Densities<'_>,
    space: &RgbSpace,
    observer: Observer,
    pointed: &Pointed<'_>,
    hide_after_gamut: &mut bool,
) -> Vec<Command> {
    let mut commands = Vec::new();
    let hovered = pointed.hovered;
    let report = frame.and_then(|f| hovered.and_then(|at| PixelReport::new(&f.xyz.xyz, at, &f.settings)));
    // The histogram is of the frame's XYZ, so its observer's locus is the one to draw.
    let observer = frame.map_or(observer, |f| f.job.request.xyz.observer);
    ui.heading(format!("Chromaticity ({} xy)", observer.label()));
    ui.label(chromaticity::locus_caption(observer));
    let seen_as = frame.and_then(|f| f.job.request.xyz.vision.map(|v| see_as::caption(&v, &f.source)));
    if let Some(caption) = &seen_as {
        ui.label(caption);
    }
    if let Some(f) = frame {
        ui.label(format!(
            "{:.1}% of pixels outside the {} triangle (red)",
            100.0 * f.chroma.outside_share(),
            f.settings.primaries
        ));
    }
    let hovered_xy = report.as_ref().map(|r| HoveredXy::of(r, space));
    let shown = Densities {
        before: densities.before.filter(|_| frame.is_some()),
        after: densities.after.filter(|_| frame.is_some()),
    };
    ui.allocate_ui(egui::vec2(ui.available_width(), ui.available_width() * 1.05), |ui| {
        chromaticity::show(ui, observer, space, &shown, hovered_xy);
    });
    let mut show_after = !*hide_after_gamut;
    if ui.checkbox(&mut show_after, chromaticity::SHOW_AFTER_GAMUT).changed() {
        *hide_after_gamut = !show_after;
    }
    if let Some(f) = frame.filter(|_| show_after) {
        ui.label(out_of_gamut_label(f));
        if let Some(h) = hovered_xy {
            ui.monospace(h.text());
        }
    }
    ui.separator();
    ui.heading("Pixel");
    if let Some(caption) = &seen_as {
        ui.label(caption);
    }
    if let Some(f) = frame {
        match f.reference.as_ref().and_then(|r| r.as_ref().ok()) {
            Some(reference) => compare_inspector::show(ui, f, reference, hovered, pointed.spectra),
            None => inspector::show(ui, &f.source, report.as_ref(), pointed.spectra),
        }
        if let Some(line) = hovered.and_then(|at| metamerism_view::pixel_line(f, at)) {
            ui.monospace(line);
        }
        commands.extend(chosen_spectra(ui, f, pointed));
    }
    commands
}

/// The share of pixels out of gamut before gamut handling: on the CPU path from the display
/// pass over every pixel, on the GPU path (the shader counts nothing) from the pass that bins
/// the after-gamut density, over the pyramid level it takes (named when it is a halving).
fn out_of_gamut_label(f: &Frame) -> String {
    let (share, of) = match &f.xyz_pyramid {
        None => (f.stats.out_of_gamut_share(), String::new()),
        Some(pyramid) => {
            let of = match pyramid.level_nearest(DENSITY_PIXELS).0 {
                0 => String::new(),
                level => {
                    let [w, h] = pyramid.grid().level_size(level);
                    format!(" (in the {w}×{h} halving)")
                }
            };
            (f.chroma_after.out_of_gamut_before_share(), of)
        }
    };
    format!("{:.1}% of pixels out of gamut before {}{of}", 100.0 * share, f.settings.gamut.id())
}

/// The pinned pixels, the region, the metamerism of two of them and the spectra export.
fn chosen_spectra(ui: &mut egui::Ui, f: &Frame, pointed: &Pointed<'_>) -> Vec<Command> {
    let mut commands = Vec::new();
    ui.separator();
    if pins::show(ui, &f.source, pointed.pins, pointed.spectra) {
        commands.push(Command::ClearPins);
    }
    ui.separator();
    if region::show(ui, pointed.region) {
        commands.push(Command::ClearRegion);
    }
    ui.separator();
    metamerism_panel::show(ui, &f.source, &f.job.request.xyz, pointed.pins, pointed.region);
    ui.separator();
    let chosen = Chosen { hovered: pointed.last_hovered, pins: pointed.pins, region: pointed.region };
    let pointed_at = chosen.hovered.is_some() || !chosen.pins.is_empty() || chosen.region.is_some();
    let available = pointed_at && f.source.spectra_origin().is_some();
    commands.extend(spectrum_export::show(ui, &chosen, available).map(|action| match action {
        SpectraAction::Copy => Command::CopySpectra,
        SpectraAction::Save => Command::ExportSpectraDialog,
    }));
    commands
}
