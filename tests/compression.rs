//! `--compression` of `spectone xyz` and `convert`: every choice writes a file whose header says
//! that compression and whose values decode to what was integrated (exactly, but for PXR24's
//! 24-bit FLOAT). The files are decoded by the `exr` crate and independently by OpenEXR itself,
//! through its Python bindings in `./scripts/test`'s environment (`SPECTONE_PYTHON`).
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use common::{python, python_output, run_ok, sample};
use std::path::Path;

use exr::compression::Compression;
use exr::prelude::{read_all_flat_layers_from_file, FlatSamples};
use spectone::core::pipeline::{compute_xyz, XyzOptions};
use spectone::core::source::Source;

/// The file's compression and its channels by name.
fn decoded(path: &Path) -> (Compression, Vec<(String, Vec<f32>)>) {
    let image = read_all_flat_layers_from_file(path).unwrap();
    let layer = &image.layer_data[0];
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|c| {
            let FlatSamples::F32(v) = &c.sample_data else { panic!("FLOAT channels") };
            (c.name.to_string(), v.clone())
        })
        .collect();
    (layer.encoding.compression, channels)
}

/// `(compression name, [Σ X, Σ Y, Σ Z])` as OpenEXR's own Python bindings read the file, or
/// `None` (with a printed reason) outside `./scripts/test`'s environment.
fn openexr_view(path: &Path) -> Option<(String, [f64; 3])> {
    let script = "import sys, numpy as np, OpenEXR\n\
                  f = OpenEXR.File(sys.argv[1], separate_channels=True); c = f.channels()\n\
                  print(f.header()['compression'])\n\
                  print(*[float(np.sum(c[n].pixels.astype(np.float64))) for n in 'XYZ'])\n";
    let text = python_output(python("the OpenEXR read-back")?, script, &[path.as_os_str()]);
    let mut lines = text.lines();
    let name = lines.next().expect("the compression line").to_string();
    let sums: Vec<f64> = lines.next().expect("the sums line").split_whitespace().map(|v| v.parse().unwrap()).collect();
    Some((name, [sums[0], sums[1], sums[2]]))
}

#[test]
fn xyz_writes_every_compression_and_the_values_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let input = sample("cornell_box_31.exr");
    let want = compute_xyz(&Source::open(&input).unwrap(), &XyzOptions::default()).unwrap().xyz;
    for (name, compression, python) in [
        ("none", Compression::Uncompressed, "Compression.NO_COMPRESSION"),
        ("rle", Compression::RLE, "Compression.RLE_COMPRESSION"),
        ("zips", Compression::ZIP1, "Compression.ZIPS_COMPRESSION"),
        ("zip", Compression::ZIP16, "Compression.ZIP_COMPRESSION"),
        ("piz", Compression::PIZ, "Compression.PIZ_COMPRESSION"),
        ("pxr24", Compression::PXR24, "Compression.PXR24_COMPRESSION"),
        ("b44", Compression::B44, "Compression.B44_COMPRESSION"),
    ] {
        let out = dir.path().join(format!("{name}.exr"));
        run_ok(&[
            "xyz".as_ref(),
            input.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
            "--compression".as_ref(),
            name.as_ref(),
        ]);
        let (found, channels) = decoded(&out);
        assert_eq!(found, compression, "{name}");
        let names: Vec<&str> = channels.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["X", "Y", "Z"]);
        for (c, (_, values)) in channels.iter().enumerate() {
            for (got, pixel) in values.iter().zip(want.data()) {
                let expected = pixel[c];
                if compression == Compression::PXR24 {
                    // PXR24 keeps 24 of FLOAT's 32 bits: 15 of the 23 mantissa bits.
                    assert!((got - expected).abs() <= expected.abs() * 2f32.powi(-15), "{name}: {got} vs {expected}");
                } else {
                    assert_eq!(got.to_bits(), expected.to_bits(), "{name}");
                }
            }
        }
        if let Some((found, sums)) = openexr_view(&out) {
            assert_eq!(found, python, "{name}");
            for (c, sum) in sums.iter().enumerate() {
                let expected: f64 = channels[c].1.iter().map(|&v| f64::from(v)).sum();
                assert!((sum - expected).abs() <= 1e-9 * expected.abs(), "{name}: OpenEXR Σ {sum} vs {expected}");
            }
        }
    }
}

#[test]
fn convert_writes_the_chosen_compression_and_zip_by_default() {
    let dir = tempfile::tempdir().unwrap();
    let input = sample("Ohta1997.exr");
    let Source::Spectral(original) = Source::open(&input).unwrap() else { panic!("spectral") };
    for (name, compression) in
        [(None, Compression::ZIP16), (Some("piz"), Compression::PIZ), (Some("none"), Compression::Uncompressed)]
    {
        let out = dir.path().join(format!("{}.exr", name.unwrap_or("default")));
        let mut args: Vec<&std::ffi::OsStr> = vec!["convert".as_ref(), input.as_os_str(), out.as_os_str()];
        if let Some(name) = name {
            args.extend::<[&std::ffi::OsStr; 2]>(["--compression".as_ref(), name.as_ref()]);
        }
        run_ok(&args);
        assert_eq!(decoded(&out).0, compression);
        let Source::Spectral(read) = Source::open(&out).unwrap() else { panic!("spectral") };
        assert_eq!(read.bins(), original.bins());
        assert!(read.data().iter().zip(original.data()).all(|(a, b)| a.to_bits() == b.to_bits()), "{name:?}");
    }
    let output = common::spectone_command()
        .args(["xyz", "seed", "-o"])
        .arg(dir.path().join("x.exr"))
        .args(["--compression", "zip16"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&output.stderr)
        .contains("unknown compression `zip16`; expected one of none, rle, zips, zip, piz, pxr24, b44"));
}
