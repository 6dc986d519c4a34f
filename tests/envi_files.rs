//! ENVI reading: the fixtures SPy wrote (`scripts/make_envi_fixtures.py`, every data type,
//! interleave and byte order) against the closed-form values they were made from; XYZ against a
//! trapezoid oracle over the CIE table in `data/`; every bad-input case with its error text; a
//! write → read round trip; and mutated headers and truncated data, which must never panic.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use common::close;
use std::path::{Path, PathBuf};

use proptest::prelude::*;

use spectone::core::formats::envi::{read_envi, write_envi, EnviError, EnviImage, EnviOptions};
use spectone::core::pipeline::{compute_xyz, XyzOptions};
use spectone::core::source::Source;
use spectone::core::spectral::image::{Quantity, SpectralImage};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/envi").join(name)
}

fn read(path: &Path) -> EnviImage {
    read_envi(path, &EnviOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn error(path: &Path, options: &EnviOptions) -> String {
    read_envi(path, options).map(|_| ()).unwrap_err().to_string()
}

fn xyz_of(image: &SpectralImage) -> Vec<[f32; 3]> {
    compute_xyz(&Source::Spectral(image.clone()), &XyzOptions::default()).unwrap().xyz.data().to_vec()
}

#[test]
fn every_data_type_interleave_and_byte_order_reads() {
    let mut count = 0;
    for code in [1, 2, 3, 4, 5, 12, 13, 14, 15] {
        let scale = if matches!(code, 4 | 5) { 0.25 } else { 1.0 };
        for interleave in ["bsq", "bil", "bip"] {
            for order in ["le", "be"] {
                let name = format!("dt{code}_{interleave}_{order}.hdr");
                let envi = read(&fixture(&name));
                let image = &envi.image;
                assert_eq!((image.width(), image.height(), image.bins().len()), (4, 3, 5), "{name}");
                assert_eq!(image.quantity(), Quantity::Radiance);
                let edges: Vec<(f64, f64)> = image.bins().as_slice().iter().map(|b| (b.lo(), b.hi())).collect();
                assert_eq!(edges, [(375.0, 425.0), (425.0, 475.0), (475.0, 525.0), (525.0, 575.0), (575.0, 625.0)]);
                for r in 0..3 {
                    for c in 0..4 {
                        let want: Vec<f32> = (0..5).map(|b| ((1 + b + 5 * c + 20 * r) as f64 * scale) as f32).collect();
                        assert_eq!(image.pixel(c, r), Some(&want[..]), "{name} pixel ({c}, {r})");
                    }
                }
                count += 1;
            }
        }
    }
    assert_eq!(count, 54);
}

#[test]
fn the_data_file_names_the_pair_too() {
    let by_header = read(&fixture("dt4_bip_le.hdr"));
    let by_data = read(&fixture("dt4_bip_le.img"));
    assert_eq!(by_header.image, by_data.image);
    assert_eq!(by_data.pair.header, fixture("dt4_bip_le.hdr"));
    let dir = tempfile::tempdir().unwrap();
    // `x.img.hdr` beside `x.img`, and a header beside a data file without an extension.
    for (header, data) in [("a.img.hdr", "a.img"), ("b.hdr", "b")] {
        std::fs::copy(fixture("dt4_bip_le.hdr"), dir.path().join(header)).unwrap();
        std::fs::copy(fixture("dt4_bip_le.img"), dir.path().join(data)).unwrap();
        assert_eq!(read(&dir.path().join(header)).image, by_header.image, "{header}");
        assert_eq!(read(&dir.path().join(data)).image, by_header.image, "{data}");
    }
}

/// (λ, S) rows of a `wavelength,value` CSV in `data/`, linearly interpolated.
fn illuminant(name: &str) -> impl Fn(f64) -> f64 {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("data").join(name)).unwrap();
    let rows: Vec<(f64, f64)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let (a, b) = l.split_once(',').unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect();
    move |x| {
        let i = rows.partition_point(|r| r.0 <= x).clamp(1, rows.len() - 1);
        let ((x0, y0), (x1, y1)) = (rows[i - 1], rows[i]);
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    }
}

/// ∫_lo^hi c̄·S by the trapezoid rule on the 1 nm CIE 1931 rows.
fn trapezoid_lit(table: &[[f64; 4]], s: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> [f64; 3] {
    let mut sum = [0.0; 3];
    for w in table.windows(2).filter(|w| w[0][0] >= lo && w[1][0] <= hi) {
        for (c, total) in sum.iter_mut().enumerate() {
            *total += 0.5 * (w[0][c + 1] * s(w[0][0]) + w[1][c + 1] * s(w[1][0])) * (w[1][0] - w[0][0]);
        }
    }
    sum
}

#[test]
fn reflectance_with_a_scale_factor_is_lit_by_d65() {
    let envi = read(&fixture("reflectance_u16.hdr"));
    let image = &envi.image;
    assert_eq!(image.quantity(), Quantity::Reflectance);
    assert_eq!(image.pixel(1, 1), Some(&[0.1f32, 0.3, 0.5, 0.7][..]));
    assert!(envi.report.scaling.contains("÷ 10000"), "{}", envi.report.scaling);
    let table = common::cie_1931_table();
    let d65 = illuminant("illuminant_d65.csv");
    let white_y = trapezoid_lit(&table, &d65, 360.0, 830.0)[1];
    let mut want = [0.0; 3];
    for (centre, r) in [(450.0, 0.1), (500.0, 0.3), (550.0, 0.5), (600.0, 0.7)] {
        let band = trapezoid_lit(&table, &d65, centre - 5.0, centre + 5.0);
        for c in 0..3 {
            want[c] += r * band[c] / white_y;
        }
    }
    for px in xyz_of(image) {
        for c in 0..3 {
            close(px[c] as f64, want[c], 2e-4, "reflectance XYZ");
        }
    }
}

#[test]
fn emit_units_convert_and_ignored_pixels_and_infrared_bands_are_reported() {
    let envi = read(&fixture("emit_like.hdr"));
    assert_eq!(envi.report.ignored_pixels, 1);
    let invisible: Vec<f64> = envi.report.invisible_bands.iter().map(|b| b.centre()).collect();
    assert_eq!(invisible.len(), 2);
    close(invisible[0], 900.0, 1e-9, "first NIR band");
    assert!(envi.report.scaling.contains("× 0.01"), "{}", envi.report.scaling);
    let image = &envi.image;
    assert_eq!(image.bins().len(), 3);
    // 100 µW/(cm²·sr·nm) is 1 W/(m²·sr·nm) over [475, 625] nm.
    assert_eq!(image.pixel(0, 0), Some(&[1.0f32, 1.0, 1.0][..]));
    let want = common::trapezoid_xyz(&common::cie_1931_table(), 475.0, 625.0);
    let xyz = xyz_of(image);
    for c in 0..3 {
        close(xyz[0][c] as f64, want[c], 1e-5, "EMIT XYZ");
    }
    assert!(xyz[image.width() + 2].iter().all(|v| v.is_nan()), "the ignored pixel is not integrated");
    let summary = envi.header.summary();
    let field = |k: &str| summary.iter().find(|(n, _)| *n == k).map(|(_, v)| v.clone()).unwrap();
    assert_eq!(field("wavelength"), "0.5 … 1.5 (5 values) micrometers");
    assert_eq!(field("data ignore value"), "-9999");
    assert!(field("data units").ends_with("(× 0.01 to W·m⁻²·sr⁻¹·nm⁻¹)"));
}

#[test]
fn wavenumbers_become_increasing_wavelengths() {
    let envi = read(&fixture("wavenumber.hdr"));
    let centres: Vec<f64> = envi.image.bins().as_slice().iter().map(|b| b.centre()).collect();
    for (got, want) in centres.iter().zip([400.0, 500.0, 600.0]) {
        close(*got, want, 1e-9, "centre");
    }
    // The file stores 600, 500, 400 nm as values 1, 2, 3.
    assert_eq!(envi.image.pixel(1, 0), Some(&[3.0f32, 2.0, 1.0][..]));
}

#[test]
fn written_envi_reads_back_exactly() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["emit_like.hdr", "reflectance_u16.hdr", "dt5_bsq_be.hdr"] {
        let original = read(&fixture(name)).image;
        let out = dir.path().join(name);
        write_envi(&original, &out, false).unwrap();
        let back = read(&out).image;
        assert_eq!(back.quantity(), original.quantity(), "{name}");
        assert_eq!(back.data().len(), original.data().len());
        for (a, b) in back.data().iter().zip(original.data()) {
            assert!(a == b || (a.is_nan() && b.is_nan()), "{name}: {a} vs {b}");
        }
        for (a, b) in back.bins().as_slice().iter().zip(original.bins().as_slice()) {
            close(a.lo(), b.lo(), 1e-12, "lo");
            close(a.hi(), b.hi(), 1e-12, "hi");
        }
        let again = write_envi(&original, &out, false).unwrap_err().to_string();
        assert_eq!(again, format!("{} already exists", out.display()));
    }
}

/// A directory with `x.hdr` (the text given) and `x.img` (`bytes` long).
fn pair(header: &str, bytes: usize) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.hdr");
    std::fs::write(&path, header).unwrap();
    std::fs::write(dir.path().join("x.img"), vec![0u8; bytes]).unwrap();
    (dir, path)
}

const HEADER: &str = "ENVI\nsamples = 4\nlines = 3\nbands = 3\nheader offset = 0\ndata type = 2\n\
                      interleave = bil\nbyte order = 1\nwavelength units = nm\nwavelength = {450, 550, 650}\n";

#[test]
fn bad_input_is_named() {
    let options = EnviOptions::default();
    let (dir, path) = pair(HEADER, 4 * 3 * 3 * 2 - 1);
    let img = dir.path().join("x.img");
    assert_eq!(
        error(&path, &options),
        format!(
            "{}: the data file has 71 bytes, but its header {} describes 72 bytes (header offset 0 + 4 samples × \
             3 lines × 3 bands × 2 bytes)",
            img.display(),
            path.display()
        )
    );
    std::fs::remove_file(&img).unwrap();
    assert!(error(&path, &options).starts_with(&format!("{}: no data file beside it (looked for", path.display())));
    let cases = [
        ("data type = 2", "data type = 8", String::from("P: field `data type`: `8` is not an ENVI data type (1, 2, 3, 4, 5, 12, 13, 14 or 15)")),
        ("interleave = bil", "interleave = bls", String::from("P: field `interleave`: `bls` is not bsq, bil or bip")),
        ("{450, 550, 650}", "{450, 650, 550}", String::from("P: field `wavelength`: values must increase, but band 3 is 550 after 650")),
        ("{450, 550, 650}", "{450, 550}", String::from("P: field `wavelength`: 2 values for 3 bands")),
        ("wavelength units = nm", "wavelength units = furlongs", String::from("P: field `wavelength units`: `furlongs` is not a wavelength unit (nanometers, micrometers, millimeters, centimeters, meters or wavenumber)")),
        ("header offset = 0\n", "data units = DN\n", String::from("P: field `data units`: `DN` is not a radiance unit spectone can convert to W·m⁻²·sr⁻¹·nm⁻¹ (give the factor to it)")),
    ];
    for (from, to, want) in cases {
        let (_dir, path) = pair(&HEADER.replace(from, to), 72);
        assert_eq!(error(&path, &options), want.replacen('P', &path.display().to_string(), 1), "{to}");
    }
    let (_dir, path) = pair(&HEADER.replace("wavelength = {450, 550, 650}\n", ""), 72);
    assert_eq!(
        error(&path, &options),
        format!("{}: field `wavelength` is missing: the band centres are needed", path.display())
    );
    let given = EnviOptions { wavelengths: Some(vec![500.0, 510.0, 520.0]), ..EnviOptions::default() };
    assert_eq!(read_envi(&path, &given).unwrap().image.bins().len(), 3);
}

#[test]
fn units_scale_overrides_unknown_units_and_the_memory_guard_refuses() {
    let (_dir, path) = pair(&HEADER.replace("header offset = 0\n", "data units = DN\n"), 72);
    let scaled = EnviOptions { units_scale: Some(0.5), ..EnviOptions::default() };
    assert!(read_envi(&path, &scaled).unwrap().report.scaling.contains("× 0.5"));
    let small = EnviOptions { max_memory: 100, ..scaled };
    assert_eq!(
        error(&path, &small),
        format!(
            "{}: the image would need 288 bytes of memory, more than the limit of 100 bytes",
            path.with_extension("img").display()
        )
    );
    let reflectance = EnviOptions { quantity: Some(Quantity::Reflectance), ..EnviOptions::default() };
    assert_eq!(read_envi(&path, &reflectance).unwrap().image.quantity(), Quantity::Reflectance);
}

#[test]
fn header_offset_skips_leading_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let header = HEADER
        .replace("header offset = 0", "header offset = 5")
        .replace("bands = 3", "bands = 1")
        .replace("{450, 550, 650}", "{550}\nfwhm = {10}");
    std::fs::write(dir.path().join("x.hdr"), header).unwrap();
    let mut bytes = vec![9u8; 5];
    bytes.extend((0..12i16).flat_map(|v| (v - 6).to_be_bytes()));
    std::fs::write(dir.path().join("x.raw"), bytes).unwrap();
    let image = read(&dir.path().join("x.raw")).image;
    assert_eq!(image.pixel(0, 0), Some(&[-6.0f32][..]));
    assert_eq!(image.pixel(3, 2), Some(&[5.0f32][..]));
}

/// Edits of a header line: a field removed, its value replaced, or its text cut.
fn mutate(text: &str, line: usize, how: u8, junk: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let i = line % lines.len();
    match how % 4 {
        0 => {
            lines.remove(i);
        }
        1 => {
            let key = lines[i].split('=').next().unwrap_or("").to_string();
            lines[i] = format!("{key}= {junk}");
        }
        2 => {
            let cut = lines[i].len().min(junk.len());
            lines[i].truncate(cut);
        }
        _ => lines.insert(i, junk.to_string()),
    }
    lines.join("\n")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]
    /// Mutated headers and truncated data give an error naming the file, or an image; never a panic.
    #[test]
    fn mutated_headers_and_truncated_data_never_panic(
        file in prop::sample::select(vec!["dt4_bil_be", "dt12_bsq_le", "emit_like", "reflectance_u16", "wavenumber"]),
        edits in prop::collection::vec((0usize..40, any::<u8>(), "[-0-9a-z{},.= ]{0,12}"), 1..4),
        cut in prop::option::of(0usize..2000),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let mut text = std::fs::read_to_string(fixture(&format!("{file}.hdr"))).unwrap();
        for (line, how, junk) in &edits {
            text = mutate(&text, *line, *how, junk);
        }
        let mut data = std::fs::read(fixture(&format!("{file}.img"))).unwrap();
        if let Some(n) = cut {
            data.truncate(n);
        }
        std::fs::write(dir.path().join("m.hdr"), &text).unwrap();
        std::fs::write(dir.path().join("m.img"), &data).unwrap();
        let options = EnviOptions { max_memory: 1 << 24, ..EnviOptions::default() };
        match read_envi(&dir.path().join("m.hdr"), &options) {
            Ok(envi) => { let _ = xyz_of(&envi.image); }
            Err(EnviError::Io { .. }) => prop_assert!(false, "a mutated header is bad data, not an I/O error"),
            Err(e) => {
                // Every refusal starts with the file it is about, the header or its data file.
                let message = e.to_string();
                let names_file = ["m.hdr", "m.img"]
                    .iter()
                    .any(|name| message.starts_with(&format!("{}: ", dir.path().join(name).display())));
                prop_assert!(names_file, "the error does not start with the file: {message}");
            }
        }
    }
}

#[test]
fn overlapping_fwhm_bins_share_the_midpoint_of_their_centres() {
    let (_dir, path) = pair(&format!("{HEADER}fwhm = {{120, 120, 120}}\n"), 72);
    let envi = read(&path);
    assert_eq!(envi.report.overlapping_bands, 2);
    let edges: Vec<(f64, f64)> = envi.image.bins().as_slice().iter().map(|b| (b.lo(), b.hi())).collect();
    assert_eq!(edges, [(390.0, 500.0), (500.0, 600.0), (600.0, 710.0)]);
    assert_eq!(read(&fixture("emit_like.hdr")).report.overlapping_bands, 0, "edges that meet up to rounding");
}
