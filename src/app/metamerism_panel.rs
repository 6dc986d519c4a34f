//! The metamerism section of the right panel: for the first two pins of a reflectance cube (or
//! the first pin and the region's mean spectrum), their ΔE2000 under each light and the CIE
//! special metamerism index from the image's illuminant (`core::compare::metamerism`). Two
//! spectra and a few lights are a few thousand multiplies: computed as the panel is drawn.

use thiserror::Error;

use super::pins::{pin_name, Pins};
use super::region::RegionReport;
use crate::core::compare::metamerism::{default_lights, pair_metamerism, PairUnderLight};
use crate::core::pipeline::XyzOptions;
use crate::core::source::Source;
use crate::core::spectral::illuminant::IlluminantError;
use crate::core::spectral::image::Quantity;

/// Heading of the section (for tests and screen readers).
pub const METAMERISM_HEADING: &str = "Metamerism";

/// Why the section shows no table.
#[derive(Debug, Error)]
pub enum NoTable {
    /// The image is no reflectance cube held in memory.
    #[error("for a reflectance cube held in memory: how two surfaces match under one light and part under another")]
    NotReflectance,
    /// Fewer than two spectra are chosen.
    #[error("pin two pixels (or one and a region) to compare them under several lights")]
    NoPair,
    /// A light has no spectrum (a CSV that cannot be read, or no luminance).
    #[error(transparent)]
    Light(#[from] IlluminantError),
}

/// The two spectra compared, with their names, or why there is no pair.
fn pair(source: &Source, pins: &Pins, region: Option<&RegionReport>) -> Result<([Vec<f64>; 2], [String; 2]), NoTable> {
    let cube = source.cube().filter(|c| c.quantity() == Quantity::Reflectance).ok_or(NoTable::NotReflectance)?;
    let spectrum = |at: (usize, usize)| cube.pixel(at.0, at.1).map(|s| s.iter().map(|v| f64::from(*v)).collect());
    let mut named: Vec<(Vec<f64>, String)> =
        pins.coloured().filter_map(|(at, _)| Some((spectrum(at)?, pin_name(at)))).take(2).collect();
    if let Some((_, mean, _)) = region.and_then(|r| r.spectrum.as_ref()) {
        named.push((mean.mean.clone(), "region".to_string()));
    }
    match <[(Vec<f64>, String); 2]>::try_from(named.into_iter().take(2).collect::<Vec<_>>()) {
        Ok([(a, na), (b, nb)]) => Ok(([a, b], [na, nb])),
        Err(_) => Err(NoTable::NoPair),
    }
}

/// The table's rows for `options`' illuminant as the reference, then the other default lights.
pub fn rows(
    source: &Source,
    options: &XyzOptions,
    pins: &Pins,
    region: Option<&RegionReport>,
) -> Result<(Vec<PairUnderLight>, [String; 2]), NoTable> {
    let ([a, b], names) = pair(source, pins, region)?;
    let cube = source.cube().ok_or(NoTable::NotReflectance)?;
    let mut lights = vec![options.illuminant.clone()];
    lights.extend(default_lights().into_iter().filter(|l| *l != options.illuminant));
    let rows = pair_metamerism(cube.bins(), [&a, &b], options.observer.cmf(), options.method, &lights)?;
    Ok((rows, names))
}

/// Draws the section.
pub fn show(ui: &mut egui::Ui, source: &Source, options: &XyzOptions, pins: &Pins, region: Option<&RegionReport>) {
    ui.heading(METAMERISM_HEADING);
    let (rows, [a, b]) = match rows(source, options, pins, region) {
        Ok(found) => found,
        Err(why) => {
            ui.weak(why.to_string());
            return;
        }
    };
    ui.label(format!("{a} against {b} ({}):", options.observer.label()));
    egui::Grid::new("metamerism").striped(true).show(ui, |ui| {
        ui.strong("light");
        ui.strong("ΔE2000");
        ui.strong(format!("index from {}", rows[0].illuminant));
        ui.end_row();
        for row in &rows {
            ui.label(row.illuminant.to_string());
            ui.monospace(format!("{:.3}", row.delta_e));
            ui.monospace(format!("{:.3}", row.index));
            ui.end_row();
        }
    });
    ui.weak("ΔE2000 in CIELAB of each light's white; index: CIE 015:2018 §9.2.2, corrected for the reference mismatch");
}
