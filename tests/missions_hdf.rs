//! The HDF5 products of imaging spectrometers: NASA EMIT L1B radiance and L2A reflectance and
//! AVIRIS-3/5 L2A reflectance written by netCDF4, and PRISMA L1 and L2D written by h5py, each in its
//! product's layout (docs/formats.md names the documents), and beside them an EnMAP L2A product
//! and a GeoTIFF with GDAL's band metadata written by tifffile. Each holds the 24 patches of the
//! ColorChecker (BabelColor's average spectra, as colour-science ships them), lit by D65 (the
//! radiances are those spectra × D65): rendered by spectone, every patch must be within ΔE2000 2 of
//! the chart's published colour (BabelColor's average xyY under D50, Bradford-adapted to D65, in
//! sRGB), computed by colour-science. Fill values must be counted by `info` and rendered black,
//! EMIT's bad band (filled with 50, far from any reflectance) must not be a colour, `--ortho` must
//! place the patches where EMIT's GLT says, and mutated files must give errors naming the file
//! and the dataset. Streamed (`xyz`, `render`, the viewer's large files), every product and grid
//! gives the whole read's XYZ bits, its regions the whole cube's samples, under a budget the
//! whole cube exceeds; a corrupt chunk or a cut file is one line of error and no output.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::ffi::{OsStr, OsString};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use common::{python, python_output, run_ok, spectone, stderr};
use spectone::core::pipeline::{compute_xyz, compute_xyz_with_progress, XyzOptions};
use spectone::core::source::{CubeHolding, OpenOptions, Source};
use spectone::core::spectral::illuminant::Illuminant;
use spectone::core::spectral::xyz::SampleReport;

const EMIT_L2A: &str = "EMIT_L2A_RFL_001_20240101T000000_2400100_001.nc";
const EMIT_L1B: &str = "EMIT_L1B_RAD_001_20240101T000000_2400100_001.nc";
const AVIRIS: &str = "AV320240101t000000_000_L2A_OE_00000000_RFL_ORT.nc";
const PRISMA: &str = "PRS_L2D_STD_20240101000000_20240101000004_0001.he5";
const PRISMA_L1: &str = "PRS_L1_STD_OFFL_20240101000000_20240101000004_0001.he5";
/// The two TIFF products beside them, for the same true-colour check.
const ENMAP: &str = "ENMAP01-____L2A-DT0000000001_20240601T101010Z_001_V010400_20240602T000000Z-SPECTRAL_IMAGE.TIF";
const GDAL_TIFF: &str = "chart_gdal.tif";

/// Writes the four products and the mutated files into argv[1]: a 6×5 image whose rows 0–3 hold
/// the 24 patches (patch i at column i % 6, row i // 6) and whose row 4 repeats row 0 with fill
/// values at (1, 4) and (4, 4) (EMIT) or (2, 4) (AVIRIS).
const WRITE: &str = r#"
import os, sys, numpy as np, netCDF4, h5py, tifffile, colour
out = sys.argv[1]
cmfs = colour.MSDS_CMFS['CIE 1931 2 Degree Standard Observer']
d65 = colour.SDS_ILLUMINANTS['D65']
chart = colour.SDS_COLOURCHECKERS['BabelColor Average']
W, H = 6, 5  # 24 patches in rows 0-3; row 4 holds the fill pixels

def reflectances(centres):
    shape = colour.SpectralShape(360, 830, 1)
    table = np.array([sd.copy().align(shape).values for sd in chart.values()])
    return np.array([np.interp(centres, shape.wavelengths, r) for r in table])  # 24 × B

def cube(centres):
    """H × W × B reflectance: patch i at (i % 6, i // 6); row 4 repeats row 0."""
    r = reflectances(centres)
    c = np.zeros((H, W, len(centres)), np.float64)
    for i in range(24):
        c[i // 6, i % 6] = r[i]
    c[4] = c[0]
    return c

def radiance_scale(centres):
    """W m-2 sr-1 nm-1 per unit reflectance: D65 at the band centres, a perfect white at Y = 1 cd/m²."""
    d = np.interp(centres, d65.wavelengths, d65.values)
    ybar = np.interp(cmfs.wavelengths, cmfs.wavelengths, cmfs.values[:, 1])
    white = 683.0 * np.trapezoid(np.interp(cmfs.wavelengths, d65.wavelengths, d65.values) * ybar, cmfs.wavelengths)
    return d / white

def emit(name, quantity, bands=None, units=None, drop=None, rank2=False, fwhm_short=False, good=True, glt=True):
    centres = np.arange(381.0, 1000.0, 7.4)
    fwhm = np.full(len(centres), 8.5)
    values = cube(centres)
    bad = int(np.argmin(np.abs(centres - 700.0)))
    if quantity == 'radiance':
        values = values * radiance_scale(centres) * 100.0  # W m-2 → µW cm-2
    else:
        values[:, :, bad] = 50.0  # a bad band (good_wavelengths 0): never a colour
    values[4, 1] = -9999.0
    values[4, 4] = -9999.0
    ds = netCDF4.Dataset(os.path.join(out, name), 'w', format='NETCDF4')
    ds.title = 'EMIT L1B At-Sensor Calibrated Radiance' if quantity == 'radiance' else 'EMIT L2A Estimated Surface Reflectance'
    ds.createDimension('downtrack', H); ds.createDimension('crosstrack', W); ds.createDimension('bands', len(centres))
    if drop != quantity:
        dims = ('downtrack', 'crosstrack') if rank2 else ('downtrack', 'crosstrack', 'bands')
        v = ds.createVariable(quantity, 'f4', dims, fill_value=np.float32(-9999.0))
        v.units = units or ('uW/cm^2/SR/nm' if quantity == 'radiance' else 'unitless')
        v[:] = values[:, :, 0] if rank2 else values
    g = ds.createGroup('sensor_band_parameters')
    w = g.createVariable('wavelengths', 'f4', ('bands',)); w.units = 'nm'; w[:] = centres
    if drop != 'fwhm':
        if fwhm_short:
            g.createDimension('short', len(centres) - 1)
            f = g.createVariable('fwhm', 'f4', ('short',)); f[:] = fwhm[:-1]
        else:
            f = g.createVariable('fwhm', 'f4', ('bands',)); f.units = 'nm'; f[:] = fwhm
    if quantity == 'reflectance' and good:
        gw = g.createVariable('good_wavelengths', 'f4', ('bands',))
        flags = np.ones(len(centres)); flags[bad] = 0
        gw[:] = flags
    if glt:
        loc = ds.createGroup('location')
        loc.createDimension('ortho_y', H + 1); loc.createDimension('ortho_x', W)
        gx = loc.createVariable('glt_x', 'i4', ('ortho_y', 'ortho_x'))
        gy = loc.createVariable('glt_y', 'i4', ('ortho_y', 'ortho_x'))
        # The ortho grid is the sensor grid turned upside down (row r shows sensor row H-1-r),
        # with a last row of no pixel (0).
        xs = np.zeros((H + 1, W), np.int32); ys = np.zeros((H + 1, W), np.int32)
        for r in range(H):
            xs[r] = np.arange(1, W + 1); ys[r] = H - r
        gx[:] = xs; gy[:] = ys
    ds.close()

def aviris(name):
    centres = np.arange(377.0, 1000.0, 7.5)
    fwhm = np.full(len(centres), 8.0)
    values = cube(centres)
    values[4, 2] = -9999.0
    ds = netCDF4.Dataset(os.path.join(out, name), 'w', format='NETCDF4')
    ds.createDimension('wavelength', len(centres)); ds.createDimension('northing', H); ds.createDimension('easting', W)
    g = ds.createGroup('reflectance')
    v = g.createVariable('reflectance', 'f4', ('wavelength', 'northing', 'easting'), fill_value=np.float32(-9999.0))
    v.units = 'unitless'
    v[:] = np.transpose(values, (2, 0, 1))
    w = g.createVariable('wavelength', 'f4', ('wavelength',)); w.units = 'nm'; w[:] = centres
    f = g.createVariable('fwhm', 'f4', ('wavelength',)); f.units = 'nm'; f[:] = fwhm
    ds.close()

def prisma(name, scale_max=1.0):
    # 66 VNIR bands listed from long to short, three unused (0) among them, as L2D lists them.
    used = np.linspace(1010.0, 402.0, 63)
    centres = np.concatenate([[0.0], used[:30], [0.0], used[30:], [0.0]])
    fwhm = np.where(centres > 0, 10.5, 0.0)  # PRISMA VNIR: FWHM ≥ the spacing (9.8 nm here)
    lo, hi = 0.0, 1.0
    values = cube(np.where(centres > 0, centres, 500.0))
    dn = np.clip(np.round((values - lo) / (hi - lo) * 65535.0), 0, 65535).astype(np.uint16)
    with h5py.File(os.path.join(out, name), 'w') as f:
        f.attrs['List_Cw_Vnir'] = centres.astype(np.float32)
        f.attrs['List_Fwhm_Vnir'] = fwhm.astype(np.float32)
        f.attrs['List_Cw_Vnir_Flags'] = (centres > 0).astype(np.int8)
        f.attrs['L2ScaleVnirMin'] = np.float32(lo)
        f.attrs['L2ScaleVnirMax'] = np.float32(scale_max)
        f.attrs['Processing_Level'] = np.bytes_('2D')
        f.create_group('HDFEOS INFORMATION').create_dataset('StructMetadata.0', data=np.bytes_('GROUP=SwathStructure'))
        fields = f.create_group('HDFEOS/SWATHS/PRS_L2D_HCO/Data Fields')
        fields.create_dataset('VNIR_Cube', data=np.transpose(dn, (0, 2, 1)))  # rows × bands × columns

def prisma_l1(name):
    # L1 radiance, W m-2 sr-1 um-1 = DN / ScaleFactor_Vnir - Offset_Vnir: the chart lit as EMIT's
    # radiance is, per micrometre, scaled so that the brightest sample is DN 60000.
    used = np.linspace(1010.0, 402.0, 63)
    centres = np.concatenate([[0.0], used[:30], [0.0], used[30:], [0.0]])
    fwhm = np.where(centres > 0, 10.5, 0.0)
    c = np.where(centres > 0, centres, 500.0)
    per_um = cube(c) * radiance_scale(c) * 1000.0
    scale = np.float32(60000.0 / per_um.max())
    dn = np.clip(np.round(per_um * scale), 0, 65535).astype(np.uint16)
    with h5py.File(os.path.join(out, name), 'w') as f:
        f.attrs['List_Cw_Vnir'] = centres.astype(np.float32)
        f.attrs['List_Fwhm_Vnir'] = fwhm.astype(np.float32)
        f.attrs['List_Cw_Vnir_Flags'] = (centres > 0).astype(np.int8)
        f.attrs['ScaleFactor_Vnir'] = scale
        f.attrs['Offset_Vnir'] = np.float32(0.0)
        f.attrs['Processing_Level'] = np.bytes_('1')
        f.create_group('HDFEOS INFORMATION').create_dataset('StructMetadata.0', data=np.bytes_('GROUP=SwathStructure'))
        fields = f.create_group('HDFEOS/SWATHS/PRS_L1_HCO/Data Fields')
        fields.create_dataset('VNIR_Cube', data=np.transpose(dn, (0, 2, 1)))  # rows × bands × columns

emit('EMIT_L2A_RFL_001_20240101T000000_2400100_001.nc', 'reflectance')
emit('EMIT_L1B_RAD_001_20240101T000000_2400100_001.nc', 'radiance')
aviris('AV320240101t000000_000_L2A_OE_00000000_RFL_ORT.nc')
prisma('PRS_L2D_STD_20240101000000_20240101000004_0001.he5')
prisma_l1('PRS_L1_STD_OFFL_20240101000000_20240101000004_0001.he5')

# EnMAP L2A (DLR's L2A Product Specification: int16 DN, reflectance = GainOfBand·DN +
# OffsetOfBand from METADATA.XML, backgroundValue −32768, here at (3, 4)) and a GeoTIFF with
# GDAL's band metadata (`wavelength`, `fwhm`, `wavelength_units` per band, as GDAL writes an
# ENVI file's; float radiance, GDAL_NODATA −9999 at (5, 4)), both written by tifffile.
def enmap(product):
    centres = np.arange(418.0, 1000.0, 6.5)
    fwhm = np.full(len(centres), 8.0)
    dn = np.round(cube(centres) / 1e-4).astype(np.int16)
    dn[4, 3] = -32768
    rows = ''.join(f'<bandID number="{b + 1}"><wavelengthCenterOfBand>{c!r}</wavelengthCenterOfBand>'
                   f'<FWHMOfBand>{f!r}</FWHMOfBand><GainOfBand>0.0001</GainOfBand><OffsetOfBand>0.0</OffsetOfBand></bandID>\n'
                   for b, (c, f) in enumerate(zip(centres.tolist(), fwhm.tolist())))
    xml = ('<?xml version="1.0" encoding="UTF-8"?>\n<level_X><metadata><name>' + product + '</name></metadata>'
           '<base><level>L2A</level></base><specific><bandCharacterisation>\n' + rows
           + '</bandCharacterisation><backgroundValue>-32768</backgroundValue></specific></level_X>\n')
    tifffile.imwrite(os.path.join(out, f'{product}-SPECTRAL_IMAGE.TIF'), np.transpose(dn, (2, 0, 1)),
                     photometric='minisblack', planarconfig='separate')
    with open(os.path.join(out, f'{product}-METADATA.XML'), 'w') as f:
        f.write(xml)

def gdal_geotiff(name):
    centres = np.arange(400.0, 1001.0, 10.0)
    radiance = (cube(centres) * radiance_scale(centres)).astype(np.float32)
    radiance[4, 5] = -9999.0
    items = ''.join(f'  <Item name="wavelength" sample="{b}">{c!r}</Item>\n  <Item name="fwhm" sample="{b}">10.0</Item>\n'
                    f'  <Item name="wavelength_units" sample="{b}">Nanometers</Item>\n' for b, c in enumerate(centres.tolist()))
    tags = [(42112, 's', 0, '<GDALMetadata>\n' + items + '</GDALMetadata>\n', True), (42113, 's', 0, '-9999', True)]
    tifffile.imwrite(os.path.join(out, name), np.transpose(radiance, (2, 0, 1)), photometric='minisblack',
                     planarconfig='separate', extratags=tags)

enmap('ENMAP01-____L2A-DT0000000001_20240601T101010Z_001_V010400_20240602T000000Z')
gdal_geotiff('chart_gdal.tif')
# Mutations, each giving one error.
emit('missing_fwhm.nc', 'reflectance', drop='fwhm')
emit('missing_cube.nc', 'reflectance', drop='reflectance')
emit('rank2.nc', 'radiance', rank2=True)
emit('band_mismatch.nc', 'reflectance', fwhm_short=True)
emit('unknown_unit.nc', 'radiance', units='furlongs per fortnight')
emit('no_glt.nc', 'reflectance', glt=False)
prisma('nan_scale.he5', scale_max=np.nan)

# Larger products, read in many blocks under a small --max-memory: random values (negatives,
# fill pixels and single fill samples), each in its product's axis order and storage (EMIT
# deflated in chunks of 10 rows, AVIRIS contiguous, PRISMA deflated in chunks of 8 rows); EMIT's
# GLT shows sensor pixels in random order, some twice, some by a negative index, some not at all.
rng = np.random.default_rng(23)
BH, BW = 300, 64

def noisy(shape):
    v = rng.uniform(-0.05, 1.0, shape)
    v[rng.random(shape[:2]) < 0.01] = -9999.0
    v[rng.random(shape) < 0.001] = -9999.0
    return v.astype(np.float32)

def big_emit(name):
    centres = np.arange(381.0, 1000.0, 7.4)
    ds = netCDF4.Dataset(os.path.join(out, name), 'w', format='NETCDF4')
    ds.createDimension('downtrack', BH); ds.createDimension('crosstrack', BW); ds.createDimension('bands', len(centres))
    v = ds.createVariable('reflectance', 'f4', ('downtrack', 'crosstrack', 'bands'), fill_value=np.float32(-9999.0),
                          zlib=True, chunksizes=(10, BW, len(centres)))
    v.units = 'unitless'
    v[:] = noisy((BH, BW, len(centres)))
    g = ds.createGroup('sensor_band_parameters')
    w = g.createVariable('wavelengths', 'f4', ('bands',)); w.units = 'nm'; w[:] = centres
    f = g.createVariable('fwhm', 'f4', ('bands',)); f.units = 'nm'; f[:] = np.full(len(centres), 8.5)
    flags = np.ones(len(centres)); flags[40] = 0
    g.createVariable('good_wavelengths', 'f4', ('bands',))[:] = flags
    loc = ds.createGroup('location')
    GH, GW = BH + 10, BW + 6
    loc.createDimension('ortho_y', GH); loc.createDimension('ortho_x', GW)
    xs = rng.integers(-BW, BW + 1, (GH, GW)).astype(np.int32)
    ys = rng.integers(-BH, BH + 1, (GH, GW)).astype(np.int32)
    xs[:4] = 0
    loc.createVariable('glt_x', 'i4', ('ortho_y', 'ortho_x'))[:] = xs
    loc.createVariable('glt_y', 'i4', ('ortho_y', 'ortho_x'))[:] = ys
    ds.close()

def big_aviris(name):
    centres = np.arange(377.0, 1000.0, 7.5)
    ds = netCDF4.Dataset(os.path.join(out, name), 'w', format='NETCDF4')
    ds.createDimension('wavelength', len(centres)); ds.createDimension('northing', BH); ds.createDimension('easting', BW)
    g = ds.createGroup('reflectance')
    v = g.createVariable('reflectance', 'f4', ('wavelength', 'northing', 'easting'), fill_value=np.float32(-9999.0),
                         contiguous=True)
    v.units = 'unitless'
    v[:] = np.transpose(noisy((BH, BW, len(centres))), (2, 0, 1))
    g.createVariable('wavelength', 'f4', ('wavelength',))[:] = centres
    g['wavelength'].units = 'nm'
    g.createVariable('fwhm', 'f4', ('wavelength',))[:] = np.full(len(centres), 8.0)
    g['fwhm'].units = 'nm'
    ds.close()

def big_prisma(name):
    used = np.linspace(1010.0, 402.0, 63)
    centres = np.concatenate([[0.0], used[:30], [0.0], used[30:], [0.0]])
    with h5py.File(os.path.join(out, name), 'w') as f:
        f.attrs['List_Cw_Vnir'] = centres.astype(np.float32)
        f.attrs['List_Fwhm_Vnir'] = np.where(centres > 0, 10.5, 0.0).astype(np.float32)
        f.attrs['L2ScaleVnirMin'] = np.float32(0.0)
        f.attrs['L2ScaleVnirMax'] = np.float32(1.0)
        fields = f.create_group('HDFEOS/SWATHS/PRS_L2D_HCO/Data Fields')
        dn = rng.integers(0, 65536, (BH, len(centres), BW)).astype(np.uint16)
        fields.create_dataset('VNIR_Cube', data=dn, chunks=(8, len(centres), BW), compression='gzip')

big_emit('big_emit.nc')
big_aviris('big_aviris.nc')
big_prisma('big_prisma.he5')
# Damage to the deflated EMIT cube: 64 bytes zeroed inside its sixth chunk, and the file cut
# inside that chunk, at a third, at two thirds, and one byte short.
with h5py.File(os.path.join(out, 'big_emit.nc'), 'r') as f:
    chunk = f['reflectance'].id.get_chunk_info(5)
big = open(os.path.join(out, 'big_emit.nc'), 'rb').read()
middle = chunk.byte_offset + chunk.size // 2
damaged = bytearray(big); damaged[middle:middle + 64] = bytes(64)
open(os.path.join(out, 'corrupt_chunk.nc'), 'wb').write(bytes(damaged))
for k, end in enumerate([middle, len(big) // 3, 2 * len(big) // 3, len(big) - 1]):
    open(os.path.join(out, f'cut_{k}.nc'), 'wb').write(big[:end])

whole = open(os.path.join(out, 'EMIT_L2A_RFL_001_20240101T000000_2400100_001.nc'), 'rb').read()
open(os.path.join(out, 'truncated.nc'), 'wb').write(whole[: len(whole) // 2])
ds = netCDF4.Dataset(os.path.join(out, 'empty.nc'), 'w', format='NETCDF4')
ds.createDimension('downtrack', 5); ds.createDimension('crosstrack', None); ds.createDimension('bands', 3)
ds.createVariable('radiance', 'f4', ('downtrack', 'crosstrack', 'bands'))
g = ds.createGroup('sensor_band_parameters')
g.createVariable('wavelengths', 'f4', ('bands',))[:] = [450.0, 550.0, 650.0]; g['wavelengths'].units = 'nm'
g.createVariable('fwhm', 'f4', ('bands',))[:] = [10.0, 10.0, 10.0]; g['fwhm'].units = 'nm'
ds.close()
with h5py.File(os.path.join(out, 'unknown.h5'), 'w') as f:
    f['temperature'] = np.zeros((2, 2))
"#;

/// Prints the largest ΔE2000 between the 16-bit sRGB PNG argv[1] and the chart's published
/// colours, after undoing spectone's tone map (k = 1: Y₀ = Y/(1+Y), so XYZ = XYZ₀/(1 − Y₀));
/// argv[2] = "flipped" reads the patches from the orthorectified grid of the EMIT file (sensor row
/// 4 − r at grid row r); argv[3] lists the pixels that must be black, "x,y;x,y".
const CHECK: &str = r#"
import sys, numpy as np, png, colour
path, grid, black = sys.argv[1], sys.argv[2], sys.argv[3]
w, h, rows, info = png.Reader(filename=path).asDirect()
assert info['bitdepth'] == 16, info
rgb = np.vstack([np.asarray(r, np.float64) for r in rows]).reshape(h, w, info['planes'])[..., :3] / 65535.0
for p in filter(None, black.split(';')):
    x, y = map(int, p.split(','))
    assert (rgb[y, x] == 0).all(), f'pixel ({x}, {y}) should be black (fill / no GLT pixel), is {rgb[y, x]}'
srgb = colour.RGB_COLOURSPACES['sRGB']
d65 = colour.CCS_ILLUMINANTS['CIE 1931 2 Degree Standard Observer']['D65']
shown = colour.cctf_decoding(rgb, 'sRGB') @ srgb.matrix_RGB_to_XYZ.T
shown = shown / (1.0 - shown[..., 1:2])
chart = colour.CCS_COLOURCHECKERS['BabelColor Average']
worst = 0.0
for i, xyY in enumerate(chart.data.values()):
    XYZ = colour.adaptation.chromatic_adaptation_VonKries(
        colour.xyY_to_XYZ(xyY), colour.xy_to_XYZ(chart.illuminant), colour.xy_to_XYZ(d65), transform='Bradford')
    published = np.clip(XYZ @ srgb.matrix_XYZ_to_RGB.T, 0, 1) @ srgb.matrix_RGB_to_XYZ.T
    row = i // 6 if grid == 'sensor' else 4 - i // 6
    places = [(i % 6, row)] + ([(i % 6, 4 if grid == 'sensor' else 0)] if i < 6 else [])
    for x, y in places:
        if f'{x},{y}' in black.split(';'):
            continue
        de = float(colour.delta_E(colour.XYZ_to_Lab(shown[y, x], d65), colour.XYZ_to_Lab(published, d65), method='CIE 2000'))
        worst = max(worst, de)
print(worst)
"#;

/// The products in a temporary folder; `None` when the test environment's Python is not set
/// (see `common::python`).
fn written() -> Option<tempfile::TempDir> {
    let dir = tempfile::tempdir().unwrap();
    python_output(python("HDF5 products written by netCDF4 and h5py")?, WRITE, &[dir.path().as_os_str()]);
    Some(dir)
}

/// `spectone render` of `name` as a 16-bit sRGB PNG, with `extra` arguments.
fn render(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(format!("{name}{}.png", extra.join("")));
    let mut args: Vec<OsString> = vec!["render".into(), dir.join(name).into()];
    args.extend(["--primaries", "srgb", "--transfer", "srgb", "--bit-depth", "16", "-o"].map(OsString::from));
    args.push(out.clone().into());
    args.extend(extra.iter().map(OsString::from));
    run_ok(&args);
    out
}

/// colour-science's largest ΔE2000 of the patches in `png` (see [`CHECK`]).
fn worst_delta_e(png: &Path, grid: &str, black: &str) -> f64 {
    let python = python("the ΔE2000 of the rendered chart").unwrap();
    let args = [png.as_os_str(), OsStr::new(grid), OsStr::new(black)];
    python_output(python, CHECK, &args).trim().parse().unwrap()
}

#[test]
fn every_product_shows_the_chart_in_true_colour() {
    let Some(dir) = written() else { return };
    let products = [
        (EMIT_L2A, "1,4;4,4"),
        (EMIT_L1B, "1,4;4,4"),
        (AVIRIS, "2,4"),
        (PRISMA, ""),
        (PRISMA_L1, ""),
        (ENMAP, "3,4"),
        (GDAL_TIFF, "5,4"),
    ];
    for (name, black) in products {
        let png = render(dir.path(), name, &[]);
        let worst = worst_delta_e(&png, "sensor", black);
        assert!(worst <= 2.0, "{name}: a patch is ΔE2000 {worst} from the chart's published colour");
    }
}

#[test]
fn ortho_places_the_pixels_where_the_glt_says() {
    let Some(dir) = written() else { return };
    let png = render(dir.path(), EMIT_L2A, &["--ortho"]);
    assert_eq!(common::decode_png(&png).size, (6, 6), "the GLT's grid");
    // Sensor fill pixels (1, 4) and (4, 4) are at grid row 0; grid row 5 has no sensor pixel.
    let worst = worst_delta_e(&png, "flipped", "1,0;4,0;0,5;1,5;2,5;3,5;4,5;5,5");
    assert!(worst <= 2.0, "ortho: a patch is ΔE2000 {worst} from the chart's published colour");
    let info = run_ok(&["info".as_ref(), "--ortho".as_ref(), dir.path().join(EMIT_L2A).as_os_str()]);
    assert!(info.contains("6×6 pixels, 6 with no sensor pixel (GLT index 0, not finite)"), "{info}");
    assert!(info.contains("no-data: -9999 (`reflectance@_FillValue`): 2 pixels"), "{info}");
}

#[test]
fn info_says_where_each_value_came_from() {
    let Some(dir) = written() else { return };
    let info = |name: &str| run_ok(&["info".as_ref(), dir.path().join(name).as_os_str()]);
    let cases: [(&str, &[&str]); 5] = [
        (
            EMIT_L2A,
            &[
                "product: NASA EMIT L2A reflectance (dataset `reflectance`)",
                "wavelengths: `sensor_band_parameters/wavelengths` ± `sensor_band_parameters/fwhm`/2 (nm)",
                "no-data: -9999 (`reflectance@_FillValue`): 2 pixels, counted as not finite",
                "bad bands: 1 (`sensor_band_parameters/good_wavelengths` = 0), left out",
                "grid: the sensor's (downtrack × crosstrack)",
            ],
        ),
        (
            EMIT_L1B,
            &[
                "product: NASA EMIT L1B radiance (dataset `radiance`)",
                "values: radiance: `radiance` × 0.01 from uW/cm^2/SR/nm to W·m⁻²·sr⁻¹·nm⁻¹",
                "no-data: -9999 (`radiance@_FillValue`): 2 pixels",
            ],
        ),
        (
            AVIRIS,
            &[
                "product: AVIRIS-3/5 L2A orthorectified reflectance (dataset `reflectance/reflectance`)",
                "wavelengths: `reflectance/wavelength` ± `reflectance/fwhm`/2 (nm)",
                "no-data: -9999 (`reflectance/reflectance@_FillValue`): 1 pixels",
            ],
        ),
        (
            PRISMA,
            &[
                "product: PRISMA L2D reflectance (VNIR cube)",
                "values: reflectance: L2ScaleVnirMin + DN·(L2ScaleVnirMax − L2ScaleVnirMin)/65535 = 0 + DN·",
                "unused bands: 3 (centre 0), left out",
                "no-data: none",
            ],
        ),
        (
            PRISMA_L1,
            &[
                "product: PRISMA L1 radiance (VNIR cube) (dataset `HDFEOS/SWATHS/PRS_L1_HCO/Data Fields/VNIR_Cube`)",
                "values: radiance: (DN / ScaleFactor_Vnir − Offset_Vnir) × 0.001 from W m-2 sr-1 um-1 to W·m⁻²·sr⁻¹·nm⁻¹",
                "radiance per nm",
            ],
        ),
    ];
    for (name, lines) in cases {
        let text = info(name);
        for line in lines {
            assert!(text.contains(line), "{name}: no `{line}` in\n{text}");
        }
    }
}

#[test]
fn bad_files_name_the_file_and_the_dataset() {
    let Some(dir) = written() else { return };
    let file = |name: &str| dir.path().join(name).display().to_string();
    let cases = [
        ("missing_fwhm.nc", format!("{}: dataset `sensor_band_parameters/fwhm` is missing", file("missing_fwhm.nc"))),
        (
            "missing_cube.nc",
            format!("{}: EMIT's cube (dataset `radiance` or `reflectance`) is missing", file("missing_cube.nc")),
        ),
        ("rank2.nc", format!("{}: dataset `radiance` has shape [5, 6]; expected a 3-D cube", file("rank2.nc"))),
        (
            "band_mismatch.nc",
            format!(
                "{}: dataset `sensor_band_parameters/fwhm` has 83 values, but the cube `reflectance` has 84 bands",
                file("band_mismatch.nc")
            ),
        ),
        (
            "unknown_unit.nc",
            format!(
                "{}: dataset `radiance`: unit `furlongs per fortnight` is not a spectral radiance unit",
                file("unknown_unit.nc")
            ),
        ),
        (
            "nan_scale.he5",
            format!("{}: attribute `@L2ScaleVnirMax`: value 1 = NaN is not a finite number", file("nan_scale.he5")),
        ),
        ("truncated.nc", format!("{}: cannot open as HDF5 (NetCDF4): ", file("truncated.nc"))),
        ("empty.nc", format!("{}: dataset `radiance`: shape [5, 0, 3] holds no pixels", file("empty.nc"))),
        ("unknown.h5", format!("{}: an HDF5 file of no known layout", file("unknown.h5"))),
    ];
    for (name, want) in cases {
        // `render` streams the cube, `info` reads it whole: the same checks, the same message.
        let o = spectone(&[
            OsStr::new("render"),
            dir.path().join(name).as_os_str(),
            OsStr::new("-o"),
            dir.path().join("x.png").as_os_str(),
        ]);
        assert!(!o.status.success() && stderr(&o).contains(&want), "{name}: {}", stderr(&o));
        let o = spectone(&[OsStr::new("info"), dir.path().join(name).as_os_str()]);
        assert!(!o.status.success() && stderr(&o).contains(&want), "{name} (info): {}", stderr(&o));
    }
    let o = spectone(&[
        OsStr::new("render"),
        OsStr::new("--ortho"),
        dir.path().join("no_glt.nc").as_os_str(),
        OsStr::new("-o"),
        dir.path().join("y.png").as_os_str(),
    ]);
    assert!(stderr(&o).contains("dataset `location/glt_x` is missing"), "{}", stderr(&o));
}

/// A budget under which every larger product streams and none can be read whole.
const SMALL_BUDGET: u64 = 3 << 20;
/// The larger products (see [`WRITE`]), read in many blocks under [`SMALL_BUDGET`].
const BIG: [&str; 3] = ["big_emit.nc", "big_aviris.nc", "big_prisma.he5"];

/// The XYZ bits and sample report of `source` by `options`.
fn xyz_of(source: &Source, options: &XyzOptions) -> (usize, usize, Vec<[u32; 3]>, SampleReport) {
    let stage = compute_xyz(source, options).unwrap_or_else(|e| panic!("{e}"));
    let bits = stage.xyz.data().iter().map(|p| p.map(f32::to_bits)).collect();
    (stage.xyz.width(), stage.xyz.height(), bits, stage.report)
}

/// The whole read of `path` and its streamed read under `budget`, `--ortho` or not.
fn whole_and_streamed(path: &Path, ortho: bool, budget: u64) -> (Source, Source) {
    let open = |holding, max_memory| {
        let options = OpenOptions { holding, ortho, max_memory, ..OpenOptions::default() };
        Source::open_with(path, &options).unwrap_or_else(|e| panic!("{e}"))
    };
    let streamed = open(CubeHolding::Streamed, budget);
    assert!(matches!(streamed, Source::Streamed(_)), "{} did not stream", path.display());
    (open(CubeHolding::Whole, OpenOptions::default().max_memory), streamed)
}

#[test]
fn streamed_xyz_is_the_whole_reads_bits_for_every_product_and_grid() {
    let Some(dir) = written() else { return };
    let cases = [EMIT_L2A, EMIT_L1B, AVIRIS, PRISMA, PRISMA_L1].into_iter().chain(BIG).map(|n| (n, false));
    for (name, ortho) in cases.chain([(EMIT_L2A, true), (EMIT_L1B, true), (BIG[0], true)]) {
        let (whole, streamed) = whole_and_streamed(&dir.path().join(name), ortho, SMALL_BUDGET);
        for options in [
            XyzOptions::default(),
            XyzOptions { illuminant: Illuminant::A, ..XyzOptions::default() },
            XyzOptions { method: "exact-f32".parse().unwrap(), ..XyzOptions::default() },
            XyzOptions { method: "wyman-multi".parse().unwrap(), ..XyzOptions::default() },
        ] {
            let (a, b) = (xyz_of(&whole, &options), xyz_of(&streamed, &options));
            assert_eq!((a.0, a.1), (b.0, b.1), "{name} (ortho {ortho}): size");
            assert!(a.2 == b.2, "{name} (ortho {ortho}): XYZ differs with {options:?}");
            assert_eq!(a.3, b.3, "{name} (ortho {ortho}): sample report");
            assert!(name.ends_with(".he5") || a.3.nonfinite_pixels > 0, "{name}: the fixture has fill pixels");
        }
    }
}

#[test]
fn regions_read_on_demand_are_the_whole_cubes_pixels() {
    let Some(dir) = written() else { return };
    for (name, ortho) in [(BIG[0], false), (BIG[0], true), (BIG[1], false), (BIG[2], false), (EMIT_L2A, true)] {
        let (whole, streamed) = whole_and_streamed(&dir.path().join(name), ortho, SMALL_BUDGET);
        let (Source::Spectral(cube), Source::Streamed(file)) = (&whole, &streamed) else { panic!("kinds") };
        let (w, h) = (cube.width(), cube.height());
        assert_eq!(file.size(), (w, h), "{name}");
        // The first rows whole (one hyperslab, or with a random GLT one read a pixel), a corner,
        // a small square and one pixel.
        for (cols, rows) in [(0..w, 0..h.min(10)), (w - 1..w, h - 1..h), (1..4, 2..5), (0..1, 0..1)] {
            let region = file.region(cols.clone(), rows.clone()).unwrap();
            assert_eq!(region.bins(), cube.bins(), "{name}");
            let want: Vec<u32> = rows
                .clone()
                .flat_map(|r| cols.clone().flat_map(move |c| cube.pixel(c, r).unwrap().iter().map(|v| v.to_bits())))
                .collect();
            let got: Vec<u32> = region.data().iter().map(|v| v.to_bits()).collect();
            assert!(got == want, "{name} (ortho {ortho}): region {cols:?} × {rows:?} differs from the cube's");
        }
        let outside = file.region(0..w + 1, 0..1).unwrap_err().to_string();
        assert!(outside.contains("does not lie in the image"), "{outside}");
        if name.starts_with("big") {
            let whole_region = file.region(0..w, 0..h).unwrap_err().to_string();
            assert!(whole_region.contains("more than the limit of 3 MiB"), "{whole_region}");
        }
    }
}

#[test]
fn xyz_streams_under_a_budget_the_whole_cube_would_exceed() {
    let Some(dir) = written() else { return };
    let budget = SMALL_BUDGET.to_string();
    for (name, extra) in BIG.map(|n| (n, None)).into_iter().chain([(BIG[0], Some("--ortho"))]) {
        let path = dir.path().join(name);
        let mut info: Vec<&OsStr> = vec!["info".as_ref(), path.as_os_str(), "--max-memory".as_ref(), budget.as_ref()];
        info.extend(extra.map(OsStr::new));
        let o = spectone(&info);
        assert!(!o.status.success() && stderr(&o).contains("more than the limit of 3 MiB"), "{name}: {}", stderr(&o));
        let out = dir.path().join(format!("{name}{}.exr", extra.unwrap_or("")));
        let mut xyz: Vec<&OsStr> = vec!["xyz".as_ref(), path.as_os_str(), "--max-memory".as_ref(), budget.as_ref()];
        xyz.extend(["-o".as_ref(), out.as_os_str()]);
        xyz.extend(extra.map(OsStr::new));
        run_ok(&xyz);
        let (whole, _) = whole_and_streamed(&path, extra.is_some(), SMALL_BUDGET);
        let (w, h, want, _) = xyz_of(&whole, &XyzOptions::default());
        let image = exr::prelude::read_first_flat_layer_from_file(&out).unwrap().layer_data;
        assert_eq!((image.size.x(), image.size.y()), (w, h), "{name}");
        let planes: Vec<Vec<f32>> =
            image.channel_data.list.iter().map(|c| c.sample_data.values_as_f32().collect()).collect();
        let got: Vec<[u32; 3]> =
            (0..w * h).map(|i| [planes[0][i], planes[1][i], planes[2][i]].map(f32::to_bits)).collect();
        assert!(got == want, "{name} {extra:?}: the written XYZ is not the whole read's");
    }
}

#[test]
fn a_corrupt_chunk_or_a_cut_file_is_a_typed_error_never_a_panic_nor_an_output() {
    let Some(dir) = written() else { return };
    let cases = [
        ("corrupt_chunk.nc", "cannot read `reflectance`: "),
        ("cut_0.nc", "cannot open as HDF5 (NetCDF4): "),
        ("cut_1.nc", "cannot open as HDF5 (NetCDF4): "),
        ("cut_2.nc", "cannot open as HDF5 (NetCDF4): "),
        ("cut_3.nc", "cannot open as HDF5 (NetCDF4): "),
    ];
    for (name, want) in cases {
        let path = dir.path().join(name);
        for (command, extra) in [("xyz", None), ("render", None), ("xyz", Some("--ortho"))] {
            let out = dir.path().join(format!("{name}.{command}.{}", if command == "xyz" { "exr" } else { "png" }));
            let mut args: Vec<&OsStr> = vec![command.as_ref(), path.as_os_str(), "-o".as_ref(), out.as_os_str()];
            args.extend(extra.map(OsStr::new));
            let o = spectone(&args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{name} {command}: {err}");
            assert!(err.contains(&format!("{}: {want}", path.display())), "{name} {command}: {err}");
            assert_eq!(err.lines().count(), 1, "{name} {command}: one line, no HDF5 diagnostics: {err}");
            assert!(!out.exists(), "{name} {command}: a damaged file left an output");
        }
    }
}

#[test]
fn streaming_reports_its_progress_block_by_block_and_can_be_cancelled() {
    let Some(dir) = written() else { return };
    let (_, streamed) = whole_and_streamed(&dir.path().join(BIG[0]), false, SMALL_BUDGET);
    let mut seen = Vec::new();
    compute_xyz_with_progress(&streamed, &XyzOptions::default(), &mut |f| {
        seen.push(f);
        ControlFlow::Continue(())
    })
    .unwrap();
    // 300 rows under 3 MiB: blocks of 10 rows (a whole number of the file's 10-row chunks).
    assert_eq!(seen.len(), 30, "{seen:?}");
    assert!(seen.windows(2).all(|w| w[0] < w[1]) && seen.last() == Some(&1.0), "{seen:?}");
    let mut calls = 0;
    let cancelled = compute_xyz_with_progress(&streamed, &XyzOptions::default(), &mut |_| {
        calls += 1;
        if calls == 3 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    let error = cancelled.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(error.ends_with("big_emit.nc: reading was cancelled"), "{error}");
    assert_eq!(calls, 3, "no block is read after the cancel");
}

#[cfg(feature = "gui")]
#[test]
fn the_viewer_opens_every_product() {
    use spectone::app::state::ViewState;
    use spectone::app::{Command, SpectoneApp};
    let Some(dir) = written() else { return };
    let mut harness = common::viewer::harness_of(|ctx| {
        SpectoneApp::with_state(ctx, ViewState::default(), None).expect("worker thread starts")
    });
    for name in [EMIT_L2A, EMIT_L1B, AVIRIS, PRISMA, PRISMA_L1] {
        harness.state_mut().run_command(Command::Open(dir.path().join(name)));
        common::viewer::settle(&mut harness);
        assert_eq!(common::viewer::shown_error(&harness), None, "{name}");
        let shown = common::viewer::texture(&harness);
        assert_eq!(shown.size, [6, 5], "{name}");
        // Patch 18, the chart's white, is the brightest pixel: no channel near black (linear
        // transfer at auto k puts it near a third of full scale).
        let white = common::viewer::pixel(&shown, 0, 3);
        assert!(white.iter().all(|&c| c > 40), "{name}: white patch shown as {white:?}");
    }
}

#[test]
fn spectrum_reads_every_product_with_its_unit() {
    let Some(dir) = written() else { return };
    let reflectance = "reflectance (unitless)";
    let cases = [
        (EMIT_L2A, reflectance),
        (EMIT_L1B, "W·m⁻²·sr⁻¹·nm⁻¹ (radiance: `radiance` × 0.01 from uW/cm^2/SR/nm"),
        (AVIRIS, reflectance),
        (PRISMA, reflectance),
        (PRISMA_L1, "W·m⁻²·sr⁻¹·nm⁻¹ (radiance: (DN / ScaleFactor_Vnir − Offset_Vnir) × 0.001"),
        (ENMAP, reflectance),
        (GDAL_TIFF, "as stored (the file records no unit)"),
    ];
    for (name, unit) in cases {
        let path = dir.path().join(name);
        let csv = run_ok(&["spectrum".as_ref(), path.as_os_str(), "--at".as_ref(), "0,3".as_ref()]);
        assert!(csv.contains(&format!("# unit: {unit}")), "{name}:\n{csv}");
        assert!(csv.contains("# pixels: 1 (0 left out"), "{name}: the white patch is finite\n{csv}");
        let bands = csv.lines().filter(|l| !l.starts_with('#')).count() - 1;
        assert!(bands >= 40, "{name}: {bands} bands");
    }
}
