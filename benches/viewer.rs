//! The viewer's slider round trip (`cargo bench --bench viewer`), at 512×512 on the seed scene.
//!
//! A k change is submitted to the conversion [`Worker`] and timed until its frame is back, with
//! the image texture set by the worker thread: the "change → texture" latency the status bar
//! shows (the floor is one 60 Hz frame, 16 ms). The XYZ is cached before measuring, as after the
//! first frame of an image. Each iteration also takes the texture delta, as a painted frame does,
//! so the texture manager does not pile up uploads.

mod common;

use std::sync::Arc;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use spectone::app::image_texture::ImageTexture;
use spectone::app::worker::{Reply, Worker};
use spectone::core::display::DisplaySettings;
use spectone::core::input::Input;
use spectone::core::pipeline::{Request, XyzOptions};
use spectone::core::scene::SeedScene;
use spectone::core::tonemap::ToneK;
use spectone::core::transfer::Transfer;

fn request(k: f64, transfer: Transfer) -> Request {
    Request {
        input: Input::Seed { size: SeedScene::default() },
        xyz: XyzOptions::default(),
        settings: DisplaySettings { transfer, ..DisplaySettings::seed_page(ToneK::new(k).expect("positive")) },
        exposure_from_file: true,
    }
}

fn round_trip(c: &mut Criterion) {
    let ctx = egui::Context::default();
    let texture = ImageTexture::new(&ctx, "image", 2048);
    let mut worker = Worker::spawn(|| {}, Some(Arc::clone(&texture))).expect("worker thread");
    worker.submit(request(1.0, Transfer::Linear));
    // The first frame of an image is the UI's to set (with the view fit); later ones the worker's.
    let Some(Reply::Frame(first)) = worker.wait(Duration::from_secs(60)).pop() else { panic!("first frame") };
    texture.set_if_newer(first.job.id, first.pyramid.clone().expect("a 512² image"));

    let mut group = c.benchmark_group("viewer");
    for transfer in Transfer::ALL {
        let mut flip = false;
        group.bench_function(format!("k change to texture, clamp+{transfer}, 512x512"), |b| {
            b.iter(|| {
                flip = !flip;
                worker.submit(request(if flip { 0.1 } else { 1.0 }, transfer));
                let reply = worker.wait(Duration::from_secs(10)).pop();
                let Some(Reply::Frame(frame)) = reply else { panic!("a frame") };
                assert!(frame.timings.upload.is_some(), "the worker set the texture");
                ctx.tex_manager().write().take_delta()
            })
        });
    }
    group.finish();
}

criterion_group! { name = benches; config = common::config(); targets = round_trip }
criterion_main!(benches);
