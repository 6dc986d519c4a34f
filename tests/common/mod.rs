//! Test fixtures shared by several test files.
//!
//! Each test crate compiles this module and uses only some of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

#[cfg(feature = "gui")]
pub mod viewer;

/// Writes an H×W×B little-endian f32 NumPy cube (format version 1.0) to `dir/name`.
pub fn write_npy(dir: &Path, name: &str, shape: (usize, usize, usize), values: &[f32]) -> PathBuf {
    let mut bytes = npy_header("<f4", shape);
    for v in values {
        bytes.extend(v.to_le_bytes());
    }
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// The NumPy format 1.0 header of an H×W×B array of dtype `descr` (`<f4`, `>f8`, …), padded so
/// the data starts on a 64-byte boundary; the values follow it.
pub fn npy_header(descr: &str, (h, w, b): (usize, usize, usize)) -> Vec<u8> {
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': ({h}, {w}, {b}), }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header.as_bytes());
    bytes
}

/// (λ, x̄, ȳ, z̄) rows of the CIE 1931 2° 1 nm table in `data/`.
pub fn cie_1931_table() -> Vec<[f64; 4]> {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("data/cie_1931_2deg_1nm.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

/// 683·∫_lo^hi (x̄, ȳ, z̄) by the trapezoid rule on the 1 nm rows (`lo`, `hi` on the grid).
pub fn trapezoid_xyz(table: &[[f64; 4]], lo: f64, hi: f64) -> [f64; 3] {
    let mut sum = [0.0; 3];
    for w in table.windows(2).filter(|w| w[0][0] >= lo && w[1][0] <= hi) {
        for (c, s) in sum.iter_mut().enumerate() {
            *s += 0.5 * (w[0][c + 1] + w[1][c + 1]) * (w[1][0] - w[0][0]);
        }
    }
    sum.map(|s| 683.0 * s)
}
