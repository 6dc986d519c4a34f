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

mod common;

use std::sync::Arc;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use spectone::app::image_texture::ImageTexture;
use spectone::app::worker::{Reply, Timings, Worker};
use spectone::core::colour::tonemap::ToneK;
use spectone::core::colour::transfer::Transfer;
use spectone::core::input::Input;
use spectone::core::pipeline::{Request, XyzOptions};
use spectone::core::render::display::DisplaySettings;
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

criterion_group! { name = benches; config = common::config(); targets = round_trip }
criterion_main!(benches);
