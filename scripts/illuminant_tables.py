#!/usr/bin/env python3
"""Writes the illuminant tables in data/ from colour-science's transcription of CIE 015:2018.

The numbers are CIE 015:2018 *Colorimetry* (4th ed.) tables: the D-series basis S0, S1, S2
(Table 6, 300-830 nm at 5 nm), the tabulated D50, D55, D65, D75 and A (300-780 nm at 5 nm
as colour ships them), the fluorescent F1-F12 and the LED series LED-B1...LED-V2 (380-780 nm at
5 nm). colour-science (``colour.SDS_ILLUMINANTS``,
``colour.colorimetry.datasets.illuminants.SDS_BASIS_FUNCTIONS_CIE_ILLUMINANT_D_SERIES``) is the
transcription; data/SOURCES.md records its version and checks. Values are written as Python
``repr(float)``, so ``float(text)`` gives back the double colour holds, and wavelengths as whole
nm. Run it with the test environment's Python (``scripts/python-env``):

    $(scripts/python-env) scripts/illuminant_tables.py            # writes data/
    $(scripts/python-env) scripts/illuminant_tables.py --check    # fails if data/ differs
"""

import sys
from pathlib import Path

import colour
from colour.colorimetry.datasets.illuminants import SDS_BASIS_FUNCTIONS_CIE_ILLUMINANT_D_SERIES

DATA = Path(__file__).resolve().parent.parent / "data"

# file name -> [(column name, colour key)]; the column names are the ones spectone parses.
TABLES = {
    "illuminant_d65.csv": [("value", "D65")],
    "illuminant_a.csv": [("value", "A")],
    # D65 keeps its own file (it was there first); the other tabulated daylights share one.
    "illuminant_d_named.csv": [(n.lower(), n) for n in ("D50", "D55", "D75")],
    "illuminant_f.csv": [(f"f{i}", f"FL{i}") for i in range(1, 13)],
    "illuminant_led.csv": [
        (k.lower(), k)
        for k in ("LED-B1", "LED-B2", "LED-B3", "LED-B4", "LED-B5", "LED-BH1", "LED-RGB1", "LED-V1", "LED-V2")
    ],
}


def number(v):
    return repr(float(v))


def table(columns):
    """One CSV of the given (name, spectral distribution) columns, all on one wavelength grid."""
    first = columns[0][1]
    for name, sd in columns:
        assert list(sd.wavelengths) == list(first.wavelengths), name
    lines = ["wavelength," + ",".join(name for name, _ in columns)]
    for i, wl in enumerate(first.wavelengths):
        assert float(wl) == int(wl), wl
        lines.append(",".join([str(int(wl))] + [number(sd.values[i]) for _, sd in columns]))
    return "\n".join(lines) + "\n"


def files():
    out = {
        name: table([(column, colour.SDS_ILLUMINANTS[key]) for column, key in columns])
        for name, columns in TABLES.items()
    }
    basis = SDS_BASIS_FUNCTIONS_CIE_ILLUMINANT_D_SERIES
    out["illuminant_d_basis.csv"] = table([(n.lower(), basis[n]) for n in ("S0", "S1", "S2")])
    return out


def main():
    check = "--check" in sys.argv[1:]
    print(f"colour-science {colour.__version__}", file=sys.stderr)
    stale = []
    for name, text in files().items():
        path = DATA / name
        if check:
            if not path.exists() or path.read_text() != text:
                stale.append(name)
        else:
            path.write_text(text)
            print(f"wrote {path}", file=sys.stderr)
    if stale:
        sys.exit(f"data/ differs from colour-science for: {', '.join(stale)}")


if __name__ == "__main__":
    main()
