//! Exporting spectra from the viewer: the pixel last hovered, the pins and the region (mean and
//! σ) as one CSV in the layout of `spectone spectrum` (`core::spectrum_csv`: band, edges and
//! centre in nm, then one column per spectrum), copied to the clipboard or saved to a file
//! through the export thread (atomic, asking before replacing a file).
//!
//! Building the CSV reads a handful of pixels and the region figures the frame views already
//! computed, so it runs on the UI thread; writing the file does not. The pixels of an image left
//! in its file are the ones the panels show, already read by the [`SpectrumReader`]: the CSV
//! never reads the file.

use std::sync::Arc;

use super::pins::{pin_name, Pins};
use super::region::RegionReport;
use super::spectrum_reader::{Fetched, SpectrumReader};
use crate::core::formats::spectrum_csv::{spectra_csv, SpectrumColumn, SpectrumCsvError};
use crate::core::source::Source;
use crate::core::spectral::bins::Bins;
use crate::core::spectral::image::Quantity;

/// Heading of the export section.
pub const SPECTRA_HEADING: &str = "Export spectra";
/// The button that copies the CSV to the clipboard.
pub const COPY_SPECTRA: &str = "Copy spectra as CSV";
/// The button that saves the CSV to a file.
pub const SAVE_SPECTRA: &str = "Save spectra CSV…";

/// The spectra the user pointed at.
#[derive(Debug, Clone, Copy)]
pub struct Chosen<'a> {
    /// The pixel last hovered over the image.
    pub hovered: Option<(usize, usize)>,
    /// The pinned pixels.
    pub pins: &'a Pins,
    /// The region's figures, once computed.
    pub region: Option<&'a RegionReport>,
}

/// The bins and quantity of `source`'s bands, in memory or in its file; `None` without bands.
fn bands_of(source: &Source) -> Option<(&Bins, Quantity)> {
    match source {
        Source::Streamed(cube) => Some((cube.bins(), cube.quantity())),
        source => source.cube().map(|c| (c.bins(), c.quantity())),
    }
}

/// The CSV of the chosen spectra of `source` (named `image` in its first comment); `Ok(None)`
/// when the image has no bands or nothing is chosen. A pixel of a streamed image that `reader`
/// has not read yet is left out.
pub fn spectra_of(
    source: &Arc<Source>,
    image: &str,
    chosen: &Chosen<'_>,
    reader: &SpectrumReader,
) -> Result<Option<String>, SpectrumCsvError> {
    let Some((bins, quantity)) = bands_of(source) else { return Ok(None) };
    let widen = |v: &[f32]| v.iter().map(|x| f64::from(*x)).collect::<Vec<f64>>();
    let pixel = |at: (usize, usize)| match (&**source, source.cube()) {
        (Source::Streamed(_), _) => match reader.fetch(source, at) {
            Fetched::Read(values) => Some(widen(&values)),
            Fetched::Reading | Fetched::Failed(_) => None,
        },
        (_, cube) => cube?.pixel(at.0, at.1).map(widen),
    };
    let mut columns = Vec::new();
    if let Some((at, values)) = chosen.hovered.and_then(|at| pixel(at).map(|v| (at, v))) {
        columns.push(SpectrumColumn::new(format!("hovered {}", pin_name(at)), values)?);
    }
    for (at, _) in chosen.pins.coloured() {
        if let Some(values) = pixel(at) {
            columns.push(SpectrumColumn::new(format!("pin {}", pin_name(at)), values)?);
        }
    }
    if let Some((r, (_, s, _))) = chosen.region.and_then(|r| r.spectrum.as_ref().map(|s| (r, s))) {
        let (a, b) = (r.rect.start, r.rect.end);
        let name = format!("region x {}-{} y {}-{}", a.0, b.0, a.1, b.1);
        columns.push(SpectrumColumn::new(format!("{name} mean"), s.mean.clone())?);
        columns.push(SpectrumColumn::new(format!("{name} sigma"), s.sigma.clone())?);
    }
    if columns.is_empty() {
        return Ok(None);
    }
    let comments = [format!("spectone spectra of {image}"), format!("unit: {}", quantity.unit())];
    spectra_csv(bins, &comments, &columns).map(Some)
}

/// What the section's buttons asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpectraAction {
    /// Copy the CSV to the clipboard.
    Copy,
    /// Ask where to save it.
    Save,
}

/// Draws the section: what would be exported and the two buttons; `available` when there is
/// something to export.
pub fn show(ui: &mut egui::Ui, chosen: &Chosen<'_>, available: bool) -> Option<SpectraAction> {
    ui.heading(SPECTRA_HEADING);
    let what = match chosen.hovered {
        Some(at) => format!("last hovered pixel ({}), {} pins", pin_name(at), chosen.pins.coloured().count()),
        None => format!("{} pins", chosen.pins.coloured().count()),
    };
    let region = if chosen.region.is_some() { ", the region's mean and σ" } else { "" };
    ui.weak(format!("{what}{region}"));
    let mut command = None;
    ui.horizontal(|ui| {
        if ui.add_enabled(available, egui::Button::new(COPY_SPECTRA)).clicked() {
            command = Some(SpectraAction::Copy);
        }
        if ui.add_enabled(available, egui::Button::new(SAVE_SPECTRA)).clicked() {
            command = Some(SpectraAction::Save);
        }
    });
    command
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectral::bins::Bins;
    use crate::core::spectral::image::SpectralImage;

    #[test]
    fn hovered_and_pinned_pixels_become_columns() {
        // 2×1 cube, bands 495–505 and 505–515 nm: pixel 0 = (1, 2), pixel 1 = (0.5, 0.25).
        let bins = Bins::from_edges(&[495.0, 505.0, 515.0]).unwrap();
        let cube = SpectralImage::new(2, 1, bins, Quantity::Radiance, vec![1.0, 2.0, 0.5, 0.25]).unwrap();
        let source = Arc::new(Source::Spectral(cube));
        let reader = SpectrumReader::spawn(|| {}).unwrap();
        let mut pins = Pins::default();
        pins.toggle((1, 0));
        let chosen = Chosen { hovered: Some((0, 0)), pins: &pins, region: None };
        let csv = spectra_of(&source, "a.npy", &chosen, &reader).unwrap().unwrap();
        let rows: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
        assert_eq!(
            rows,
            ["band,lo_nm,centre_nm,hi_nm,hovered x 0 y 0,pin x 1 y 0", "0,495,500,505,1,0.5", "1,505,510,515,2,0.25"]
        );
        let nothing = Chosen { hovered: None, pins: &Pins::default(), region: None };
        assert_eq!(spectra_of(&source, "a.npy", &nothing, &reader), Ok(None));
        let seed = Arc::new(Source::Seed(crate::core::spectral::scene::SeedScene::new(4, 4).unwrap()));
        assert_eq!(spectra_of(&seed, "seed", &chosen, &reader), Ok(None), "the seed scene has no bands");
        assert_eq!(reader.reads(), 0, "a cube in memory is not the reader's");
    }
}
