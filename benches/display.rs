//! The display stages per frame (`cargo bench --bench display`), at 512×512 and 3840×2160.
//!
//! `stages/*`: the staged [`render`] (tone + matrix + clamp + transfer into an f32 image), RGBA8
//! packing of that image, and PNG encoding (into memory, default compression). `gamut/*`: the
//! exact fused path (`texture::render_rgba8_into`, f64) with each strategy of
//! `GamutStrategy::ALL`. `slider/<strategy>/*`: a slider move on the seed scene at k = 0.01,
//! from the per-image cache to the RGBA8 texture ([`SliderImage`], f32; linear transfer, and
//! clamp with sRGB). `memcpy/*`: parallel and single-threaded copies of 8 and 16 bytes per pixel;
//! the slider reads 16 (M·XYZ and Y in f32) and writes 4. Any run whose filter names `slider`
//! also measures `memcpy/16 B/px parallel/3840x2160`, the reference of the 4K floor, so
//! `cargo bench --bench display -- slider` gives every figure of issue 12 in one run.
mod common;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use spectone::core::colour::colorspace::Primaries;
use spectone::core::colour::gamut::GamutStrategy;
use spectone::core::colour::tonemap::ToneK;
use spectone::core::colour::transfer::Transfer;
use spectone::core::render::display::{render, DisplaySettings, EXPORT_INVALID};
use spectone::core::render::slider::SliderImage;
use spectone::core::render::texture::render_rgba8_into;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::image::XyzImage;
use spectone::core::spectral::scene::SeedScene;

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
        let cache = SliderImage::new(&image, Primaries::Seed);
        let mut texture = vec![0u8; w * h * 4];
        group.throughput(Throughput::Elements((w * h) as u64));
        let mut cases: Vec<(String, DisplaySettings)> =
            GamutStrategy::ALL.iter().map(|&g| (g.id().to_string(), settings(g, Transfer::Linear))).collect();
        cases.push(("clamp+srgb".into(), settings(GamutStrategy::Clamp, Transfer::Srgb)));
        for (name, s) in cases {
            // The first frame builds the strategy's cache (compressed colours, OKLab planes, the
            // oklch table); the slider moves that follow are what is measured.
            cache.render_rgba8_into(&image, &s, EXPORT_INVALID, &mut texture);
            group.bench_function(BenchmarkId::new(name, format!("{w}x{h}")), |b| {
                b.iter(|| cache.render_rgba8_into(&image, &s, EXPORT_INVALID, &mut texture))
            });
        }
    }
    group.finish();
}

/// A parallel copy of `bytes_per_pixel` bytes per pixel (as many read as written).
fn parallel_copy(group: &mut BenchmarkGroup<'_, WallTime>, bytes_per_pixel: usize, (w, h): (usize, usize)) {
    let bytes = w * h * bytes_per_pixel;
    let src = vec![1u8; bytes];
    let mut dst = vec![0u8; bytes];
    group.throughput(Throughput::Elements((w * h) as u64));
    group.bench_function(BenchmarkId::new(format!("{bytes_per_pixel} B/px parallel"), format!("{w}x{h}")), |b| {
        b.iter(|| dst.par_chunks_mut(1 << 20).zip(src.par_chunks(1 << 20)).for_each(|(d, s)| d.copy_from_slice(s)))
    });
}

fn memcpy(c: &mut Criterion) {
    let mut group = c.benchmark_group("memcpy");
    for (w, h) in SIZES {
        parallel_copy(&mut group, 8, (w, h));
        let bytes = w * h * 8;
        let src = vec![1u8; bytes];
        let mut dst = vec![0u8; bytes];
        group.bench_function(BenchmarkId::new("8 B/px single thread", format!("{w}x{h}")), |b| {
            b.iter(|| dst.copy_from_slice(&src))
        });
        parallel_copy(&mut group, 16, (w, h));
    }
    group.finish();
}

/// The slider floor is 3× this copy at 4K: 16 B/px, the slider's cached planes (M·XYZ and Y in
/// f32), measured in every run that measures the slider, whatever the filter.
fn slider_memory_reference(c: &mut Criterion) {
    let mut group = c.benchmark_group("memcpy");
    parallel_copy(&mut group, 16, (3840, 2160));
    group.finish();
}

fn main() {
    let mut criterion = common::config().configure_from_args();
    for bench in [stages, gamut, slider, memcpy] {
        bench(&mut criterion);
    }
    criterion.final_summary();
    if std::env::args().skip(1).any(|a| a.contains("slider")) {
        let mut reference = common::config().configure_from_args().with_filter("^memcpy/16 B/px parallel/3840x2160$");
        slider_memory_reference(&mut reference);
        reference.final_summary();
    }
}
