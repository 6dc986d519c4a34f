"""spectone: spectral images to displayable colour, from Python.

Exact CIE XYZ integration of binned spectra, the tone map, gamut mapping and transfer curves
of the spectone command line, through its Rust core (no formula is copied here)::

    import spectone
    img = spectone.open("render.exr")          # any input spectone reads
    xyz = img.xyz(observer="1931")              # float32 (H, W, 3)
    rgb = spectone.display(xyz, k="auto", gamut="oklch", primaries="srgb", transfer="srgb")

`spectone.dask` (needs dask) runs the same calls on the blocks of a Dask array.
"""
from __future__ import annotations

from typing import Optional, Sequence, Tuple, Union

import numpy as np

from . import _spectone
from ._spectone import Image

__all__ = ["Image", "open", "display", "auto_k", "white_point", "xyz_from_cube"]


def open(path, wavelengths: Optional[Sequence[float]] = None, quantity: Optional[str] = None,
         units_scale: Optional[float] = None, layer: Optional[str] = None,
         max_memory: Optional[int] = None, ortho: bool = False) -> Image:
    """Opens a spectral EXR, .npy cube, ENVI image, multi-band TIFF or GeoTIFF, EnMAP product, EMIT,
    AVIRIS-3/5 or PRISMA product (ortho: EMIT's orthorectified grid), band folder, or "seed"."""
    wl = None if wavelengths is None else [float(w) for w in wavelengths]
    return _spectone.open(str(path), wl, quantity, units_scale, layer, max_memory, bool(ortho))


def display(xyz, k: Union[str, float] = "auto", gamut: str = "clamp", primaries: str = "seed",
            transfer: str = "linear", exposure: float = 0.0, key: float = 0.18, adapt: str = "bradford",
            white_balance: Optional[str] = None, observer: str = "1931",
            threads: Optional[int] = None) -> np.ndarray:
    """8-bit display RGB (H, W, 3) of XYZ (H, W, 3), byte for byte what `spectone render` writes.

    `adapt` and `white_balance` are `--adapt` and `--white-balance` (an illuminant or x,y; an
    emissive image is adapted only when a white balance is given); `observer` sets the cone
    space of von Kries adaptation. `threads`: None works on every core, n on n threads of this
    call's own (1 where many calls run at once, as Dask's blocks do)."""
    if isinstance(k, str):
        if k != "auto":
            raise ValueError(f"`{k}` is not a number (or `auto`)")
        k = None
    array = _native(xyz)
    return _spectone.display(array, None if k is None else float(k), gamut, primaries, transfer,
                             float(exposure), float(key), adapt, white_balance, observer, threads)


def auto_k(xyz, key: float = 0.18, exposure: float = 0.0) -> float:
    """The k that `display(xyz, k="auto", key=key, exposure=exposure)` renders with: computed once
    on the whole image and given to `display` for each part, the parts render as the whole does."""
    array = _native(xyz)
    return _spectone.auto_k(array, float(key), float(exposure))


def white_point(white_balance: str, observer: str = "1931", pixels=None) -> Tuple[float, float]:
    """The chromaticity (x, y) of the white that `display(..., white_balance=...)` adapts from:
    an illuminant's (for `observer`) or an x,y as it is; a pixel or region (`"COL,ROW"`,
    `"COL,ROW,COL,ROW"`) needs `pixels`, the XYZ of exactly those pixels. Given as `f"{x!r},{y!r}"`,
    it balances any part of the image as the original balances the whole."""
    array = None if pixels is None else _native(pixels)
    return _spectone.white_point(white_balance, observer, array)


def xyz_from_cube(cube, bins: Sequence[Tuple[float, float]], quantity: str = "radiance",
                  observer: str = "1931", illuminant: str = "d65", method: str = "exact",
                  vision: Optional[str] = None, vision_model: str = "brettel",
                  threads: Optional[int] = None) -> np.ndarray:
    """XYZ float32 (H, W, 3) of an (H, W, B) cube of band densities in the bins (lo, hi) nm;
    `vision` is `--vision` (`"deutan"`, `"protan:0.6"`), `vision_model` `--vision-model`;
    `threads` as for `display`."""
    array = _native(cube)
    pairs = [(float(lo), float(hi)) for lo, hi in bins]
    return _spectone.xyz_from_cube(array, pairs, quantity, observer, illuminant, method, vision, vision_model,
                                   threads)


def _native(array) -> np.ndarray:
    """`array` as the native calls read it: C-contiguous, aligned float32, copied only when it is
    not (a strided view, another dtype, or an unaligned buffer such as dask.distributed hands a
    worker after moving a block)."""
    return np.require(array, dtype=np.float32, requirements=["C_CONTIGUOUS", "ALIGNED"])
