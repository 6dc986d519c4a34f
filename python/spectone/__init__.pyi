from os import PathLike
from typing import List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Quantity = Literal["radiance", "reflectance"]

class Image:
    @property
    def shape(self) -> Tuple[int, int, int]: ...
    @property
    def bins(self) -> List[Tuple[float, float]]: ...
    @property
    def quantity(self) -> Literal["radiance", "reflectance", "bispectral", "colour", "seed"]: ...
    def xyz(
        self,
        observer: str = "1931",
        illuminant: str = "d65",
        method: str = "exact",
        vision: Optional[str] = None,
        vision_model: str = "brettel",
    ) -> npt.NDArray[np.float32]: ...

def open(
    path: Union[str, PathLike[str]],
    wavelengths: Optional[Sequence[float]] = None,
    quantity: Optional[Quantity] = None,
    units_scale: Optional[float] = None,
    layer: Optional[str] = None,
    max_memory: Optional[int] = None,
    ortho: bool = False,
) -> Image: ...
def display(
    xyz: npt.ArrayLike,
    k: Union[Literal["auto"], float] = "auto",
    gamut: str = "clamp",
    primaries: str = "seed",
    transfer: str = "linear",
    exposure: float = 0.0,
    key: float = 0.18,
    adapt: str = "bradford",
    white_balance: Optional[str] = None,
    observer: str = "1931",
    threads: Optional[int] = None,
) -> npt.NDArray[np.uint8]: ...
def auto_k(xyz: npt.ArrayLike, key: float = 0.18, exposure: float = 0.0) -> float: ...
def white_point(
    white_balance: str, observer: str = "1931", pixels: Optional[npt.ArrayLike] = None
) -> Tuple[float, float]: ...
def xyz_from_cube(
    cube: npt.ArrayLike,
    bins: Sequence[Tuple[float, float]],
    quantity: Quantity = "radiance",
    observer: str = "1931",
    illuminant: str = "d65",
    method: str = "exact",
    vision: Optional[str] = None,
    vision_model: str = "brettel",
    threads: Optional[int] = None,
) -> npt.NDArray[np.float32]: ...
