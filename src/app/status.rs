//! The status bar: the image's size and bands, where the time of the last change went (the
//! worker's stages from [`Frame::timings`], the upload and the UI frame measured here), the
//! out-of-gamut share and the non-finite pixels.
//!
//! The latency of a change is shown as its parts: compute (the worker's stages), upload (setting
//! the texture), and the wait for the frame that paints it, measured from the texture being set
//! to the end of that frame's layout (egui paints right after).

use std::time::{Duration, Instant};

use super::worker::Frame;
use crate::core::source::Source;

/// Who ran the display stages of the image on screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DisplayPath {
    /// The window's shader, from the XYZ pyramid; the newest settings change was on screen after
    /// `frames` painted frames (`None`: not yet painted).
    Gpu {
        /// Painted frames from the change to the first frame that drew it.
        frames: Option<u64>,
    },
    /// The worker, per pixel on the CPU, for this reason.
    Cpu(&'static str),
}

/// Measured times of the UI thread, for the status bar (the worker's are in [`Frame::timings`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Measured {
    /// Setting the image texture for the last frame (by the worker, or here for a new image).
    pub upload: Duration,
    /// From the settings change to the new texture being set.
    pub latency: Duration,
    /// The worker's stages for the last frame (open + XYZ when they ran, display, pack).
    pub compute: Duration,
    /// From the texture being set to the end of the layout of the frame that paints it.
    pub wait: Option<Duration>,
    /// When the newest texture was set, until a frame has painted it.
    texture_set: Option<Instant>,
    /// End of the last frame's layout.
    last_end: Option<Instant>,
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

impl Measured {
    /// Notes a new texture, set at `at` by the worker or the UI, and the worker's compute time.
    pub fn texture_set(&mut self, at: Instant, compute: Duration) {
        self.texture_set = Some(at);
        self.compute = compute;
    }

    /// Notes the end of a frame's layout (`now`): a texture set before the previous frame ended
    /// was painted by that one, a later one is painted by this one.
    pub fn frame_ended(&mut self, now: Instant) {
        if let Some(set) = self.texture_set.take() {
            let painted_by = self.last_end.filter(|end| set <= *end).unwrap_or(now);
            self.wait = Some(painted_by.saturating_duration_since(set));
        }
        self.last_end = Some(now);
        self.frame = self.last_start.map_or(Duration::ZERO, |start| now - start);
    }
}

/// Frames closer than this count as one stream of repaints (an idle gap is not a frame interval).
const CONTINUOUS_FRAMES: Duration = Duration::from_millis(250);

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Draws the bar for the frame on screen, after what a running watch says; returns where it was
/// drawn.
pub fn show(
    ui: &mut egui::Ui,
    frame: Option<&Frame>,
    measured: &Measured,
    path: DisplayPath,
    watch: Option<&str>,
) -> egui::Rect {
    ui.horizontal_wrapped(|ui| {
        if let Some(watch) = watch {
            ui.label(watch);
            ui.separator();
        }
        let Some(frame) = frame else {
            ui.label("no image yet");
            return;
        };
        ui.label(describe(&frame.source));
        ui.separator();
        match path {
            DisplayPath::Gpu { frames } => gpu_timings(ui, frame, frames),
            DisplayPath::Cpu(why) => timings(ui, frame, measured, why),
        }
        ui.separator();
        match path {
            // The shader counts nothing: the share outside the primaries' triangle, from the
            // chromaticity histogram (whole image, once per primaries) instead.
            DisplayPath::Gpu { .. } => {
                ui.label(format!("outside the triangle {:.1}%", 100.0 * frame.chroma.outside_share()))
            }
            DisplayPath::Cpu(_) => ui.label(format!("out of gamut {:.1}%", 100.0 * frame.stats.out_of_gamut_share())),
        };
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
        Source::Colour(c) if !c.missing.is_empty() => {
            format!("colour, no {} channel (read as 0)", c.missing.join(", "))
        }
        Source::Colour(_) => "colour".to_string(),
        Source::Streamed(s) => format!("{} bands, streamed from the file", s.bins().len()),
    };
    format!("{w}×{h}, {bands}")
}

/// On the GPU path: what ran once for the XYZ, and how soon a settings change was painted.
fn gpu_timings(ui: &mut egui::Ui, frame: &Frame, frames: Option<u64>) {
    let integrate = frame.timings.integrate.map_or("cached".to_string(), |d| format!("{:.1} ms", ms(d)));
    ui.label(format!("integrate {integrate} · XYZ pyramid {:.1} ms", ms(frame.timings.pack))).on_hover_text(
        "once per XYZ: integrate = open and XYZ; XYZ pyramid = its halvings in tiles, which the \
         display shader reads (0 when it was cached)",
    );
    ui.separator();
    let painted = match frames {
        Some(1) => "1 frame".to_string(),
        Some(n) => format!("{n} frames"),
        None => "waiting".to_string(),
    };
    ui.label(format!("change → painted: {painted}, GPU")).on_hover_text(
        "the display stages run in a fragment shader: a k, gamut, primaries, transfer or exposure \
         change writes one uniform buffer and is drawn by the next painted frame, with no \
         per-pixel CPU pass and no texture upload",
    );
}

/// Where the last change's time went, on the CPU path (and why it was not the GPU's).
fn timings(ui: &mut egui::Ui, frame: &Frame, measured: &Measured, why: &str) {
    let integrate = frame.timings.integrate.map_or("cached".to_string(), |d| format!("{:.1} ms", ms(d)));
    ui.label(format!(
        "integrate {integrate} · tone+matrix+gamut {:.1} ms · pack {:.1} ms · upload {:.1} ms",
        ms(frame.timings.display),
        ms(frame.timings.pack),
        ms(measured.upload)
    ))
    .on_hover_text(
        "tone map, matrix and gamut run as one pass per pixel over the slider cache \
         (core::slider; integrate includes building that cache for a new image or primaries), \
         so they are timed together; pack = into the texture's pixel format; upload = \
         TextureHandle::set",
    );
    if let Some(skipped) = frame.slider_skipped {
        ui.label(format!("· {skipped}")).on_hover_text(
            "the slider's per-pixel cache would need more memory than its limit for an image this \
             large, so every frame runs the exact path from the XYZ (core::texture)",
        );
    }
    ui.separator();
    let wait = measured.wait.map_or("–".to_string(), |d| format!("{:.1} ms", ms(d)));
    ui.label(format!(
        "change → texture {:.1} ms (compute {:.1} ms · upload {:.1} ms) · wait for frame {wait} · CPU ({why})",
        ms(measured.latency),
        ms(measured.compute),
        ms(measured.upload),
    ))
    .on_hover_text(
        "from the settings change to the new texture being set (by the worker thread for updates \
         of the image on screen): the worker's compute, the texture upload, and queueing; then \
         the wait until the frame that paints it has been laid out",
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wait_runs_to_the_end_of_the_frame_that_paints_the_texture() {
        let t0 = Instant::now();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        let mut m = Measured::default();
        m.frame_started(at(0));
        m.frame_ended(at(4)); // frame A laid out 0–4 ms
                              // Set by the worker at 10 ms, between frames: painted by frame B, which ends at 20 ms.
        m.texture_set(at(10), Duration::from_millis(3));
        m.frame_started(at(16));
        m.frame_ended(at(20));
        assert_eq!(m.wait, Some(Duration::from_millis(10)));
        assert_eq!(m.frame, Duration::from_millis(4));
        // Set at 22 ms while frame C (21–30 ms) is laid out, noticed only in frame D (33–40 ms):
        // frame C ended after it and painted it, so the wait is 8 ms, not 18.
        m.frame_started(at(21));
        m.frame_ended(at(30));
        m.texture_set(at(22), Duration::from_millis(3));
        m.frame_started(at(33));
        m.frame_ended(at(40));
        assert_eq!(m.wait, Some(Duration::from_millis(8)));
        assert_eq!(m.compute, Duration::from_millis(3));
    }
}
