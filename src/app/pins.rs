//! Pinned pixels: a click on the image pins the pixel under it (a second click unpins it); the
//! pins are marked on the image and their spectra overlaid in the right panel, one colour each,
//! with a legend giving each one's coordinates.

use std::sync::Arc;

use egui::Color32;
use egui_plot::{Legend, Line, Plot, PlotPoints};

use super::inspector::{spectrum, Spectrum, READING_SPECTRUM};
use super::spectrum_reader::SpectrumReader;
use crate::core::source::Source;

/// How many pixels can be pinned; a new pin beyond this replaces the oldest.
pub const MAX_PINS: usize = 8;

/// Heading of the pins section (for tests and screen readers).
pub const PINS_HEADING: &str = "Pinned pixels";

/// Eight colours that stay apart on a dark background (Okabe & Ito 2008, "Color Universal
/// Design", with white for their black).
const PALETTE: [Color32; MAX_PINS] = [
    Color32::from_rgb(230, 159, 0),
    Color32::from_rgb(86, 180, 233),
    Color32::from_rgb(0, 158, 115),
    Color32::from_rgb(240, 228, 66),
    Color32::from_rgb(0, 114, 178),
    Color32::from_rgb(213, 94, 0),
    Color32::from_rgb(204, 121, 167),
    Color32::from_rgb(255, 255, 255),
];

/// The pinned pixels (column, row), oldest first.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pins {
    pixels: Vec<(usize, usize)>,
}

impl Pins {
    /// Pins `at`, or unpins it when pinned.
    pub fn toggle(&mut self, at: (usize, usize)) {
        if let Some(i) = self.pixels.iter().position(|p| *p == at) {
            self.pixels.remove(i);
            return;
        }
        if self.pixels.len() == MAX_PINS {
            self.pixels.remove(0);
        }
        self.pixels.push(at);
    }

    /// Removes every pin (a new image).
    pub fn clear(&mut self) {
        self.pixels.clear();
    }

    /// The pins with their colours.
    pub fn coloured(&self) -> impl Iterator<Item = ((usize, usize), Color32)> + '_ {
        self.pixels.iter().copied().zip(PALETTE)
    }

    /// Whether nothing is pinned.
    pub fn is_empty(&self) -> bool {
        self.pixels.is_empty()
    }
}

/// The legend name of a pin.
pub fn pin_name((col, row): (usize, usize)) -> String {
    format!("x {col} y {row}")
}

/// Draws the section: the overlaid spectra with a legend and one line per pin; returns true
/// when "clear" was clicked.
pub fn show(ui: &mut egui::Ui, source: &Arc<Source>, pins: &Pins, reader: &SpectrumReader) -> bool {
    ui.heading(PINS_HEADING);
    if pins.is_empty() {
        ui.weak("Click the image to pin pixels and compare their spectra.");
        return false;
    }
    let spectra: Vec<_> = pins.coloured().map(|(at, colour)| (at, colour, spectrum(source, at, reader))).collect();
    Plot::new("pinned spectra").height(140.0).x_axis_label("nm").legend(Legend::default()).allow_scroll(false).show(
        ui,
        |plot| {
            for (at, colour, s) in &spectra {
                let points = match s {
                    Spectrum::Bands { points, .. } => points.clone(),
                    Spectrum::Delta { lambda, energy } => vec![[*lambda, 0.0], [*lambda, *energy]],
                    Spectrum::Reading | Spectrum::Unreadable(_) | Spectrum::None => continue,
                };
                plot.line(Line::new(pin_name(*at), PlotPoints::from(points)).color(*colour).width(1.5));
            }
        },
    );
    for (at, colour, s) in &spectra {
        let what = match s {
            Spectrum::Bands { points, unit } => format!("{} bands, {unit}", points.len()),
            Spectrum::Delta { lambda, energy } => format!("a line at {lambda:.1} nm, energy {energy:.4}"),
            Spectrum::Reading => READING_SPECTRUM.to_string(),
            Spectrum::Unreadable(message) => format!("cannot read: {message}"),
            Spectrum::None => "no spectrum".to_string(),
        };
        ui.colored_label(*colour, format!("● {}: {what}", pin_name(*at)));
    }
    ui.small_button("clear pins").clicked()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_click_unpins_and_the_oldest_pin_gives_way() {
        let mut pins = Pins::default();
        pins.toggle((1, 2));
        pins.toggle((3, 4));
        pins.toggle((1, 2));
        assert_eq!(pins.coloured().map(|(p, _)| p).collect::<Vec<_>>(), [(3, 4)]);
        for i in 0..MAX_PINS {
            pins.toggle((10 + i, 0));
        }
        let kept: Vec<_> = pins.coloured().map(|(p, _)| p).collect();
        assert_eq!(kept.len(), MAX_PINS);
        assert_eq!(kept[0], (10, 0), "(3, 4) was the oldest and went");
        let colours: std::collections::HashSet<_> = pins.coloured().map(|(_, c)| c).collect();
        assert_eq!(colours.len(), MAX_PINS, "every pin has its own colour");
    }
}
