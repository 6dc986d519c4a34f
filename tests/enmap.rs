//! EnMAP products: a spectral image TIFF written by tifffile beside a `METADATA.XML` that follows
//! the element names of DLR's product specifications (`level_X/base/level`,
//! `specific/bandCharacterisation/bandID[@number]/wavelengthCenterOfBand`, `FWHMOfBand`,
//! `GainOfBand`, `OffsetOfBand`, `specific/backgroundValue`). L2A reflectance lit by D65 and L1B
//! radiance (mW·m⁻²·sr⁻¹·nm⁻¹) are checked against numpy integrating the same spectra over the same
//! FWHM bins of colour-science's CIE 1931 table and D65; background pixels must not be a colour;
//! mutated metadata must give errors naming the file and the element.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use common::{close, python, python_output, run_ok, spectone};
use spectone::core::pipeline::{compute_xyz, XyzOptions};
use spectone::core::source::{CubeHolding, OpenOptions, Source};
use spectone::core::spectral::image::Quantity;

const PRODUCT: &str = "ENMAP01-____L2A-DT0000000001_20240601T101010Z_001_V010400_20240602T000000Z";

/// Writes an L2A product into argv[1]/l2a, an L1B one (its VNIR image: the first 12 of 20 bands)
/// into argv[1]/l1b, and mutated L2A metadata into argv[1]/<case>; prints `level x y X Y Z` lines.
const WRITE: &str = r#"
import os, sys, numpy as np, tifffile, colour
out, product = sys.argv[1], sys.argv[2]
B, H, W = 20, 6, 8
centres = np.linspace(420.0, 1000.0, B)
fwhm = np.linspace(6.5, 11.0, B)
rng = np.random.default_rng(5)
cmfs = colour.MSDS_CMFS['CIE 1931 2 Degree Standard Observer']
d65 = colour.SDS_ILLUMINANTS['D65']
wl = cmfs.wavelengths

def r(v):
    return repr(float(v))

def metadata(level, gains, offsets, bands=B, background=None, gain0=None):
    rows = []
    for b in range(bands):
        g = gain0 if (b == 1 and gain0 is not None) else r(gains[b])
        rows.append(f'<bandID number="{b + 1}"><wavelengthCenterOfBand>{r(centres[b])}</wavelengthCenterOfBand>'
                    f'<FWHMOfBand>{r(fwhm[b])}</FWHMOfBand><GainOfBand>{g}</GainOfBand>'
                    f'<OffsetOfBand>{r(offsets[b])}</OffsetOfBand></bandID>')
    bg = '' if background is None else f'<backgroundValue>{background}</backgroundValue>'
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<level_X><metadata><name>' + product + '</name></metadata>'
            f'<base><level>{level}</level></base><specific><bandCharacterisation>\n' + '\n'.join(rows)
            + f'\n</bandCharacterisation>{bg}</specific></level_X>\n')

def product_dir(name, image, data, xml):
    d = os.path.join(out, name)
    os.makedirs(d)
    tifffile.imwrite(os.path.join(d, f'{product}-{image}.TIF'), data, photometric='minisblack', planarconfig='separate')
    with open(os.path.join(d, f'{product}-METADATA.XML'), 'w') as f:
        f.write(xml)

def integral(lo, hi, light):
    x = np.linspace(lo, hi, 4001)
    s = light(x)
    return np.array([np.trapezoid(s * np.interp(x, wl, cmfs.values[:, c], left=0, right=0), x) for c in range(3)])

def lit(x):
    return np.interp(x, d65.wavelengths, d65.values, left=0, right=0)

# L2A: reflectance = 1e-4 * DN; the background −32768 (the specification's) at (2, 1).
reflectance = 0.05 + 0.6 * rng.random((B, H, W))
dn = np.round(reflectance / 1e-4).astype(np.int16)
dn[:, 1, 2] = -32768
gains, offsets = np.full(B, 1e-4), np.zeros(B)
product_dir('l2a', 'SPECTRAL_IMAGE', dn, metadata('L2A', gains, offsets))
white = integral(360.0, 830.0, lit)[1]
weights = np.array([integral(c - f / 2, c + f / 2, lit) for c, f in zip(centres, fwhm)]) / white
for (px, py) in [(0, 0), (6, 4)]:
    R = dn[:, py, px] * gains + offsets
    print('L2A', px, py, *[r(v) for v in (R[:, None] * weights).sum(0)])

# L1B VNIR: radiance = (gain * DN + offset) mW m-2 sr-1 nm-1; background 0 from the metadata at (4, 3).
vnir = 12
dn1 = rng.integers(1000, 60000, size=(vnir, H, W)).astype(np.uint16)
dn1[:, 3, 4] = 0
gains1, offsets1 = 1e-3 * (1 + np.arange(B) / B), 0.05 * np.ones(B)
product_dir('l1b', 'SPECTRAL_IMAGE_VNIR', dn1, metadata('L1B', gains1, offsets1, background=0))
weights1 = np.array([integral(c - f / 2, c + f / 2, lambda x: np.ones_like(x)) for c, f in zip(centres, fwhm)])[:vnir]
for (px, py) in [(1, 1), (7, 5)]:
    L = (dn1[:, py, px] * gains1[:vnir] + offsets1[:vnir]) * 1e-3
    print('L1B', px, py, *[r(v) for v in 683.0 * (L[:, None] * weights1).sum(0)])

x = metadata('L2A', gains, offsets)
product_dir('truncated', 'SPECTRAL_IMAGE', dn, x[: len(x) // 2])
product_dir('fewer_bands', 'SPECTRAL_IMAGE', dn, metadata('L2A', gains, offsets, bands=B - 1))
product_dir('nan_gain', 'SPECTRAL_IMAGE', dn, metadata('L2A', gains, offsets, gain0='NaN'))
product_dir('no_level', 'SPECTRAL_IMAGE', dn, x.replace('<base><level>L2A</level></base>', ''))
"#;

type Expected = Vec<(String, usize, usize, [f64; 3])>;

/// The products in a temporary folder and the expected XYZ; `None` when the cross-check cannot
/// run (see `common::python`).
fn written() -> Option<(tempfile::TempDir, Expected)> {
    let dir = tempfile::tempdir().unwrap();
    let args = [dir.path().as_os_str(), OsStr::new(PRODUCT)];
    let out = python_output(python("EnMAP products written by tifffile")?, WRITE, &args);
    let expected = out
        .lines()
        .map(|l| {
            let t: Vec<&str> = l.split_whitespace().collect();
            let v: Vec<f64> = t[3..].iter().map(|x| x.parse().unwrap()).collect();
            (t[0].to_string(), t[1].parse().unwrap(), t[2].parse().unwrap(), [v[0], v[1], v[2]])
        })
        .collect();
    Some((dir, expected))
}

fn image(dir: &Path, case: &str) -> PathBuf {
    let name = if case == "l1b" { "SPECTRAL_IMAGE_VNIR" } else { "SPECTRAL_IMAGE" };
    dir.join(case).join(format!("{PRODUCT}-{name}.TIF"))
}

#[test]
fn l2a_reflectance_and_l1b_radiance_match_numpy() {
    let Some((dir, expected)) = written() else { return };
    for (case, quantity, background) in [("l2a", Quantity::Reflectance, (2, 1)), ("l1b", Quantity::Radiance, (4, 3))] {
        let source =
            Source::open_with(&image(dir.path(), case), &OpenOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let cube = source.cube().unwrap();
        assert_eq!(cube.quantity(), quantity, "{case}");
        let first = cube.bins().as_slice()[0];
        close(first.lo(), 420.0 - 6.5 / 2.0, 1e-9, "the first bin is centre − FWHM/2");
        assert!(cube.pixel(background.0, background.1).unwrap().iter().all(|v| v.is_nan()), "{case} background");
        let stage = compute_xyz(&source, &XyzOptions::default()).unwrap();
        assert_eq!(stage.report.nonfinite_pixels, 1, "{case}: the background pixel is not a colour");
        let level = case.to_ascii_uppercase();
        for (_, x, y, want) in expected.iter().filter(|e| e.0 == level) {
            let got = stage.xyz.data()[y * cube.width() + x];
            for c in 0..3 {
                close(f64::from(got[c]), want[c], 1e-4, &format!("{case} ({x}, {y}) XYZ[{c}]"));
            }
        }
    }
}

#[test]
fn info_names_the_metadata_and_where_values_came_from() {
    let Some((dir, _)) = written() else { return };
    let info = run_ok(&["info".as_ref(), image(dir.path(), "l2a").as_os_str()]);
    assert!(info.contains("format: EnMAP L1B/L1C/L2A product"), "{info}");
    assert!(
        info.contains(&format!(
            "EnMAP L2A metadata: {}",
            dir.path().join("l2a").join(format!("{PRODUCT}-METADATA.XML")).display()
        )),
        "{info}"
    );
    assert!(info.contains("wavelengths: METADATA.XML's wavelengthCenterOfBand ± FWHMOfBand/2 (nm)"), "{info}");
    assert!(info.contains("values: reflectance: GainOfBand·DN + OffsetOfBand"), "{info}");
    assert!(info.contains("no-data: -32768 (the L2A specification's background −32768): 1 pixels"), "{info}");
    let info = run_ok(&["info".as_ref(), image(dir.path(), "l1b").as_os_str()]);
    assert!(info.contains("radiance: (GainOfBand·DN + OffsetOfBand) × 0.001 from mW m-2 sr-1 nm-1"), "{info}");
    assert!(info.contains("no-data: 0 (METADATA.XML's backgroundValue): 1 pixels"), "{info}");
}

#[test]
fn bad_metadata_names_the_file_and_the_element() {
    let Some((dir, _)) = written() else { return };
    let metadata = |case: &str| dir.path().join(case).join(format!("{PRODUCT}-METADATA.XML")).display().to_string();
    let cases = [
        ("truncated", format!("{}: the XML ends inside", metadata("truncated"))),
        ("fewer_bands", format!("the image has 20 bands, but {} describes 19", metadata("fewer_bands"))),
        (
            "nan_gain",
            format!("{}: element `bandID number=\"2\"/GainOfBand`: `NaN` is not a finite number", metadata("nan_gain")),
        ),
        ("no_level", format!("{}: element `level_X/base/level` is missing", metadata("no_level"))),
    ];
    for (case, want) in cases {
        let o = spectone(&[
            OsStr::new("render"),
            image(dir.path(), case).as_os_str(),
            OsStr::new("-o"),
            dir.path().join("x.png").as_os_str(),
        ]);
        assert!(!o.status.success() && common::stderr(&o).contains(&want), "{case}: {}", common::stderr(&o));
    }
}

#[test]
fn l2a_and_l1b_images_stream_to_the_whole_reads_bits_and_a_cut_one_is_refused() {
    let Some((dir, _)) = written() else { return };
    let open = |path: &Path, holding| {
        Source::open_with(path, &OpenOptions { holding, ..OpenOptions::default() }).unwrap_or_else(|e| panic!("{e}"))
    };
    for case in ["l2a", "l1b"] {
        let path = image(dir.path(), case);
        let (whole, streamed) = (open(&path, CubeHolding::Whole), open(&path, CubeHolding::Streamed));
        let (Source::Spectral(cube), Source::Streamed(file)) = (&whole, &streamed) else { panic!("{case}: kinds") };
        for options in
            [XyzOptions::default(), XyzOptions { method: "wyman-multi".parse().unwrap(), ..XyzOptions::default() }]
        {
            let (a, b) = (compute_xyz(&whole, &options).unwrap(), compute_xyz(&streamed, &options).unwrap());
            let bits = |s: &spectone::core::pipeline::XyzStage| -> Vec<[u32; 3]> {
                s.xyz.data().iter().map(|p| p.map(f32::to_bits)).collect()
            };
            assert!(bits(&a) == bits(&b), "{case}: XYZ differs with {options:?}");
            assert_eq!(a.report, b.report, "{case}");
        }
        let region = file.region(0..cube.width(), 0..cube.height()).unwrap();
        let same = region.data().iter().zip(cube.data()).all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same && region.data().len() == cube.data().len(), "{case}: the region is not the cube");
    }
    // The L2A image cut 10 bytes short, beside its metadata.
    let cut = dir.path().join("cut");
    std::fs::create_dir(&cut).unwrap();
    let metadata = format!("{PRODUCT}-METADATA.XML");
    std::fs::copy(dir.path().join("l2a").join(&metadata), cut.join(&metadata)).unwrap();
    let bytes = std::fs::read(image(dir.path(), "l2a")).unwrap();
    let path = image(dir.path(), "cut");
    std::fs::write(&path, &bytes[..bytes.len() - 10]).unwrap();
    let out = dir.path().join("cut.exr");
    let o = spectone(&[OsStr::new("xyz"), path.as_os_str(), OsStr::new("-o"), out.as_os_str()]);
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("{}: the file ends at byte", path.display())) && err.contains("(truncated)"),
        "{err}"
    );
    assert!(!out.exists());
}
