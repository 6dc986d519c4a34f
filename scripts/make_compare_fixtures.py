#!/usr/bin/env python3
"""Writes the spectral OpenEXR fixtures of tests/gui_compare.rs in tests/fixtures/compare/ with the
OpenEXR Python bindings (`pip install OpenEXR numpy`), independently of spectone's own writer.

Each file is an emissive spectral EXR (Fichet et al. 2021 layout, FLOAT `S0.<λ>nm` channels) of a
few pixels, checked in; the test derives its expected figures from the same numbers by hand.

- `a.exr`: 8×4 pixels, bands at 450, 550 and 650 nm; pixel (x, y) holds (2, x + 1, 3)·10⁻³.
- `b.exr`: `a.exr` with the 550 nm band doubled.
- `other_bins.exr`: 8×4 pixels, bands at 450 and 650 nm only, 10⁻³ everywhere.
- `small.exr`: 3×3 pixels, the three bands of `a.exr`, 10⁻³ everywhere.

Run from the repository root: "$(scripts/python-env)" scripts/make_compare_fixtures.py
"""
import os

import numpy as np
import OpenEXR

OUT = os.path.join("tests", "fixtures", "compare")
WIDTH, HEIGHT = 8, 4


def write(name, bands):
    """`bands`: {wavelength in nm: H×W array}."""
    channels = {f"S0.{nm},0nm": values.astype(np.float32) for nm, values in bands.items()}
    header = {
        "compression": OpenEXR.ZIP_COMPRESSION,
        "type": OpenEXR.scanlineimage,
        "spectralLayoutVersion": "1.0",
        "emissiveUnits": "W.m^-2.sr^-1",
    }
    with OpenEXR.File(header, channels) as f:
        f.write(os.path.join(OUT, name))


def main():
    os.makedirs(OUT, exist_ok=True)
    columns = np.tile(np.arange(1, WIDTH + 1, dtype=np.float64), (HEIGHT, 1))
    a = {450: np.full((HEIGHT, WIDTH), 2e-3), 550: 1e-3 * columns, 650: np.full((HEIGHT, WIDTH), 3e-3)}
    write("a.exr", a)
    write("b.exr", {**a, 550: 2.0 * a[550]})
    write("other_bins.exr", {450: np.full((HEIGHT, WIDTH), 1e-3), 650: np.full((HEIGHT, WIDTH), 1e-3)})
    write("small.exr", {nm: np.full((3, 3), 1e-3) for nm in (450, 550, 650)})


if __name__ == "__main__":
    main()
