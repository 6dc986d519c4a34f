//! Driving the viewer under egui_kittest: a harness settled on its first image, waiting for the
//! worker, pointer gestures at image pixels, dropped files, and what the window shows.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

use std::path::{Path, PathBuf};
use std::sync::Arc;

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use spectone::app::SpectoneApp;

/// The window size of every harness.
pub const SIZE: [f32; 2] = [1280.0, 800.0];

/// A harness around the app `make` builds, settled on its first image.
pub fn harness_of(make: impl FnOnce(&egui::Context) -> SpectoneApp + 'static) -> Harness<'static, SpectoneApp> {
    let mut harness = Harness::builder()
        .with_size(SIZE)
        .with_accessibility_check(false)
        .with_max_steps(64)
        .wgpu()
        .build_eframe(move |cc| make(&cc.egui_ctx));
    settle(&mut harness);
    harness
}

/// Runs frames until the worker answered the newest request and the answer is on screen.
pub fn settle(harness: &mut Harness<'_, SpectoneApp>) {
    harness.run_steps(2);
    harness.state_mut().wait_for_worker();
    harness.run();
}

/// The pixels of image A's texture.
pub fn texture(harness: &Harness<'_, SpectoneApp>) -> egui::ColorImage {
    harness.state().texture_pixels().expect("a frame is shown").clone()
}

/// The RGB code values of pixel (`col`, `row`).
pub fn pixel(img: &egui::ColorImage, col: usize, row: usize) -> [u8; 3] {
    let c = img.pixels[row * img.size[0] + col];
    [c.r(), c.g(), c.b()]
}

/// The error message in the window, if any.
pub fn shown_error(harness: &Harness<'_, SpectoneApp>) -> Option<String> {
    harness.query_by_label_contains("Error: ").and_then(|n| n.value())
}

/// The status bar's watch text (empty when nothing is watched).
pub fn watch_status(harness: &Harness<'_, SpectoneApp>) -> String {
    harness.query_by_label_contains("watching ").and_then(|n| n.value()).unwrap_or_default()
}

/// Runs frames until `done`, for at most 20 s: for reports that arrive on their own thread (a
/// watch's) and so are not waited for by [`settle`].
pub fn step_until(
    harness: &mut Harness<'_, SpectoneApp>,
    what: &str,
    done: impl Fn(&Harness<'_, SpectoneApp>) -> bool,
) {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(20);
    while !done(harness) {
        assert!(std::time::Instant::now() < deadline, "gave up waiting for {what}; status: {}", watch_status(harness));
        std::thread::sleep(std::time::Duration::from_millis(50));
        harness.run_steps(1);
        harness.state_mut().wait_for_worker();
        harness.run_steps(1);
    }
}

/// The screen point at the centre of image pixel (`col`, `row`).
pub fn screen_point(harness: &Harness<'_, SpectoneApp>, (col, row): (usize, usize)) -> egui::Pos2 {
    let rect = harness.state().image_rect().expect("image drawn");
    let size = texture(harness).size;
    let scale = rect.width() / size[0] as f32;
    rect.min + egui::vec2(col as f32 + 0.5, row as f32 + 0.5) * scale
}

/// Moves the pointer to `pos` and lets the window react.
pub fn hover(harness: &mut Harness<'_, SpectoneApp>, pos: egui::Pos2) {
    harness.input_mut().events.push(egui::Event::PointerMoved(pos));
    harness.run();
}

/// Drags with the primary button from `from` to `to`.
pub fn drag(harness: &mut Harness<'_, SpectoneApp>, from: egui::Pos2, to: egui::Pos2) {
    drag_holding(harness, from, to, egui::Modifiers::NONE);
}

/// Drags with the primary button from `from` to `to` with `modifiers` held throughout (shift:
/// select a region rather than pan).
pub fn drag_holding(
    harness: &mut Harness<'_, SpectoneApp>,
    from: egui::Pos2,
    to: egui::Pos2,
    modifiers: egui::Modifiers,
) {
    let button =
        |pos, pressed| egui::Event::PointerButton { pos, button: egui::PointerButton::Primary, pressed, modifiers };
    harness.input_mut().events.push(egui::Event::ModifiersChanged(modifiers));
    harness.input_mut().events.push(egui::Event::PointerMoved(from));
    harness.step();
    harness.input_mut().events.push(button(from, true));
    harness.step();
    for t in [0.25, 0.5, 0.75, 1.0] {
        harness.input_mut().events.push(egui::Event::PointerMoved(from + (to - from) * t));
        harness.step();
    }
    harness.input_mut().events.push(button(to, false));
    harness.step();
    harness.input_mut().events.push(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    settle(harness);
}

/// A file dropped onto the window.
#[derive(Debug)]
struct Dropped(PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

/// Drops `path` onto the window with `modifiers` held, and waits for what it asked for.
pub fn drop_file(harness: &mut Harness<'_, SpectoneApp>, path: &Path, modifiers: egui::Modifiers) {
    harness.input_mut().events.push(egui::Event::ModifiersChanged(modifiers));
    harness.step();
    harness.input_mut().dropped_files.push(Arc::new(Dropped(path.to_path_buf())));
    harness.step();
    harness.input_mut().events.push(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    settle(harness);
}

/// The colour the rendered window shows at `pos` (in points; the harness renders at 1 px/pt).
pub fn rendered_at(rendered: &image::RgbaImage, pos: egui::Pos2) -> [u8; 3] {
    let p = rendered.get_pixel(pos.x as u32, pos.y as u32);
    [p[0], p[1], p[2]]
}

/// Presses and releases the primary button at `pos`, in separate frames as a hand does.
pub fn click_at(harness: &mut Harness<'_, SpectoneApp>, pos: egui::Pos2) {
    let button = |pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    harness.input_mut().events.push(egui::Event::PointerMoved(pos));
    harness.run();
    harness.input_mut().events.push(button(true));
    harness.step();
    harness.input_mut().events.push(button(false));
    harness.run();
}

/// eframe's storage in memory (eframe keeps its own behind the `persistence` feature's file).
#[derive(Default)]
pub struct MemoryStorage(std::collections::HashMap<String, String>);

impl eframe::Storage for MemoryStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_string(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}
