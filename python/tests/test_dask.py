"""spectone on Dask (`spectone.dask`): the blocks' XYZ and display equal one call on the whole
array bit for bit, on a two-process LocalCluster and on the threaded scheduler, whatever the
blocks' memory layout; the threaded scheduler runs blocks at the same time (the GIL is released
inside each call) and so uses two cores."""
import pathlib
import re
import subprocess
import sys
import threading
import time

import dask.array as da
import numpy as np
import png
import pytest
import zarr
from dask.distributed import Client, LocalCluster, wait

import spectone
import spectone.dask

DOCS = pathlib.Path(__file__).resolve().parents[2] / "docs" / "python.md"
BINS = [(395.0 + 10 * i, 405.0 + 10 * i) for i in range(31)]
LOOK = dict(gamut="oklch", primaries="srgb", transfer="srgb", exposure=0.5)
BALANCED = dict(primaries="srgb", transfer="srgb", adapt="cat16", white_balance="a")


def scene(height, width, seed):
    """Radiance growing 1000-fold from left to right (so one block's auto k is not the image's),
    with a NaN band, a negative pixel, an infinite pixel and a black one."""
    rng = np.random.default_rng(seed)
    ramp = np.geomspace(1e-3, 1.0, width, dtype=np.float32)[None, :, None]
    cube = rng.uniform(0.0, 0.05, (height, width, len(BINS))).astype(np.float32) * ramp
    cube[3, 5, 7] = np.nan
    cube[10, 20] = -0.01
    cube[height - 1, width - 1] = np.inf
    cube[0, 0] = 0.0
    return cube


def same_bits(a, b):
    """Equal bit for bit, NaN positions and payloads included."""
    return a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a.view(np.uint8), b.view(np.uint8))


def test_blocks_on_a_local_cluster_equal_one_call():
    cube = scene(90, 70, 1)
    whole = spectone.xyz_from_cube(cube, BINS)
    assert np.isnan(whole).any() and (whole[..., 1] < 0).any()
    shown = spectone.display(whole, k="auto", **LOOK)
    balanced = spectone.display(whole, k=0.5, **BALANCED)
    # Rows, columns and bands all split; spectone.dask gathers the bands.
    lazy = da.from_array(cube, chunks=(32, 25, 16))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster) as client:
        xyz = client.persist(spectone.dask.xyz(lazy, BINS))
        wait(xyz)
        holders = {address for held in client.who_has(xyz).values() for address in held}
        got_xyz, got_shown, got_balanced = client.compute(
            [xyz, spectone.dask.display(xyz, k="auto", **LOOK), spectone.dask.display(xyz, k=0.5, **BALANCED)],
            sync=True)
    assert len(holders) == 2, holders  # both worker processes integrated blocks
    assert xyz.numblocks == (3, 3, 1)
    assert same_bits(got_xyz, whole)
    assert same_bits(got_shown, shown)
    assert same_bits(got_balanced, balanced)
    # Each block choosing its own auto k would show another picture: the test can tell.
    own_k = spectone.dask.xyz(lazy, BINS).map_blocks(spectone.display, k="auto", **LOOK, dtype=np.uint8)
    assert not np.array_equal(own_k.compute(scheduler="threads"), shown)


def test_blocks_of_any_layout_and_options_equal_one_call():
    cube = scene(40, 50, 2)
    options = dict(quantity="reflectance", illuminant="a", vision="deutan", vision_model="vienot")
    whole = spectone.xyz_from_cube(cube, BINS, **options)
    # Bands first, as many files store a cube: the blocks are strided views, not C-contiguous.
    planes = da.from_array(np.ascontiguousarray(cube.transpose(2, 0, 1)), chunks=(31, 16, 16))
    strided = planes.transpose(1, 2, 0)
    layouts = []

    def layout(block):
        layouts.append(block.flags.c_contiguous)
        return block

    strided.map_blocks(layout, meta=strided._meta).compute(scheduler="threads")
    assert len(layouts) == 12 and not any(layouts)
    got = spectone.dask.xyz(strided, BINS, **options).compute(scheduler="threads")
    assert same_bits(got, whole)
    # float64 blocks are converted to float32 as a whole array would be.
    wide = da.from_array(cube.astype(np.float64), chunks=(16, 16, 31))
    assert same_bits(spectone.dask.xyz(wide, BINS, **options).compute(scheduler="threads"), whole)
    # An unaligned buffer (as dask.distributed hands a worker a block it received) is copied.
    raw = np.empty(cube.nbytes + 1, np.uint8)[1:].view(np.float32).reshape(cube.shape)
    raw[...] = cube
    assert not raw.flags.aligned
    assert same_bits(spectone.xyz_from_cube(raw, BINS, **options), whole)
    # A NumPy array is taken as one block.
    assert same_bits(spectone.dask.xyz(cube, BINS, **options).compute(scheduler="threads"), whole)


def test_auto_k_is_the_k_display_chooses():
    cube = scene(30, 40, 3)
    xyz = spectone.xyz_from_cube(cube, BINS)
    for exposure in (0.0, 1.5):
        k = spectone.auto_k(xyz, exposure=exposure)
        assert same_bits(spectone.display(xyz, k=k, exposure=exposure), spectone.display(xyz, exposure=exposure))
    # Reinhard et al. 2002 eq. 1 with the δ of core::colour::tonemap::auto_k, here in float64: k = key / Ȳ_log,
    # Ȳ_log = exp(mean ln(δ + max(Y, 0))) over finite Y, δ = 1e-4 × the mean positive Y.
    y = xyz[..., 1].astype(np.float64)
    y = np.maximum(y[np.isfinite(y)], 0.0)
    delta = 1e-4 * y.sum() / np.count_nonzero(y)
    assert spectone.auto_k(xyz, key=0.18) == pytest.approx(0.18 / np.exp(np.log(delta + y).mean()), rel=1e-12)
    assert spectone.auto_k(np.zeros((2, 2, 3), np.float32)) == 1.0  # black: k = 1, as render does


def test_a_white_balance_by_pixels_is_taken_once_as_x_y():
    cube = scene(30, 40, 5)
    xyz = spectone.xyz_from_cube(cube, BINS)
    by_pixels = spectone.display(xyz, k=0.5, primaries="srgb", white_balance="12,3,15,6")
    x, y = spectone.white_point("12,3,15,6", pixels=xyz[3:7, 12:16])
    assert same_bits(spectone.display(xyz, k=0.5, primaries="srgb", white_balance=f"{x!r},{y!r}"), by_pixels)
    lazy = da.from_array(xyz, chunks=(8, 8, 3))
    got = spectone.dask.display(lazy, k=0.5, primaries="srgb", white_balance=f"{x!r},{y!r}")
    assert same_bits(got.compute(scheduler="threads"), by_pixels)
    # Each block would take its own pixels 12..15, 3..6: refused, naming the slice to give.
    with pytest.raises(ValueError, match=r"takes its white from pixels: give their XYZ, pixels=xyz\[3:7, 12:16\]"):
        spectone.dask.display(lazy, k=0.5, white_balance="12,3,15,6")
    with pytest.raises(ValueError, match="names 4 × 4 pixels; pixels has 3 × 4"):
        spectone.white_point("12,3,15,6", pixels=xyz[3:7, 12:15])
    with pytest.raises(ValueError, match="no region of pixels lies between its corners"):
        spectone.white_point("15,6,12,3", pixels=xyz[3:7, 12:16])
    # Corners at the end of the integers are refused, not overflowed.
    huge = f"0,0,{2**64 - 1},0"
    with pytest.raises(ValueError, match=rf"pixels=xyz\[0:1, 0:{2**64 - 1}\]"):
        spectone.white_point(huge)
    with pytest.raises(ValueError, match="no region of pixels lies between its corners"):
        spectone.white_point(huge, pixels=xyz[:1, :1])
    # An illuminant's white is the same whatever the pixels: CIE 015:2018 Table 11.3, A (2°).
    assert spectone.white_point("a") == pytest.approx((0.44758, 0.40745), abs=2e-4)


def test_bad_arrays_and_threads_are_refused():
    with pytest.raises(ValueError, match=r"cube must be \(H, W, B\), got 2 axes"):
        spectone.dask.xyz(da.zeros((4, 4), dtype=np.float32), BINS)
    with pytest.raises(ValueError, match=r"xyz must be \(H, W, 3\), got 4 axes"):
        spectone.dask.display(da.zeros((1, 4, 4, 3), dtype=np.float32), k=1.0)
    with pytest.raises(ValueError, match="threads must be at least 1, got 0"):
        spectone.xyz_from_cube(np.zeros((1, 1, 31), np.float32), BINS, threads=0)
    with pytest.raises(ValueError, match=r"xyz must be \(H, W, 3\), got 4 channels"):
        spectone.auto_k(np.zeros((2, 2, 4), np.float32))
    # The native call reads row-major memory: a Fortran-order cube is refused, not misread.
    fortran = np.asfortranarray(np.zeros((2, 3, 31), np.float32))
    with pytest.raises(ValueError, match="cube must be a C-contiguous, aligned float32 array"):
        spectone._spectone.xyz_from_cube(fortran, BINS, "radiance", "1931", "d65", "exact", None, "brettel", None)


def busy_at_once(intervals):
    """How much shorter the union of the (start, end) intervals is than their sum: 0 when they
    never overlap, 0.5 when two threads were busy together all the time."""
    total = sum(end - start for start, end in intervals)
    union, reach = 0.0, float("-inf")
    for start, end in sorted(intervals):
        union += max(0.0, end - max(start, reach))
        reach = max(reach, end)
    return 1.0 - union / total


def test_threaded_scheduler_uses_two_cores():
    # 2048 × 1024 × 31 float32: 260 MB in 16 blocks of 128 rows (16 MB each, far above Dask's
    # per-task overhead). Each block works on its own thread (spectone.dask's threads=1), so two
    # scheduler threads can only be faster than one if both run spectone at once: the GIL is
    # released for the integration and for the copies in and out (0.90 when the copies held it,
    # 0.52-0.54 since, on an idle 2-core machine). Wall time needs the two cores free: on a
    # machine busy with other work the ratio tends to 1 while the overlap still holds.
    cube = np.random.default_rng(4).random((2048, 1024, len(BINS)), dtype=np.float32)
    lazy = da.from_array(cube, chunks=(128, 1024, len(BINS)))
    xyz = spectone.dask.xyz(lazy, BINS)

    intervals, threads = [], set()

    def timed(block, **options):
        start = time.perf_counter()
        out = spectone.xyz_from_cube(block, **options)
        intervals.append((start, time.perf_counter()))
        threads.add(threading.get_ident())
        return out

    lazy.map_blocks(timed, bins=BINS, threads=1, chunks=xyz.chunks, meta=xyz._meta).compute(
        scheduler="threads", num_workers=2)
    assert len(intervals) == 16 and len(threads) == 2
    # Held GIL would serialise the calls: their union would be (almost) their sum.
    assert busy_at_once(intervals) > 0.3, intervals

    def seconds(workers):
        start = time.perf_counter()
        xyz.compute(scheduler="threads", num_workers=workers)
        return time.perf_counter() - start

    # Best of 3 each, taken in turns so that a change of load weighs on both.
    times = [(seconds(1), seconds(2)) for _ in range(3)]
    one, two = min(t[0] for t in times), min(t[1] for t in times)
    assert two <= 0.7 * one, f"2 threads {two:.3f} s, 1 thread {one:.3f} s: ratio {two / one:.2f}"


def test_the_documented_zarr_example_runs_and_writes_the_whole_image(tmp_path):
    section = DOCS.read_text(encoding="utf-8").split("## Dask", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 2, "docs/python.md's Dask section: the cube and the recipe"
    (tmp_path / "example.py").write_text("\n".join(blocks), encoding="utf-8")
    subprocess.run([sys.executable, "example.py"], cwd=tmp_path, check=True)
    width, height, rows, _ = png.Reader(filename=str(tmp_path / "scene.png")).read()
    written = np.vstack([np.frombuffer(bytes(r), dtype=np.uint8) for r in rows]).reshape(height, width, 3)
    group = zarr.open_group(str(tmp_path / "scene.zarr"), mode="r")
    xyz = spectone.xyz_from_cube(group["radiance"][:], [tuple(b) for b in group.attrs["bins"]])
    assert same_bits(da.from_zarr(str(tmp_path / "scene_xyz.zarr")).compute(), xyz)
    assert same_bits(written, spectone.display(xyz, gamut="oklch", primaries="srgb", transfer="srgb"))

def test_spectone_imports_without_dask():
    # dask is optional: with it unimportable, spectone imports and only spectone.dask fails.
    code = ("import sys; sys.modules['dask'] = None\n"
            "import spectone\n"
            "try:\n    import spectone.dask\nexcept ImportError:\n    print('no dask')\n")
    done = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    assert done.stdout == "no dask\n"
