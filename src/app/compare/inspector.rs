//! The pixel inspector while comparing: for the pixel under the cursor, A's and B's values one
//! above the other (XYZ, xy, every display stage), the error there, and both spectra in one
//! plot. Both traces come from the worker's cached XYZ, as in [`crate::app::inspector`].

use egui::Color32;
use egui_plot::{Legend, Line, Plot, PlotPoints};

use crate::app::inspector::{spectrum, triple, PixelReport, Spectrum};
use crate::app::spectrum_reader::SpectrumReader;
use crate::app::worker::compare_job::ReferenceFrame;
use crate::app::worker::Frame;
use crate::core::compare::error_stats::short_figure;

/// Colours of A's and B's spectra.
const A_COLOUR: Color32 = Color32::LIGHT_GREEN;
const B_COLOUR: Color32 = Color32::from_rgb(230, 159, 0);

/// Draws both pixels at `at` (or a hint when nothing is hovered).
pub fn show(ui: &mut egui::Ui, a: &Frame, b: &ReferenceFrame, at: Option<(usize, usize)>, reader: &SpectrumReader) {
    let reports = at.and_then(|at| {
        Some((PixelReport::new(&a.xyz.xyz, at, &a.settings)?, PixelReport::new(&b.xyz.xyz, at, &b.settings)?))
    });
    let Some((ra, rb)) = reports else {
        ui.weak("Hover the image to inspect a pixel of A and of B.");
        return;
    };
    egui::Grid::new("compared pixel values").num_columns(3).striped(true).show(ui, |ui| {
        ui.label("pixel");
        ui.label("");
        ui.monospace(format!("x {}  y {}", ra.at.0, ra.at.1));
        ui.end_row();
        let mut rows = |name: &str, value: &dyn Fn(&PixelReport) -> String| {
            for (tag, report) in [("A", &ra), ("B", &rb)] {
                ui.label(if tag == "A" { name } else { "" });
                ui.label(tag);
                ui.monospace(value(report));
                ui.end_row();
            }
        };
        rows("XYZ", &|r| triple(r.xyz));
        rows("xy", &|r| r.xy.map_or("—".to_string(), |xy| format!("{:.4}  {:.4}", xy[0], xy[1])));
        rows("tone-mapped XYZ", &|r| triple(r.trace.tone_mapped));
        rows("RGB after gamut", &|r| triple(r.trace.rgb_mapped));
        rows("encoded", &|r| triple(r.trace.encoded));
        if let Ok(d) = &b.difference {
            let width = d.map.width();
            let value = d.map.values().get(ra.at.1 * width + ra.at.0).copied().unwrap_or(f32::NAN);
            ui.label("error");
            ui.label("");
            let text = if value.is_finite() { short_figure(f64::from(value)) } else { "not compared".into() };
            ui.monospace(format!("{text} ({})", d.metric.id()));
            ui.end_row();
        }
    });
    let lines: Vec<_> =
        [("A", A_COLOUR, spectrum(&a.source, ra.at, reader)), ("B", B_COLOUR, spectrum(&b.source, ra.at, reader))]
            .into_iter()
            .filter_map(|(name, colour, s)| match s {
                Spectrum::Bands { points, .. } => Some((name, colour, points)),
                Spectrum::Delta { lambda, energy } => Some((name, colour, vec![[lambda, 0.0], [lambda, energy]])),
                Spectrum::Reading | Spectrum::Unreadable(_) | Spectrum::None => None,
            })
            .collect();
    if lines.is_empty() {
        ui.weak("no spectra: both images are already colour");
        return;
    }
    ui.label(format!("spectra of A and B at x {} y {}", ra.at.0, ra.at.1));
    Plot::new("compared spectra").height(120.0).x_axis_label("nm").legend(Legend::default()).allow_scroll(false).show(
        ui,
        |plot| {
            for (name, colour, points) in lines {
                plot.line(Line::new(name, PlotPoints::from(points)).color(colour).width(1.5));
            }
        },
    );
}
