//! GeoTIFFs with GDAL's band metadata, written by tifffile with the `GDAL_METADATA` (42112) and
//! `GDAL_NODATA` (42113) tags as GDAL's GTiff driver writes them: the IMAGERY domain's
//! `CENTRAL_WAVELENGTH_UM`/`FWHM_UM` and the per-band `wavelength`/`fwhm`/`wavelength_units` of
//! GDAL's ENVI driver, with `scale`/`offset` roles. A pixel's XYZ is checked against numpy
//! integrating the same spectrum over the same FWHM bins of colour-science's CIE 1931 table; the
//! no-data pixel must not be a colour; and mutated tags must give errors naming the tag and item.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::ffi::OsStr;
use std::path::Path;

use common::{close, python, python_output, run_ok, spectone};
use spectone::core::formats::band_stack::BandStackOptions;
use spectone::core::formats::memory_limit::default_max_memory;
use spectone::core::formats::multiband_tiff::{read_multiband_tiff, TiffImage};
use spectone::core::pipeline::{compute_xyz, XyzOptions};
use spectone::core::source::{CubeHolding, OpenOptions, Source};
use spectone::core::spectral::image::Quantity;
use spectone::core::spectral::xyz::SampleReport;

/// Writes `imagery.tif`, `envi.tif` and the mutated files into argv[1]; prints, per line,
/// `x y X Y Z` of the pixels to check (radiance: XYZ = 683·Σ L_b·∫_bin c̄, bins centre ± fwhm/2).
const WRITE: &str = r#"
import sys, numpy as np, tifffile, colour
out = sys.argv[1]
B, H, W = 20, 6, 8
centres = np.linspace(420.0, 1000.0, B)
fwhm = np.full(B, 12.0)
rng = np.random.default_rng(23)
raw = rng.integers(200, 30000, size=(B, H, W)).astype(np.int16)
raw[7, 2, 3] = -9999
scale = 1e-6 * (1.0 + np.arange(B) / B)
offset = 1e-4 * np.arange(B)

def item(name, value, sample=None, role=None, domain=None):
    attrs = f' name="{name}"'
    if sample is not None: attrs += f' sample="{sample}"'
    if role is not None: attrs += f' role="{role}"'
    if domain is not None: attrs += f' domain="{domain}"'
    return f'  <Item{attrs}>{value}</Item>\n'

def r(v):
    return repr(float(v))

def scaling(b, s=None):
    b = min(b, B - 1)
    return item('OFFSET', r(offset[b]), b, 'offset') + item('SCALE', s if s is not None else r(scale[b]), b, 'scale')

def imagery(bands=B, s0=None):
    step = centres[1] - centres[0]
    body = ''.join(item('CENTRAL_WAVELENGTH_UM', r((centres[0] + b * step) / 1000), b, domain='IMAGERY')
                   + item('FWHM_UM', r(fwhm[0] / 1000), b, domain='IMAGERY')
                   + scaling(b, s0 if b == 0 else None) for b in range(bands))
    return '<GDALMetadata>\n' + body + '</GDALMetadata>\n'

def envi(units='Micrometers'):
    body = item('wavelength_units', units) + ''.join(
        item('wavelength', r(centres[b] / 1000), b) + item('fwhm', r(fwhm[b] / 1000), b)
        + item('wavelength_units', units, b) + scaling(b) for b in range(B))
    return '<GDALMetadata>\n' + body + '</GDALMetadata>\n'

def write(name, xml):
    tags = [(42112, 's', 0, xml, True), (42113, 's', 0, '-9999', True)]
    tifffile.imwrite(f'{out}/{name}', raw, photometric='minisblack', planarconfig='separate', extratags=tags)

write('imagery.tif', imagery())
write('envi.tif', envi())
x = imagery()
write('truncated.tif', x[: len(x) // 2])
write('more_bands.tif', imagery(B + 1))
write('unknown_units.tif', envi('Furlongs'))
write('nan_scale.tif', imagery(s0='nan'))

# No GDAL_METADATA: samples scaled to 0…1 page by page (8 then 16 bits), GDAL_NODATA 255 in either.
with tifffile.TiffWriter(f'{out}/plain.tif') as t:
    page8, page16 = np.full((H, W), 100, np.uint8), np.full((H, W), 1000, np.uint16)
    page8[0, 0], page16[0, 1] = 255, 255
    t.write(page8, photometric='minisblack', extratags=[(42113, 's', 0, '255', True)])
    t.write(page16, photometric='minisblack')

# Larger files for streaming, 37 × 29 pixels of random int16 with no-data samples, in each
# storage: planar or chunky, strips or 16 × 16 tiles, raw or deflated; and cut copies of one.
SH, SW = 29, 37
big = rng.integers(-300, 30000, size=(B, SH, SW)).astype(np.int16)
big[rng.random((B, SH, SW)) < 0.01] = -9999
tags = [(42112, 's', 0, imagery(), True), (42113, 's', 0, '-9999', True)]
for name, planar, extra in [
    ('planar_strips.tif', True, dict(rowsperstrip=5)),
    ('chunky_strips.tif', False, dict(rowsperstrip=4, compression='zlib')),
    ('chunky_tiles.tif', False, dict(tile=(16, 16))),
    ('planar_tiles.tif', True, dict(tile=(16, 16), compression='zlib')),
    ('one_strip.tif', False, dict(rowsperstrip=SH)),
]:
    data = big if planar else np.moveaxis(big, 0, -1)
    tifffile.imwrite(f'{out}/{name}', data, photometric='minisblack', planarconfig='separate' if planar else 'contig',
                     extratags=tags, **extra)
whole = open(f'{out}/planar_tiles.tif', 'rb').read()
for k, end in enumerate([len(whole) // 4, len(whole) // 2, len(whole) - 100, len(whole) - 1]):
    open(f'{out}/cut_{k}.tif', 'wb').write(whole[:end])
damaged = bytearray(whole); damaged[len(whole) // 2:len(whole) // 2 + 64] = bytes(64)
open(f'{out}/corrupt_tile.tif', 'wb').write(bytes(damaged))

cmfs = colour.MSDS_CMFS['CIE 1931 2 Degree Standard Observer']
wl = cmfs.wavelengths
def band_integral(lo, hi):
    x = np.linspace(lo, hi, 4001)
    return np.array([np.trapezoid(np.interp(x, wl, cmfs.values[:, c], left=0, right=0), x) for c in range(3)])
weights = np.array([band_integral(c - f / 2, c + f / 2) for c, f in zip(centres, fwhm)])
for (px, py) in [(0, 0), (5, 4), (7, 5)]:
    L = raw[:, py, px].astype(np.float64) * scale + offset
    X, Y, Z = 683.0 * (L[:, None] * weights).sum(0)
    print(px, py, repr(X), repr(Y), repr(Z))
"#;

/// The pixels to check: (x, y, XYZ).
type Expected = Vec<(usize, usize, [f64; 3])>;

/// The files in a temporary folder, and the expected pixels; `None` when the cross-check cannot
/// run (see `common::python`).
fn written() -> Option<(tempfile::TempDir, Expected)> {
    let dir = tempfile::tempdir().unwrap();
    let out = python_output(python("GeoTIFFs written by tifffile")?, WRITE, &[dir.path().as_os_str()]);
    let pixels = out
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            (v[0] as usize, v[1] as usize, [v[2], v[3], v[4]])
        })
        .collect();
    Some((dir, pixels))
}

fn options() -> BandStackOptions {
    BandStackOptions { wavelengths: None, quantity: Quantity::Radiance, max_memory: default_max_memory() }
}

fn read(path: &Path) -> TiffImage {
    read_multiband_tiff(path, &options()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn gdal_metadata_gives_the_bins_scaling_and_no_data() {
    let Some((dir, pixels)) = written() else { return };
    for name in ["imagery.tif", "envi.tif"] {
        let tiff = read(&dir.path().join(name));
        let image = &tiff.image;
        // 420…1000 nm in 20 bands: those below 830 + 6 nm are visible.
        let centres: Vec<f64> = image.bins().as_slice().iter().map(|b| b.centre()).collect();
        assert_eq!(centres.len(), 14, "{name}: {centres:?}");
        let first = image.bins().as_slice()[0];
        close(first.lo(), 414.0, 1e-9, "first bin's lower edge (420 − 12/2 nm)");
        close(first.hi(), 426.0, 1e-9, "first bin's upper edge");
        assert_eq!(tiff.report.invisible_bands.len(), 6);
        assert_eq!(tiff.report.nodata_pixels, 1);
        assert!(image.pixel(3, 2).unwrap().iter().any(|v| v.is_nan()), "{name}: the no-data pixel");
        let stage = compute_xyz(&Source::Spectral(image.clone()), &XyzOptions::default()).unwrap();
        assert_eq!(stage.report.nonfinite_pixels, 1, "{name}: the no-data pixel is not a colour");
        for &(x, y, want) in &pixels {
            let got = stage.xyz.data()[y * image.width() + x];
            for c in 0..3 {
                close(f64::from(got[c]), want[c], 1e-4, &format!("{name} ({x}, {y}) XYZ[{c}]"));
            }
        }
    }
}

#[test]
fn info_says_where_the_wavelengths_values_and_no_data_came_from() {
    let Some((dir, _)) = written() else { return };
    let info = run_ok(&["info".as_ref(), dir.path().join("imagery.tif").as_os_str()]);
    assert!(info.contains("wavelengths: GDAL_METADATA, IMAGERY domain: CENTRAL_WAVELENGTH_UM, FWHM_UM (µm)"), "{info}");
    assert!(info.contains("values: samples × scale + offset"), "{info}");
    assert!(info.contains("no-data: -9999 (tag GDAL_NODATA): 1 pixels"), "{info}");
    let info = run_ok(&["info".as_ref(), dir.path().join("envi.tif").as_os_str()]);
    assert!(info.contains("wavelengths: GDAL_METADATA: each band's `wavelength` and widths in micrometers"), "{info}");
    // A sidecar that disagrees is named, and the file's own metadata is used.
    std::fs::write(dir.path().join("wavelengths.txt"), "400:590:10").unwrap();
    let info = run_ok(&["info".as_ref(), dir.path().join("envi.tif").as_os_str()]);
    assert!(info.contains("wavelengths.txt DISAGREES and was not used"), "{info}");
}

#[test]
fn bad_tags_name_the_tag_and_the_item() {
    let Some((dir, _)) = written() else { return };
    let cases = [
        ("truncated.tif", "tag GDAL_METADATA: the XML ends inside"),
        (
            "more_bands.tif",
            "tag GDAL_METADATA: item `CENTRAL_WAVELENGTH_UM` is for sample 20, but the TIFF has 20 bands",
        ),
        (
            "unknown_units.tif",
            "tag GDAL_METADATA: item `wavelength_units` of sample 0: `Furlongs` is not a wavelength unit",
        ),
        ("nan_scale.tif", "tag GDAL_METADATA: item `SCALE` of sample 0: `nan` is not a finite number"),
    ];
    for (name, want) in cases {
        let path = dir.path().join(name);
        let err = read_multiband_tiff(&path, &options()).map(|_| ()).unwrap_err().to_string();
        assert!(err.starts_with(&path.display().to_string()) && err.contains(want), "{name}: {err}");
        let o = spectone(&[OsStr::new("info"), path.as_os_str()]);
        assert!(!o.status.success() && common::stderr(&o).contains(want), "{name}: {}", common::stderr(&o));
    }
}

#[test]
fn without_band_metadata_no_data_is_matched_page_by_page() {
    let Some((dir, _)) = written() else { return };
    let given = BandStackOptions { wavelengths: Some(vec![500.0, 600.0]), ..options() };
    let tiff = read_multiband_tiff(&dir.path().join("plain.tif"), &given).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(tiff.report.nodata_pixels, 2, "255 in the 8-bit page at (0, 0) and in the 16-bit one at (1, 0)");
    let image = &tiff.image;
    assert!(image.pixel(0, 0).unwrap()[0].is_nan() && image.pixel(1, 0).unwrap()[1].is_nan());
    assert_eq!(image.pixel(2, 0).unwrap(), &[(100.0f64 / 255.0) as f32, (1000.0f64 / 65535.0) as f32][..]);
    assert_eq!(tiff.report.scaling, "integer samples ÷ their type's maximum (0…1)");
}

/// The streamed layouts of [`WRITE`].
const STREAMED: [&str; 5] =
    ["planar_strips.tif", "chunky_strips.tif", "chunky_tiles.tif", "planar_tiles.tif", "one_strip.tif"];

fn open_as(path: &Path, holding: CubeHolding) -> Source {
    let options = OpenOptions { holding, ..OpenOptions::default() };
    Source::open_with(path, &options).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn xyz_bits(source: &Source, options: &XyzOptions) -> (Vec<[u32; 3]>, SampleReport) {
    let stage = compute_xyz(source, options).unwrap_or_else(|e| panic!("{e}"));
    (stage.xyz.data().iter().map(|p| p.map(f32::to_bits)).collect(), stage.report)
}

#[test]
fn every_storage_streams_to_the_whole_reads_bits_and_regions() {
    let Some((dir, _)) = written() else { return };
    // Every file holds the same samples; the whole read of planar tiles whose width is not a
    // whole number of tiles panics inside the `tiff` crate (0.11.3, `read_image_to_buffer`), so
    // the whole read of the planar strips stands for all of them.
    let whole = open_as(&dir.path().join(STREAMED[0]), CubeHolding::Whole);
    let Source::Spectral(cube) = &whole else { panic!("kinds") };
    for name in STREAMED {
        let path = dir.path().join(name);
        let streamed = open_as(&path, CubeHolding::Streamed);
        let Source::Streamed(file) = &streamed else { panic!("{name}: did not stream") };
        for options in [
            XyzOptions::default(),
            XyzOptions { method: "exact-f32".parse().unwrap(), ..XyzOptions::default() },
            XyzOptions { method: "wyman-multi".parse().unwrap(), ..XyzOptions::default() },
        ] {
            let (a, b) = (xyz_bits(&whole, &options), xyz_bits(&streamed, &options));
            assert!(a.0 == b.0, "{name}: XYZ differs with {options:?}");
            assert_eq!(a.1, b.1, "{name}: sample report");
            assert!(a.1.nonfinite_pixels > 0, "{name}: the fixture has no-data samples");
        }
        for (cols, rows) in [(0..37, 0..29), (15..18, 14..19), (36..37, 28..29), (0..1, 3..4)] {
            let region = file.region(cols.clone(), rows.clone()).unwrap();
            let want: Vec<u32> = rows
                .clone()
                .flat_map(|r| cols.clone().flat_map(move |c| cube.pixel(c, r).unwrap().iter().map(|v| v.to_bits())))
                .collect();
            let got: Vec<u32> = region.data().iter().map(|v| v.to_bits()).collect();
            assert!(got == want, "{name}: region {cols:?} × {rows:?} differs from the cube's");
        }
        let outside = file.region(0..38, 0..1).unwrap_err().to_string();
        assert!(outside.contains("do not lie in the 37×29 image"), "{outside}");
    }
    // The whole read of the planar tiles is an error that says what failed, not a panic.
    let tiles = dir.path().join("planar_tiles.tif");
    let info = spectone(&[OsStr::new("info"), tiles.as_os_str()]);
    let err = common::stderr(&info);
    assert_eq!(info.status.code(), Some(1), "{err}");
    assert!(err.contains("the tiff crate failed on page 1 ("), "{err}");
}

#[test]
fn a_cut_or_corrupt_tiff_is_a_typed_error_never_a_panic_nor_an_output() {
    let Some((dir, _)) = written() else { return };
    for name in ["cut_0.tif", "cut_1.tif", "cut_2.tif", "cut_3.tif", "corrupt_tile.tif"] {
        let path = dir.path().join(name);
        let out = dir.path().join(format!("{name}.exr"));
        let o = spectone(&[OsStr::new("xyz"), path.as_os_str(), OsStr::new("-o"), out.as_os_str()]);
        let err = common::stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(err.starts_with(&format!("spectone: error: {}: ", path.display())), "{name}: {err}");
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        let why = if name.starts_with("cut") { "(truncated)" } else { "strip or tile " };
        assert!(err.contains(why), "{name}: {err}");
        assert!(!out.exists(), "{name}: a damaged file left an output");
    }
}
