//! The display stages per frame (`cargo bench --bench display`), at 512×512 and 3840×2160.
//!
//! `stages/*`: the staged [`render`] (tone + matrix + clamp + transfer into an f32 image), RGBA8
//! packing of that image, and PNG encoding (into memory, default compression). `gamut/*`: the
//! fused path with each strategy of `GamutStrategy::ALL`. `slider/*`: the whole slider update,
//! cached XYZ → RGBA8 texture ([`render_rgba8_into`]), linear and sRGB transfer. `memcpy/*`: a
//! parallel and a single-threaded copy of 8 bytes per pixel — the same 16 bytes of memory traffic
//! per pixel as the slider update (12 read + 4 written), i.e. the machine's bandwidth limit.

mod common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use spectone::core::cmf::Observer;
use spectone::core::display::{render, DisplaySettings, EXPORT_INVALID};
use spectone::core::gamut::GamutStrategy;
use spectone::core::image::XyzImage;
use spectone::core::scene::SeedScene;
use spectone::core::texture::render_rgba8_into;
use spectone::core::tonemap::ToneK;
use spectone::core::transfer::Transfer;

const SIZES: [(usize, usize); 2] = [(512, 512), (3840, 2160)];

fn xyz(width: usize, height: usize) -> XyzImage {
    SeedScene::new(width, height).expect("a bench size").closed_form_xyz(Observer::Cie1931.cmf())
}

fn settings(gamut: GamutStrategy, transfer: Transfer) -> DisplaySettings {
    DisplaySettings { gamut, transfer, ..DisplaySettings::seed_page(ToneK::new(0.01).expect("positive")) }
}

fn stages(c: &mut Criterion) {
    let mut group = c.benchmark_group("stages");
    for (w, h) in SIZES {
        let image = xyz(w, h);
        let size = format!("{w}x{h}");
        group.throughput(Throughput::Elements((w * h) as u64));
        let s = settings(GamutStrategy::Clamp, Transfer::Linear);
        group.bench_function(BenchmarkId::new("tone+matrix+clamp (staged render)", &size), |b| {
            b.iter(|| render(&image, &s))
        });
        let (display, _) = render(&image, &s);
        group.bench_function(BenchmarkId::new("rgba8 packing", &size), |b| b.iter(|| display.to_rgba8(EXPORT_INVALID)));
        let rgb8 = display.to_rgb8(EXPORT_INVALID);
        group.bench_function(BenchmarkId::new("png encode", &size), |b| {
            b.iter(|| {
                let mut out = Vec::with_capacity(rgb8.len() / 2);
                let mut encoder = png::Encoder::new(&mut out, w as u32, h as u32);
                encoder.set_color(png::ColorType::Rgb);
                encoder.set_depth(png::BitDepth::Eight);
                let mut writer = encoder.write_header().expect("header");
                writer.write_image_data(&rgb8).expect("encode");
                writer.finish().expect("finish");
                out
            })
        });
    }
    group.finish();
}

fn gamut(c: &mut Criterion) {
    let mut group = c.benchmark_group("gamut");
    for (w, h) in SIZES {
        let image = xyz(w, h);
        let mut texture = vec![0u8; w * h * 4];
        group.throughput(Throughput::Elements((w * h) as u64));
        for strategy in GamutStrategy::ALL {
            let s = settings(strategy, Transfer::Linear);
            group.bench_function(BenchmarkId::new(strategy.id(), format!("{w}x{h}")), |b| {
                b.iter(|| render_rgba8_into(&image, &s, EXPORT_INVALID, &mut texture))
            });
        }
    }
    group.finish();
}

fn slider(c: &mut Criterion) {
    let mut group = c.benchmark_group("slider");
    for (w, h) in SIZES {
        let image = xyz(w, h);
        let mut texture = vec![0u8; w * h * 4];
        group.throughput(Throughput::Elements((w * h) as u64));
        for transfer in Transfer::ALL {
            let s = settings(GamutStrategy::Clamp, transfer);
            group.bench_function(BenchmarkId::new(format!("clamp+{transfer}"), format!("{w}x{h}")), |b| {
                b.iter(|| render_rgba8_into(&image, &s, EXPORT_INVALID, &mut texture))
            });
        }
    }
    group.finish();
}

fn memcpy(c: &mut Criterion) {
    let mut group = c.benchmark_group("memcpy");
    for (w, h) in SIZES {
        let bytes = w * h * 8;
        let src = vec![1u8; bytes];
        let mut dst = vec![0u8; bytes];
        group.throughput(Throughput::Elements((w * h) as u64));
        group.bench_function(BenchmarkId::new("8 B/px parallel", format!("{w}x{h}")), |b| {
            b.iter(|| dst.par_chunks_mut(1 << 20).zip(src.par_chunks(1 << 20)).for_each(|(d, s)| d.copy_from_slice(s)))
        });
        group.bench_function(BenchmarkId::new("8 B/px single thread", format!("{w}x{h}")), |b| {
            b.iter(|| dst.copy_from_slice(&src))
        });
    }
    group.finish();
}

criterion_group! { name = benches; config = common::config(); targets = stages, gamut, slider, memcpy }
criterion_main!(benches);
