#![allow(clippy::unwrap_used)]
//! Drawing through the display shader again and again holds no more memory: the viewer draws
//! it every frame while k is dragged (issue 20 §8). lavapipe (Mesa 22.3) compiles a new copy of
//! a fragment shader whose branches test uniform values on every draw and never frees it, which
//! grew the viewer by about 0.5 MB a frame until the shader took its modes as a flat input.
//! One test in its own process, so that no other test's memory moves the count.

use eframe::wgpu;
use spectone::app::gpu::display_pipeline::DisplayPipeline;
use spectone::app::gpu::offscreen;
use spectone::app::gpu::uniforms::{Look, Uniforms};
use spectone::core::colour::gamut::GamutStrategy;
use spectone::core::colour::tonemap::ToneK;
use spectone::core::colour::transfer::Transfer;
use spectone::core::render::display::DisplaySettings;
use spectone::core::spectral::image::XyzImage;

/// Resident memory of this process, bytes (Linux's `/proc/self/status`).
fn resident_bytes() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("Linux's /proc/self/status");
    let line = status.lines().find(|l| l.starts_with("VmRSS:")).expect("a VmRSS line");
    let kib: u64 = line.split_whitespace().nth(1).and_then(|v| v.parse().ok()).expect("VmRSS in kB");
    kib * 1024
}

#[test]
fn drawing_the_same_image_again_holds_no_more_memory() {
    let state = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        eframe::egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let (device, queue) = (&state.device, &state.queue);
    let format = wgpu::TextureFormat::Rgba8Unorm;
    let pipeline = DisplayPipeline::new(device, format);
    let xyz = XyzImage::new(32, 32, (0..1024).map(|i| [i as f32 / 512.0, i as f32 / 1024.0, 0.3]).collect()).unwrap();
    let look = Look { invalid: [255, 0, 255], zebra: Some([0, 0, 0, 128]), linear_output: false };
    let mut settings = DisplaySettings::seed_page(ToneK::new(0.5).unwrap());
    (settings.gamut, settings.transfer) = (GamutStrategy::Oklch, Transfer::Srgb);
    let uniforms = Uniforms::new(&settings, &look).unwrap();
    let draw = || offscreen::render(device, queue, &pipeline, format, &uniforms, &xyz).unwrap();
    let first = draw();
    for _ in 0..10 {
        draw(); // the driver's caches and the allocator settle
    }
    let before = resident_bytes();
    const DRAWS: u64 = 60;
    for _ in 0..DRAWS {
        assert_eq!(draw(), first, "the same image and settings draw the same codes");
    }
    let grown = resident_bytes().saturating_sub(before);
    // A leak of the size lavapipe's was (≈ 0.5 MB a draw) would be ≈ 30 MB here.
    assert!(grown < 8 << 20, "{DRAWS} draws grew the process by {:.1} MB", grown as f64 / 1e6);
}
