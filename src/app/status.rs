//! The status bar: the image's size and bands, where the time of the last change went (the
//! worker's stages from [`Frame::timings`], the upload and the UI frame measured here), the
//! out-of-gamut share and the non-finite pixels.

use std::time::{Duration, Instant};

use super::worker::Frame;
use crate::core::source::Source;

/// Measured times of the UI thread, for the status bar (the worker's are in [`Frame::timings`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Measured {
    /// Setting the image texture for the last frame (by the worker, or here for a new image).
    pub upload: Duration,
    /// From the settings change to the new texture being set.
    pub latency: Duration,
    /// CPU time of the last UI frame (layout only; painting follows).
    pub frame: Duration,
    /// Time from one frame's start to the next while frames follow each other: the paint
    /// cadence, the most a new texture waits to be on screen.
    pub interval: Option<Duration>,
    /// Start of the last frame.
    last_start: Option<Instant>,
}

impl Measured {
    /// Notes the start of a frame.
    pub fn frame_started(&mut self, now: Instant) {
        if let Some(gap) = self.last_start.map(|t| now - t).filter(|gap| *gap < CONTINUOUS_FRAMES) {
            self.interval = Some(gap);
        }
        self.last_start = Some(now);
    }
}

/// Frames closer than this count as one stream of repaints (an idle gap is not a frame interval).
const CONTINUOUS_FRAMES: Duration = Duration::from_millis(250);

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Draws the bar for the frame on screen; returns where it was drawn.
pub fn show(ui: &mut egui::Ui, frame: Option<&Frame>, measured: &Measured) -> egui::Rect {
    ui.horizontal_wrapped(|ui| {
        let Some(frame) = frame else {
            ui.label("no image yet");
            return;
        };
        ui.label(describe(&frame.source));
        ui.separator();
        timings(ui, frame, measured);
        ui.separator();
        ui.label(format!("out of gamut {:.1}%", 100.0 * frame.stats.out_of_gamut_share()));
        if frame.stats.nonfinite > 0 {
            ui.label(format!("· {} non-finite pixels (magenta)", frame.stats.nonfinite));
        }
        ui.separator();
        let interval = measured.interval.map_or("–".to_string(), |d| format!("{:.1} ms", ms(d)));
        ui.label(format!("frame {:.1} ms · interval {interval}", ms(measured.frame)))
            .on_hover_text("UI layout time of the last frame · time between frames while repainting");
    })
    .response
    .rect
}

/// "256×256, 31 bands".
fn describe(source: &Source) -> String {
    let (w, h) = source.size();
    let bands = match source {
        Source::Spectral(s) => format!("{} bands", s.bins().len()),
        Source::Bispectral(b) => format!("{} bands, bispectral", b.diagonal().bins().len()),
        Source::Seed(_) => "closed form (deltas)".to_string(),
        Source::Colour(_) => "colour".to_string(),
    };
    format!("{w}×{h}, {bands}")
}

/// Where the last change's time went.
fn timings(ui: &mut egui::Ui, frame: &Frame, measured: &Measured) {
    let integrate = frame.timings.integrate.map_or("cached".to_string(), |d| format!("{:.1} ms", ms(d)));
    ui.label(format!(
        "integrate {integrate} · tone+matrix+gamut {:.1} ms · pack {:.1} ms · upload {:.1} ms",
        ms(frame.timings.display),
        ms(frame.timings.pack),
        ms(measured.upload)
    ))
    .on_hover_text(
        "tone map, matrix and gamut run as one fused pass per pixel (core::texture), so they \
         are timed together; pack = into the texture's pixel format; upload = TextureHandle::set",
    );
    ui.separator();
    ui.label(format!("change → texture {:.1} ms", ms(measured.latency))).on_hover_text(
        "from the settings change to the new texture being set, measured (by the worker \
         thread for updates of the image on screen); it is on screen with the next frame painted",
    );
}
