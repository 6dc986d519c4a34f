"""spectone on Dask arrays: `xyz_from_cube` and `display` run block by block
(`dask.array.map_blocks`), on any scheduler, a `dask.distributed` cluster included::

    import dask.array as da
    import spectone, spectone.dask
    cube = da.from_zarr("scene.zarr", component="radiance")    # (H, W, B), chunked by rows/columns
    xyz = spectone.dask.xyz(cube, bins)                          # lazy float32 (H, W, 3)
    rgb = spectone.dask.display(xyz, k="auto", primaries="srgb", transfer="srgb")

Each block is integrated and displayed on its own, with the GIL released, so the blocks give
exactly the whole-array result: both calls are per pixel once all bands (or all three channels)
are in one chunk, and what depends on the whole image, auto k (`spectone.auto_k`) and a white
balance's white (`spectone.white_point`), is found once and given to every block. Needs dask
(the `dask` extra: `pip install "spectone[dask]"`); the rest of spectone does not.
"""
from __future__ import annotations

from typing import Iterator, Optional, Sequence, Tuple, Union

import dask.array as da
import numpy as np

import spectone

__all__ = ["xyz", "display", "rows"]


def xyz(cube, bins: Sequence[Tuple[float, float]], quantity: str = "radiance", observer: str = "1931",
        illuminant: str = "d65", method: str = "exact", vision: Optional[str] = None,
        vision_model: str = "brettel", threads: Optional[int] = 1) -> da.Array:
    """Lazy float32 (H, W, 3) XYZ of an (H, W, B) cube (a Dask array, or anything
    `dask.array.asarray` takes), keeping its row and column chunks; the bands are gathered into
    one chunk first. The keywords are `spectone.xyz_from_cube`'s; each block works on `threads`
    threads (one: Dask runs the blocks in parallel)."""
    cube = _whole_last_axis(cube, "cube", "(H, W, B)")
    pairs = [(float(lo), float(hi)) for lo, hi in bins]
    return cube.map_blocks(spectone.xyz_from_cube, bins=pairs, quantity=quantity, observer=observer,
                           illuminant=illuminant, method=method, vision=vision, vision_model=vision_model,
                           threads=threads, chunks=cube.chunks[:2] + ((3,),), dtype=np.float32,
                           meta=np.empty((0, 0, 0), np.float32))


def display(xyz, k: Union[str, float] = "auto", key: float = 0.18, exposure: float = 0.0,
            threads: Optional[int] = 1, **options) -> da.Array:
    """Lazy 8-bit display RGB (H, W, 3) of an (H, W, 3) XYZ array, each block what
    `spectone.display` gives for the whole image there. `k="auto"` computes the XYZ once to
    choose k (`spectone.auto_k`, 12 bytes a pixel in this process); give a number to avoid it.
    The other keywords are `spectone.display`'s (`threads` as for `xyz`). A `white_balance` is
    turned into its x,y here (`spectone.white_point`), so the workers need no illuminant file; one
    naming pixels would name each block's own, so it is refused with the slice whose XYZ
    `spectone.white_point(..., pixels=...)` takes instead."""
    xyz = _whole_last_axis(xyz, "xyz", "(H, W, 3)")
    if isinstance(k, str) and k == "auto":
        k = spectone.auto_k(xyz.compute(), key, exposure)
    white = options.pop("white_balance", None)
    if white is not None:
        x, y = spectone.white_point(white, options.get("observer", "1931"))
        options["white_balance"] = f"{x!r},{y!r}"
    return xyz.map_blocks(spectone.display, k=k, key=key, exposure=exposure, threads=threads, **options,
                          dtype=np.uint8, meta=np.empty((0, 0, 0), np.uint8))


def rows(image) -> Iterator[np.ndarray]:
    """The rows of an (H, W, C) Dask array, each flattened to W·C values, one chunk of rows
    computed at a time: what a streaming writer takes (pypng's `Writer.write`)."""
    image = da.asarray(image)
    for i in range(image.numblocks[0]):
        band = image.blocks[i].compute()
        yield from band.reshape(band.shape[0], -1)


def _whole_last_axis(array, name: str, shape: str) -> da.Array:
    """`array` as a Dask array of three axes with its last axis in one chunk."""
    array = da.asarray(array)
    if array.ndim != 3:
        raise ValueError(f"{name} must be {shape}, got {array.ndim} axes")
    return array if array.numblocks[2] == 1 else array.rechunk({2: -1})
