"""`spectone.open` reads the products of imaging spectrometers (issue 23): an EMIT L2A
reflectance written by netCDF4 and a PRISMA L2D written by h5py, each in its product's layout
(docs/formats.md names the documents). Their XYZ must be what `spectone.xyz_from_cube` gives for
the same reflectances in the bins the files declare, computed here from the files' own numbers:
the reader's layout, band order, scaling and fill values are what is tested, the integration
is tested elsewhere."""
import h5py
import netCDF4
import numpy as np

import spectone

H, W = 3, 4
# Visible bands whose FWHM equals their spacing, so the bins are centre ± FWHM/2 exactly.
CENTRES = np.arange(400.0, 701.0, 10.0)
BINS = [(c - 5.0, c + 5.0) for c in CENTRES]


def reflectances():
    """H × W × B reflectances, smooth and different in every pixel."""
    rng = np.random.default_rng(23)
    tilt = rng.uniform(-0.5, 0.5, (H, W, 1))
    level = rng.uniform(0.1, 0.8, (H, W, 1))
    return np.clip(level + tilt * (CENTRES - 550.0) / 300.0, 0.0, 1.0).astype(np.float32)


def expected(cube):
    return spectone.xyz_from_cube(cube, BINS, quantity="reflectance", illuminant="d65")


def test_emit_l2a_reflectance_with_its_fill_value(tmp_path):
    cube = reflectances()
    stored = cube.copy()
    stored[1, 2, :] = -9999.0  # EMIT's fill value
    path = tmp_path / "EMIT_L2A_RFL_001_20240101T000000_2400100_001.nc"
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        ds.title = "EMIT L2A Estimated Surface Reflectance"
        ds.createDimension("downtrack", H)
        ds.createDimension("crosstrack", W)
        ds.createDimension("bands", len(CENTRES))
        v = ds.createVariable("reflectance", "f4", ("downtrack", "crosstrack", "bands"), fill_value=np.float32(-9999.0))
        v.units = "unitless"
        v[:] = stored
        g = ds.createGroup("sensor_band_parameters")
        g.createVariable("wavelengths", "f4", ("bands",))[:] = CENTRES
        g.createVariable("fwhm", "f4", ("bands",))[:] = np.full(len(CENTRES), 10.0)
        g.createVariable("good_wavelengths", "f4", ("bands",))[:] = np.ones(len(CENTRES))
    image = spectone.open(path)
    assert image.shape == (H, W, len(CENTRES)) and image.quantity == "reflectance"
    assert image.bins == BINS
    got = image.xyz()
    want = expected(cube)
    assert np.isnan(got[1, 2]).all(), "a fill pixel is not finite, never a colour"
    got[1, 2], want[1, 2] = 0.0, 0.0
    assert np.array_equal(got.view(np.uint32), want.view(np.uint32))


def test_prisma_l2d_vnir_cube_rows_bands_columns_scaled(tmp_path):
    # PRISMA lists its VNIR bands from long to short, with 0 for an unused band, and stores
    # reflectance as uint16 DN: L2ScaleVnirMin + DN·(L2ScaleVnirMax − L2ScaleVnirMin)/65535.
    lo, hi = 0.0, 1.0
    dn = np.round(reflectances().astype(np.float64) * 65535.0).astype(np.uint16)
    listed = np.concatenate([[0.0], CENTRES[::-1]])
    stored = np.concatenate([np.zeros((H, W, 1), np.uint16), dn[:, :, ::-1]], axis=2)
    path = tmp_path / "PRS_L2D_STD_20240101000000_20240101000004_0001.he5"
    with h5py.File(path, "w") as f:
        f.attrs["List_Cw_Vnir"] = listed.astype(np.float32)
        f.attrs["List_Fwhm_Vnir"] = np.where(listed > 0, 10.0, 0.0).astype(np.float32)
        f.attrs["L2ScaleVnirMin"] = np.float32(lo)
        f.attrs["L2ScaleVnirMax"] = np.float32(hi)
        f.attrs["Processing_Level"] = np.bytes_("2D")
        f.create_group("HDFEOS INFORMATION").create_dataset("StructMetadata.0", data=np.bytes_("GROUP=SwathStructure"))
        fields = f.create_group("HDFEOS/SWATHS/PRS_L2D_HCO/Data Fields")
        fields.create_dataset("VNIR_Cube", data=np.transpose(stored, (0, 2, 1)))  # rows × bands × columns
    image = spectone.open(path)
    assert image.shape == (H, W, len(CENTRES)) and image.bins == BINS
    reflectance = (lo + dn.astype(np.float64) * (hi - lo) / 65535.0).astype(np.float32)
    np.testing.assert_allclose(image.xyz(), expected(reflectance), rtol=1e-6, atol=0)
