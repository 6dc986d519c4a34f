//! Fuzz target: any bytes given to the spectral OpenEXR reader must give `Ok` or `Err`, never a
//! panic, and whatever is read must integrate to XYZ without panicking.
//! Run: `cargo +nightly fuzz run read_exr fuzz/corpus` (seed the corpus with `assets/samples/*.exr`).

#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use spectone::core::formats::exr::{read_exr_bytes, ReadOptions};
use spectone::core::pipeline::{compute_xyz, XyzOptions};
use spectone::core::source::Source;

fuzz_target!(|data: &[u8]| {
    let options = ReadOptions { layer: None, max_memory: 64 << 20 };
    if let Ok(image) = read_exr_bytes(data, Path::new("fuzz.exr"), &options) {
        let _ = compute_xyz(&Source::from(image.content), &XyzOptions::default());
    }
});
