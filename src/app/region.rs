//! The region: a rectangle shift-dragged over the image. Its mean spectrum with a ±1 σ band
//! (`core::region`), its mean XYZ and xy, and its pixel count, computed off the UI thread by
//! [`Derived`](super::derived::Derived) and shown in the right panel.

use egui::Color32;
use egui_plot::{Line, LineStyle, Plot, PlotPoints};

use super::viewer::PixelRect;
use crate::core::colour::tonemap::chromaticity;
use crate::core::source::Source;
use crate::core::spectral::image::XyzImage;
use crate::core::spectral::region::{region_spectrum, Region, RegionSpectrum};

/// Heading of the region section (for tests and screen readers).
pub const REGION_HEADING: &str = "Region";

/// Bands listed one by one under the plot (more are only plotted).
const LISTED_BANDS: usize = 16;

/// What is shown about a region.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionReport {
    /// The rectangle.
    pub rect: PixelRect,
    /// Pixels in it.
    pub pixels: usize,
    /// Mean XYZ over its pixels with finite XYZ.
    pub mean_xyz: [f64; 3],
    /// Chromaticity of the mean XYZ.
    pub xy: Option<[f64; 2]>,
    /// Band centres (nm), mean and σ per band, and the unit, for a spectral cube.
    pub spectrum: Option<(Vec<f64>, RegionSpectrum, &'static str)>,
}

impl RegionReport {
    /// Computes the report of `rect` over `source` and its `xyz` (whole-region work: run it off
    /// the UI thread). `None` when the rectangle is not inside the image.
    pub fn compute(source: &Source, xyz: &XyzImage, rect: PixelRect) -> Option<Self> {
        let region = Region::new(rect.start, rect.end, (xyz.width(), xyz.height())).ok()?;
        let (mut sum, mut n) = ([0.0; 3], 0usize);
        for row in rect.start.1..=rect.end.1 {
            for col in rect.start.0..=rect.end.0 {
                let p = xyz.pixel(col, row)?.map(f64::from);
                if p.iter().all(|v| v.is_finite()) {
                    (0..3).for_each(|c| sum[c] += p[c]);
                    n += 1;
                }
            }
        }
        let mean_xyz = sum.map(|s| s / n as f64);
        let spectrum = source.cube().map(|c| {
            (c.bins().as_slice().iter().map(|b| b.centre()).collect(), region_spectrum(c, &region), c.quantity().unit())
        });
        Some(Self { rect, pixels: region.pixels(), mean_xyz, xy: chromaticity(mean_xyz), spectrum })
    }
}

/// Draws the section; returns true when "clear region" was clicked.
pub fn show(ui: &mut egui::Ui, report: Option<&RegionReport>) -> bool {
    ui.heading(REGION_HEADING);
    let Some(r) = report else {
        ui.weak("Shift-drag over the image to select a region.");
        return false;
    };
    let (s, e) = (r.rect.start, r.rect.end);
    ui.label(format!("x {}–{}, y {}–{}: {} pixels", s.0, e.0, s.1, e.1, r.pixels));
    let [x, y, z] = r.mean_xyz;
    ui.label(format!("mean XYZ {x:.5}  {y:.5}  {z:.5}"));
    ui.label(r.xy.map_or("mean xy —".to_string(), |xy| format!("mean xy {:.4}  {:.4}", xy[0], xy[1])));
    match &r.spectrum {
        Some((centres, spectrum, unit)) => spectrum_plot(ui, centres, spectrum, unit),
        None => {
            ui.weak("no spectrum to average: this image has no bands");
        }
    }
    ui.small_button("clear region").clicked()
}

/// The mean spectrum with dashed lines at ±1 σ, and the figures of up to [`LISTED_BANDS`] bands.
fn spectrum_plot(ui: &mut egui::Ui, centres: &[f64], s: &RegionSpectrum, unit: &str) {
    ui.label(format!("mean spectrum ± 1σ ({unit}, {} pixels, {} non-finite left out)", s.pixels, s.nonfinite));
    let line =
        |f: &dyn Fn(usize) -> f64| -> Vec<[f64; 2]> { centres.iter().enumerate().map(|(i, c)| [*c, f(i)]).collect() };
    let mean = line(&|i| s.mean[i]);
    let above = line(&|i| s.mean[i] + s.sigma[i]);
    let below = line(&|i| s.mean[i] - s.sigma[i]);
    Plot::new("region spectrum").height(120.0).x_axis_label("nm").allow_scroll(false).show(ui, |plot| {
        let band = Color32::from_rgb(120, 160, 220);
        plot.line(Line::new("+1σ", PlotPoints::from(above)).color(band).style(LineStyle::dashed_dense()));
        plot.line(Line::new("−1σ", PlotPoints::from(below)).color(band).style(LineStyle::dashed_dense()));
        plot.line(Line::new("mean", PlotPoints::from(mean)).color(Color32::WHITE).width(1.5));
    });
    if centres.len() <= LISTED_BANDS {
        for (i, c) in centres.iter().enumerate() {
            ui.monospace(format!("{c:.1} nm: {:.4} ± {:.4}", s.mean[i], s.sigma[i]));
        }
    }
}
