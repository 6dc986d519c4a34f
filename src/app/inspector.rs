//! The pixel inspector: for the pixel under the cursor its coordinates, its spectrum (the bands,
//! or the seed scene's single delta), XYZ, xy, tone-mapped XYZ, and RGB before and after gamut
//! handling, all from the worker's cached XYZ through `core::display::trace_pixel`. The spectrum
//! of an image left in its file comes from the [`SpectrumReader`]'s thread: a frame shows
//! [`READING_SPECTRUM`] until it arrives and never waits for the file.

use std::sync::Arc;

use egui::Color32;
use egui_plot::{Line, Plot, PlotPoints, Points};

use super::spectrum_reader::{Fetched, SpectrumReader};
use crate::core::render::display::{trace_pixel, DisplaySettings, PixelTrace};
use crate::core::source::Source;
use crate::core::spectral::image::XyzImage;

/// Everything shown about one pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct PixelReport {
    /// Column, row.
    pub at: (usize, usize),
    /// CIE XYZ from the cache.
    pub xyz: [f64; 3],
    /// Its chromaticity, when defined.
    pub xy: Option<[f64; 2]>,
    /// Every display stage.
    pub trace: PixelTrace,
}

impl PixelReport {
    /// Traces pixel `at` of `xyz` with `settings`; `None` outside the image.
    pub fn new(xyz: &XyzImage, at: (usize, usize), settings: &DisplaySettings) -> Option<Self> {
        let p = xyz.pixel(at.0, at.1)?.map(f64::from);
        let trace = trace_pixel(p, settings, &settings.primaries.space());
        Some(Self { at, xyz: p, xy: crate::core::colour::tonemap::chromaticity(p), trace })
    }
}

/// The spectrum of pixel `at`: a polyline over band centres, or one spike for the seed's delta.
pub enum Spectrum {
    /// (band centre in nm, value as stored) per band.
    Bands {
        /// The points.
        points: Vec<[f64; 2]>,
        /// What the values are.
        unit: &'static str,
    },
    /// The seed scene's single line.
    Delta {
        /// Its wavelength, nm.
        lambda: f64,
        /// Its energy.
        energy: f64,
    },
    /// A spectrum being read from the file.
    Reading,
    /// The file could not be read there: why.
    Unreadable(String),
    /// A colour image: no spectrum.
    None,
}

/// What the inspector says while a spectrum is read from the file.
pub const READING_SPECTRUM: &str = "reading spectrum from the file…";

/// The spectrum of pixel (`col`, `row`) of `source`; for an image left in its file, as far as
/// `reader` has read it (asking for it otherwise).
pub fn spectrum(source: &Arc<Source>, (col, row): (usize, usize), reader: &SpectrumReader) -> Spectrum {
    let read;
    let (bins, quantity, values) = match &**source {
        Source::Spectral(image) => (image.bins(), image.quantity(), image.pixel(col, row)),
        Source::Bispectral(image) => {
            (image.diagonal().bins(), image.diagonal().quantity(), image.diagonal().pixel(col, row))
        }
        Source::Streamed(cube) => {
            read = match reader.fetch(source, (col, row)) {
                Fetched::Read(values) => values,
                Fetched::Reading => return Spectrum::Reading,
                Fetched::Failed(message) => return Spectrum::Unreadable(message),
            };
            (cube.bins(), cube.quantity(), Some(&read[..]))
        }
        Source::Seed(scene) if col < scene.width() && row < scene.height() => {
            let d = scene.delta(col, row);
            return Spectrum::Delta { lambda: d.lambda, energy: d.energy };
        }
        Source::Seed(_) | Source::Colour(_) => return Spectrum::None,
    };
    let Some(values) = values else { return Spectrum::None };
    Spectrum::Bands {
        points: bins.as_slice().iter().zip(values).map(|(b, v)| [b.centre(), f64::from(*v)]).collect(),
        unit: quantity.unit(),
    }
}

/// Three values to five decimals.
pub fn triple(v: [f64; 3]) -> String {
    format!("{:.5}  {:.5}  {:.5}", v[0], v[1], v[2])
}

/// Draws the inspector for `report` (or a hint when nothing is hovered).
pub fn show(ui: &mut egui::Ui, source: &Arc<Source>, report: Option<&PixelReport>, reader: &SpectrumReader) {
    let Some(r) = report else {
        ui.weak("Hover the image to inspect a pixel.");
        return;
    };
    egui::Grid::new("pixel values").num_columns(2).striped(true).show(ui, |ui| {
        let mut row = |name: &str, value: String| {
            ui.label(name);
            ui.monospace(value);
            ui.end_row();
        };
        row("pixel", format!("x {}  y {}", r.at.0, r.at.1));
        row("XYZ", triple(r.xyz));
        row("xy", r.xy.map_or("—".to_string(), |xy| format!("{:.4}  {:.4}", xy[0], xy[1])));
        row("tone-mapped XYZ", triple(r.trace.tone_mapped));
        row("RGB before gamut", triple(r.trace.rgb_linear));
        row("RGB after gamut", triple(r.trace.rgb_mapped));
        row("encoded", triple(r.trace.encoded));
    });
    source.spectra_origin().into_iter().for_each(|origin| _ = ui.weak(origin));
    match spectrum(source, r.at, reader) {
        Spectrum::Bands { points, unit } => {
            ui.label(format!("spectrum ({} bands, {unit})", points.len()));
            Plot::new("pixel spectrum").height(110.0).x_axis_label("nm").allow_scroll(false).show(ui, |plot| {
                plot.line(Line::new("spectrum", PlotPoints::from(points.clone())).color(Color32::LIGHT_GREEN));
                plot.points(Points::new("bands", PlotPoints::from(points)).radius(2.0).color(Color32::LIGHT_GREEN));
            });
        }
        Spectrum::Delta { lambda, energy } => {
            ui.label(format!("spectrum: a single line at {lambda:.1} nm, energy {energy:.4}"));
            Plot::new("pixel spectrum")
                .height(110.0)
                .x_axis_label("nm")
                .include_x(380.0)
                .include_x(800.0)
                .include_y(0.0)
                .include_y(1.0)
                .allow_scroll(false)
                .show(ui, |plot| {
                    plot.line(
                        Line::new("delta", PlotPoints::from(vec![[lambda, 0.0], [lambda, energy]]))
                            .color(Color32::LIGHT_GREEN)
                            .width(2.0),
                    );
                });
        }
        Spectrum::Reading => {
            ui.weak(READING_SPECTRUM);
        }
        Spectrum::Unreadable(message) => {
            ui.colored_label(Color32::LIGHT_RED, format!("cannot read the spectrum: {message}"));
        }
        Spectrum::None => {
            ui.weak("no spectrum: this image is already colour");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::core::colour::tonemap::ToneK;

    #[test]
    fn report_traces_the_display_stages() {
        // XYZ (1, 1, 1), k = 1: tone-mapped (0.5, 0.5, 0.5); the seed matrix's rows sum to 1, so
        // RGB = 0.5 before and after clamping; xy = (1/3, 1/3).
        let img = XyzImage::new(2, 1, vec![[0.0; 3], [1.0; 3]]).unwrap();
        let settings = DisplaySettings::seed_page(ToneK::new(1.0).unwrap());
        let r = PixelReport::new(&img, (1, 0), &settings).unwrap();
        assert_eq!(r.trace.tone_mapped, [0.5; 3]);
        for c in r.trace.rgb_linear.iter().chain(&r.trace.rgb_mapped) {
            assert!((c - 0.5).abs() < 1e-12);
        }
        let xy = r.xy.unwrap();
        assert!((xy[0] - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(PixelReport::new(&img, (2, 0), &settings), None);
        assert_eq!(PixelReport::new(&img, (0, 0), &settings).unwrap().xy, None);
    }
}
