//! The viewer's slider round trip (`cargo bench --bench viewer`), on the seed scene at 512×512
//! and 3840×2160.
//!
//! A k change is submitted to the conversion [`Worker`] and timed until its frame is back, with
//! the image texture set by the worker thread: the "change → texture" latency the status bar
//! shows (the floor is one 60 Hz frame, 16 ms), without painting. The XYZ and the slider cache
//! are built before measuring, as after the first frame of an image. Each iteration also takes
//! the texture delta, as a painted frame does, so the texture manager does not pile up uploads.
//! After each benchmark the worker's own figures of the measured frames are printed as their
//! means: compute (display + pack), upload, and the round trip the worker saw.
//!
//! `viewer/k_change/<strategy>/<size>` is the GPU path's k change (issue 20): from setting the
//! new k's uniform, through the window's frame as eframe runs it (egui's layout with the image
//! texture's paint callback, tessellation, `egui_wgpu::Renderer::update_buffers` and `render`),
//! to the frame's commands submitted, in a 1280×800 window with the image fit. CPU time only,
//! and the thread's own ([`thread_cpu_time`]): the device's work is waited for outside the
//! measurement (on lavapipe the CPU runs the shader too, on other threads: that is not a GPU
//! figure), and time the thread spends preempted by other processes on a shared machine is not
//! counted (it was 1–15 ms in a third of the wall-clock samples on 2 loaded cores, against
//! 0.25 ms for the frame itself).

mod common;

use std::sync::Arc;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use eframe::egui_wgpu::{self, wgpu};
use spectone::app::gpu::image_view::GpuImages;
use spectone::app::gpu::uniforms::{Look, Uniforms};
use spectone::app::image_texture::{ImageTexture, NONFINITE_MARKER};
use spectone::app::worker::{Reply, Timings, Worker};
use spectone::core::colour::gamut::GamutStrategy;
use spectone::core::colour::tonemap::ToneK;
use spectone::core::colour::transfer::Transfer;
use spectone::core::input::Input;
use spectone::core::pipeline::{Request, XyzOptions};
use spectone::core::render::display::DisplaySettings;
use spectone::core::render::tiling::grid::MAX_TILE_SIDE;
use spectone::core::render::tiling::placement::{Placement, ScreenRect};
use spectone::core::render::tiling::xyz_pyramid::XyzPyramid;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::scene::SeedScene;

const SIZES: [(usize, usize); 2] = [(512, 512), (3840, 2160)];

fn request(size: SeedScene, k: f64, transfer: Transfer) -> Request {
    Request {
        input: Input::Seed { size },
        xyz: XyzOptions::default(),
        settings: DisplaySettings { transfer, ..DisplaySettings::seed_page(ToneK::new(k).expect("positive")) },
        exposure_from_file: true,
    }
}

/// Milliseconds of the mean of `durations`.
fn mean_ms(durations: impl Iterator<Item = Duration>) -> f64 {
    let (sum, n) = durations.fold((Duration::ZERO, 0u32), |(s, n), d| (s + d, n + 1));
    sum.as_secs_f64() * 1e3 / f64::from(n.max(1))
}

fn round_trip(c: &mut Criterion) {
    let mut group = c.benchmark_group("viewer");
    for (w, h) in SIZES {
        let size = SeedScene::new(w, h).expect("a bench size");
        let ctx = egui::Context::default();
        let texture = ImageTexture::new(&ctx, "image", 2048);
        let mut worker = Worker::spawn(|| {}, Some(Arc::clone(&texture))).expect("worker thread");
        worker.submit(request(size, 1.0, Transfer::Linear));
        // The first frame of an image is the UI's to set (with the view fit); later ones the worker's.
        let Some(Reply::Frame(first)) = worker.wait(Duration::from_secs(600)).pop() else { panic!("first frame") };
        texture.set_if_newer(first.job.id, first.pyramid.clone().expect("the seed scene has a pyramid"));
        for transfer in Transfer::ALL {
            let mut flip = false;
            let mut seen: Vec<Timings> = Vec::new();
            group.bench_function(format!("k change to texture, clamp+{transfer}, {w}x{h}"), |b| {
                b.iter(|| {
                    flip = !flip;
                    worker.submit(request(size, if flip { 0.1 } else { 1.0 }, transfer));
                    let reply = worker.wait(Duration::from_secs(60)).pop();
                    let Some(Reply::Frame(frame)) = reply else { panic!("a frame") };
                    assert!(frame.timings.upload.is_some(), "the worker set the texture");
                    assert_eq!(frame.timings.integrate, None, "XYZ and the slider cache are cached");
                    seen.push(frame.timings);
                    ctx.tex_manager().write().take_delta()
                })
            });
            println!(
                "viewer/clamp+{transfer}/{w}x{h}: {} frames, means: compute {:.2} ms (display {:.2} + pack {:.2}) · \
                 upload {:.2} ms · worker's round trip {:.2} ms",
                seen.len(),
                mean_ms(seen.iter().map(|t| t.display + t.pack)),
                mean_ms(seen.iter().map(|t| t.display)),
                mean_ms(seen.iter().map(|t| t.pack)),
                mean_ms(seen.iter().filter_map(|t| t.upload)),
                mean_ms(seen.iter().map(|t| t.latency)),
            );
        }
    }
    group.finish();
}

/// CPU time this thread has run (`CLOCK_THREAD_CPUTIME_ID`, POSIX `clock_gettime`).
#[cfg(unix)]
fn thread_cpu_time() -> Duration {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `t` is a valid timespec to write into; the clock id is a constant POSIX defines.
    let status = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(status, 0, "the thread's CPU clock");
    Duration::new(t.tv_sec as u64, t.tv_nsec as u32)
}

/// Where there is no thread clock, the wall clock since the first call (preemption included).
#[cfg(not(unix))]
fn thread_cpu_time() -> Duration {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    START.get_or_init(std::time::Instant::now).elapsed()
}

/// The window the GPU path's frame is drawn into, pixels (1 pixel a point).
const WINDOW: [u32; 2] = [1280, 800];

/// One frame of a window (drawn into `window`, which eframe's surface is) showing `texture` fit
/// to it, as eframe draws it on wgpu; returns when its commands are submitted, with the
/// submission to wait for.
fn gpu_frame(
    ctx: &egui::Context,
    state: &egui_wgpu::RenderState,
    window: &wgpu::TextureView,
    texture: &ImageTexture,
) -> wgpu::SubmissionIndex {
    let size = egui::vec2(WINDOW[0] as f32, WINDOW[1] as f32);
    let input =
        egui::RawInput { screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, size)), ..Default::default() };
    let output = ctx.run_ui(input, |ui| {
        let rect = ui.max_rect();
        let view = ScreenRect { min: [0.0; 2], max: [f64::from(rect.width()), f64::from(rect.height())] };
        let image = texture.size().expect("an image is set");
        texture.paint(&ui.painter_at(rect), &Placement::fit(view, image), egui::Color32::WHITE);
    });
    let jobs = ctx.tessellate(output.shapes, output.pixels_per_point);
    let screen = egui_wgpu::ScreenDescriptor { size_in_pixels: WINDOW, pixels_per_point: output.pixels_per_point };
    let (device, queue) = (&state.device, &state.queue);
    let mut renderer = state.renderer.write();
    let mut textures = output.textures_delta;
    for (id, deltas) in &textures.set {
        for delta in deltas {
            renderer.update_texture(device, queue, *id, delta);
        }
    }
    for id in &textures.free {
        renderer.free_texture(id);
    }
    textures.clear(); // applied
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("window") });
    let mut commands = renderer.update_buffers(device, queue, &mut encoder, &jobs, &screen);
    {
        let mut pass = encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("window"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: window,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            })
            .forget_lifetime();
        renderer.render(&mut pass, &jobs, &screen);
    }
    commands.push(encoder.finish());
    queue.submit(commands)
}

/// The window's colour target, made once, as eframe's surface is.
fn window_target(state: &egui_wgpu::RenderState) -> wgpu::TextureView {
    let target = state.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("window"),
        size: wgpu::Extent3d { width: WINDOW[0], height: WINDOW[1], depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: state.target_format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    target.create_view(&wgpu::TextureViewDescriptor::default())
}

fn k_change(c: &mut Criterion) {
    let state = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    GpuImages::install(&state);
    let window = window_target(&state);
    let max_side = (state.device.limits().max_texture_dimension_2d as usize).min(MAX_TILE_SIDE);
    let look = Look { invalid: NONFINITE_MARKER, zebra: None, linear_output: false };
    let mut group = c.benchmark_group("viewer");
    for (w, h) in SIZES {
        let xyz = Arc::new(SeedScene::new(w, h).expect("a bench size").closed_form_xyz(Observer::Cie1931.cmf()));
        let pyramid = Arc::new(XyzPyramid::build(xyz, max_side).expect("a tile side"));
        let ctx = egui::Context::default();
        let texture = ImageTexture::new(&ctx, "image", max_side);
        texture.set_xyz_if_newer(1, pyramid);
        for gamut in GamutStrategy::ALL {
            let settings = |k: f64| DisplaySettings {
                gamut,
                ..request(SeedScene::new(w, h).expect("size"), k, Transfer::Srgb).settings
            };
            let uniforms = [0.1, 1.0].map(|k| Uniforms::new(&settings(k), &look).expect("k on the GPU"));
            // The first frame uploads the tiles it draws; the measured ones upload nothing.
            texture.set_uniforms(uniforms[1]);
            let first = gpu_frame(&ctx, &state, &window, &texture);
            state.device.poll(wgpu::PollType::Wait { submission_index: Some(first), timeout: None }).expect("device");
            let mut flip = false;
            group.bench_function(format!("k_change/{}/{w}x{h}", gamut.id()), |b| {
                b.iter_custom(|iterations| {
                    let mut spent = Duration::ZERO;
                    for _ in 0..iterations {
                        flip = !flip;
                        let t = thread_cpu_time();
                        texture.set_uniforms(uniforms[usize::from(flip)]);
                        let submitted = gpu_frame(&ctx, &state, &window, &texture);
                        spent += thread_cpu_time() - t;
                        let wait = wgpu::PollType::Wait { submission_index: Some(submitted), timeout: None };
                        state.device.poll(wait).expect("the device finished the frame");
                    }
                    spent
                })
            });
        }
    }
    group.finish();
}

criterion_group! { name = benches; config = common::config(); targets = round_trip, k_change }
criterion_main!(benches);
