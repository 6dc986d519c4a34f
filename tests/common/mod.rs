//! Test fixtures shared by several test files.

use std::path::{Path, PathBuf};

/// Writes an H×W×B little-endian f32 NumPy cube (format version 1.0) to `dir/name`.
pub fn write_npy(dir: &Path, name: &str, shape: (usize, usize, usize), values: &[f32]) -> PathBuf {
    let mut header =
        format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({}, {}, {}), }}", shape.0, shape.1, shape.2);
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header.as_bytes());
    for v in values {
        bytes.extend(v.to_le_bytes());
    }
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}
