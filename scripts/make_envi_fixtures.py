#!/usr/bin/env python3
"""Writes the ENVI fixtures in tests/fixtures/envi/ with SPy (`pip install spectral numpy`).

Every file is small (a few hundred bytes) and checked in; tests/envi_files.rs reads them and
compares with the same closed-form values, computed there independently of the reader.

- `dt{code}_{interleave}_{le|be}.hdr`: every real data type × interleave × byte order, 3 lines ×
  4 samples × 5 bands at 400, 450, …, 600 nm; value(line r, sample c, band b) = 1 + b + 5c + 20r
  (× 0.25 for the float types).
- `reflectance_u16.hdr`: uint16 BIL reflectance, scale factor 10000, fwhm 10 nm.
- `emit_like.hdr`: float32 BIL radiance in EMIT's units and micrometres with fwhm, two NIR bands,
  and data ignore value -9999 in pixel (line 1, sample 2).
- `wavenumber.hdr`: float32 BSQ, wavelengths as wavenumbers in cm⁻¹.

Run from the repository root: "$(scripts/python-env)" scripts/make_envi_fixtures.py
"""
import os

import numpy as np
import spectral.io.envi as envi

OUT = os.path.join("tests", "fixtures", "envi")
DTYPES = {1: np.uint8, 2: np.int16, 3: np.int32, 4: np.float32, 5: np.float64,
          12: np.uint16, 13: np.uint32, 14: np.int64, 15: np.uint64}


def pattern(lines, samples, bands):
    r, c, b = np.meshgrid(np.arange(lines), np.arange(samples), np.arange(bands), indexing="ij")
    return (1 + b + 5 * c + 20 * r).astype(np.float64)


def save(name, cube, **kwargs):
    envi.save_image(os.path.join(OUT, name + ".hdr"), cube, force=True, ext=".img", **kwargs)


def main():
    os.makedirs(OUT, exist_ok=True)
    base = pattern(3, 4, 5)
    meta = {"wavelength units": "Nanometers", "wavelength": [400, 450, 500, 550, 600]}
    for code, dtype in DTYPES.items():
        cube = base * 0.25 if np.issubdtype(dtype, np.floating) else base
        for interleave in ("bsq", "bil", "bip"):
            for order, word in ((0, "le"), (1, "be")):
                save(f"dt{code}_{interleave}_{word}", cube.astype(dtype), dtype=dtype,
                     interleave=interleave, byteorder=order, metadata=meta)

    # Reflectance r(b) = 0.1 + 0.2·b at every pixel, stored × 10000 as uint16.
    refl = np.empty((2, 2, 4))
    refl[:, :] = [0.1, 0.3, 0.5, 0.7]
    save("reflectance_u16", np.round(refl * 10000).astype(np.uint16), dtype=np.uint16, interleave="bil",
         byteorder=0, metadata={"wavelength units": "Nanometers", "wavelength": [450, 500, 550, 600],
                                "fwhm": [10, 10, 10, 10], "reflectance scale factor": 10000,
                                "band names": ["r450", "r500", "r550", "r600"], "default bands": [3, 2, 1]})

    # Radiance 100 µW/(cm² sr nm) = 1 W/(m² sr nm) in every visible band; NIR bands 7, 8.
    emit = np.full((2, 3, 5), 100.0, dtype=np.float32)
    emit[:, :, 3:] = 5.0
    emit[1, 2, :] = -9999.0
    save("emit_like", emit, dtype=np.float32, interleave="bil", byteorder=0, metadata={
        "wavelength units": "Micrometers", "wavelength": [0.5, 0.55, 0.6, 0.9, 1.5],
        "fwhm": [0.05, 0.05, 0.05, 0.01, 0.01], "data ignore value": -9999,
        "data units": "microWatts per (steradian nanometer [centimeter squared])",
        "description": "EMIT-like radiance for spectone's tests"})

    # 25000, 20000, 16666.67 cm⁻¹ = 400, 500, 600 nm; value = band number.
    wn = np.empty((1, 2, 3), dtype=np.float32)
    wn[:, :] = [1.0, 2.0, 3.0]
    save("wavenumber", wn, dtype=np.float32, interleave="bsq", byteorder=1, metadata={
        "wavelength units": "Wavenumber", "wavelength": [1e7 / 600, 20000, 25000]})


if __name__ == "__main__":
    main()
