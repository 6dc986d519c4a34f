//! End to end: `spectone table` and `spectone render` on the seed scene, decoded and checked
//! pixel by pixel against an independent f64 computation of the page's formulas.
//!
//! The oracle below reads the CIE table itself and re-derives every step in plain f64; it shares
//! no code with the library.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use common::{decode_png, decode_rgb8, spectone_command as spectone};

/// Linear interpolation in the 1 nm table.
fn cmf_at(table: &[[f64; 4]], lambda: f64) -> [f64; 3] {
    let i = (lambda - table[0][0]).floor() as usize;
    if i + 1 >= table.len() {
        return [table[i][1], table[i][2], table[i][3]];
    }
    let t = lambda - table[i][0];
    [1, 2, 3].map(|c| table[i][c] + t * (table[i + 1][c] - table[i][c]))
}

/// The seed page's formulas, k-tone map with the Z₀ typo corrected, seed matrix, clamp, ·255.
fn oracle_pixel(table: &[[f64; 4]], col: usize, row: usize, n: usize, k: f64) -> [u8; 3] {
    let lambda = 380.0 + 420.0 * col as f64 / n as f64;
    let y_frac = (n - 1 - row) as f64 / n as f64;
    let [xb, yb, zb] = cmf_at(table, lambda);
    let (x, y, z) = (683.0 * y_frac * xb, 683.0 * y_frac * yb, 683.0 * y_frac * zb);
    let d = 1.0 + k * y;
    let (x0, y0, z0) = (k * x / d, k * y / d, k * z / d);
    let r = 2.5623 * x0 - 1.1661 * y0 - 0.3962 * z0;
    let g = -1.0215 * x0 + 1.9778 * y0 + 0.0437 * z0;
    let b = 0.0752 * x0 - 0.2562 * y0 + 1.1810 * z0;
    [r, g, b].map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
}

#[test]
fn hand_derived_top_left_pixel_at_k_1() {
    // Column 0 (380 nm), row 0 (y = 511/512), k = 1, worked by hand from x̄,ȳ,z̄(380) =
    // (0.001368, 3.9e-05, 0.006450001): XYZ = 681.666·(…) = (0.93252, 0.026585, 4.39675);
    // 1 + kY = 1.026585; RGB = (0.60044, −0.68952, 5.11976) → clamp·255 → (153, 0, 255).
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("k1.png");
    let status = spectone().args(["render", "--k", "1", "-o"]).arg(&out).status().unwrap();
    assert!(status.success());
    let (w, h, px) = decode_rgb8(&out);
    assert_eq!((w, h), (512, 512));
    assert_eq!(&px[0..3], &[153, 0, 255]);
    // The bottom row is black.
    let last = ((h - 1) * w * 3) as usize;
    assert!(px[last..].iter().all(|&v| v == 0));
}

#[test]
fn table_matches_the_f64_oracle_within_one_code_value() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let output = spectone().args(["table", "-o"]).arg(&out).output().unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(stdout.lines().filter(|l| l.starts_with("wrote ")).count(), 16, "{stdout}");

    let table = common::cie_1931_table();
    let ks = ["100", "10", "1", "0.1", "0.01", "0.005", "0.001"];
    for label in ks {
        let k: f64 = label.parse().unwrap();
        let (w, h, png) = decode_rgb8(&out.join(format!("k_{label}.png")));
        assert_eq!((w, h), (512, 512));
        let mut worst = 0;
        for row in 0..512 {
            for col in 0..512 {
                let want = oracle_pixel(&table, col, row, 512, k);
                let i = (row * 512 + col) * 3;
                for c in 0..3 {
                    worst = worst.max((i32::from(png[i + c]) - i32::from(want[c])).abs());
                }
            }
        }
        assert!(worst <= 1, "k = {label}: worst difference {worst} code values");
        // The JPEG is lossy: compare its mean error to the oracle loosely.
        let (jw, jh, jpg) = decode_rgb8(&out.join(format!("k_{label}.jpg")));
        assert_eq!((jw, jh), (512, 512));
        let mean: f64 =
            jpg.iter().zip(&png).map(|(a, b)| (f64::from(*a) - f64::from(*b)).abs()).sum::<f64>() / jpg.len() as f64;
        assert!(mean < 4.0, "k = {label}: JPEG mean error {mean}");
    }
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    for label in ks {
        assert!(html.contains(&format!("<td>{label}</td>")), "row for k = {label}");
        assert!(html.contains(&format!("href=\"k_{label}.jpg\"")) && html.contains(&format!("src=\"k_{label}.png\"")));
    }
    let (sw, sh, _) = decode_rgb8(&out.join("contact_sheet.png"));
    assert!(sw >= 7 * 256 && sh >= 256, "contact sheet {sw}×{sh}");
}

#[test]
fn png_records_the_settings() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.png");
    let status = spectone()
        .args(["render", "--k", "0.01", "--primaries", "srgb", "--transfer", "srgb", "--bit-depth", "16", "-o"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let decoded = decode_png(&out);
    assert_eq!(decoded.bit_depth, png::BitDepth::Sixteen);
    let text = decoded.text;
    for (key, value) in [("k", "0.01"), ("primaries", "srgb"), ("transfer", "srgb"), ("gamut", "clamp")] {
        assert!(text.contains(&(key.to_string(), value.to_string())), "{key} in {text:?}");
    }
}

#[test]
fn other_sizes_follow_the_same_formulas() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("small.png");
    let status = spectone().args(["render", "--size", "64x32", "--k", "0.1", "-o"]).arg(&out).status().unwrap();
    assert!(status.success());
    let (w, h, px) = decode_rgb8(&out);
    assert_eq!((w, h), (64, 32));
    let table = common::cie_1931_table();
    // The seed formula uses n_x for λ and n_y for brightness separately.
    for (col, row) in [(0, 0), (20, 5), (63, 30)] {
        let lambda = 380.0 + 420.0 * col as f64 / 64.0;
        let y_frac = (32 - 1 - row) as f64 / 32.0;
        let [xb, yb, zb] = cmf_at(&table, lambda);
        let s = 683.0 * y_frac;
        let (x, y, z) = (s * xb, s * yb, s * zb);
        let d = 1.0 + 0.1 * y;
        let (x0, y0, z0) = (0.1 * x / d, 0.1 * y / d, 0.1 * z / d);
        let rgb = [
            2.5623 * x0 - 1.1661 * y0 - 0.3962 * z0,
            -1.0215 * x0 + 1.9778 * y0 + 0.0437 * z0,
            0.0752 * x0 - 0.2562 * y0 + 1.1810 * z0,
        ]
        .map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as i32);
        let i = (row * 64 + col) * 3;
        for c in 0..3 {
            assert!((i32::from(px[i + c]) - rgb[c]).abs() <= 1, "({col},{row}) channel {c}");
        }
    }
}
