#!/usr/bin/env python3
"""Python baselines for docs/performance.md: the same XYZ integration in NumPy and colour-science.

    pip install numpy colour-science OpenEXR
    "$(scripts/python-env)" benches/compare_python.py            # in-memory kernels on a 512x512x31 cube
    "$(scripts/python-env)" benches/compare_python.py job IN.exr OUT.exr   # the whole Python job, one process
    "$(scripts/python-env)" benches/compare_python.py make-exr cube.exr    # a 1024x1024x31 FLOAT spectral EXR
    "$(scripts/python-env)" benches/compare_python.py zip-write SPECTONE cube.exr  # ZIP output: spectone vs OpenEXR
    "$(scripts/python-env)" benches/compare_python.py table SPECTONE cube.exr      # issue 22's table, one run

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


def timed_ms(f):
    t = time.perf_counter()
    f()
    return 1e3 * (time.perf_counter() - t)


def run(*command):
    import subprocess

    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def output_dir():
    """A RAM file system when the machine has one, as the criterion bench uses: `cat` writes nothing,
    so the rows compare the work, not the disk's flush of what spectone writes."""
    import tempfile

    return tempfile.TemporaryDirectory(dir="/dev/shm" if os.path.isdir("/dev/shm") else None)


class ZipWrite:
    """The cost of ZIP output, spectone against OpenEXR: spectone's `xyz --compression zip` minus
    `xyz --compression none` on the same input (the read and the integration cancel); OpenEXR
    writing the same X, Y, Z arrays with ZIP minus without, timed inside this process (its
    bindings; OpenEXR's default thread count)."""

    def __init__(self, spectone, cube_path, tmp):
        import OpenEXR

        self.spectone, self.cube_path, self.tmp = spectone, cube_path, tmp
        self.out = os.path.join(tmp, "xyz.exr")
        self.spectone_xyz("none")
        with OpenEXR.File(self.out) as f:
            self.xyz = {n: np.ascontiguousarray(c.pixels) for n, c in f.channels().items()}
        self.megabytes = sum(a.nbytes for a in self.xyz.values()) / 1e6

    def spectone_xyz(self, compression):
        run(self.spectone, "xyz", self.cube_path, "-o", self.out, "--compression", compression, "--force")

    def openexr_write(self, compression):
        import OpenEXR

        # A new dict of new arrays each time: the bindings' File keeps the header it was given.
        channels = {n: a.copy() for n, a in self.xyz.items()}
        with OpenEXR.File({"compression": compression, "type": OpenEXR.scanlineimage}, channels) as f:
            f.write(os.path.join(self.tmp, "openexr.exr"))

    def round(self):
        """One round: (spectone ms, OpenEXR ms) of ZIP output beyond uncompressed output."""
        import OpenEXR

        spectone = timed_ms(lambda: self.spectone_xyz("zip")) - timed_ms(lambda: self.spectone_xyz("none"))
        openexr = timed_ms(lambda: self.openexr_write(OpenEXR.ZIP_COMPRESSION)) - timed_ms(
            lambda: self.openexr_write(OpenEXR.NO_COMPRESSION)
        )
        return spectone, openexr


def zip_write(spectone, cube_path, repeats):
    """ZipWrite's rounds, alternating in one run, and their medians."""
    with output_dir() as tmp:
        zw = ZipWrite(spectone, cube_path, tmp)
        rounds = [zw.round() for _ in range(repeats)]
        spectone_ms, openexr_ms = (statistics.median(r[i] for r in rounds) for i in (0, 1))
        print(f"ZIP output of {zw.megabytes:.1f} MB of XYZ, median of {repeats} alternating rounds:")
        print(f"  spectone xyz, zip minus none: {spectone_ms:8.1f} ms  (rounds: {', '.join(f'{r[0]:.0f}' for r in rounds)})")
        print(f"  OpenEXR write, ZIP minus none: {openexr_ms:8.1f} ms  (rounds: {', '.join(f'{r[1]:.0f}' for r in rounds)})")
        print(f"  ratio spectone / OpenEXR: {spectone_ms / openexr_ms:.2f}")


def table(spectone, cube_path, repeats):
    """Issue 22's table in one run, every job timed in alternating rounds: the uncompressed job
    against `cat`, the ZIP-input job against OpenEXR reading that ZIP file, the ZIP output against
    OpenEXR writing it, and the whole job against the Python one."""
    import OpenEXR

    with output_dir() as tmp:
        zip_cube = os.path.join(tmp, "cube-zip.exr")
        with OpenEXR.File(cube_path) as f:
            channels = {n: np.ascontiguousarray(c.pixels) for n, c in f.channels().items()}
        with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, channels) as f:
            f.write(zip_cube)
        del channels
        out = os.path.join(tmp, "out.exr")

        def openexr_read():
            with OpenEXR.File(zip_cube) as f:
                for c in f.channels().values():
                    c.pixels.sum(dtype=np.float64)

        cat = lambda: run("cat", cube_path)
        xyz = lambda path: run(spectone, "xyz", path, "-o", out, "--compression", "none", "--force")
        # A process of its own, as the criterion bench runs it: start-up and imports count.
        python = lambda: run(sys.executable, os.path.abspath(__file__), "job", cube_path, os.path.join(tmp, "python.exr"))
        zw = ZipWrite(spectone, cube_path, tmp)
        rows = {k: [] for k in ("cat", "xyz", "zip in", "openexr read", "zip out", "openexr zip out", "python job")}
        for _ in range(repeats):
            rows["cat"].append(timed_ms(cat))
            rows["xyz"].append(timed_ms(lambda: xyz(cube_path)))
            rows["zip in"].append(timed_ms(lambda: xyz(zip_cube)))
            rows["openexr read"].append(timed_ms(openexr_read))
            spectone_zip, openexr_zip = zw.round()
            rows["zip out"].append(spectone_zip)
            rows["openexr zip out"].append(openexr_zip)
            rows["python job"].append(timed_ms(python))
        m = {k: statistics.median(v) for k, v in rows.items()}
        print(f"medians of {repeats} alternating rounds; output in {tmp}")
        print("| job, 1024×1024×31 FLOAT | spectone | reference, same run | ratio | floor |")
        print("|---|---:|---:|---:|---|")
        print(f"| `xyz` uncompressed in and out | {m['xyz']:.1f} ms | `cat FILE > /dev/null` {m['cat']:.1f} ms | {m['xyz'] / m['cat']:.2f}× cat | ≤ 3× cat |")
        print(f"| `xyz` ZIP in, uncompressed out | {m['zip in']:.1f} ms | OpenEXR (Python bindings) reading the ZIP file: {m['openexr read']:.1f} ms | {m['zip in'] / m['openexr read']:.2f}× | ≤ 1× |")
        print(f"| ZIP output of {zw.megabytes:.1f} MB of XYZ: `xyz --compression zip` minus `none` | {m['zip out']:.1f} ms | OpenEXR writing it, ZIP minus none: {m['openexr zip out']:.1f} ms | {m['zip out'] / m['openexr zip out']:.2f}× | ≤ 1× |")
        print(f"| the whole job, against Python (OpenEXR + colour-science, `job`) | {m['xyz']:.1f} ms | {m['python job']:.1f} ms | {m['python job'] / m['xyz']:.1f}× faster | |")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("command", nargs="?", default="kernels", choices=["kernels", "job", "make-exr", "zip-write", "table"])
    parser.add_argument("paths", nargs="*")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    if args.command == "kernels":
        kernels(args.repeats)
    elif args.command == "make-exr":
        make_exr(args.paths[0])
    elif args.command == "zip-write":
        zip_write(args.paths[0], args.paths[1], args.repeats)
    elif args.command == "table":
        table(args.paths[0], args.paths[1], args.repeats)
    else:
        job(args.paths[0], args.paths[1])


if __name__ == "__main__":
    sys.exit(main())
