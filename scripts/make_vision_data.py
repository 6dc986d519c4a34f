#!/usr/bin/env python3
"""Writes the colour-vision tables of `data/` from colour-science 0.4.7 (see data/SOURCES.md):

- `stockman_sharpe_2deg_lms_1nm.csv`: the Stockman & Sharpe (2000) 2° cone fundamentals, the
  CIE 2006 / CIE 170-1 LMS fundamentals (energy, linear, each normalised to peak 1), 390–830 nm at
  1 nm, from `colour.colorimetry.MSDS_CMFS_LMS['Stockman & Sharpe 2 Degree Cone Fundamentals']`.
- `machado_2009_cvd.csv`: the 3×3 linear-RGB simulation matrices of Machado, Oliveira & Fernandes
  (2009) for protanomaly, deuteranomaly and tritanomaly at severities 0, 0.1, …, 1, from
  `colour.blindness.datasets.machado2010.CVD_MATRICES_MACHADO2010`: one row per severity, then
  per deficiency its nine entries row by row (`protan_00` … `protan_22`, `deutan_…`, `tritan_…`).

Values are written as Python `repr(float)` so that `float(text)` gives back colour's doubles.

Run from the repository root: "$(scripts/python-env)" scripts/make_vision_data.py
"""
import os
import warnings

warnings.filterwarnings("ignore")

from colour.blindness.datasets.machado2010 import CVD_MATRICES_MACHADO2010  # noqa: E402
from colour.colorimetry import MSDS_CMFS_LMS  # noqa: E402

DATA = "data"
DEFICIENCIES = [("protan", "Protanomaly"), ("deutan", "Deuteranomaly"), ("tritan", "Tritanomaly")]


def number(v):
    """`repr` of the double, with -0.0 written as 0.0 (colour stores a few negative zeros)."""
    v = float(v)
    return repr(v + 0.0)


def write_lms():
    lms = MSDS_CMFS_LMS["Stockman & Sharpe 2 Degree Cone Fundamentals"]
    with open(os.path.join(DATA, "stockman_sharpe_2deg_lms_1nm.csv"), "w", newline="\n") as f:
        f.write("wavelength,lbar,mbar,sbar\n")
        for nm, row in zip(lms.wavelengths, lms.values):
            f.write(f"{int(nm)}," + ",".join(number(v) for v in row) + "\n")


def write_machado():
    header = ["severity"] + [f"{short}_{r}{c}" for short, _ in DEFICIENCIES for r in range(3) for c in range(3)]
    with open(os.path.join(DATA, "machado_2009_cvd.csv"), "w", newline="\n") as f:
        f.write(",".join(header) + "\n")
        for severity in sorted(CVD_MATRICES_MACHADO2010["Protanomaly"]):
            cells = [repr(float(severity))]
            for _, name in DEFICIENCIES:
                cells += [number(v) for v in CVD_MATRICES_MACHADO2010[name][severity].ravel()]
            f.write(",".join(cells) + "\n")


if __name__ == "__main__":
    write_lms()
    write_machado()
