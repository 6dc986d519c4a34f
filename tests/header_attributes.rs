//! Hostile header attributes never crash the reader: a property test writes small EXRs (with the
//! `exr` crate) whose every attribute the reader interprets takes arbitrary values —
//! `chromaticities`, `EV`, the data and display windows, `emissiveUnits`,
//! `spectralLayoutVersion`, `spectoneBins` — and opens each file in process and with
//! `spectone info`.
//!
//! Properties: nothing panics; an error names the file; an error about an attribute names that
//! attribute, and is about one this case set; a file whose attributes are all well-formed (the
//! `good_*` strategies) opens; the command line exits 0 or 1, never 101.
//!
//! CI runs 48 cases (a few seconds); `PROPTEST_CASES=5000 cargo test --test header_attributes`
//! runs a long search.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::path::Path;

use exr::image::{AnyChannel, AnyChannels, Encoding, Image, Layer};
use exr::math::Vec2;
use exr::meta::attribute::{AttributeValue, Chromaticities, IntegerBounds, Text};
use exr::meta::header::{ImageAttributes, LayerAttributes};
use exr::prelude::{FlatSamples, SmallVec, WritableImage};
use proptest::prelude::*;

use spectone::core::source::{OpenOptions, Opened};

/// One case: the channels and every attribute the reader looks at.
#[derive(Debug, Clone)]
struct Case {
    /// R,G,B (true) or two emissive bands S0.500nm, S0.600nm (false).
    rgb: bool,
    /// Data window size (the pixels written) and position.
    data_size: (usize, usize),
    data_position: (i32, i32),
    /// Display window.
    display: (i32, i32, usize, usize),
    chromaticities: Option<[f32; 8]>,
    ev: Option<AttributeValue>,
    units: Option<AttributeValue>,
    version: Option<AttributeValue>,
    bins: Option<AttributeValue>,
    /// Whether every value came from a well-formed strategy.
    well_formed: bool,
}

/// A float from the awkward corners and from anywhere.
fn hostile_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f32::MIN_POSITIVE),
        Just(f32::MAX),
        Just(1e30),
        -2.0f32..2.0,
        any::<f32>(),
    ]
}

fn text(s: impl AsRef<str>) -> AttributeValue {
    AttributeValue::Text(Text::from(s.as_ref()))
}

/// A value of a type the reader does not want, or arbitrary text.
fn hostile_value() -> impl Strategy<Value = AttributeValue> {
    prop_oneof![
        "[ -~]{0,24}".prop_map(text),
        hostile_f32().prop_map(AttributeValue::F32),
        any::<f64>().prop_map(AttributeValue::F64),
        any::<i32>().prop_map(AttributeValue::I32),
        (any::<i32>(), any::<i32>()).prop_map(|(x, y)| AttributeValue::IntVec2(Vec2(x, y))),
        Just(AttributeValue::IntegerBounds(IntegerBounds::new((0, 0), (1, 1)))),
    ]
}

/// `spectoneBins` texts: near-valid ones (right count, shifted, reversed, overlapping) and noise.
fn hostile_bins() -> impl Strategy<Value = AttributeValue> {
    prop_oneof![
        Just(text("450-550;550-650")),
        Just(text("450-550")),
        Just(text("550-450;550-650")),
        Just(text("450-560;550-650")),
        Just(text("450-550;550-inf")),
        Just(text("NaN-550;550-650")),
        Just(text(";")),
        "[0-9.;e+-]{0,30}".prop_map(text),
        hostile_value(),
    ]
}

/// A window coordinate: small, or at the edges of i32.
fn coordinate() -> impl Strategy<Value = i32> {
    prop_oneof![
        12 => -4i32..4,
        1 => Just(i32::MIN),
        1 => Just(i32::MAX),
        1 => Just(i32::MIN / 2),
        1 => Just(i32::MAX / 2),
        1 => any::<i32>(),
    ]
}

/// A display-window side: small, large enough to be refused by the memory guard, or extreme.
fn side() -> impl Strategy<Value = usize> {
    prop_oneof![
        1 => Just(0usize),
        8 => 1usize..6,
        1 => Just(1 << 20),
        1 => Just(i32::MAX as usize),
        1 => Just(usize::MAX / 2),
    ]
}

fn hostile_case() -> impl Strategy<Value = Case> {
    (
        any::<bool>(),
        (1usize..4, 1usize..4),
        (coordinate(), coordinate()),
        (coordinate(), coordinate(), side(), side()),
        proptest::option::of(proptest::array::uniform8(hostile_f32())),
        proptest::option::of(hostile_value()),
        proptest::option::of(hostile_value()),
        proptest::option::of(hostile_value()),
        proptest::option::of(hostile_bins()),
    )
        .prop_map(|(rgb, data_size, data_position, display, chromaticities, ev, units, version, bins)| Case {
            rgb,
            data_size,
            data_position,
            display,
            chromaticities,
            ev,
            units,
            version,
            bins,
            well_formed: false,
        })
}

/// Attributes that must open: sRGB-like chromaticities, EV within ±64, text units and version,
/// bins centred on the bands, windows that overlap or not.
fn good_case() -> impl Strategy<Value = Case> {
    (
        any::<bool>(),
        (1usize..4, 1usize..4),
        (-3i32..3, -3i32..3),
        (-3i32..3, -3i32..3, 1usize..5, 1usize..5),
        proptest::option::of((-0.01f32..0.01, -0.01f32..0.01)),
        proptest::option::of(prop_oneof![
            (-64.0f32..64.0).prop_map(AttributeValue::F32),
            (-64i32..=64).prop_map(AttributeValue::I32),
            (-64.0f64..64.0).prop_map(|v| text(v.to_string())),
        ]),
        proptest::option::of("[ -~]{0,16}".prop_map(text)),
        any::<bool>(),
    )
        .prop_map(|(rgb, data_size, data_position, display, jitter, ev, units, bins)| Case {
            rgb,
            data_size,
            data_position,
            display,
            chromaticities: jitter.map(|(dx, dy)| [0.64 + dx, 0.33 + dy, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290]),
            ev,
            units,
            version: Some(text("1.0")),
            bins: bins.then(|| text("450-550;550-650")),
            well_formed: true,
        })
}

/// Writes a case to `path`; `None` when the `exr` crate itself refuses to write it (headers it
/// refuses to write it also refuses to read, so they are not the reader's to handle).
fn write(case: &Case, path: &Path) -> Option<()> {
    let pixels = case.data_size.0 * case.data_size.1;
    let names: &[&str] = if case.rgb { &["B", "G", "R"] } else { &["S0.500nm", "S0.600nm"] };
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> =
        names.iter().map(|n| AnyChannel::new(Text::from(*n), FlatSamples::F32(vec![0.5; pixels]))).collect();
    let mut layer_attributes =
        LayerAttributes { layer_position: Vec2(case.data_position.0, case.data_position.1), ..Default::default() };
    for (name, value) in [
        ("EV", &case.ev),
        ("emissiveUnits", &case.units),
        ("spectralLayoutVersion", &case.version),
        ("spectoneBins", &case.bins),
    ] {
        if let Some(value) = value {
            layer_attributes.other.insert(Text::from(name), value.clone());
        }
    }
    let layer = Layer::new(case.data_size, layer_attributes, Encoding::UNCOMPRESSED, AnyChannels::sort(channels));
    let (x, y, w, h) = case.display;
    let mut attributes = ImageAttributes::new(IntegerBounds::new((x, y), (w, h)));
    attributes.chromaticities = case.chromaticities.map(|c| Chromaticities {
        red: Vec2(c[0], c[1]),
        green: Vec2(c[2], c[3]),
        blue: Vec2(c[4], c[5]),
        white: Vec2(c[6], c[7]),
    });
    let image = Image::new(attributes, layer);
    // The writer may also panic on some extreme windows; that is the crate's, not the reader's.
    let written = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| image.write().to_file(path)));
    written.ok()?.ok()
}

/// The attributes a case sets, as the reader names them in messages.
fn attributes_set(case: &Case) -> Vec<&'static str> {
    let mut names = Vec::new();
    for (name, set) in [
        ("chromaticities", case.chromaticities.is_some()),
        ("EV", case.ev.is_some()),
        ("emissiveUnits", case.units.is_some()),
        ("spectralLayoutVersion", case.version.is_some()),
        ("spectoneBins", case.bins.is_some()),
    ] {
        if set {
            names.push(name);
        }
    }
    names
}

fn check(case: &Case) -> Result<(), TestCaseError> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.exr");
    if write(case, &path).is_none() {
        prop_assert!(!case.well_formed, "the exr crate refused a well-formed case: {case:?}");
        return Ok(());
    }
    let file = path.display().to_string();
    let options = OpenOptions { max_memory: 64 << 20, ..Default::default() };
    match Opened::open(&path, &options, &mut |_| std::ops::ControlFlow::Continue(())) {
        Ok(_) => {}
        Err(e) => {
            let message = e.to_string();
            prop_assert!(!case.well_formed, "a well-formed case was refused: {message}\n{case:?}");
            prop_assert!(message.starts_with(&file), "the error does not name the file: {message}");
            if let Some(rest) = message.split("attribute `").nth(1) {
                let named = rest.split('`').next().unwrap_or("");
                prop_assert!(
                    attributes_set(case).contains(&named),
                    "names `{named}`, which the case did not set: {message}"
                );
            }
        }
    }
    let out = common::spectone(&["info", &file]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    prop_assert!(matches!(out.status.code(), Some(0 | 1)), "exit {:?}: {stderr}", out.status.code());
    if out.status.code() == Some(1) {
        prop_assert!(stderr.contains(&file), "the CLI error does not name the file: {stderr}");
    }
    Ok(())
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(48)
}

/// Runs `strategy`'s cases through [`check`] on a thread with a 64 MiB stack: the nested
/// strategies of a debug build need more than a test thread's 2 MiB.
fn run_cases<S: Strategy<Value = Case> + Send + 'static>(strategy: S) {
    let config = ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() };
    let runner = std::thread::Builder::new().stack_size(64 << 20).spawn(move || {
        proptest::test_runner::TestRunner::new(config).run(&strategy, |case| check(&case)).map_err(|e| e.to_string())
    });
    let outcome = runner.expect("a test thread starts").join().expect("the runner reports failures, never panics");
    if let Err(failure) = outcome {
        panic!("{failure}");
    }
}

#[test]
fn hostile_header_attributes_never_panic() {
    run_cases(hostile_case());
}

#[test]
fn well_formed_header_attributes_open() {
    run_cases(good_case());
}
