#!/usr/bin/env python3
"""Python baselines for docs/performance.md: the same XYZ integration in NumPy and colour-science.

    pip install numpy colour-science OpenEXR
    "$(scripts/python-env)" benches/compare_python.py            # in-memory kernels on a 512x512x31 cube
    "$(scripts/python-env)" benches/compare_python.py job IN.exr OUT.exr   # the whole Python job, one process
    "$(scripts/python-env)" benches/compare_python.py make-exr cube.exr    # a 1024x1024x31 FLOAT spectral EXR
    "$(scripts/python-env)" benches/compare_python.py zip-write SPECTONE cube.exr  # ZIP output: spectone vs OpenEXR

The cube is 31 bins of 10 nm centred on 400, 410, ..., 700 nm (float32 densities). The weights
are the exact bin integrals of the piecewise-linear CIE 1931 table times 683, as
`spectone::core::spectral::bins::bin_weights` computes them (trapezoid on the union of 1 nm knots and bin
edges, exact for a linear function). Every timing is the median of --repeats runs.
"""
import argparse
import os
import statistics
import sys
import time
import warnings

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
CMF_CSV = os.path.join(HERE, "..", "data", "cie_1931_2deg_1nm.csv")
CENTRES = np.arange(400.0, 701.0, 10.0)
EDGES = np.concatenate([CENTRES - 5.0, [CENTRES[-1] + 5.0]])


def exact_weights():
    table = np.loadtxt(CMF_CSV, delimiter=",", skiprows=1)
    lam, cmf = table[:, 0], table[:, 1:]
    weights = np.zeros((len(CENTRES), 3))
    for b in range(len(CENTRES)):
        lo, hi = EDGES[b], EDGES[b + 1]
        knots = np.unique(np.concatenate([[lo, hi], lam[(lam > lo) & (lam < hi)]]))
        values = np.stack([np.interp(knots, lam, cmf[:, c]) for c in range(3)], axis=1)
        weights[b] = np.trapezoid(values, knots, axis=0) if hasattr(np, "trapezoid") else np.trapz(values, knots, axis=0)
    return 683.0 * weights


def cube(width, height):
    return np.random.default_rng(1).random((height, width, len(CENTRES)), dtype=np.float32)


def median_ms(f, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


def colour_shape_and_cmfs():
    warnings.filterwarnings("ignore")
    import colour

    shape = colour.SpectralShape(400, 700, 10)
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"].copy().align(shape)
    return colour, shape, cmfs


def kernels(repeats):
    colour, shape, cmfs = colour_shape_and_cmfs()
    data = cube(512, 512)
    w64 = exact_weights()
    w32 = w64.astype(np.float32)
    rows = [
        ("numpy einsum, f64 weights (cube upcast)", lambda: np.einsum("ijk,kl->ijl", data, w64)),
        ("numpy einsum, f32 weights", lambda: np.einsum("ijk,kl->ijl", data, w32)),
        ("numpy matmul (BLAS), f32", lambda: data.reshape(-1, 31) @ w32),
        (
            "colour-science msds_to_XYZ (Integration)",
            lambda: colour.msds_to_XYZ(data, cmfs, method="Integration", shape=shape),
        ),
    ]
    print(f"512x512x31 cube, median of {repeats} runs (numpy {np.__version__}, colour {colour.__version__})")
    print("| kernel | ms |")
    print("|---|---:|")
    for name, f in rows:
        print(f"| {name} | {median_ms(f, repeats):.1f} |")


def make_exr(path, width=1024, height=1024):
    import OpenEXR

    data = cube(width, height)
    channels = {f"S0.{int(c)},000000nm": np.ascontiguousarray(data[:, :, i]) for i, c in enumerate(CENTRES)}
    header = {"compression": OpenEXR.NO_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, channels) as f:
        f.write(path)


def job(src, dst):
    """Read a spectral EXR, integrate with colour-science, write X, Y, Z as an EXR."""
    import OpenEXR

    colour, shape, cmfs = colour_shape_and_cmfs()
    with OpenEXR.File(src) as f:
        channels = f.channels()
        names = sorted((n for n in channels if n.startswith("S0.")), key=lambda n: float(n[3:].split("nm")[0].replace(",", ".")))
        data = np.stack([channels[n].pixels for n in names], axis=-1)
    xyz = colour.msds_to_XYZ(data, cmfs, method="Integration", shape=shape).astype(np.float32)
    out = {c: np.ascontiguousarray(xyz[:, :, i]) for i, c in enumerate("XYZ")}
    with OpenEXR.File({"compression": OpenEXR.NO_COMPRESSION, "type": OpenEXR.scanlineimage}, out) as f:
        f.write(dst)


def zip_write(spectone, cube_path, repeats):
    """The cost of ZIP output, spectone against OpenEXR, alternating in one run.

    spectone: `xyz --compression zip` minus `xyz --compression none` on the same input (the read
    and the integration cancel). OpenEXR: writing the same X, Y, Z arrays with ZIP minus without,
    timed inside this process (its bindings; OpenEXR's default thread count).
    """
    import subprocess
    import tempfile

    import OpenEXR

    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "xyz.exr")

        def spectone_xyz(compression):
            subprocess.run([spectone, "xyz", cube_path, "-o", out, "--compression", compression, "--force"], check=True)

        spectone_xyz("none")
        with OpenEXR.File(out) as f:
            xyz = {n: np.ascontiguousarray(c.pixels) for n, c in f.channels().items()}

        def openexr_write(compression):
            # A new dict of new arrays each time: the bindings' File keeps the header it was given.
            channels = {n: a.copy() for n, a in xyz.items()}
            with OpenEXR.File({"compression": compression, "type": OpenEXR.scanlineimage}, channels) as f:
                f.write(os.path.join(tmp, "openexr.exr"))

        rows = {"spectone": [], "openexr": []}
        for _ in range(repeats):
            for name, write, zip_, none in (
                ("spectone", spectone_xyz, "zip", "none"),
                ("openexr", openexr_write, OpenEXR.ZIP_COMPRESSION, OpenEXR.NO_COMPRESSION),
            ):
                rows[name].append(median_ms(lambda: write(zip_), 1) - median_ms(lambda: write(none), 1))
        mb = sum(a.nbytes for a in xyz.values()) / 1e6
        spectone_ms, openexr_ms = (statistics.median(rows[n]) for n in ("spectone", "openexr"))
        print(f"ZIP output of {mb:.1f} MB of XYZ, median of {repeats} alternating rounds:")
        print(f"  spectone xyz, zip minus none: {spectone_ms:8.1f} ms  (rounds: {', '.join(f'{v:.0f}' for v in rows['spectone'])})")
        print(f"  OpenEXR write, ZIP minus none: {openexr_ms:8.1f} ms  (rounds: {', '.join(f'{v:.0f}' for v in rows['openexr'])})")
        print(f"  ratio spectone / OpenEXR: {spectone_ms / openexr_ms:.2f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("command", nargs="?", default="kernels", choices=["kernels", "job", "make-exr", "zip-write"])
    parser.add_argument("paths", nargs="*")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    if args.command == "kernels":
        kernels(args.repeats)
    elif args.command == "make-exr":
        make_exr(args.paths[0])
    elif args.command == "zip-write":
        zip_write(args.paths[0], args.paths[1], args.repeats)
    else:
        job(args.paths[0], args.paths[1])


if __name__ == "__main__":
    sys.exit(main())
