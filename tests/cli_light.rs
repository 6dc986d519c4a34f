//! `spectone render` with `--illuminant`, `--adapt` and `--white-balance`: what the PNG's text
//! chunks record, that adaptation keeps the ColorChecker's white patch neutral, and the errors
//! for a bad white.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::path::Path;

fn png_text(path: &Path, key: &str) -> Option<String> {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let reader = decoder.read_info().unwrap();
    reader.info().uncompressed_latin1_text.iter().find(|t| t.keyword == key).map(|t| t.text.clone())
}

/// Pixel (`col`, `row`) of an 8-bit PNG.
fn pixel(path: &Path, col: u32, row: u32) -> [u8; 3] {
    image::open(path).unwrap().to_rgb8().get_pixel(col, row).0
}

#[test]
fn the_illuminant_and_the_adaptation_are_recorded_and_keep_white_white() {
    let dir = tempfile::tempdir().unwrap();
    let chart = common::sample("Ohta1997.exr");
    let adapted = dir.path().join("f11.png");
    let plain = dir.path().join("f11_none.png");
    let render = |out: &Path, extra: &[&str]| {
        let mut args: Vec<std::ffi::OsString> =
            vec!["render".into(), chart.clone().into(), "--illuminant".into(), "f11".into()];
        args.extend(extra.iter().map(|a| a.into()));
        args.extend(["-o".into(), out.as_os_str().to_owned()]);
        common::run_ok(&args);
    };
    render(&adapted, &[]);
    render(&plain, &["--adapt", "none"]);
    assert_eq!(png_text(&adapted, "illuminant").as_deref(), Some("f11"));
    assert_eq!(png_text(&adapted, "adaptation").as_deref(), Some("bradford"));
    assert_eq!(png_text(&adapted, "observer").as_deref(), Some("1931"));
    assert_eq!(png_text(&adapted, "white balance").as_deref(), Some("none"));
    // F11's white for the 1931 observer (CIE 015: x = 0.3805, y = 0.3769) over the chart's bands.
    let white = png_text(&adapted, "source white xy").unwrap();
    let xy: Vec<f64> = white.split(',').map(|v| v.parse().unwrap()).collect();
    assert!((xy[0] - 0.3805).abs() < 5e-3 && (xy[1] - 0.3769).abs() < 5e-3, "{white}");
    assert_eq!(png_text(&plain, "adaptation").as_deref(), Some("none"));
    // The white patch (bottom left): neutral when adapted, warm without.
    let spread = |p: [u8; 3]| p.iter().max().unwrap() - p.iter().min().unwrap();
    let (a, n) = (pixel(&adapted, 0, 3), pixel(&plain, 0, 3));
    assert!(spread(a) <= 3, "adapted white patch {a:?}");
    assert!(n[0] > n[2] + 10, "unadapted white patch under F11 {n:?}");
}

#[test]
fn a_white_balance_outside_the_image_or_unparseable_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.png");
    let run =
        |wb: &str| common::spectone(&["render", "--size", "16x8", "--white-balance", wb, "-o", out.to_str().unwrap()]);
    let outside = run("20,3");
    assert!(!outside.status.success());
    assert!(common::stderr(&outside).contains("outside the 16×8 image"), "{}", common::stderr(&outside));
    let bad = run("0.3,0.3,0.3");
    assert!(!bad.status.success());
    assert!(common::stderr(&bad).contains("expected x,y"), "{}", common::stderr(&bad));
    let ok = run("d50");
    assert!(ok.status.success(), "{}", common::stderr(&ok));
    // D50's white for the 1931 observer (CIE 015: x = 0.3457, y = 0.3585) is the white adapted from.
    let white = png_text(&out, "source white xy").unwrap();
    let xy: Vec<f64> = white.split(',').map(|v| v.parse().unwrap()).collect();
    assert!((xy[0] - 0.3457).abs() < 2e-4 && (xy[1] - 0.3585).abs() < 2e-4, "{white}");
    assert!(png_text(&out, "white balance").unwrap().starts_with("0.345"), "the balance is recorded as its xy");
}
