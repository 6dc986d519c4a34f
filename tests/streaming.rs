//! Integrating while decoding (`CubeHolding::Streamed`): the XYZ of every sample and of every
//! kind of fixture is bit for bit the whole-cube path's; regions read on demand are the cube's
//! pixels; a file that ends early names the file and the block and leaves no output.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use common::sample;
use std::path::{Path, PathBuf};

use exr::image::{AnyChannel, AnyChannels, Encoding, Image, Layer};
use exr::math::Vec2;
use exr::meta::attribute::{IntegerBounds, Text};
use exr::meta::header::{ImageAttributes, LayerAttributes};
use exr::prelude::{f16, Blocks, Compression, FlatSamples, LineOrder, SmallVec, WritableImage};
use spectone::core::formats::exr::ReadOptions;
use spectone::core::pipeline::{compute_xyz, XyzOptions, XyzStage};
use spectone::core::source::{CubeHolding, OpenOptions, Source};
use spectone::core::spectral::illuminant::Illuminant;

fn options(holding: CubeHolding) -> OpenOptions {
    OpenOptions { holding, ..OpenOptions::default() }
}

/// The whole-cube source and the streamed one of `path`.
fn both(path: &Path, base: &OpenOptions) -> (Source, Source) {
    let whole = Source::open_with(path, &OpenOptions { holding: CubeHolding::Whole, ..base.clone() })
        .unwrap_or_else(|e| panic!("{e}"));
    let streamed = Source::open_with(path, &OpenOptions { holding: CubeHolding::Streamed, ..base.clone() })
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(matches!(streamed, Source::Streamed(_)), "{} did not stream", path.display());
    (whole, streamed)
}

fn bits(stage: &XyzStage) -> Vec<[u32; 3]> {
    stage.xyz.data().iter().map(|p| p.map(f32::to_bits)).collect()
}

/// Both paths give the same XYZ bits and the same sample report, for several options.
fn assert_identical(path: &Path, base: &OpenOptions) {
    let (whole, streamed) = both(path, base);
    for options in [
        XyzOptions::default(),
        XyzOptions { illuminant: Illuminant::A, ..XyzOptions::default() },
        XyzOptions { method: "exact-f32".parse().unwrap(), ..XyzOptions::default() },
        XyzOptions { method: "wyman-multi".parse().unwrap(), ..XyzOptions::default() },
    ] {
        let a = compute_xyz(&whole, &options).unwrap_or_else(|e| panic!("{e}"));
        let b = compute_xyz(&streamed, &options).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((a.xyz.width(), a.xyz.height()), (b.xyz.width(), b.xyz.height()));
        assert!(bits(&a) == bits(&b), "{}: XYZ differs with {options:?}", path.display());
        assert_eq!(a.report, b.report, "{}", path.display());
        assert!(b.stages.iter().any(|s| s.stage.ends_with("while reading the file")), "{:?}", b.stages);
    }
}

/// Deterministic values with negatives and the odd NaN/∞, so any misplaced sample shows.
fn values(n: usize, seed: u64) -> Vec<f32> {
    let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (0..n)
        .map(|i| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let v = ((state >> 40) as f32) / (1u64 << 22) as f32 - 0.5;
            match i % 997 {
                13 => f32::NAN,
                501 => f32::INFINITY,
                _ => v,
            }
        })
        .collect()
}

fn channel(name: &str, values: Vec<f32>) -> AnyChannel<FlatSamples> {
    AnyChannel::new(Text::from(name), FlatSamples::F32(values))
}

fn bands(prefix: &str, lambdas: &[f64], pixels: usize, seed: u64) -> Vec<AnyChannel<FlatSamples>> {
    lambdas
        .iter()
        .enumerate()
        .map(|(i, l)| {
            channel(&format!("{prefix}{}nm", l.to_string().replace('.', ",")), values(pixels, seed + i as u64))
        })
        .collect()
}

fn layer(
    size: (usize, usize),
    channels: Vec<AnyChannel<FlatSamples>>,
    encoding: Encoding,
) -> Layer<AnyChannels<FlatSamples>> {
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = channels.into_iter().collect();
    Layer::new(size, LayerAttributes::default(), encoding, AnyChannels::sort(list))
}

fn write_layer(path: &Path, layer: Layer<AnyChannels<FlatSamples>>) -> PathBuf {
    Image::from_layer(layer).write().to_file(path).unwrap();
    path.to_path_buf()
}

fn write_layers(path: &Path, attributes: ImageAttributes, layers: Vec<Layer<AnyChannels<FlatSamples>>>) -> PathBuf {
    Image::from_layers(attributes, layers).write().to_file(path).unwrap();
    path.to_path_buf()
}

const LAMBDAS: [f64; 9] = [400.0, 430.0, 460.0, 490.0, 520.0, 550.0, 580.0, 610.0, 640.0];

#[test]
fn every_sample_streams_to_the_same_bits() {
    for name in ["D65.exr", "Ohta1997.exr", "Polarised.exr", "cornell_box_31.exr"] {
        assert_identical(&sample(name), &OpenOptions::default());
    }
}

#[test]
fn scanline_and_tiled_files_of_every_compression_stream_to_the_same_bits() {
    let dir = tempfile::tempdir().unwrap();
    let size = (37, 29);
    let compressions = [
        Compression::Uncompressed,
        Compression::RLE,
        Compression::ZIP1,
        Compression::ZIP16,
        Compression::PIZ,
        Compression::PXR24,
        Compression::B44,
    ];
    for (i, compression) in compressions.into_iter().enumerate() {
        for blocks in [Blocks::ScanLines, Blocks::Tiles(Vec2(16, 8))] {
            let encoding = Encoding { compression, blocks, line_order: LineOrder::Increasing };
            let l = layer(size, bands("S0.", &LAMBDAS, size.0 * size.1, i as u64), encoding);
            let path = write_layer(&dir.path().join(format!("c{i}-{}.exr", matches!(blocks, Blocks::Tiles(_)))), l);
            assert_identical(&path, &OpenOptions::default());
        }
    }
}

#[test]
fn windows_smaller_larger_and_offset_stream_to_the_same_bits() {
    let dir = tempfile::tempdir().unwrap();
    // Data windows inside, around and partly outside the display window (-3, 2)–(16, 13).
    for (k, (position, size)) in [((1, 4), (9, 5)), ((-6, -1), (30, 20)), ((10, 10), (12, 9))].into_iter().enumerate() {
        for blocks in [Blocks::ScanLines, Blocks::Tiles(Vec2(4, 4))] {
            let encoding = Encoding { compression: Compression::ZIP16, blocks, line_order: LineOrder::Increasing };
            let mut l = layer(size, bands("T.", &LAMBDAS, size.0 * size.1, 7 + k as u64), encoding);
            l.attributes.layer_position = Vec2(position.0, position.1);
            let attributes = ImageAttributes::new(IntegerBounds::new((-3, 2), (20, 12)));
            let path = dir.path().join(format!("w{k}-{}.exr", matches!(blocks, Blocks::Tiles(_))));
            assert_identical(&write_layers(&path, attributes, vec![l]), &OpenOptions::default());
        }
    }
}

#[test]
fn half_uint_layered_bispectral_and_multi_part_files_stream_to_the_same_bits() {
    let dir = tempfile::tempdir().unwrap();
    let (size, n) = ((13, 11), 13 * 11);
    let zip = Encoding::SMALL_LOSSLESS;
    // HALF and UINT bands next to FLOAT ones.
    let half = AnyChannel::new(
        Text::from("S0.500nm"),
        FlatSamples::F16(values(n, 1).into_iter().map(f16::from_f32).collect()),
    );
    let uint = AnyChannel::new(Text::from("S0.600nm"), FlatSamples::U32((0..n as u32).map(|v| v * 977).collect()));
    let float = channel("S0.700nm", values(n, 2));
    let mixed = write_layer(&dir.path().join("mixed.exr"), layer(size, vec![half, uint, float], zip));
    assert_identical(&mixed, &OpenOptions::default());
    // Two layers by prefix, plus RGB preview channels; the chosen one streams.
    let mut channels = bands("diffuse.S0.", &LAMBDAS, n, 3);
    channels.extend(bands("specular.S0.", &LAMBDAS[..5], n, 4));
    channels.extend(["R", "G", "B"].map(|c| channel(c, values(n, 5))));
    let layered = write_layer(&dir.path().join("layered.exr"), layer(size, channels, zip));
    for name in ["diffuse", "specular"] {
        let base = OpenOptions { layer: Some(name.into()), ..OpenOptions::default() };
        assert_identical(&layered, &base);
    }
    // Bispectral: a diagonal with a missing entry (610 nm only as λo) and reradiation terms.
    let mut channels = bands("T.", &LAMBDAS[..6], n, 6);
    channels.push(channel("T.400nm.550nm", values(n, 8).into_iter().map(f32::abs).collect()));
    channels.push(channel("T.430nm.610nm", values(n, 9)));
    let bispectral = write_layer(&dir.path().join("bispectral.exr"), layer(size, channels, zip));
    assert_identical(&bispectral, &OpenOptions::default());
    // Several parts: an RGB part first, the spectral part tiled second.
    let mut rgb = layer(size, ["R", "G", "B"].map(|c| channel(c, values(n, 10))).to_vec(), zip);
    rgb.attributes.layer_name = Some(Text::from("preview"));
    let tiled = Encoding {
        compression: Compression::PIZ,
        blocks: Blocks::Tiles(Vec2(8, 8)),
        line_order: LineOrder::Increasing,
    };
    let mut spectral = layer(size, bands("S0.", &LAMBDAS, n, 11), tiled);
    spectral.attributes.layer_name = Some(Text::from("spectrum"));
    let attributes = ImageAttributes::new(IntegerBounds::from_dimensions(size));
    assert_identical(
        &write_layers(&dir.path().join("parts.exr"), attributes, vec![rgb, spectral]),
        &OpenOptions::default(),
    );
}

#[test]
fn npy_cubes_stream_to_the_same_bits() {
    let dir = tempfile::tempdir().unwrap();
    let (h, w, b) = (23, 17, 9);
    let path = common::write_npy(dir.path(), "cube.npy", (h, w, b), &values(h * w * b, 12));
    let base = OpenOptions { wavelengths: Some(LAMBDAS.to_vec()), ..OpenOptions::default() };
    assert_identical(&path, &base);
    // f64, big-endian: the same conversion to f32 as the whole read.
    let mut bytes = common::npy_header(">f8", (h, w, b));
    for (i, v) in values(h * w * b, 13).into_iter().enumerate() {
        bytes.extend((f64::from(v) * (1.0 + 1e-9 * i as f64)).to_be_bytes());
    }
    let f64_path = dir.path().join("cube64.npy");
    std::fs::write(&f64_path, bytes).unwrap();
    assert_identical(&f64_path, &base);
}

#[test]
fn regions_read_on_demand_are_the_cubes_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let size = (30, 21);
    let tiled = Encoding {
        compression: Compression::ZIP16,
        blocks: Blocks::Tiles(Vec2(8, 8)),
        line_order: LineOrder::Increasing,
    };
    let mut l = layer(size, bands("S0.", &LAMBDAS, size.0 * size.1, 20), tiled);
    l.attributes.layer_position = Vec2(-2, 3);
    let attributes = ImageAttributes::new(IntegerBounds::new((0, 0), (26, 26)));
    let path = write_layers(&dir.path().join("region.exr"), attributes, vec![l]);
    let npy = common::write_npy(dir.path(), "cube.npy", (9, 7, 9), &values(9 * 7 * 9, 21));
    let npy_options = OpenOptions { wavelengths: Some(LAMBDAS.to_vec()), ..OpenOptions::default() };
    for (path, base, rects) in [
        (&path, OpenOptions::default(), vec![(0..26, 0..26), (5..6, 2..3), (7..19, 20..26), (25..26, 0..4)]),
        (&npy, npy_options, vec![(0..7, 0..9), (3..4, 8..9), (1..6, 2..5)]),
    ] {
        let (whole, streamed) = both(path, &base);
        let (Source::Spectral(cube), Source::Streamed(file)) = (&whole, &streamed) else { panic!("kinds") };
        for (cols, rows) in rects {
            let region = file.region(cols.clone(), rows.clone()).unwrap();
            assert_eq!(region.bins(), cube.bins());
            for (j, y) in rows.clone().enumerate() {
                for (i, x) in cols.clone().enumerate() {
                    let want: Vec<u32> = cube.pixel(x, y).unwrap().iter().map(|v| v.to_bits()).collect();
                    let got: Vec<u32> = region.pixel(i, j).unwrap().iter().map(|v| v.to_bits()).collect();
                    assert_eq!(got, want, "{} ({x}, {y})", path.display());
                }
            }
        }
        assert!(file.region(0..1, 0..cube.height() + 1).is_err());
    }
}

#[test]
fn the_viewer_holds_the_cube_only_when_it_fits() {
    let path = sample("cornell_box_31.exr");
    let fits = Source::open_with(&path, &options(CubeHolding::WholeIfItFits)).unwrap();
    assert!(matches!(fits, Source::Spectral(_)));
    assert_eq!(fits.spectra_origin(), Some("spectra from the cube in memory"));
    // 256×256×31 FLOAT needs 15.5 MiB whole; the XYZ image and blocks need far less.
    let budget = OpenOptions { max_memory: 8 << 20, ..options(CubeHolding::WholeIfItFits) };
    let streamed = Source::open_with(&path, &budget).unwrap();
    let Source::Streamed(cube) = &streamed else { panic!("streamed") };
    assert_eq!(
        streamed.spectra_origin(),
        Some("spectra read from the file on demand (the cube is not held in memory)")
    );
    let Source::Spectral(whole) = fits else { panic!() };
    assert_eq!(cube.pixel(128, 128).unwrap(), whole.pixel(128, 128).unwrap());
    assert_eq!(
        cube.needs_whole_cube("the band view").to_string(),
        format!(
            "{}: the band view needs the whole cube in memory (15.5 MiB), more than the limit of 8 MiB",
            path.display()
        )
    );
    // Too small even for streaming: refused up front with the figure.
    let tiny = OpenOptions { max_memory: 100_000, ..options(CubeHolding::Streamed) };
    let e = Source::open_with(&path, &tiny).unwrap_err().to_string();
    assert!(e.contains("the image would need") && e.ends_with("more than the limit of 97.7 KiB"), "{e}");
}

/// `path` cut to `keep` bytes, in `dir`.
fn truncated(dir: &Path, path: &Path, keep: usize) -> PathBuf {
    let bytes = std::fs::read(path).unwrap();
    let cut = dir.join(format!("cut-{}", path.file_name().unwrap().to_string_lossy()));
    std::fs::write(&cut, &bytes[..keep]).unwrap();
    cut
}

#[test]
fn a_file_that_ends_early_names_the_file_and_block_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cornell = truncated(dir.path(), &sample("cornell_box_31.exr"), 4_000_000);
    let out = dir.path().join("xyz.exr");
    let run = |input: &Path, extra: &[&str]| {
        let mut cmd = common::spectone_command();
        cmd.arg("xyz").arg(input).arg("-o").arg(&out).args(extra);
        let output = cmd.output().unwrap();
        assert!(!output.status.success());
        assert!(!out.exists(), "no output for a truncated file");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert!(!names.iter().any(|n| n.to_string_lossy().ends_with(".tmp")), "{names:?}");
        String::from_utf8(output.stderr).unwrap()
    };
    let e = run(&cornell, &[]);
    // ZIP blocks of 16 scanlines: 16 blocks; the cut falls inside one of them.
    assert!(e.contains(&format!("{}: block ", cornell.display())) && e.contains(" of 16"), "{e}");
    assert!(e.contains("the file ends before this block does"), "{e}");
    // A truncated .npy is refused before any row, naming the row where it ends.
    let npy = common::write_npy(dir.path(), "cube.npy", (8, 4, 9), &values(8 * 4 * 9, 30));
    let cut = truncated(dir.path(), &npy, 128 + 5 * 4 * 9 * 4 + 10);
    let e = run(&cut, &["--wavelengths", "400:640:30"]);
    assert!(e.contains(&format!("{}: the file ends at byte 858, in row 5 of 8", cut.display())), "{e}");
}

/// `values`, with −∞ as well.
fn values_with_negative_infinity(n: usize, seed: u64) -> Vec<f32> {
    let mut v = values(n, seed);
    for x in v.iter_mut().skip(777).step_by(997) {
        *x = f32::NEG_INFINITY;
    }
    v
}

/// Channels `S0.<λ>nm` for `count` bands from 380 nm every 5 nm, with negatives, NaN and ±∞.
fn plain_bands(count: usize, pixels: usize, seed: u64) -> Vec<AnyChannel<FlatSamples>> {
    (0..count)
        .map(|i| {
            let samples = values_with_negative_infinity(pixels, seed + i as u64);
            channel(&format!("S0.{}nm", 380 + 5 * i), samples)
        })
        .collect()
}

/// How `path`'s blocks were integrated by the plain band kernel (f64 and f32), checking both
/// precisions agree on it.
fn block_paths(path: &Path) -> spectone::core::formats::exr::BlockPaths {
    use spectone::core::spectral::cmf::Observer;
    use spectone::core::spectral::method::{Accumulation, IntegrationMethod};
    use spectone::core::spectral::xyz::PixelIntegrator;
    let stream =
        spectone::core::formats::exr::open_exr_stream(path, &ReadOptions::default()).unwrap().expect("streams");
    let weights = IntegrationMethod::Exact.weights_for_bins(stream.bins(), Observer::Cie1931.cmf(), None);
    let [a, b] = [Accumulation::F64, Accumulation::F32].map(|accumulation| {
        let kernel = PixelIntegrator::new(&weights, accumulation);
        let (_, _, paths) = stream.integrate_counting(&kernel, &mut |_| std::ops::ControlFlow::Continue(())).unwrap();
        paths
    });
    assert_eq!(a, b);
    a
}

#[test]
fn band_planes_integrate_to_the_same_bits_for_any_band_count_and_width() {
    let dir = tempfile::tempdir().unwrap();
    // 7 bands (fewer than the kernel's 8 lanes), 17 (a tail of one), 31 and 81; widths that are
    // not a multiple of the planar kernel's tile; scanlines and tiles (partial ones at the right
    // and bottom edges), uncompressed (one scanline a block) and ZIP (16).
    let cases = [(7, (131, 5)), (17, (300, 3)), (31, (257, 4)), (81, (129, 2))];
    for (k, (count, size)) in cases.into_iter().enumerate() {
        for compression in [Compression::Uncompressed, Compression::ZIP16] {
            for blocks in [Blocks::ScanLines, Blocks::Tiles(Vec2(64, 3))] {
                let encoding = Encoding { compression, blocks, line_order: LineOrder::Increasing };
                let l = layer(size, plain_bands(count, size.0 * size.1, 40 + k as u64), encoding);
                let tiled = matches!(blocks, Blocks::Tiles(_));
                let path = write_layer(&dir.path().join(format!("p{count}-{compression:?}-{tiled}.exr")), l);
                assert_identical(&path, &OpenOptions::default());
                let paths = block_paths(&path);
                assert!(paths.planar > 0 && paths.interleaved == 0, "{}: {paths:?}", path.display());
            }
        }
    }
}

#[test]
fn the_planar_path_runs_for_plain_layers_and_not_for_bispectral_ones() {
    let dir = tempfile::tempdir().unwrap();
    let (size, n) = ((13, 11), 13 * 11);
    let zip = Encoding::SMALL_LOSSLESS;
    // A plain layer with RGB preview channels beside it, and the samples (emissive, polarised,
    // reflective): every block from planes. 13 rows in ZIP blocks of 16: one block.
    let mut channels = bands("S0.", &LAMBDAS, n, 50);
    channels.extend(["R", "G", "B"].map(|c| channel(c, values(n, 51))));
    let with_rgb = write_layer(&dir.path().join("rgb.exr"), layer(size, channels, zip));
    assert_eq!(block_paths(&with_rgb), spectone::core::formats::exr::BlockPaths { planar: 1, interleaved: 0 });
    for name in ["D65.exr", "Ohta1997.exr", "Polarised.exr", "cornell_box_31.exr"] {
        let paths = block_paths(&sample(name));
        assert!(paths.planar > 0 && paths.interleaved == 0, "{name}: {paths:?}");
    }
    // Bispectral: the kernel needs the reradiation terms of whole pixels, so blocks interleave.
    let mut channels = bands("T.", &LAMBDAS[..6], n, 52);
    channels.push(channel("T.400nm.550nm", values(n, 53).into_iter().map(f32::abs).collect()));
    let bispectral = write_layer(&dir.path().join("bispectral.exr"), layer(size, channels, zip));
    let stream = spectone::core::formats::exr::open_exr_stream(&bispectral, &ReadOptions::default()).unwrap().unwrap();
    let illuminant = Illuminant::D65.spectrum().unwrap();
    let kernel = spectone::core::spectral::bispectral::BispectralKernel::new(
        stream.bins(),
        stream.entries().unwrap(),
        spectone::core::spectral::cmf::Observer::Cie1931.cmf(),
        &illuminant,
    );
    let (_, _, paths) = stream.integrate_counting(&kernel, &mut |_| std::ops::ControlFlow::Continue(())).unwrap();
    assert_eq!(paths, spectone::core::formats::exr::BlockPaths { planar: 0, interleaved: 1 });
}

/// Where the offset table of a single-part file with `chunks` chunks starts: the first place
/// whose first entry points just past the table (OpenEXR file layout: headers, table, chunks).
fn offset_table_start(bytes: &[u8], chunks: usize) -> usize {
    let entry = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
    (8..bytes.len() - 8 * chunks).find(|&at| entry(at) == at + 8 * chunks).unwrap()
}

/// The error the streamed XYZ of `bytes` (written to `dir/name`) gives.
fn streamed_error(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    let source = match Source::open_with(&path, &options(CubeHolding::Streamed)) {
        Ok(source) => source,
        Err(e) => return e.to_string(),
    };
    match compute_xyz(&source, &XyzOptions::default()) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("{name}: a damaged file was read"),
    }
}

#[test]
fn a_damaged_offset_table_or_chunk_prefix_names_the_block_and_never_panics() {
    let dir = tempfile::tempdir().unwrap();
    // 40 rows in ZIP blocks of 16: three chunks, each read by its table entry.
    let size = (32, 40);
    let l = layer(size, plain_bands(7, size.0 * size.1, 70), Encoding::SMALL_LOSSLESS);
    let good = std::fs::read(write_layer(&dir.path().join("good.exr"), l)).unwrap();
    let table = offset_table_start(&good, 3);
    let entry =
        |bytes: &[u8], k: usize| u64::from_le_bytes(bytes[table + 8 * k..table + 8 * k + 8].try_into().unwrap());
    let with_entry = |k: usize, value: u64| {
        let mut bytes = good.clone();
        bytes[table + 8 * k..table + 8 * k + 8].copy_from_slice(&value.to_le_bytes());
        bytes
    };
    // Entries 0 and 1 swapped: block 1 (in file order) is not the chunk its entry stands for.
    let mut swapped = with_entry(0, entry(&good, 1));
    swapped[table + 8..table + 16].copy_from_slice(&entry(&good, 0).to_le_bytes());
    let e = streamed_error(dir.path(), "swapped.exr", &swapped);
    assert!(e.contains("block 1 of 3") && e.contains("the chunk holds y = 0"), "{e}");
    assert!(e.contains("but the offset table stands for y = 16 here"), "{e}");
    // An entry past the end of the file: the file ends before that block.
    let e = streamed_error(dir.path(), "past.exr", &with_entry(2, good.len() as u64 + 100));
    assert!(e.contains("block 3 of 3") && e.contains("the file ends before this block does"), "{e}");
    // An entry into the headers, and two entries at one byte: the table itself is refused.
    let e = streamed_error(dir.path(), "headers.exr", &with_entry(2, 10));
    assert!(e.contains("the offset table places a chunk at byte 10, before the chunks start"), "{e}");
    let e = streamed_error(dir.path(), "twice.exr", &with_entry(2, entry(&good, 1)));
    assert!(e.contains("the offset table places two chunks at byte"), "{e}");
    // A chunk that claims more bytes than its block can take.
    let mut huge = good.clone();
    let count_at = entry(&good, 0) as usize + 4;
    huge[count_at..count_at + 4].copy_from_slice(&i32::MAX.to_le_bytes());
    let e = streamed_error(dir.path(), "huge.exr", &huge);
    assert!(e.contains("block 1 of 3") && e.contains("the chunk claims 2147483647 bytes"), "{e}");
    // Every byte of the table and of the chunk prefixes set to 0xff, one at a time: an error or
    // a read, never a panic.
    let prefixes = (0..3).flat_map(|k| entry(&good, k) as usize..entry(&good, k) as usize + 8);
    for at in (table..table + 24).chain(prefixes) {
        let mut bytes = good.clone();
        bytes[at] = 0xff;
        let path = dir.path().join("one-byte.exr");
        std::fs::write(&path, &bytes).unwrap();
        if let Ok(source) = Source::open_with(&path, &options(CubeHolding::Streamed)) {
            let _ = compute_xyz(&source, &XyzOptions::default());
        }
    }
}

#[test]
fn chunks_with_gaps_between_them_and_out_of_order_read_as_the_same_image() {
    let dir = tempfile::tempdir().unwrap();
    // Three ZIP chunks, rewritten as chunk 0, 13 stray bytes, chunk 2, 7 stray bytes, chunk 1:
    // no chunk ends where the next begins, so the reader's one-call read of a chunk with its
    // prefix (which assumes it does) must see the prefix's byte count and read again.
    let size = (32, 40);
    let l = layer(size, plain_bands(7, size.0 * size.1, 70), Encoding::SMALL_LOSSLESS);
    let good_path = write_layer(&dir.path().join("good.exr"), l);
    let good = std::fs::read(&good_path).unwrap();
    let table = offset_table_start(&good, 3);
    let entry = |k: usize| u64::from_le_bytes(good[table + 8 * k..table + 8 * k + 8].try_into().unwrap()) as usize;
    let chunk = |k: usize| &good[entry(k)..if k == 2 { good.len() } else { entry(k + 1) }];
    let mut gapped = good[..entry(0)].to_vec();
    let place = |bytes: &mut Vec<u8>, k: usize, stray: usize| {
        let at = bytes.len() as u64;
        bytes[table + 8 * k..table + 8 * k + 8].copy_from_slice(&at.to_le_bytes());
        bytes.extend_from_slice(chunk(k));
        bytes.extend(std::iter::repeat_n(0xa5, stray));
    };
    place(&mut gapped, 0, 13);
    place(&mut gapped, 2, 7);
    place(&mut gapped, 1, 0);
    let gapped_path = dir.path().join("gapped.exr");
    std::fs::write(&gapped_path, &gapped).unwrap();
    let xyz = |path: &Path| {
        let source = Source::open_with(path, &options(CubeHolding::Streamed)).unwrap();
        let stage = compute_xyz(&source, &XyzOptions::default()).unwrap();
        stage.xyz.data().iter().map(|p| p.map(f32::to_bits)).collect::<Vec<_>>()
    };
    assert!(xyz(&gapped_path) == xyz(&good_path), "the gapped file's XYZ differs");
}
