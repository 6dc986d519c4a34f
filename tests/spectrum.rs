//! `spectone spectrum` end to end: the CSV's bands, values and unit against the file read here
//! with the `exr` crate directly, region means and σ by hand, and the refusals.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use common::{run_ok, sample, spectone, stderr};
use std::path::{Path, PathBuf};

use exr::prelude::*;

/// (comment lines, header, rows of numbers).
fn parse_csv(text: &str) -> (Vec<String>, String, Vec<Vec<f64>>) {
    let comments = text.lines().filter(|l| l.starts_with('#')).map(str::to_string).collect();
    let mut rest = text.lines().filter(|l| !l.starts_with('#'));
    let header = rest.next().unwrap().to_string();
    let rows = rest.map(|l| l.split(',').map(|v| v.parse().unwrap_or(f64::NAN)).collect()).collect();
    (comments, header, rows)
}

/// Channel `name` of the first layer at (col, row), read with the `exr` crate.
fn exr_sample(path: &Path, name: &str, (col, row): (usize, usize)) -> f64 {
    let image = read_all_flat_layers_from_file(path).unwrap();
    let layer = &image.layer_data[0];
    let width = layer.size.width();
    let channel = layer.channel_data.list.iter().find(|c| c.name == *name).unwrap();
    match &channel.sample_data {
        FlatSamples::F32(v) => f64::from(v[row * width + col]),
        FlatSamples::F16(v) => f64::from(v[row * width + col].to_f32()),
        FlatSamples::U32(v) => f64::from(v[row * width + col]),
    }
}

#[test]
fn one_pixel_of_a_spectral_exr_is_its_stored_bands() {
    let path = sample("cornell_box_31.exr");
    let csv = run_ok(&["spectrum", path.to_str().unwrap(), "--at", "100,120"]);
    let (comments, header, rows) = parse_csv(&csv);
    assert_eq!(header, "band,lo_nm,centre_nm,hi_nm,value");
    assert!(comments.contains(&"# unit: W.m^-2.sr^-1".to_string()), "{comments:?}");
    assert!(comments[0].ends_with("pixel (100, 120)"), "{comments:?}");
    assert_eq!(rows.len(), 31);
    for (i, row) in rows.iter().enumerate() {
        // Bands every 10 nm from 400 to 700 nm; edges halfway to the neighbours.
        let centre = 400.0 + 10.0 * i as f64;
        assert_eq!(row[..4], [i as f64, centre - 5.0, centre, centre + 5.0]);
        let want = exr_sample(&path, &format!("S0.{centre:.0},000000nm"), (100, 120));
        assert_eq!(row[4], want, "band {i}");
    }
}

#[test]
fn a_reflectance_file_says_its_values_are_unitless() {
    let csv = run_ok(&["spectrum", sample("Ohta1997.exr").to_str().unwrap(), "--at", "0,0"]);
    assert!(csv.contains("# unit: reflectance (unitless)\n"), "{csv}");
}

/// 3×2 pixels, two bands at 500 and 600 nm: pixel p = (p, 10 + p²), pixel 5 has a NaN.
fn cube(dir: &Path) -> PathBuf {
    let mut values: Vec<f32> = (0..6).flat_map(|p| [p as f32, 10.0 + (p * p) as f32]).collect();
    values[11] = f32::NAN;
    common::write_npy(dir, "cube.npy", (2, 3, 2), &values)
}

#[test]
fn a_region_gives_mean_and_sigma_per_band_over_its_finite_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let cube = cube(dir.path());
    let csv = run_ok(&["spectrum", cube.to_str().unwrap(), "--wavelengths", "500,600", "--region", "0,0,2,1"]);
    let (comments, header, rows) = parse_csv(&csv);
    assert_eq!(header, "band,lo_nm,centre_nm,hi_nm,mean,sigma");
    assert!(comments.contains(&"# pixels: 5 (1 left out for NaN or infinite bands)".to_string()), "{comments:?}");
    assert!(comments.contains(&"# unit: as stored (the file records no unit)".to_string()), "{comments:?}");
    // Pixels 0–4: band 0 = 0, 1, 2, 3, 4 → mean 2, σ = √2; band 1 = 10, 11, 14, 19, 26 → mean 16,
    // σ = √((36 + 25 + 4 + 9 + 100)/5) = √34.8.
    assert_eq!(rows[0][..5], [0.0, 450.0, 500.0, 550.0, 2.0]);
    assert!((rows[0][5] - 2f64.sqrt()).abs() < 1e-12);
    assert_eq!(rows[1][..5], [1.0, 550.0, 600.0, 650.0, 16.0]);
    assert!((rows[1][5] - 34.8f64.sqrt()).abs() < 1e-12);
    // A one-column region: pixels 1 and 4 → band 0 mean 2.5, σ 1.5.
    let csv = run_ok(&["spectrum", cube.to_str().unwrap(), "--wavelengths", "500,600", "--region", "1,0,1,1"]);
    let (_, _, rows) = parse_csv(&csv);
    assert_eq!((rows[0][4], rows[0][5]), (2.5, 1.5));
}

#[test]
fn csv_files_are_written_once_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let cube = cube(dir.path());
    let out = dir.path().join("pixel.csv");
    let args =
        ["spectrum", cube.to_str().unwrap(), "--wavelengths", "500,600", "--at", "2,0", "-o", out.to_str().unwrap()];
    let line = run_ok(&args);
    assert!(line.starts_with(&format!("wrote {} (2 bands, 1 pixels)", out.display())), "{line}");
    let (_, _, rows) = parse_csv(&std::fs::read_to_string(&out).unwrap());
    assert_eq!((rows[0][4], rows[1][4]), (2.0, 14.0));
    std::fs::write(&out, b"precious").unwrap();
    let o = spectone(&args);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("already exists"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    let mut forced = args.to_vec();
    forced.push("--force");
    run_ok(&forced);
    assert_ne!(std::fs::read(&out).unwrap(), b"precious");
}

#[test]
fn bad_requests_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let cube = cube(dir.path());
    let cube = cube.to_str().unwrap();
    let o = spectone(&["spectrum", cube, "--wavelengths", "500,600", "--region", "0,0,3,1"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("region (0, 0)–(3, 1) reaches outside the 3×2 image (columns 0–2, rows 0–1)"),
        "{}",
        stderr(&o)
    );
    let o = spectone(&["spectrum", cube, "--wavelengths", "500,600", "--at", "0,0", "--region", "0,0,1,1"]);
    assert_eq!(o.status.code(), Some(2), "--at and --region exclude each other");
    let o = spectone(&["spectrum", cube, "--wavelengths", "500,600"]);
    assert_eq!(o.status.code(), Some(2), "one of --at and --region is needed");
    let o = spectone(&["spectrum", cube, "--wavelengths", "500,600", "--at", "1;2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("is not a pixel like 120,200"), "{}", stderr(&o));

    let rgb = dir.path().join("rgb.exr");
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> =
        ["R", "G", "B"].iter().map(|c| AnyChannel::new(Text::from(*c), FlatSamples::F32(vec![0.5; 4]))).collect();
    let layer = Layer::new((2, 2), LayerAttributes::default(), Encoding::SMALL_LOSSLESS, AnyChannels::sort(channels));
    Image::from_layer(layer).write().to_file(&rgb).unwrap();
    let o = spectone(&["spectrum", rgb.to_str().unwrap(), "--at", "0,0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("rgb.exr: a colour image (RGB or XYZ) has no spectral bands"), "{}", stderr(&o));
    let missing = dir.path().join("missing.npy");
    let o = spectone(&["spectrum", missing.to_str().unwrap(), "--wavelengths", "500,600", "--at", "0,0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("missing.npy"), "{}", stderr(&o));
}

#[test]
fn an_envi_pixel_is_its_closed_form_with_the_converted_unit() {
    // scripts/make_envi_fixtures.py wrote band b of pixel (c, r) as (1 + b + 5c + 20r) × 0.25
    // for data type 4 (float32), at 400, 450, …, 600 nm.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/envi/dt4_bsq_le.hdr");
    let csv = run_ok(&["spectrum", path.to_str().unwrap(), "--at", "2,1"]);
    let (comments, _, rows) = parse_csv(&csv);
    assert!(comments[1].starts_with("# unit: W·m⁻²·sr⁻¹·nm⁻¹ (read from the ENVI file: "), "{comments:?}");
    assert_eq!(rows.len(), 5);
    for (b, row) in rows.iter().enumerate() {
        let centre = 400.0 + 50.0 * b as f64;
        assert_eq!(row[..], [b as f64, centre - 25.0, centre, centre + 25.0, (31 + b) as f64 * 0.25], "band {b}");
    }
}
