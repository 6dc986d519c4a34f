//! The `EV` attribute of a spectral EXR is applied as exposure (XYZ × 2^EV before the tone map),
//! `--exposure` overrides it, `--k auto` is chosen on the exposed image, and `spectone xyz`
//! stays physical. Checked on synthetic files against a hand-computed pixel.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use common::spectone;
use std::path::{Path, PathBuf};

use exr::image::{AnyChannel, AnyChannels, Encoding, Image, Layer};
use exr::meta::attribute::{AttributeValue, Text};
use exr::meta::header::LayerAttributes;
use exr::prelude::{FlatSamples, SmallVec, WritableImage};
use spectone::core::source::{OpenOptions, Opened};

fn ok(args: &[&str]) -> String {
    let out = spectone(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// A 2×1 emissive file: bands at 500 and 600 nm (bins [450, 550] and [550, 650] by the
/// midpoint rule), pixel 0 = 1 W·m⁻²·sr⁻¹·nm⁻¹ in both, pixel 1 = 0.25; `EV` as given.
fn write_file(dir: &Path, name: &str, ev: Option<AttributeValue>) -> PathBuf {
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = ["S0.500,0nm", "S0.600,0nm"]
        .into_iter()
        .map(|n| AnyChannel::new(Text::from(n), FlatSamples::F32(vec![1.0, 0.25])))
        .collect();
    let mut attributes = LayerAttributes::default();
    attributes.other.insert(Text::from("spectralLayoutVersion"), AttributeValue::Text(Text::from("1.0")));
    if let Some(ev) = ev {
        attributes.other.insert(Text::from("EV"), ev);
    }
    let layer = Layer::new((2, 1), attributes, Encoding::SMALL_LOSSLESS, AnyChannels::sort(channels));
    let path = dir.join(name);
    Image::from_layer(layer).write().to_file(&path).unwrap();
    path
}

fn pixels(path: &Path) -> Vec<u8> {
    image::open(path).unwrap().to_rgb8().into_raw()
}

fn png_text(path: &Path, key: &str) -> Option<String> {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let reader = decoder.read_info().unwrap();
    let info = reader.info();
    info.uncompressed_latin1_text.iter().find(|t| t.keyword == key).map(|t| t.text.clone())
}

/// The page's formulas in plain f64: XYZ × 2^ev, tone map, seed matrix (column-major reading),
/// clamp, ·255.
fn oracle(radiance: f64, ev: f64, k: f64) -> [u8; 3] {
    let xyz = common::trapezoid_xyz(&common::cie_1931_table(), 450.0, 650.0);
    let [x, y, z] = xyz.map(|v| radiance * v * ev.exp2());
    let s = k / (1.0 + k * y);
    let t = [x * s, y * s, z * s];
    let m = [[2.5623, -1.1661, -0.3962], [-1.0215, 1.9778, 0.0437], [0.0752, -0.2562, 1.1810]];
    m.map(|row| {
        let v = row[0] * t[0] + row[1] * t[1] + row[2] * t[2];
        (v.clamp(0.0, 1.0) * 255.0).round() as u8
    })
}

fn assert_near(got: &[u8], want: [u8; 3], what: &str) {
    for (g, w) in got.iter().zip(want) {
        assert!(g.abs_diff(w) <= 1, "{what}: got {got:?}, want {want:?}");
    }
}

#[test]
fn the_files_ev_is_read_as_float_or_as_the_reference_writers_text() {
    let dir = tempfile::tempdir().unwrap();
    let open = |p: &Path| Opened::open(p, &OpenOptions::default(), &mut |_| std::ops::ControlFlow::Continue(()));
    let float = write_file(dir.path(), "f.exr", Some(AttributeValue::F32(2.0)));
    assert_eq!(open(&float).unwrap().exposure.stops(), 2.0);
    // afichet/spectral-exr writes `EV` as a string (std::to_string).
    let text = write_file(dir.path(), "t.exr", Some(AttributeValue::Text(Text::from("-1.500000"))));
    assert_eq!(open(&text).unwrap().exposure.stops(), -1.5);
    let none = write_file(dir.path(), "n.exr", None);
    assert_eq!(open(&none).unwrap().exposure.stops(), 0.0);
}

#[test]
fn render_applies_the_files_ev_before_the_tone_map() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_file(dir.path(), "ev2.exr", Some(AttributeValue::F32(2.0)));
    let f = file.to_str().unwrap();
    let out = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let k = "1e-5";

    let shown = out("ev_file.png");
    let stdout = ok(&["render", f, "--k", k, "--explain", "-o", &shown]);
    assert!(stdout.contains("stage: exposure (+2 EV, folded into k) + tone (k = 1e-5)"), "{stdout}");
    assert!(
        stdout.contains("exposure +2 EV from the file's EV attribute: XYZ × 4.0000 before the tone map"),
        "{stdout}"
    );
    let got = pixels(Path::new(&shown));
    assert_near(&got[..3], oracle(1.0, 2.0, 1e-5), "pixel 0 at +2 EV");
    assert_near(&got[3..], oracle(0.25, 2.0, 1e-5), "pixel 1 at +2 EV");
    assert_eq!(png_text(Path::new(&shown), "exposure EV").as_deref(), Some("+2"));

    // +2 EV is k × 4 exactly (a power of two): the same bytes as the unexposed file at 4k.
    let unexposed_4k = out("unexposed_4k.png");
    ok(&["render", f, "--exposure", "0", "--k", "4e-5", "-o", &unexposed_4k]);
    assert_eq!(pixels(Path::new(&unexposed_4k)), got);

    // --exposure overrides the file, and the difference is visible.
    let plain = out("plain.png");
    let stdout = ok(&["render", f, "--exposure", "0", "--k", k, "--explain", "-o", &plain]);
    assert!(stdout.contains("skipped: exposure (0 EV from --exposure)"), "{stdout}");
    assert!(!stdout.contains("stage: exposure"), "{stdout}");
    assert_near(&pixels(Path::new(&plain))[..3], oracle(1.0, 0.0, 1e-5), "pixel 0 unexposed");
    assert_ne!(pixels(Path::new(&plain)), got);
    let minus = out("minus.png");
    let stdout = ok(&["render", f, "--exposure", "-1", "--k", k, "-o", &minus]);
    assert!(
        stdout.contains("exposure -1 EV from --exposure: XYZ × 0.5000 before the tone map (the file asks for +2 EV)")
    );
    assert_near(&pixels(Path::new(&minus))[..3], oracle(1.0, -1.0, 1e-5), "pixel 0 at -1 EV");
}

#[test]
fn auto_k_is_chosen_on_the_exposed_image() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_file(dir.path(), "ev3.exr", Some(AttributeValue::F32(3.0)));
    let f = file.to_str().unwrap();
    let exposed = dir.path().join("a.png");
    let plain = dir.path().join("b.png");
    let auto_k = |stdout: &str| -> f64 {
        let line = stdout.lines().find(|l| l.starts_with("k auto: ")).unwrap();
        line["k auto: ".len()..].split(' ').next().unwrap().parse().unwrap()
    };
    let k_exposed = auto_k(&ok(&["render", f, "--k", "auto", "-o", exposed.to_str().unwrap()]));
    let k_plain = auto_k(&ok(&["render", f, "--exposure", "0", "--k", "auto", "-o", plain.to_str().unwrap()]));
    assert!((k_exposed * 8.0 / k_plain - 1.0).abs() < 1e-12, "{k_exposed} vs {k_plain}");
    assert_eq!(pixels(&exposed), pixels(&plain));
}

#[test]
fn xyz_writes_the_physical_values_whatever_the_ev() {
    let dir = tempfile::tempdir().unwrap();
    let with = write_file(dir.path(), "with.exr", Some(AttributeValue::F32(5.0)));
    let without = write_file(dir.path(), "without.exr", None);
    let a = dir.path().join("a_xyz.exr");
    let b = dir.path().join("b_xyz.exr");
    let stdout = ok(&["xyz", with.to_str().unwrap(), "-o", a.to_str().unwrap()]);
    assert!(stdout.contains("the file's EV attribute (+5 EV) is not applied: these are the physical values"));
    ok(&["xyz", without.to_str().unwrap(), "-o", b.to_str().unwrap()]);
    let y = |p: &Path| {
        let image = exr::prelude::read_first_flat_layer_from_file(p).unwrap();
        let channel = image.layer_data.channel_data.list.iter().find(|c| c.name.eq("Y")).unwrap();
        channel.sample_data.values_as_f32().collect::<Vec<f32>>()
    };
    assert_eq!(y(&a), y(&b));
    let want = common::trapezoid_xyz(&common::cie_1931_table(), 450.0, 650.0)[1];
    assert!((f64::from(y(&a)[0]) / want - 1.0).abs() < 1e-6, "{} vs {want}", y(&a)[0]);
}

#[test]
fn a_non_finite_ev_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_file(dir.path(), "nan.exr", Some(AttributeValue::F32(f32::NAN)));
    let out = spectone(&["render", file.to_str().unwrap(), "-o", dir.path().join("x.png").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!(
            "{}: attribute `EV`: exposure NaN EV is not a finite number of stops within ±64",
            file.display()
        )),
        "{err}"
    );
    assert!(!dir.path().join("x.png").exists());
    let bad = spectone(&["render", "seed", "--exposure", "inf", "-o", dir.path().join("y.png").to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("exposure inf EV is not a finite number of stops within ±64"));
}
