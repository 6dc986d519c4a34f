#![allow(clippy::unwrap_used)]
//! The viewer on eframe's wgpu renderer (lavapipe here): the image view draws the display stages
//! with the shader from the XYZ pyramid, a k change runs no CPU display pass and uploads no
//! texture, the status bar says so, and the window at 1:1 is `display::render` within 1 code; a
//! k the shader does not take goes back to the CPU path and says why.

mod common;

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use spectone::app::controls::K_FIELD;
use spectone::app::image_texture::NONFINITE_MARKER;
use spectone::app::{Command, DisplayPath, SpectoneApp};
use spectone::core::render::display::render;

/// A harness whose app was made as `app::run` makes it (on wgpu), settled on the seed scene.
fn gpu_harness() -> Harness<'static, SpectoneApp> {
    let mut harness = Harness::builder()
        .with_size(common::viewer::SIZE)
        .with_pixels_per_point(1.0)
        .with_accessibility_check(false)
        .with_max_steps(64)
        .wgpu()
        .build_eframe(|cc| SpectoneApp::new(cc, None).unwrap());
    common::viewer::settle(&mut harness);
    harness.render().unwrap(); // kittest prepares and paints the callbacks only when it renders
    harness
}

/// Types `k` into the k field, as a user does.
fn set_k(harness: &mut Harness<'_, SpectoneApp>, k: &str) {
    harness.get_by_label(K_FIELD).focus();
    harness.run();
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    harness.get_by_label(K_FIELD).type_text(k);
    harness.key_press(egui::Key::Tab);
    common::viewer::settle(harness);
}

#[test]
fn a_k_change_on_the_gpu_path_runs_no_cpu_pass_and_uploads_nothing() {
    let mut harness = gpu_harness();
    assert_eq!(harness.state().display_path(), DisplayPath::Gpu { frames: Some(1) });
    assert!(harness.state().texture_pixels().is_none(), "the GPU path makes no CPU texture");
    let before = harness.state().frame().unwrap().pipeline_stats;
    let uploads = harness.state().texture_uploads();
    assert!(uploads > 0, "the first frame uploads the XYZ tiles");
    assert_eq!(before.renders, 0, "not even the first frame ran the display stages on the CPU");

    set_k(&mut harness, "3.5");
    harness.render().unwrap();
    let frame = harness.state().frame().unwrap();
    assert_eq!(frame.settings.k.get(), 3.5);
    assert_eq!(frame.pipeline_stats.renders - before.renders, 0, "no CPU display pass");
    assert_eq!(harness.state().texture_uploads() - uploads, 0, "no texture upload");
    assert_eq!(frame.pipeline_stats.integrations, before.integrations);
    assert_eq!(harness.state().display_path(), DisplayPath::Gpu { frames: Some(1) });
    assert!(harness.query_by_label_contains("change → painted: 1 frame, GPU").is_some());
    // The shader counts nothing: the side panel's share out of gamut comes from the density's
    // pass (the seed scene is its own only level), and is the reference's.
    let share = render(&frame.xyz.xyz, &frame.settings).1.out_of_gamut_share();
    assert!(share > 0.5, "the seed scene is mostly out of gamut at k 3.5: {share}");
    let label = format!("{:.1}% of pixels out of gamut before {}", 100.0 * share, frame.settings.gamut.id());
    assert!(harness.query_by_label(&label).is_some(), "{label}");
}

#[test]
fn the_window_at_1_to_1_is_the_reference_render_within_one_code() {
    let mut harness = gpu_harness();
    set_k(&mut harness, "2");
    harness.state_mut().run_command(Command::ActualSize);
    harness.run();
    let (settings, xyz) = {
        let frame = harness.state().frame().unwrap();
        (frame.settings, std::sync::Arc::clone(&frame.xyz))
    };
    let want = render(&xyz.xyz, &settings).0.to_rgba8(NONFINITE_MARKER);
    let rect = harness.state().image_rect().unwrap();
    let view = harness.state().view_rect().unwrap().intersect(rect);
    let shot = harness.render().unwrap();
    let (w, h) = (xyz.xyz.width(), xyz.xyz.height());
    assert_eq!((rect.width().round() as usize, rect.height().round() as usize), (w, h), "1:1");
    let mut worst = 0;
    let (x0, y0) = (rect.min.x.round() as i64, rect.min.y.round() as i64);
    for sy in view.min.y.ceil() as i64..view.max.y.floor() as i64 {
        for sx in view.min.x.ceil() as i64..view.max.x.floor() as i64 {
            let (ix, iy) = ((sx - x0) as usize, (sy - y0) as usize);
            let got = shot.get_pixel(sx as u32, sy as u32).0;
            let i = 4 * (iy * w + ix);
            for c in 0..3 {
                worst = worst.max(got[c].abs_diff(want[i + c]));
            }
        }
    }
    assert!(worst <= 1, "the window differs from display::render by {worst} codes");
}

#[test]
fn a_k_beyond_the_shaders_range_takes_the_cpu_path_and_says_why() {
    let mut harness = gpu_harness();
    set_k(&mut harness, "1e38");
    assert_eq!(harness.state().display_path(), DisplayPath::Cpu("k out of the shader's range"));
    assert!(harness.state().texture_pixels().is_some(), "the worker rendered the frame");
    assert!(harness.query_by_label_contains("CPU (k out of the shader's range)").is_some());
    set_k(&mut harness, "1");
    assert!(matches!(harness.state().display_path(), DisplayPath::Gpu { .. }));
}
