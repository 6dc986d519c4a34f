//! Spectral → XYZ integration per megapixel (`cargo bench --bench xyz`).
//!
//! `integrate/*`: [`spectone::core::spectral::xyz::integrate_with`] on band-interleaved cubes of B = 16, 31
//! and 81 bands at 512×512 and 3840×2160, f64 and f32 accumulation. `layout/*`: the same dot
//! products on a band-sequential (planar) copy of the 512²×31 cube, tiled so the partial sums stay
//! in cache — the measurement behind keeping the interleaved layout (see docs/performance.md).
//! `streaming/*`: the whole `spectone xyz` job (the release binary, uncompressed in and out) on a
//! 1024×1024×31 FLOAT file next to `cat FILE > /dev/null` and the Python job of
//! `benches/compare_python.py` (in the environment of `SPECTONE_PYTHON=$(scripts/python-env)`); and, on a
//! ZIP copy, integrating while decoding next to the `exr` crate's bare parallel decode.

mod common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use spectone::core::formats::exr::compression::OutputCompression;
use spectone::core::formats::exr::write::{write_spectral_exr, WriteOptions};
use spectone::core::input::Input;
use spectone::core::pipeline::{Pipeline, XyzOptions};
use spectone::core::source::OpenOptions;
use spectone::core::spectral::bins::Bins;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::image::{Quantity, SpectralImage};
use spectone::core::spectral::method::{Accumulation, IntegrationMethod};
use spectone::core::spectral::xyz::{integrate_with, PixelIntegrator};

/// A deterministic cube of positive densities (a cheap LCG; the values do not matter for speed,
/// but must not be all zero or denormal).
fn cube(width: usize, height: usize, bands: usize) -> SpectralImage {
    let bins = Bins::uniform(400.0, 700.0, 300.0 / bands as f64).expect("valid bins");
    let mut data = vec![0.0f32; width * height * bands];
    data.par_chunks_mut(4096).enumerate().for_each(|(i, chunk)| {
        let mut state = (i as u64).wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        for v in chunk {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            *v = ((state >> 40) as f32) / (1u64 << 24) as f32;
        }
    });
    SpectralImage::new(width, height, bins, Quantity::Radiance, data).expect("sized buffer")
}

fn integrate(c: &mut Criterion) {
    let cmf = Observer::Cie1931.cmf();
    let mut group = c.benchmark_group("integrate");
    for (width, height) in [(512, 512), (3840, 2160)] {
        for bands in [16, 31, 81] {
            let image = cube(width, height, bands);
            let weights = IntegrationMethod::Exact.weights(&image, cmf, None);
            group.throughput(Throughput::Elements((width * height) as u64));
            for (name, acc) in [("f64", Accumulation::F64), ("f32", Accumulation::F32)] {
                group.bench_with_input(
                    BenchmarkId::new(name, format!("{width}x{height}x{bands}")),
                    &image,
                    |b, image| b.iter(|| integrate_with(image, &weights, acc)),
                );
            }
        }
    }
    group.finish();
}

/// Band-sequential kernel: for each tile of pixels, for each band, acc[p] += w[b]·plane_b[p].
fn integrate_planar(planes: &[Vec<f32>], weights: &[[f64; 3]], out: &mut [[f32; 3]]) {
    const TILE: usize = 1024;
    out.par_chunks_mut(TILE).enumerate().for_each(|(t, out)| {
        let start = t * TILE;
        let mut acc = [[0.0f64; TILE]; 3];
        for (plane, w) in planes.iter().zip(weights) {
            let src = &plane[start..start + out.len()];
            for (acc, &wc) in acc.iter_mut().zip(w) {
                for (a, &v) in acc.iter_mut().zip(src) {
                    *a += wc * f64::from(v);
                }
            }
        }
        for (p, o) in out.iter_mut().enumerate() {
            *o = [acc[0][p] as f32, acc[1][p] as f32, acc[2][p] as f32];
        }
    });
}

fn layout(c: &mut Criterion) {
    let cmf = Observer::Cie1931.cmf();
    let (width, height, bands) = (512, 512, 31);
    let image = cube(width, height, bands);
    let weights = IntegrationMethod::Exact.weights(&image, cmf, None);
    let planes: Vec<Vec<f32>> =
        (0..bands).map(|b| image.data().iter().skip(b).step_by(bands).copied().collect()).collect();
    let mut out = vec![[0.0f32; 3]; width * height];
    let mut group = c.benchmark_group("layout");
    group.throughput(Throughput::Elements((width * height) as u64));
    group.bench_function("interleaved-f64/512x512x31", |b| {
        b.iter(|| integrate_with(&image, &weights, Accumulation::F64))
    });
    group.bench_function("planar-tiled-f64/512x512x31", |b| {
        b.iter(|| integrate_planar(&planes, &weights.weights, &mut out))
    });
    // spectone's own planar kernel as the streamed EXR job runs it: each image row's bands read
    // where they lie (`PixelIntegrator::integrate_rows`), rows on every core.
    let integrator = PixelIntegrator::new(&weights, Accumulation::F64);
    group.bench_function("spectone-rows-f64/512x512x31", |b| {
        b.iter(|| {
            out.par_chunks_mut(width).enumerate().for_each(|(y, out)| {
                let rows: Vec<&[f32]> = planes.iter().map(|p| &p[y * width..(y + 1) * width]).collect();
                integrator.integrate_rows(&rows, out);
            })
        })
    });
    group.finish();
}

/// The bench's 1024×1024×31 FLOAT input, uncompressed or ZIP, written once into `dir`.
fn streaming_input(dir: &std::path::Path, compression: OutputCompression) -> std::path::PathBuf {
    let path = dir.join(format!("cube-{compression}.exr"));
    write_spectral_exr(&cube(1024, 1024, 31), &path, WriteOptions { force: true, compression }).expect("written");
    path
}

/// Runs `program` with `args`, output to /dev/null, and checks it succeeded.
fn run(program: impl AsRef<std::ffi::OsStr>, args: &[&std::ffi::OsStr]) {
    let status =
        std::process::Command::new(&program).args(args).stdout(std::process::Stdio::null()).status().expect("started");
    assert!(status.success(), "{} failed", program.as_ref().to_string_lossy());
}

/// The Python of the project's test environment (`SPECTONE_PYTHON=$(scripts/python-env)`), with
/// numpy, OpenEXR and colour-science; `None`, with the reason printed, when it is not set, so a
/// Python row is never timed with whatever `python3` happens to be installed.
fn python(row: &str) -> Option<std::ffi::OsString> {
    match std::env::var_os("SPECTONE_PYTHON") {
        Some(python) => Some(python),
        None => {
            eprintln!("{row} not run: set SPECTONE_PYTHON=$(scripts/python-env) to time it");
            None
        }
    }
}

/// Reads every chunk of `path` and decompresses it on the `exr` crate's thread pool, dropping
/// the blocks: the floor for any reader of the file.
fn bare_parallel_decode(path: &std::path::Path) -> usize {
    use exr::block::reader::ChunksReader;
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("opened"));
    let chunks = exr::block::read(file, false).expect("header").all_chunks(false).expect("chunks");
    let blocks = chunks.parallel_decompressor(false).unwrap_or_else(|_| panic!("a ZIP file decodes in parallel"));
    blocks.map(|block| block.expect("decoded").data.len()).sum()
}

fn streaming(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let plain = streaming_input(dir.path(), OutputCompression::None);
    let zip = streaming_input(dir.path(), OutputCompression::Zip);
    // On a RAM file system when the machine has one: `cat` writes nothing, so the pair then
    // compares the work, not the disk's flush of the 12 MB written (docs/performance.md has both).
    let out_dir = tempfile::tempdir_in("/dev/shm").unwrap_or_else(|_| tempfile::tempdir().expect("temp dir"));
    eprintln!("streaming/spectone-xyz-job writes into {}", out_dir.path().display());
    let out = out_dir.path().join("xyz.exr");
    let spectone = env!("CARGO_BIN_EXE_spectone");
    let mut group = c.benchmark_group("streaming");
    group.throughput(Throughput::Elements(1024 * 1024));
    group.bench_function("cat-to-dev-null/1024x1024x31", |b| b.iter(|| run("cat", &[plain.as_os_str()])));
    let xyz_args: [&std::ffi::OsStr; 7] = [
        "xyz".as_ref(),
        plain.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--force".as_ref(),
        "--compression".as_ref(),
        "none".as_ref(),
    ];
    group.bench_function("spectone-xyz-job/1024x1024x31", |b| b.iter(|| run(spectone, &xyz_args)));
    if let Some(python) = python("streaming/python-job") {
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/compare_python.py");
        let python_out = dir.path().join("python-xyz.exr");
        group.bench_function("python-job/1024x1024x31", |b| {
            b.iter(|| run(&python, &[script.as_ref(), "job".as_ref(), plain.as_os_str(), python_out.as_os_str()]))
        });
    }
    group.bench_function("exr-bare-parallel-decode/zip/1024x1024x31", |b| b.iter(|| bare_parallel_decode(&zip)));
    let streamed = Input::File { path: zip.clone(), options: OpenOptions::default() }.streamed();
    group.bench_function("integrate-while-decoding/zip/1024x1024x31", |b| {
        b.iter(|| Pipeline::new().xyz(&streamed, &XyzOptions::default()).expect("integrated"))
    });
    group.finish();
}

criterion_group! { name = benches; config = common::config(); targets = integrate, layout, streaming }
criterion_main!(benches);
