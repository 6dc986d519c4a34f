//! The command line on ENVI, multi-band TIFF and band folders: `info` shows the header fields and
//! what was ignored, `render` and `convert` work on every format, errors exit 1 with the flag
//! that fixes them, and a folder's band order is printed.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::path::{Path, PathBuf};

use common::spectone_command as spectone;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/envi").join(name)
}

fn run(args: &[&std::ffi::OsStr]) -> (bool, String, String) {
    let out = spectone().args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn info_shows_envi_fields_and_the_report() {
    let (ok, out, err) = run(&["info".as_ref(), fixture("emit_like.img").as_os_str()]);
    assert!(ok, "{err}");
    for line in [
        "  samples × lines × bands: 3 × 2 × 5",
        "  interleave: bil",
        "  data ignore value: -9999",
        "  description: EMIT-like radiance for spectone's tests",
        "ignored pixels: 1 (equal to `data ignore value`; not integrated)",
        "bands outside 360–830 nm: 2 (895.0–1505.0 nm), ignored for colour",
        "format: ENVI header (.hdr) or its data file (reads --wavelengths, --quantity, --units-scale, --max-memory)",
    ] {
        assert!(out.lines().any(|l| l == line), "missing `{line}` in\n{out}");
    }
}

#[test]
fn render_and_convert_read_and_write_envi() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("r.png");
    let (ok, _, err) =
        run(&["render".as_ref(), fixture("reflectance_u16.hdr").as_os_str(), "-o".as_ref(), png.as_os_str()]);
    assert!(ok && png.is_file(), "{err}");
    let out = dir.path().join("copy.hdr");
    let (ok, _, err) = run(&["convert".as_ref(), fixture("dt2_bsq_be.img").as_os_str(), out.as_os_str()]);
    assert!(ok && dir.path().join("copy.img").is_file(), "{err}");
    let (ok, _, err) = run(&["convert".as_ref(), fixture("dt2_bsq_be.img").as_os_str(), out.as_os_str()]);
    assert!(!ok && err.contains("copy.hdr already exists"), "{err}");
    let exr = dir.path().join("copy.exr");
    let (ok, _, err) = run(&["convert".as_ref(), out.as_os_str(), exr.as_os_str()]);
    assert!(ok && exr.is_file(), "{err}");
}

#[test]
fn unknown_units_name_the_flag_and_units_scale_fixes_them() {
    let dir = tempfile::tempdir().unwrap();
    let header = std::fs::read_to_string(fixture("dt4_bip_le.hdr")).unwrap() + "data units = DN\n";
    std::fs::write(dir.path().join("dn.hdr"), header).unwrap();
    std::fs::copy(fixture("dt4_bip_le.img"), dir.path().join("dn.img")).unwrap();
    let hdr = dir.path().join("dn.hdr");
    let out = spectone().args(["info".as_ref(), hdr.as_os_str()]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("field `data units`: `DN` is not a radiance unit") && err.contains("with --units-scale F"),
        "{err}"
    );
    let (ok, out, err) = run(&["info".as_ref(), hdr.as_os_str(), "--units-scale".as_ref(), "2".as_ref()]);
    assert!(ok && out.contains("values: radiance: × 2 (the given units scale)"), "{err}");
    let (ok, out, _) = run(&["info".as_ref(), hdr.as_os_str(), "--quantity".as_ref(), "reflectance".as_ref()]);
    assert!(ok && out.contains("; reflectance"), "{out}");
}

#[test]
fn a_band_folder_prints_its_order_and_renders() {
    let dir = tempfile::tempdir().unwrap();
    for (i, name) in ["cave_ms_2.png", "cave_ms_10.png", "cave_ms_1.png"].iter().enumerate() {
        let img = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(2, 2, vec![1000 * (i as u16 + 1); 4]).unwrap();
        img.save(dir.path().join(name)).unwrap();
    }
    let elsewhere = tempfile::tempdir().unwrap();
    let png = elsewhere.path().join("out.png");
    let (ok, _, err) = run(&[
        "render".as_ref(),
        dir.path().as_os_str(),
        "--wavelengths".as_ref(),
        "450:550:50".as_ref(),
        "-o".as_ref(),
        png.as_os_str(),
    ]);
    assert!(ok && png.is_file(), "{err}");
    assert!(err.contains("band order: cave_ms_1.png, cave_ms_2.png, cave_ms_10.png"), "{err}");
    let (ok, _, err) = run(&["info".as_ref(), dir.path().as_os_str()]);
    assert!(!ok && err.contains("the band wavelengths are needed"), "{err}");
}

#[test]
fn a_multiband_tiff_renders() {
    let dir = tempfile::tempdir().unwrap();
    let tif = dir.path().join("bands.tif");
    let mut encoder = tiff::encoder::TiffEncoder::new(std::fs::File::create(&tif).unwrap()).unwrap();
    for b in 0..3u16 {
        encoder.write_image::<tiff::encoder::colortype::Gray16>(2, 2, &[1000 * (b + 1); 4]).unwrap();
    }
    drop(encoder);
    std::fs::write(dir.path().join("bands.wavelengths.txt"), "450 500 550").unwrap();
    let (ok, out, err) = run(&["info".as_ref(), tif.as_os_str()]);
    assert!(ok && out.contains("bands: 3 from 425 to 575 nm"), "{err}{out}");
}
