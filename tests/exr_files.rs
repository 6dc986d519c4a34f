//! Spectral OpenEXR reading: the real samples in `assets/samples/` (values cross-checked with the
//! OpenEXR 3.5.3 Python bindings and numpy), synthetic files written here with the `exr` crate
//! for every layout variant, every bad-input case with its exact error text, and a replay of
//! deterministically mutated sample files that must never panic.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use common::{close, sample};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use exr::image::{AnyChannel, AnyChannels, Encoding, Image, Layer};
use exr::math::Vec2;
use exr::meta::attribute::{Chromaticities, IntegerBounds, Text};
use exr::meta::header::{ImageAttributes, LayerAttributes};
use exr::prelude::{f16, Blocks, Compression, FlatSamples, LineOrder, SmallVec, WritableImage};

use spectone::core::formats::exr::{
    read_exr, read_exr_bytes, read_exr_with_progress, ExrContent, ExrError, ExrImage, LayoutKind, ReadOptions,
};
use spectone::core::pipeline::{compute_xyz, XyzOptions};
use spectone::core::readable::OverMemoryLimit;
use spectone::core::source::{OpenOptions, Opened, Source};
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::illuminant::Illuminant;

fn read(path: &Path) -> ExrImage {
    read_exr(path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn xyz_of(source: &Source) -> Vec<[f32; 3]> {
    compute_xyz(source, &XyzOptions::default()).unwrap().xyz.data().to_vec()
}

/// Band `b` of pixel (x, y) of a cube.
/// (As f64, so the f32 samples compare exactly with the Python bindings' printed values.)
fn value(image: &spectone::core::spectral::image::SpectralImage, x: usize, y: usize, b: usize) -> f64 {
    f64::from(image.pixel(x, y).unwrap()[b])
}

// ---------------------------------------------------------------- real samples

#[test]
fn d65_sample_is_emissive_with_97_half_bands() {
    let img = read(&sample("D65.exr"));
    assert_eq!(img.info.kind, LayoutKind::Emissive { polarised: false });
    assert_eq!(img.info.pixel_types, ["HALF"]);
    assert_eq!(img.info.ev, Some(15.745606422424316));
    assert_eq!(img.info.emissive_units.as_deref(), Some("W.m^-2.sr^-1"));
    let ExrContent::Emissive { s0, stokes } = &img.content else { panic!("emissive") };
    assert!(stokes.is_empty());
    let bins = s0.bins().as_slice();
    assert_eq!(bins.len(), 97);
    assert_eq!((bins[0].centre(), bins[96].centre()), (300.0, 780.0));
    // OpenEXR python: S0.300,0nm = 0.034088134765625, S0.555,0nm = 102.0, S0.780,0nm = 63.375.
    assert_eq!(value(s0, 0, 0, 0), 0.034088134765625);
    assert_eq!(value(s0, 0, 0, 51), 102.0);
    assert_eq!(value(s0, 0, 0, 96), 63.375);
    // numpy, exact bin integrals of the 1 nm CIE 1931 table × 683 (bins at the centres' midpoints).
    let xyz = xyz_of(&Source::Spectral(s0.clone()))[0];
    for (g, w) in xyz.iter().zip([6860138.554059981, 7217706.337532443, 7858965.169184467]) {
        close(f64::from(*g), w, 2e-6, "D65 XYZ");
    }
    // README check value (plain sum): xy = (0.31271, 0.32901).
    let sum: f32 = xyz.iter().sum();
    close(f64::from(xyz[0] / sum), 0.31271, 1e-4, "x");
    close(f64::from(xyz[1] / sum), 0.32901, 1e-4, "y");
}

#[test]
fn ohta_sample_is_a_reflective_colour_checker() {
    let img = read(&sample("Ohta1997.exr"));
    assert_eq!(img.info.kind, LayoutKind::Reflective);
    assert_eq!(img.info.emissive_units, None);
    let ExrContent::Reflective(r) = &img.content else { panic!("reflective") };
    assert_eq!((r.width(), r.height(), r.bins().len()), (6, 4, 16));
    // OpenEXR python: T.400,0nm / T.560,0nm / T.700,0nm at (0,0), (5,3), (0,3).
    for ((x, y), want) in [
        ((0, 0), [0.06500244140625, 0.08697509765625, 0.281982421875]),
        ((5, 3), [0.035003662109375, 0.032989501953125, 0.032012939453125]),
        ((0, 3), [0.408935546875, 0.88720703125, 0.88818359375]),
    ] {
        assert_eq!([value(r, x, y, 0), value(r, x, y, 8), value(r, x, y, 15)], want, "pixel ({x},{y})");
    }
    // numpy: exact ∫ R·D65·c̄ / ∫ ȳ·D65 over bins [c−10, c+10]; the README's plain-sum check
    // values agree to about 0.006.
    let xyz = xyz_of(&Source::Spectral(r.clone()));
    for ((x, y), want) in [
        ((0, 0), [0.1095478400240347, 0.0971434680854618, 0.06056607124608456]),
        ((1, 0), [0.38072404851584024, 0.3560436097667526, 0.25931155196174627]),
        ((0, 3), [0.8407201399054196, 0.8873189209207738, 0.9521913875238701]),
        ((3, 3), [0.19291891694507626, 0.20298320570830786, 0.22124541781797424]),
        ((5, 3), [0.031768134368373765, 0.033453152337136194, 0.037940838551333414]),
    ] {
        for (g, w) in xyz[y * 6 + x].iter().zip(want) {
            close(f64::from(*g), w, 1e-5, "Ohta XYZ");
        }
    }
}

#[test]
fn polarised_sample_keeps_all_four_stokes_components() {
    let img = read(&sample("Polarised.exr"));
    assert_eq!(img.info.kind, LayoutKind::Emissive { polarised: true });
    assert_eq!(img.info.pixel_types, ["FLOAT"]);
    let ExrContent::Emissive { s0, stokes } = &img.content else { panic!("emissive") };
    assert_eq!(stokes.iter().map(|(c, _)| *c).collect::<Vec<_>>(), [1, 2, 3]);
    assert_eq!(s0.bins().len(), 8);
    // OpenEXR python: S0.400 and S0.560 at (16,16) and (0,31), S1.560 at (16,16).
    assert_eq!(value(s0, 16, 16, 0), 0.38581568002700806);
    assert_eq!(value(s0, 16, 16, 4), 0.6806126236915588);
    assert_eq!(value(s0, 0, 31, 0), 0.22292619943618774);
    assert_eq!(value(&stokes[0].1, 16, 16, 4), -0.043530967086553574);
    assert_eq!(value(&stokes[2].1, 16, 16, 7), 0.0);
    let xyz = xyz_of(&Source::Spectral(s0.clone()))[16 * 32 + 16];
    for (g, w) in xyz.iter().zip([53420.26355806741, 51557.00204367106, 43018.051416990485]) {
        close(f64::from(*g), w, 1e-5, "Polarised XYZ");
    }
}

#[test]
fn cornell_box_matches_the_reference_xyz_per_pixel() {
    let img = read(&sample("cornell_box_31.exr"));
    let ExrContent::Emissive { s0, .. } = &img.content else { panic!("emissive") };
    assert_eq!((s0.width(), s0.height(), s0.bins().len()), (256, 256, 31));
    assert!(s0.bins().is_uniform());
    // OpenEXR python: (x=128, y=128) and (x=10, y=250) at 400, 550, 700 nm.
    assert_eq!(
        [value(s0, 128, 128, 0), value(s0, 128, 128, 15), value(s0, 128, 128, 30)],
        [0.020565403625369072, 0.0990297719836235, 0.12500306963920593]
    );
    assert_eq!(value(s0, 10, 250, 15), 0.08368436247110367);
    // The reference used trapezoids on the 1 nm table over bins whose edges are on that grid,
    // which is the exact integral of the piecewise-linear table: agreement to f32 rounding.
    let file = std::fs::File::open(sample("cornell_box_31.xyz.npy")).unwrap();
    let reference: Vec<f64> = npyz::NpyFile::new(std::io::BufReader::new(file)).unwrap().into_vec().unwrap();
    let xyz = xyz_of(&Source::Spectral(s0.clone()));
    assert_eq!(reference.len(), xyz.len() * 3);
    let mut worst = 0.0f64;
    for (p, r) in xyz.iter().zip(reference.chunks_exact(3)) {
        for c in 0..3 {
            let err = (f64::from(p[c]) - r[c]).abs() / (r[c].abs() + 1e-3);
            worst = worst.max(err);
        }
    }
    assert!(worst < 2e-6, "worst relative error {worst}");
    let centre = xyz[128 * 256 + 128];
    close(f64::from(centre[1]), 7141.06475696, 1e-6, "Y(128,128)");
}

#[test]
fn rgb_preview_channels_are_ignored_when_spectral_bands_exist() {
    // All samples have R,G,B previews; the spectral bands win.
    for name in ["D65.exr", "Ohta1997.exr", "Polarised.exr"] {
        let img = read(&sample(name));
        assert!(!matches!(img.content, ExrContent::Colour(_)), "{name}");
        assert!(img.info.channels.iter().any(|c| c.name == "R"));
    }
}

#[test]
fn progress_hook_reports_and_can_cancel() {
    let mut seen = Vec::new();
    read_exr_with_progress(&sample("cornell_box_31.exr"), &ReadOptions::default(), &mut |p| {
        seen.push(p);
        ControlFlow::Continue(())
    })
    .unwrap();
    assert!(seen.len() > 2 && seen.windows(2).all(|w| w[1] >= w[0]), "{seen:?}");
    let err =
        read_exr_with_progress(&sample("cornell_box_31.exr"), &ReadOptions::default(), &mut |_| ControlFlow::Break(()))
            .unwrap_err();
    assert!(matches!(err, ExrError::Cancelled { .. }), "{err}");
    assert!(err.to_string().ends_with("cornell_box_31.exr: reading was cancelled"), "{err}");
}

// ---------------------------------------------------------------- synthetic files

fn channel(name: &str, values: Vec<f32>) -> AnyChannel<FlatSamples> {
    AnyChannel::new(Text::from(name), FlatSamples::F32(values))
}

fn layer(size: (usize, usize), channels: Vec<AnyChannel<FlatSamples>>) -> Layer<AnyChannels<FlatSamples>> {
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = channels.into_iter().collect();
    Layer::new(size, LayerAttributes::default(), Encoding::SMALL_LOSSLESS, AnyChannels::sort(list))
}

fn write_one(dir: &Path, name: &str, layer: Layer<AnyChannels<FlatSamples>>) -> PathBuf {
    let path = dir.join(name);
    Image::from_layer(layer).write().to_file(&path).unwrap();
    path
}

fn constant(name: &str, pixels: usize, v: f32) -> AnyChannel<FlatSamples> {
    channel(name, vec![v; pixels])
}

fn open(path: &Path) -> Source {
    Source::open(path).unwrap_or_else(|e| panic!("{e}"))
}

fn err_text(path: &Path) -> String {
    let e = read_exr(path, &ReadOptions::default()).unwrap_err();
    e.to_string().replace(&format!("{}", path.display()), "FILE")
}

#[test]
fn bispectral_without_off_diagonal_terms_is_plain_reflectance() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_one(
        dir.path(),
        "diag.exr",
        layer((1, 1), vec![constant("T.500nm.500nm", 1, 0.5), constant("T.600nm", 1, 0.5)]),
    );
    let b = write_one(
        dir.path(),
        "refl.exr",
        layer((1, 1), vec![constant("T.500nm", 1, 0.5), constant("T.600nm", 1, 0.5)]),
    );
    assert!(matches!(open(&a), Source::Spectral(_)));
    let stage = compute_xyz(&open(&a), &XyzOptions::default()).unwrap();
    assert!(stage.skipped.iter().any(|s| s.starts_with("fluorescence")), "{:?}", stage.skipped);
    assert_eq!(xyz_of(&open(&a)), xyz_of(&open(&b)));
}

#[test]
fn bispectral_fluorescence_adds_the_reradiated_light() {
    // Bands 400 and 500 nm → bins [350, 450], [450, 550]; under E (1 per nm) input bin 0 gets
    // energy 90 (E starts at 360 nm). T(400 → 500) = 0.5 puts density 0.5·90/100 = 0.45 into
    // [450, 550]: ΔY = 0.45·∫_450^550 ȳ / ∫_360^830 ȳ; diagonal 0 everywhere.
    let dir = tempfile::tempdir().unwrap();
    let p = write_one(
        dir.path(),
        "fluo.exr",
        layer(
            (1, 1),
            vec![constant("T.400nm", 1, 0.0), constant("T.500nm", 1, 0.0), constant("T.400nm.500nm", 1, 0.5)],
        ),
    );
    let img = read(&p);
    assert_eq!(img.info.kind, LayoutKind::Bispectral);
    let source = open(&p);
    let options = XyzOptions { observer: Observer::Cie1931, illuminant: Illuminant::E, ..XyzOptions::default() };
    let stage = compute_xyz(&source, &options).unwrap();
    let cmf = Observer::Cie1931.cmf();
    let want = 0.45 * cmf.integral(450.0, 550.0)[1] / cmf.integral(360.0, 830.0)[1];
    close(f64::from(stage.xyz.data()[0][1]), want, 1e-6, "fluorescent Y");
    assert!(stage.stages[0].stage.contains("1 off-diagonal terms, 100.00% of Y"), "{}", stage.stages[0].stage);
}

#[test]
fn pixels_outside_the_data_window_are_zero() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("window.exr");
    let mut l = layer((2, 1), vec![constant("S0.500nm", 2, 3.0), constant("S0.600nm", 2, 4.0)]);
    l.attributes.layer_position = Vec2(1, 1);
    // Display window (-1, 0)–(2, 2): 4×3; the data window (1,1)–(2,1) maps to columns 2..3 of row 1.
    let image = Image::from_layers(ImageAttributes::new(IntegerBounds::new((-1, 0), (4, 3))), vec![l]);
    image.write().to_file(&path).unwrap();
    let img = read(&path);
    assert_eq!(img.info.display_window.to_string(), "(-1, 0)–(2, 2), 4×3");
    assert_eq!(img.info.data_window.to_string(), "(1, 1)–(2, 1), 2×1");
    let ExrContent::Emissive { s0, .. } = &img.content else { panic!() };
    assert_eq!((s0.width(), s0.height()), (4, 3));
    for row in 0..3 {
        for col in 0..4 {
            let want = if row == 1 && col >= 2 { [3.0, 4.0] } else { [0.0, 0.0] };
            assert_eq!(s0.pixel(col, row).unwrap(), want, "({col},{row})");
        }
    }
}

#[test]
fn frequency_units_become_wavelengths() {
    // λ = c/ν: 599,584916 THz = 500 nm, 499,654096666667 THz = 600 nm (c = 299 792 458 m/s).
    let dir = tempfile::tempdir().unwrap();
    let p = write_one(
        dir.path(),
        "hz.exr",
        layer((1, 1), vec![constant("S0.599,584916THz", 1, 1.0), constant("S0.4,99654096666667E+14Hz", 1, 2.0)]),
    );
    let img = read(&p);
    let ExrContent::Emissive { s0, .. } = &img.content else { panic!() };
    let centres: Vec<f64> = s0.bins().as_slice().iter().map(|b| b.centre()).collect();
    close(centres[0], 500.0, 1e-9, "500 nm");
    close(centres[1], 600.0, 1e-9, "600 nm");
    // Sorted by wavelength: the higher frequency is the shorter wavelength.
    assert_eq!(s0.pixel(0, 0).unwrap(), [1.0, 2.0]);
    let mut units = img.info.units.clone();
    units.sort();
    assert_eq!(units, ["Hz", "THz"]);
}

#[test]
fn layer_prefixes_need_a_choice_when_there_are_several() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_one(
        dir.path(),
        "layers.exr",
        layer(
            (1, 1),
            vec![
                constant("diffuse.S0.500,0nm", 1, 1.0),
                constant("diffuse.S0.600,0nm", 1, 1.0),
                constant("specular.S0.500,0nm", 1, 7.0),
                constant("specular.S0.600,0nm", 1, 8.0),
            ],
        ),
    );
    assert_eq!(err_text(&p), "FILE: several spectral layers: `diffuse`, `specular`; choose one by name");
    let options = ReadOptions { layer: Some("specular".into()), ..ReadOptions::default() };
    let img = read_exr(&p, &options).unwrap();
    assert_eq!(img.info.layer, "specular");
    let ExrContent::Emissive { s0, .. } = &img.content else { panic!() };
    assert_eq!(s0.pixel(0, 0).unwrap(), [7.0, 8.0]);
    let options = ReadOptions { layer: Some("glossy".into()), ..ReadOptions::default() };
    let e = read_exr(&p, &options).unwrap_err().to_string();
    assert!(e.ends_with("no spectral layer `glossy`; layers found: `diffuse`, `specular`"), "{e}");
    let via_source = Source::open_with(&p, &OpenOptions { layer: Some("diffuse".into()), ..OpenOptions::default() });
    assert!(matches!(via_source, Ok(Source::Spectral(_))));
}

#[test]
fn half_and_uint_samples_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let half = AnyChannel::new(Text::from("T.500nm"), FlatSamples::F16(vec![f16::from_f32(0.25); 4]));
    let uint = AnyChannel::new(Text::from("T.600nm"), FlatSamples::U32(vec![3; 4]));
    let p = write_one(dir.path(), "half.exr", layer((2, 2), vec![half, uint]));
    let img = read(&p);
    let mut types = img.info.pixel_types.clone();
    types.sort();
    assert_eq!(types, ["HALF", "UINT"]);
    let ExrContent::Reflective(r) = &img.content else { panic!() };
    assert_eq!(r.pixel(1, 1).unwrap(), [0.25, 3.0]);
}

#[test]
fn tiled_files_with_other_compressions_are_read() {
    let dir = tempfile::tempdir().unwrap();
    for (i, compression) in
        [Compression::PIZ, Compression::RLE, Compression::Uncompressed, Compression::ZIP1].into_iter().enumerate()
    {
        let values: Vec<f32> = (0..40 * 30).map(|v| v as f32).collect();
        let mut l = layer((40, 30), vec![channel("S0.500nm", values.clone()), channel("S0.510nm", values)]);
        l.encoding = Encoding { compression, blocks: Blocks::Tiles(Vec2(16, 16)), line_order: LineOrder::Increasing };
        let p = write_one(dir.path(), &format!("tiled{i}.exr"), l);
        let img = read(&p);
        assert!(img.info.tiled);
        let ExrContent::Emissive { s0, .. } = &img.content else { panic!() };
        assert_eq!(s0.pixel(39, 29).unwrap(), [1199.0, 1199.0], "{compression:?}");
        assert_eq!(s0.pixel(17, 2).unwrap(), [97.0, 97.0]);
    }
}

#[test]
fn several_parts_pick_the_spectral_one() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("parts.exr");
    let mut rgb = layer((2, 1), vec![constant("R", 2, 1.0), constant("G", 2, 1.0), constant("B", 2, 1.0)]);
    rgb.attributes.layer_name = Some(Text::from("preview"));
    let mut spectral = layer((2, 1), vec![constant("S0.500nm", 2, 5.0), constant("S0.600nm", 2, 6.0)]);
    spectral.attributes.layer_name = Some(Text::from("spectrum"));
    Image::from_layers(ImageAttributes::new(IntegerBounds::from_dimensions((2, 1))), vec![rgb, spectral])
        .write()
        .to_file(&path)
        .unwrap();
    let img = read(&path);
    assert_eq!(img.info.parts, 2);
    assert_eq!(img.info.layer, "spectrum");
    let ExrContent::Emissive { s0, .. } = &img.content else { panic!() };
    assert_eq!(s0.pixel(1, 0).unwrap(), [5.0, 6.0]);
}

#[test]
fn rgb_and_xyz_files_open_as_colour() {
    let dir = tempfile::tempdir().unwrap();
    let rgb = write_one(
        dir.path(),
        "rgb.exr",
        layer((1, 1), vec![constant("R", 1, 1.0), constant("G", 1, 1.0), constant("B", 1, 1.0)]),
    );
    // No chromaticities: Rec.709/D65, so RGB white is the D65 white with Y = 1:
    // X = 0.3127/0.3290 = 0.950456, Z = (1 − 0.3127 − 0.3290)/0.3290 = 1.089058.
    let Source::Colour(xyz) = open(&rgb) else { panic!("colour") };
    let p = xyz.pixel(0, 0).unwrap();
    close(f64::from(p[0]), 0.3127 / 0.3290, 1e-6, "X");
    close(f64::from(p[1]), 1.0, 1e-6, "Y");
    close(f64::from(p[2]), (1.0 - 0.3127 - 0.3290) / 0.3290, 1e-6, "Z");
    let x = write_one(
        dir.path(),
        "xyz.exr",
        layer((1, 1), vec![constant("X", 1, 0.2), constant("Y", 1, 0.3), constant("Z", 1, 0.4)]),
    );
    let Source::Colour(xyz) = open(&x) else { panic!("colour") };
    assert_eq!(xyz.pixel(0, 0), Some([0.2, 0.3, 0.4]));
    let stage = compute_xyz(&open(&x), &XyzOptions::default()).unwrap();
    assert!(stage.stages.is_empty());
    assert_eq!(stage.skipped, ["spectral integration (the image is already colour)"]);
}

// ---------------------------------------------------------------- bad input

#[test]
fn malformed_spectral_names_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    for (name, want) in [
        ("S0.nm", "FILE: channel `S0.nm`: the wavelength `nm` has no digits"),
        ("S0.,nm", "FILE: channel `S0.,nm`: the wavelength `,nm` has no digits"),
        ("T.Hz", "FILE: channel `T.Hz`: the wavelength `Hz` has no digits"),
        ("S0.55x0nm", "FILE: channel `S0.55x0nm`: `55x0n` is not a number (expected e.g. 550,0 or 5,5E+02)"),
    ] {
        let p =
            write_one(dir.path(), "bad.exr", layer((1, 1), vec![constant(name, 1, 1.0), constant("S0.600nm", 1, 1.0)]));
        assert_eq!(err_text(&p), want);
        std::fs::remove_file(p).unwrap();
    }
}

/// An RGB file (1×1, white) whose `chromaticities` attribute is `c`.
fn rgb_with_chromaticities(dir: &Path, name: &str, c: [f32; 8]) -> PathBuf {
    let mut image =
        Image::from_layer(layer((1, 1), vec![constant("R", 1, 1.0), constant("G", 1, 1.0), constant("B", 1, 1.0)]));
    let v = |i: usize| Vec2(c[i], c[i + 1]);
    image.attributes.chromaticities = Some(Chromaticities { red: v(0), green: v(2), blue: v(4), white: v(6) });
    let path = dir.join(name);
    image.write().to_file(&path).unwrap();
    path
}

#[test]
fn degenerate_chromaticities_are_refused_by_file_attribute_and_values() {
    let dir = tempfile::tempdir().unwrap();
    let d65 = [0.3127, 0.329];
    for (name, c, want) in [
        (
            "collinear.exr",
            [0.1, 0.1, 0.2, 0.2, 0.3, 0.3, d65[0], d65[1]],
            "FILE: attribute `chromaticities`: the primaries red (0.1, 0.1), green (0.2, 0.2), blue (0.3, 0.3) lie on one line, so they make no colour space",
        ),
        (
            "red_y0.exr",
            [0.64, 0.0, 0.3, 0.6, 0.15, 0.06, d65[0], d65[1]],
            "FILE: attribute `chromaticities`: red (0.64, 0) is not a chromaticity: x and y must be finite and y must not be 0",
        ),
        (
            "nan.exr",
            [f32::NAN, 0.33, 0.3, 0.6, 0.15, 0.06, d65[0], d65[1]],
            "FILE: attribute `chromaticities`: red (NaN, 0.33) is not a chromaticity: x and y must be finite and y must not be 0",
        ),
        (
            "white_y0.exr",
            [0.64, 0.33, 0.3, 0.6, 0.15, 0.06, 0.3127, 0.0],
            "FILE: attribute `chromaticities`: white (0.3127, 0) is not a chromaticity: x and y must be finite and y must not be 0",
        ),
        (
            "white_on_an_edge.exr",
            [0.64, 0.33, 0.3, 0.6, 0.15, 0.06, 0.225, 0.33],
            "FILE: attribute `chromaticities`: the white (0.225, 0.33) lies on the line through two primaries, so RGB (1, 1, 1) cannot be it",
        ),
    ] {
        let path = rgb_with_chromaticities(dir.path(), name, c);
        assert_eq!(err_text(&path), want, "{name}");
        // The command line: exit 1 with the same message, never the old panic (exit 101).
        let out_png = dir.path().join("out.png");
        for args in [vec!["info", path.to_str().unwrap()], vec!["render", path.to_str().unwrap(), "-o", out_png.to_str().unwrap()]] {
            let out = common::spectone_command().args(&args).output().unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr).replace(&path.display().to_string(), "FILE");
            assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
            assert!(stderr.contains(want), "{args:?}: {stderr}");
            assert!(!out_png.exists());
        }
    }
    // Valid but unusual: ACES AP0 (its blue has y < 0) opens.
    let ap0 =
        rgb_with_chromaticities(dir.path(), "ap0.exr", [0.7347, 0.2653, 0.0, 1.0, 0.0001, -0.077, 0.32168, 0.33767]);
    let Source::Colour(xyz) = open(&ap0) else { panic!("colour") };
    // RGB (1, 1, 1) is the white with Y = 1: X = 0.32168/0.33767.
    close(f64::from(xyz.pixel(0, 0).unwrap()[0]), 0.32168 / 0.33767, 1e-6, "AP0 white X");
}

#[test]
fn a_file_without_spectral_channels_lists_what_it_has() {
    let dir = tempfile::tempdir().unwrap();
    let p =
        write_one(dir.path(), "none.exr", layer((1, 1), vec![constant("depth", 1, 1.0), constant("alpha", 1, 1.0)]));
    assert_eq!(
        err_text(&p),
        "FILE: no spectral channels (S0.<λ>, T.<λ>, T.<λi>.<λo>) and no R,G,B or X,Y,Z; channels found: `alpha`, `depth`"
    );
}

#[test]
fn duplicate_wavelengths_and_single_bands_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_one(
        dir.path(),
        "dup.exr",
        layer((1, 1), vec![constant("S0.550nm", 1, 1.0), constant("S0.0,55um", 1, 1.0)]),
    );
    assert_eq!(err_text(&p), "FILE: channels `S0.0,55um` and `S0.550nm` have the same wavelength 550 nm");
    let p = write_one(dir.path(), "one.exr", layer((1, 1), vec![constant("S0.550nm", 1, 1.0)]));
    assert_eq!(err_text(&p), "FILE: only one spectral band (550 nm): a single band has no width to integrate over");
}

#[test]
fn stokes_without_s0_and_a_reradiation_named_twice_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_one(
        dir.path(),
        "s1.exr",
        layer((1, 1), vec![constant("S1.500nm", 1, 0.1), constant("S1.600nm", 1, 0.1)]),
    );
    assert_eq!(err_text(&p), "FILE: Stokes components S1–S3 without S0 (the intensity) cannot be shown");
    let terms = ["T.500nm", "T.600nm", "T.500nm.600nm", "T.0,5um.600nm"];
    let p = write_one(dir.path(), "twice.exr", layer((1, 1), terms.iter().map(|n| constant(n, 1, 0.5)).collect()));
    assert_eq!(err_text(&p), "FILE: two channels name the same reradiation 500 nm → 600 nm");
}

#[test]
fn bands_outside_the_cmf_range_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_one(
        dir.path(),
        "ir.exr",
        layer((1, 1), vec![constant("S0.1000nm", 1, 1.0), constant("S0.1,1um", 1, 1.0)]),
    );
    let e = compute_xyz(&open(&p), &XyzOptions::default()).unwrap_err().to_string();
    assert_eq!(
        e,
        "all 2 bands (950–1150 nm) lie outside the CIE 1931 2° colour-matching functions (360–830 nm); the image would be black"
    );
}

#[test]
fn nan_inf_and_negative_samples_are_counted() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_one(
        dir.path(),
        "nan.exr",
        layer(
            (4, 1),
            vec![
                channel("S0.500nm", vec![1.0, f32::NAN, -1.0, 1.0]),
                channel("S0.600nm", vec![1.0, 1.0, -2.0, f32::INFINITY]),
            ],
        ),
    );
    let stage = compute_xyz(&open(&p), &XyzOptions::default()).unwrap();
    assert_eq!((stage.report.nonfinite_pixels, stage.report.negative_samples), (2, 2));
    assert!(stage.xyz.data()[0][1].is_finite() && stage.xyz.data()[1][1].is_nan() && stage.xyz.data()[3][1].is_nan());
}

#[test]
fn oversized_files_are_refused_before_decoding() {
    let options = ReadOptions { layer: None, max_memory: 1_000_000 };
    // cornell: 256² px × 31 FLOAT channels decoded (8 126 464 B) + the 256²×31 f32 cube (8 126 464 B).
    let e = read_exr(&sample("cornell_box_31.exr"), &options).unwrap_err();
    assert!(
        matches!(e, ExrError::TooLarge { memory: OverMemoryLimit { needed: 16_252_928, limit: 1_000_000 }, .. }),
        "{e}"
    );
    assert!(e
        .to_string()
        .ends_with("cornell_box_31.exr: the image would need 15.5 MiB of memory, more than the limit of 976.6 KiB"));
    // The core states the figures; the command line adds the flag that changes the limit.
    let path = sample("cornell_box_31.exr");
    let out = common::spectone(&["info", path.to_str().unwrap(), "--max-memory", "1000000"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.trim_end().ends_with(
            "the image would need 15.5 MiB of memory, more than the limit of 976.6 KiB (raise it with --max-memory)"
        ),
        "{stderr}"
    );
}

#[test]
fn damaged_files_are_errors_not_panics() {
    let name = Path::new("x.exr");
    let opts = ReadOptions::default();
    let msg = |bytes: &[u8]| read_exr_bytes(bytes, name, &opts).unwrap_err().to_string();
    assert_eq!(msg(b""), "x.exr: not a valid OpenEXR file: reference to missing bytes");
    assert_eq!(
        msg(b"random bytes, not an exr file at all"),
        "x.exr: not a valid OpenEXR file: file identifier missing"
    );
    let ohta = std::fs::read(sample("Ohta1997.exr")).unwrap();
    let truncated = msg(&ohta[..ohta.len() - 300]);
    assert!(truncated.starts_with("x.exr: not a valid OpenEXR file: "), "{truncated}");
    let header_cut = msg(&ohta[..20_000]);
    assert_eq!(header_cut, "x.exr: not a valid OpenEXR file: reference to missing bytes");
    let missing = read_exr(Path::new("/nonexistent/file.exr"), &opts).unwrap_err();
    assert!(matches!(missing, ExrError::Io { .. }));
    assert_eq!(missing.to_string(), "/nonexistent/file.exr: cannot read the file");
    let cause = std::error::Error::source(&missing).map(|c| c.to_string()).unwrap_or_default();
    assert!(cause.contains("No such file"), "{cause}");
}

/// `bytes` with the `name` box2i header attribute's max corner set to `max`.
fn patch_box(bytes: &[u8], name: &str, max: (i32, i32)) -> Vec<u8> {
    let key = [name.as_bytes(), b"\0box2i\0"].concat();
    let at = bytes.windows(key.len()).position(|w| w == key).expect("attribute present") + key.len() + 4;
    let mut out = bytes.to_vec();
    out[at + 8..at + 12].copy_from_slice(&max.0.to_le_bytes());
    out[at + 12..at + 16].copy_from_slice(&max.1.to_le_bytes());
    out
}

#[test]
fn zero_sized_images_are_refused() {
    let ohta = std::fs::read(sample("Ohta1997.exr")).unwrap();
    let opts = ReadOptions::default();
    let msg = |bytes: &[u8]| read_exr_bytes(bytes, Path::new("z.exr"), &opts).unwrap_err().to_string();
    // OpenEXR windows are inclusive boxes, so an empty one can only be written as max < min.
    // The `exr` crate reads an inverted display window as the box between the two corners, and
    // refuses an inverted data window while decoding; neither panics.
    let inverted = read_exr_bytes(&patch_box(&ohta, "displayWindow", (-1, 3)), Path::new("z.exr"), &opts).unwrap();
    assert_eq!(inverted.info.display_window.to_string(), "(-1, 0)–(0, 3), 2×4");
    assert_eq!(
        msg(&patch_box(&ohta, "dataWindow", (5, -1))),
        "z.exr: not a valid OpenEXR file: compressed ZIP16 data (invalid: zlib-compressed data malformed)"
    );
    assert_eq!(
        msg(&patch_box(&ohta, "displayWindow", (i32::MIN, 3))),
        "z.exr: not a valid OpenEXR file: missing or invalid display window attribute"
    );
    // A .npy cube can be truly empty: shape (0, 4, 3).
    let dir = tempfile::tempdir().unwrap();
    let path = common::write_npy(dir.path(), "empty.npy", (0, 4, 3), &[]);
    let options = OpenOptions { wavelengths: Some(vec![500.0, 550.0, 600.0]), ..OpenOptions::default() };
    let e = Source::open_with(&path, &options).unwrap_err().to_string();
    assert_eq!(e.replace(&path.display().to_string(), "FILE"), "FILE: image size 4×0 has no pixels");
}

/// A little-endian f32 `.npy` file (NEP 1, version 1.0) of `shape`.
#[test]
fn npy_cubes_open_with_their_wavelengths() {
    let dir = tempfile::tempdir().unwrap();
    // H=1, W=2, B=3: pixel (0,0) = [1, 2, 3], pixel (1,0) = [4, 5, 6].
    let path = common::write_npy(dir.path(), "cube.npy", (1, 2, 3), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    let with =
        |w: Option<Vec<f64>>| Source::open_with(&path, &OpenOptions { wavelengths: w, ..OpenOptions::default() });
    let Ok(Source::Spectral(cube)) = with(Some(vec![500.0, 550.0, 600.0])) else { panic!("spectral") };
    assert_eq!((cube.width(), cube.height()), (2, 1));
    assert_eq!(cube.pixel(1, 0).unwrap(), [4.0, 5.0, 6.0]);
    assert_eq!(cube.bins().as_slice()[0].lo(), 475.0);
    let name = path.display().to_string();
    let text = |w| with(w).unwrap_err().to_string().replace(&name, "FILE");
    assert_eq!(text(None), "FILE: a .npy cube needs its band wavelengths");
    assert_eq!(text(Some(vec![500.0, 600.0])), "FILE: the cube has 3 bands but 2 wavelengths were given");
    assert_eq!(text(Some(vec![500.0, 600.0, 550.0])), "FILE: wavelengths must strictly increase");
}

#[test]
fn mutated_npy_cubes_never_panic() {
    // The same kinds of damage to a .npy cube, header included (its dict is Python literal text
    // that npyz parses): every case is Ok or Err, never a panic.
    let dir = tempfile::tempdir().unwrap();
    let values: Vec<f32> = (0..60).map(|v| v as f32 * 0.1).collect();
    let original = std::fs::read(common::write_npy(dir.path(), "cube.npy", (4, 3, 5), &values)).unwrap();
    let options = OpenOptions {
        wavelengths: Some(vec![400.0, 450.0, 500.0, 550.0, 600.0]),
        max_memory: 64 << 20,
        ..OpenOptions::default()
    };
    let mut rng = common::Rng(0x0bad_cafe_f00d_1234);
    let path = dir.path().join("mutated.npy");
    let mut opened = 0;
    for case in 0..300 {
        let mut bytes = original.clone();
        match case % 3 {
            // The 128-byte header: magic, version, length and the shape/dtype dict.
            0 => {
                for _ in 0..1 + rng.below(4) {
                    let i = rng.below(128);
                    bytes[i] = rng.next() as u8;
                }
            }
            1 => bytes.truncate(rng.below(bytes.len())),
            _ => {
                let i = rng.below(bytes.len());
                bytes[i] ^= 1 << rng.below(8);
            }
        }
        std::fs::write(&path, &bytes).unwrap();
        if let Ok(source) = Source::open_with(&path, &options) {
            let _ = compute_xyz(&source, &XyzOptions::default());
            opened += 1;
        }
    }
    assert!(opened > 0 && opened < 300, "some damage is harmless, some is not: {opened} opened");
}

#[test]
fn mutated_samples_never_panic() {
    // Byte flips, random bytes, truncations and zeroed runs of the three small samples and of a
    // file spectone wrote: every case must return (Ok or Err) without panicking, with a memory
    // limit so a corrupted size is refused instead of allocated.
    let options = ReadOptions { layer: None, max_memory: 256 << 20 };
    let mut rng = common::Rng(0x5eed_1234_abcd_ef01);
    let mut cases = 0;
    // Also a file as spectone writes it, with uneven bins in its `spectoneBins` text attribute.
    let dir = tempfile::tempdir().unwrap();
    let written = dir.path().join("uneven.exr");
    {
        use spectone::core::spectral::bins::Bins;
        use spectone::core::spectral::image::{Quantity, SpectralImage};
        let uneven = Bins::from_edges(&[400.0, 410.0, 435.5, 500.0]).unwrap();
        let values = (0..12).map(|v| v as f32).collect();
        let image = SpectralImage::new(2, 2, uneven, Quantity::Radiance, values).unwrap();
        spectone::core::formats::exr::write::write_spectral_exr(
            &image,
            &written,
            spectone::core::formats::exr::write::WriteOptions::default(),
        )
        .unwrap();
    }
    for name in ["D65.exr", "Ohta1997.exr", "Polarised.exr", "uneven.exr"] {
        let original = std::fs::read(if name == "uneven.exr" { written.clone() } else { sample(name) }).unwrap();
        for case in 0..120 {
            let mut bytes = original.clone();
            match case % 4 {
                0 => {
                    for _ in 0..1 + rng.below(8) {
                        let i = rng.below(bytes.len());
                        bytes[i] ^= 1 << rng.below(8);
                    }
                }
                1 => {
                    // Damage the header or the offset table, where sizes and offsets live.
                    let end = bytes.len().min(40_000);
                    for _ in 0..1 + rng.below(4) {
                        let i = rng.below(end);
                        bytes[i] = rng.next() as u8;
                    }
                }
                2 => bytes.truncate(rng.below(bytes.len())),
                _ => {
                    let start = rng.below(bytes.len());
                    let len = rng.below(64).min(bytes.len() - start);
                    bytes[start..start + len].fill(0);
                }
            }
            let result = read_exr_bytes(&bytes, Path::new(name), &options);
            if let Ok(image) = result {
                // Whatever was read must also integrate without panicking.
                let _ = compute_xyz(&Source::from(image.content), &XyzOptions::default());
            }
            cases += 1;
        }
    }
    assert_eq!(cases, 480);
}

#[test]
fn convert_and_xyz_write_readable_files() {
    use spectone::core::formats::exr::write::{write_spectral_exr, write_xyz_exr, WriteOptions};
    use spectone::core::spectral::bins::Bins;
    use spectone::core::spectral::scene::SeedScene;
    let dir = tempfile::tempdir().unwrap();
    let seed = SeedScene::new(16, 8).unwrap();
    let bins = Bins::uniform(380.0, 800.0, 1.0).unwrap();
    let cube = seed.binned(&bins);
    let path = dir.path().join("seed.exr");
    write_spectral_exr(&cube, &path, WriteOptions::default()).unwrap();
    let e = write_spectral_exr(&cube, &path, WriteOptions::default()).unwrap_err().to_string();
    assert!(e.ends_with("seed.exr already exists"), "{e}");
    let back = read(&path);
    let ExrContent::Emissive { s0, .. } = back.content else { panic!() };
    assert_eq!(s0.bins(), cube.bins());
    assert_eq!(s0.data(), cube.data());
    let xyz = compute_xyz(&Source::Spectral(s0), &XyzOptions::default()).unwrap().xyz;
    let xyz_path = dir.path().join("xyz.exr");
    write_xyz_exr(&xyz, &xyz_path, WriteOptions::default()).unwrap();
    let Source::Colour(again) = open(&xyz_path) else { panic!("colour") };
    assert_eq!(again.data(), xyz.data());
}

#[test]
fn info_xyz_and_convert_work_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        let out = common::spectone_command().args(args).current_dir(dir.path()).output().unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let ohta = sample("Ohta1997.exr");
    let (code, info, _) = run(&["info", ohta.to_str().unwrap()]);
    assert_eq!(code, Some(0));
    for line in [
        "display window: (0, 0)–(5, 3), 6×4",
        "layout: reflective (T)",
        "pixel type: HALF",
        "bands: 16 from 390 to 710 nm (centres 400–700 nm), spacing uniform, 20 nm; reflectance (unitless)",
        "  spectralLayoutVersion = 1.0",
        "skipped: fluorescence (no off-diagonal bispectral terms)",
    ] {
        assert!(info.lines().any(|l| l == line), "missing `{line}` in\n{info}");
    }
    let (code, out, _) = run(&["convert", "seed", "--size", "8x4", "--bands", "380:800:1", "seed.exr"]);
    assert_eq!(code, Some(0), "{out}");
    let (code, info, _) = run(&["info", "seed.exr"]);
    assert_eq!(code, Some(0));
    let line = "  spectoneBins = 420 bins (nm): 380-381;381-382;382-383;…;799-800";
    assert!(info.lines().any(|l| l == line), "missing `{line}` in\n{info}");
    let (code, _, err) = run(&["convert", "seed", "--size", "8x4", "seed.exr"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("seed.exr already exists (use --force to overwrite)"), "{err}");
    let (code, _, _) = run(&["xyz", "seed.exr", "-o", "xyz.exr"]);
    assert_eq!(code, Some(0));
    let (code, info, _) = run(&["info", "xyz.exr"]);
    assert_eq!(code, Some(0));
    assert!(info.contains("layout: XYZ colour"), "{info}");
    let (code, _, err) = run(&["render", "missing.exr", "-o", "m.png"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("missing.exr: cannot read the file: No such file or directory"), "{err}");
}

#[test]
fn opening_a_source_reports_progress_and_can_be_cancelled() {
    // The viewer opens files through `Opened::open`: the fractions reach 1 in order,
    // and a `Break` ends the open with the EXR reader's Cancelled error, naming the file.
    let path = sample("cornell_box_31.exr");
    let mut seen = Vec::new();
    let opened = Opened::open(&path, &OpenOptions::default(), &mut |p| {
        seen.push(p);
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(opened.source.size(), (256, 256));
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{seen:?}");
    assert_eq!(seen.last().copied(), Some(1.0));
    let err = Opened::open(&path, &OpenOptions::default(), &mut |_| ControlFlow::Break(())).unwrap_err();
    assert!(matches!(err, spectone::core::source::SourceError::Exr(ExrError::Cancelled { .. })), "{err}");
    assert!(err.to_string().contains("cornell_box_31.exr"), "{err}");
}

// ---------------------------------------------------------------- spectone's bin limits

#[test]
fn non_contiguous_bins_round_trip_exactly() {
    use spectone::core::formats::exr::write::{write_spectral_exr, WriteOptions};
    use spectone::core::spectral::bins::Bins;
    use spectone::core::spectral::image::{Quantity, SpectralImage};
    // Midpoint edges would make these [352.5, 457.5] and [457.5, 562.5]; the attribute keeps them.
    let bins = Bins::from_limits([(400.0, 410.0), (500.0, 520.0)]).unwrap();
    // Pixel 0: 0 in [400, 410], 1 in [500, 520]; pixel 1: arbitrary values.
    let image = SpectralImage::new(2, 1, bins.clone(), Quantity::Radiance, vec![0.0, 1.0, 2.5, 0.75]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("gaps.exr");
    write_spectral_exr(&image, &path, WriteOptions::default()).unwrap();
    let back = read(&path);
    assert!(back.info.attributes.contains(&("spectoneBins".into(), "2 bins (nm): 400-410;500-520".into())));
    let ExrContent::Emissive { s0, .. } = back.content else { panic!("emissive") };
    assert_eq!(s0.bins(), &bins);
    assert_eq!(s0.data(), image.data());
    let xyz = xyz_of(&Source::Spectral(s0));
    assert_eq!(xyz, xyz_of(&Source::Spectral(image)));
    // A constant 1 per nm over [500, 520] nm: X, Y, Z = 683·∫_500^520 (x̄, ȳ, z̄).
    let want = common::trapezoid_xyz(&common::cie_1931_table(), 500.0, 520.0);
    for (g, w) in xyz[0].iter().zip(want) {
        close(f64::from(*g), w, 1e-6, "XYZ of 1 in [500, 520]");
    }
}

#[test]
fn uneven_reflective_and_bispectral_bins_round_trip_exactly() {
    use spectone::core::formats::exr::write::{write_bispectral_exr, write_spectral_exr, WriteOptions};
    use spectone::core::spectral::bins::Bins;
    use spectone::core::spectral::bispectral::BispectralImage;
    use spectone::core::spectral::image::{Quantity, SpectralImage};
    let dir = tempfile::tempdir().unwrap();
    // Uniform 8 nm bins from 380 to 800 end with a 4 nm bin [796, 800] (midpoints: [795, 801]).
    let bins = Bins::uniform(380.0, 800.0, 8.0).unwrap();
    let seed = spectone::core::spectral::scene::SeedScene::new(8, 4).unwrap().binned(&bins);
    let seed_path = dir.path().join("seed8.exr");
    write_spectral_exr(&seed, &seed_path, WriteOptions::default()).unwrap();
    let ExrContent::Emissive { s0, .. } = read(&seed_path).content else { panic!("emissive") };
    assert_eq!(s0.bins(), seed.bins());
    assert!(s0.data() == seed.data(), "pixel values differ");
    // Reflectance with limits that need all 17 digits.
    let odd = Bins::from_limits([(400.1, 400.1 + 1.0 / 3.0), (612.7, 700.0)]).unwrap();
    let reflectance = SpectralImage::new(1, 1, odd.clone(), Quantity::Reflectance, vec![0.25, 0.5]).unwrap();
    let refl_path = dir.path().join("odd.exr");
    write_spectral_exr(&reflectance, &refl_path, WriteOptions::default()).unwrap();
    let ExrContent::Reflective(r) = read(&refl_path).content else { panic!("reflective") };
    assert_eq!((r.bins(), r.data()), (&odd, reflectance.data()));
    assert_eq!(xyz_of(&Source::Spectral(r)), xyz_of(&Source::Spectral(reflectance)));
    // Bispectral: 400 → 600 nm reradiation over bins with a gap.
    let gaps = Bins::from_limits([(390.0, 410.0), (500.0, 505.0), (600.0, 640.0)]).unwrap();
    let diagonal = SpectralImage::new(1, 1, gaps.clone(), Quantity::Reflectance, vec![0.1, 0.2, 0.3]).unwrap();
    let image = BispectralImage::new(diagonal, vec![(0, 2)], vec![0.4]).unwrap();
    let bi_path = dir.path().join("bi.exr");
    write_bispectral_exr(&image, &bi_path, WriteOptions::default()).unwrap();
    let ExrContent::Bispectral(b) = read(&bi_path).content else { panic!("bispectral") };
    assert_eq!(b.diagonal().bins(), &gaps);
    assert_eq!(
        (b.diagonal().data(), b.entries(), b.values()),
        (image.diagonal().data(), image.entries(), image.values())
    );
    assert_eq!(xyz_of(&Source::Bispectral(b)), xyz_of(&Source::Bispectral(image)));
}

#[test]
fn a_bins_attribute_that_does_not_fit_the_channels_is_refused() {
    use exr::meta::attribute::AttributeValue;
    let dir = tempfile::tempdir().unwrap();
    let with_bins = |name: &str, bins: AttributeValue, channels: &[&str]| {
        let mut l = layer((1, 1), channels.iter().map(|c| constant(c, 1, 1.0)).collect());
        l.attributes.other.insert(Text::from("spectoneBins"), bins);
        write_one(dir.path(), name, l)
    };
    let text = |t: &str| AttributeValue::Text(Text::from(t));
    let two = ["S0.405nm", "S0.510nm"];
    for (name, bins, want) in [
        (
            "centre.exr",
            text("400-410;500-522"),
            "FILE: attribute `spectoneBins`: bin [500, 522] nm is centred on 511 nm, but channel `S0.510nm` is at 510 nm",
        ),
        (
            "count.exr",
            text("400-410"),
            "FILE: attribute `spectoneBins`: the number of bins (1) differs from the number of bands (2)",
        ),
        ("item.exr", text("400-410;500"), "FILE: attribute `spectoneBins`: `500` is not a bin `lo-hi` in nm"),
        (
            "overlap.exr",
            text("400-410;405-415"),
            "FILE: attribute `spectoneBins`: bands [400, 410] nm and [405, 415] nm overlap",
        ),
        ("type.exr", AttributeValue::F32(1.0), "FILE: attribute `spectoneBins` must be text such as `400-410;500-520`"),
    ] {
        assert_eq!(err_text(&with_bins(name, bins, &two)), want, "{name}");
    }
    // Each Stokes component must fit: S1 has a band the bins do not.
    let p = with_bins("stokes.exr", text("400-410;500-520"), &["S0.405nm", "S0.510nm", "S1.405nm", "S1.520nm"]);
    assert_eq!(
        err_text(&p),
        "FILE: attribute `spectoneBins`: bin [500, 520] nm is centred on 510 nm, but channel `S1.520nm` is at 520 nm"
    );
    // A fitting attribute gives even a single band its width.
    let p = with_bins("single.exr", text("500-520"), &["S0.510nm"]);
    let ExrContent::Emissive { s0, .. } = read(&p).content else { panic!("emissive") };
    assert_eq!(s0.bins().as_slice(), [spectone::core::spectral::bins::Bin::new(500.0, 520.0).unwrap()]);
}
