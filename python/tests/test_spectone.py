"""pytest suite of the spectone Python package: XYZ against colour-science on the same cube,
display against the bytes `spectone render` writes, errors with the command line's messages."""
import os
import pathlib
import subprocess
import sys

import colour
import numpy as np
import png
import pytest

import spectone

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORNELL = ROOT / "assets" / "samples" / "cornell_box_31.exr"
ENVI = ROOT / "tests" / "fixtures" / "envi"


def spectone_binary():
    exe = os.environ.get("SPECTONE_BIN")
    if exe:
        return exe
    target = os.environ.get("CARGO_TARGET_DIR", str(ROOT / "target"))
    return str(pathlib.Path(target) / "debug" / "spectone")


def test_open_reports_shape_bins_and_quantity():
    img = spectone.open(CORNELL)
    assert img.shape == (256, 256, 31)
    assert img.bins[0] == (395.0, 405.0) and img.bins[-1] == (695.0, 705.0)
    assert img.quantity == "radiance"
    refl = spectone.open(ENVI / "reflectance_u16.hdr")
    assert refl.quantity == "reflectance" and refl.shape == (2, 2, 4)


def test_xyz_matches_colour_science_on_the_same_cube():
    # A cube constant within 10 nm bins. On the 1 nm grid, colour's "Integration" (a plain sum
    # of S·c̄·Δλ, k = 683, an illuminant of ones) equals spectone's exact integral of the
    # piecewise-linear CMF when each shared bin edge carries the mean of its two bins and each
    # outer edge half of its bin (the trapezoid rule). Tolerance: 1e-4 relative (float32 cube).
    rng = np.random.default_rng(7)
    cube = rng.uniform(0.0, 0.02, size=(3, 4, 31)).astype(np.float32)
    bins = [(395.0 + 10 * i, 405.0 + 10 * i) for i in range(31)]
    ours = spectone.xyz_from_cube(cube, bins)
    wl = np.arange(360, 831, 1)
    dense = np.zeros((3, 4, wl.size))
    values = cube.astype(np.float64)
    for i, (lo, hi) in enumerate(bins):
        inside = (wl > lo) & (wl < hi)
        dense[:, :, inside] = values[:, :, i : i + 1]
        dense[:, :, wl == lo] += 0.5 * values[:, :, i : i + 1]
        dense[:, :, wl == hi] += 0.5 * values[:, :, i : i + 1]
    shape = colour.SpectralShape(360, 830, 1)
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"].copy().align(shape)
    msds = colour.MultiSpectralDistributions(dense.reshape(-1, wl.size).T, wl)
    theirs = colour.msds_to_XYZ(msds, cmfs=cmfs, illuminant=colour.sd_ones(shape), k=683,
                                method="Integration", shape=shape)
    # colour's docstring: with an explicit k the values "are assumed to be absolute and are thus
    # converted from percentages by a final division by 100"; undo it.
    np.testing.assert_allclose(ours.reshape(-1, 3), 100 * theirs, rtol=1e-4)


def test_reflectance_xyz_is_lit_by_d65_with_white_at_y_1():
    bins = [(380.0 + 10 * i, 390.0 + 10 * i) for i in range(45)]
    white = np.ones((1, 1, 45), dtype=np.float32)
    xyz = spectone.xyz_from_cube(white, bins, quantity="reflectance")
    assert xyz.dtype == np.float32 and xyz.shape == (1, 1, 3)
    # D65 white point (CIE 015:2018 Table 11.3, 2°): x 0.31272, y 0.32903.
    x, y, _ = xyz[0, 0] / xyz[0, 0].sum()
    assert abs(x - 0.31272) < 2e-3 and abs(y - 0.32903) < 2e-3
    assert abs(xyz[0, 0, 1] - 1.0) < 2e-2


def test_vision_keyword_keeps_greys_and_changes_colours():
    # A grey under D65 is on every dichromat's neutral axis: deutan and normal cone vision
    # (severity 0) give the same XYZ; a saturated red does not. The severity is checked.
    bins = [(380.0 + 10 * i, 390.0 + 10 * i) for i in range(45)]
    grey = np.full((1, 1, 45), 0.4, dtype=np.float32)
    red = np.zeros((1, 1, 45), dtype=np.float32)
    red[..., 27:] = 0.9
    for cube in (grey, red):
        normal = spectone.xyz_from_cube(cube, bins, quantity="reflectance", vision="deutan:0")
        deutan = spectone.xyz_from_cube(cube, bins, quantity="reflectance", vision="deutan", vision_model="vienot")
        same = np.allclose(normal, deutan, rtol=1e-5)
        assert same == (cube is grey)
    with pytest.raises(ValueError, match="severity `1.5` is not a number from 0"):
        spectone.xyz_from_cube(grey, bins, quantity="reflectance", vision="deutan:1.5")


def test_display_equals_spectone_render_byte_for_byte(tmp_path):
    exe = spectone_binary()
    if not pathlib.Path(exe).exists():
        pytest.fail(f"spectone binary not found at {exe} (set SPECTONE_BIN)")
    out = tmp_path / "cornell.png"
    subprocess.run([exe, "render", str(CORNELL), "--k", "auto", "--gamut", "oklch", "--primaries", "srgb",
                    "--transfer", "srgb", "--exposure", "0", "-o", str(out)], check=True, capture_output=True)
    width, height, rows, _ = png.Reader(filename=str(out)).read()
    rendered = np.vstack([np.frombuffer(bytes(r), dtype=np.uint8) for r in rows]).reshape(height, width, 3)
    xyz = spectone.open(CORNELL).xyz(observer="1931")
    ours = spectone.display(xyz, k="auto", gamut="oklch", primaries="srgb", transfer="srgb")
    assert ours.dtype == np.uint8 and ours.shape == (256, 256, 3)
    assert np.array_equal(ours, rendered)


def test_errors_carry_the_command_line_messages():
    with pytest.raises(OSError, match="nope.exr"):
        spectone.open(ROOT / "nope.exr")
    with pytest.raises(ValueError, match="missing.hdr: no data file beside it"):
        spectone.open(ENVI / "missing.hdr")
    bad = ENVI / "dt4_bip_le.hdr"
    with pytest.raises(ValueError, match="unknown quantity `.*`; expected one of radiance, reflectance"):
        spectone.open(bad, quantity="light")
    with pytest.raises(ValueError, match="unknown gamut strategy `nope`"):
        spectone.display(np.zeros((1, 1, 3), np.float32), k=1.0, gamut="nope")
    with pytest.raises(ValueError, match="overlap"):
        spectone.xyz_from_cube(np.zeros((1, 1, 2), np.float32), [(400, 420), (410, 430)])


def test_the_large_file_generator_writes_the_scene_it_documents(tmp_path):
    # scripts/make_large_exr.py writes the EXR by hand, one scanline at a time (the 21 GB run of
    # docs/performance.md); at a small size its cube must be the documented closed form and its
    # XYZ that of the same cube computed here.
    path = tmp_path / "gen.exr"
    width, height, bands = 40, 24, 81
    subprocess.run([sys.executable, str(ROOT / "scripts" / "make_large_exr.py"), str(path),
                    "--size", f"{width}x{height}", "--bands", str(bands)], check=True)
    img = spectone.open(path)
    assert img.shape == (height, width, bands)
    assert img.bins == [(377.5 + 5 * b, 382.5 + 5 * b) for b in range(bands)]
    x, y, lam = np.arange(width), np.arange(height), 380.0 + 5.0 * np.arange(bands)
    centre = 380.0 + 420.0 * x / width
    cube = ((y[:, None, None] + 0.5) / height) * np.exp(-((lam[None, None, :] - centre[None, :, None]) ** 2) / 200.0)
    expected = spectone.xyz_from_cube(cube.astype(np.float32), img.bins)
    np.testing.assert_allclose(img.xyz(), expected, rtol=1e-6, atol=1e-9)
    # Mid-image, the line at about 590 nm is bright and yellow-orange: X > Y > Z.
    X, Y, Z = expected[height // 2, width // 2]
    assert X > Y > 10 * Z > 0


def test_display_white_balance_takes_the_source_white_to_neutral():
    # The white of illuminant A, by colour-science's own integration, balanced from "a" under
    # each transform: a neutral grey (R = G = B within one code); without the balance it is orange.
    white = colour.sd_to_XYZ(colour.SDS_ILLUMINANTS["A"]) / 100.0
    xyz = np.tile(np.asarray(white, dtype=np.float32) * 0.5, (2, 2, 1))
    for adapt in ("bradford", "cat16", "von-kries"):
        rgb = spectone.display(xyz, k=1.0, primaries="srgb", transfer="srgb", adapt=adapt, white_balance="a")
        assert int(rgb.max()) - int(rgb.min()) <= 1, (adapt, rgb[0, 0])
    plain = spectone.display(xyz, k=1.0, primaries="srgb", transfer="srgb")
    assert int(plain[0, 0, 0]) - int(plain[0, 0, 2]) > 40, plain[0, 0]
