"""Type stubs of the native module (Rust). See docs/python.md for the walk-through."""

from os import PathLike
from typing import Any, List, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
_Path = Union[str, "PathLike[str]"]
_Vec3 = Tuple[float, float, float]

DEFAULT_SPP: int
DEFAULT_SEED: int
__version__: str

class Sampler:
    """Sampler state: a preset by its CLI name (``texfilter render --filter``), then any
    of wgpu's fields by keyword."""

    def __init__(
        self,
        filter: str = "trilinear",
        *,
        address_mode: Optional[str] = None,
        address_mode_u: Optional[str] = None,
        address_mode_v: Optional[str] = None,
        mag_filter: Optional[str] = None,
        min_filter: Optional[str] = None,
        mipmap_filter: Optional[str] = None,
        lod_min_clamp: Optional[float] = None,
        lod_max_clamp: Optional[float] = None,
        lod_bias: Optional[float] = None,
        max_anisotropy: Optional[int] = None,
        anisotropy_clamp: Optional[int] = None,
        border_color: Optional[Tuple[float, float, float, float]] = None,
        lod_formula: Optional[str] = None,
    ) -> None: ...
    @staticmethod
    def at_mip_level(k: float) -> "Sampler":
        """Every lookup at mip level ``k``, as GLSL's ``textureLod`` and
        ``texfilter render --mip-level``: bilinear in the level, a fractional ``k`` blends
        two, 0 is bilinear without mipmaps, past the last level reads the last; NaN,
        infinite or negative ``k`` raises ValueError."""
    @property
    def filter(self) -> str: ...
    @property
    def address_mode_u(self) -> str: ...
    @property
    def address_mode_v(self) -> str: ...
    @property
    def mag_filter(self) -> str: ...
    @property
    def min_filter(self) -> str: ...
    @property
    def mipmap_filter(self) -> str: ...
    @property
    def lod_min_clamp(self) -> float: ...
    @property
    def lod_max_clamp(self) -> float: ...
    @property
    def lod_bias(self) -> float: ...
    @property
    def anisotropy_clamp(self) -> int: ...
    @property
    def max_anisotropy(self) -> int: ...
    @property
    def border_color(self) -> List[float]: ...
    @property
    def lod_formula(self) -> str: ...
    @property
    def ewa(self) -> bool: ...
    @property
    def ewa_kernel(self) -> str: ...
    @property
    def feline(self) -> bool: ...

class Texture:
    """An image and its mip pyramid."""

    @staticmethod
    def from_file(
        path: _Path, color_space: str = "srgb", mip_filter: str = "box", max_size: int = ...
    ) -> "Texture": ...
    @staticmethod
    def from_numpy(
        array: np.ndarray, color_space: Optional[str] = None, mip_filter: str = "box"
    ) -> "Texture": ...
    @staticmethod
    def checker(size: int = 512, square: int = 8, color_space: str = "srgb") -> "Texture": ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def level_count(self) -> int: ...
    @property
    def color_space(self) -> str: ...
    @property
    def format(self) -> str: ...
    @property
    def levels(self) -> List[npt.NDArray[np.float32]]: ...
    def level(self, i: int) -> npt.NDArray[np.float32]: ...
    def sample(
        self,
        sampler: Sampler,
        uv: ArrayLike,
        duv_dx: ArrayLike,
        duv_dy: ArrayLike,
        *,
        texels: bool = False,
        lod: bool = False,
    ) -> Any:
        """(N, 4) float32 colours; a tuple (colours, texels (N,) uint32, lod (N,) float32)
        with the extras asked for."""
    def sample_level(
        self,
        sampler: Sampler,
        uv: ArrayLike,
        lod: Union[float, ArrayLike],
        *,
        texels: bool = False,
        return_lod: bool = False,
    ) -> Any: ...
    def _repr_png_(self) -> bytes: ...

class Image:
    """A render in linear light with per-pixel statistics."""

    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def color(self) -> npt.NDArray[np.float32]: ...
    def rgba8(self, color_space: Optional[str] = None) -> npt.NDArray[np.uint8]: ...
    @property
    def texels(self) -> npt.NDArray[np.uint32]: ...
    @property
    def coverage(self) -> npt.NDArray[np.uint32]: ...
    @property
    def fully_covered(self) -> npt.NDArray[np.bool_]: ...
    @property
    def mean_texels(self) -> float: ...
    @property
    def samples_per_pixel(self) -> int: ...
    @property
    def color_space(self) -> str: ...
    def save_png(self, path: _Path) -> None: ...
    def _repr_png_(self) -> bytes: ...
    def __array__(self, dtype: Any = None, copy: Optional[bool] = None) -> np.ndarray: ...

class Rasterizer:
    """The course starter code's rasterizer with the built-in shaders by name."""

    def __init__(
        self,
        width: int,
        height: int,
        spp: int = 1,
        *,
        pixel_filter: str = "box",
        derivatives: str = "quad",
        seed: int = 0,
    ) -> None: ...
    def create_object(self) -> int: ...
    def set_vertex_attribs(self, object: int, index: int, data: ArrayLike) -> None: ...
    def set_triangle_indices(self, object: int, indices: Sequence[Sequence[int]]) -> None: ...
    def create_shader_program(self, vertex: str, fragment: str) -> int: ...
    def use_shader_program(self, program: int) -> None: ...
    def set_uniform(self, program: int, name: str, value: Any) -> None: ...
    def enable_depth_test(self) -> None: ...
    def disable_depth_test(self) -> None: ...
    def set_output_color_space(self, space: str) -> None: ...
    def clear(self, color: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)) -> None: ...
    def draw_object(self, object: int) -> None: ...
    def render(self) -> Image: ...
    def save_png(self, path: _Path) -> None: ...

def render(
    scene: str = "grazing-plane",
    filter: Union[str, Sampler] = "trilinear",
    *,
    size: Optional[Tuple[int, int]] = None,
    texture: Union[None, Texture, _Path] = None,
    eye: Optional[_Vec3] = None,
    target: Optional[_Vec3] = None,
    fov: Optional[float] = None,
    color: str = "srgb",
    spp: int = 1,
    pixel_filter: str = "box",
    derivatives: str = "quad",
    lod_bias: Optional[float] = None,
    lod_formula: Optional[str] = None,
    seed: int = 1,
    view: str = "color",
) -> Image: ...
def reference(
    scene: str = "grazing-plane",
    *,
    size: Optional[Tuple[int, int]] = None,
    texture: Union[None, Texture, _Path] = None,
    eye: Optional[_Vec3] = None,
    target: Optional[_Vec3] = None,
    fov: Optional[float] = None,
    color: str = "srgb",
    spp: int = 512,
    pixel_filter: str = "gaussian",
    seed: int = 1,
) -> Image: ...
def score(
    image: Union[Image, np.ndarray],
    reference: Union[Image, np.ndarray],
    mask: Optional[ArrayLike] = None,
) -> dict: ...
def compare(scene: str = "grazing-plane", **kwargs: Any) -> str: ...
def camera_path(
    scene: str = "grazing-plane", path: str = "dolly", frames: int = 8
) -> List[Tuple[Tuple[float, float, float], Tuple[float, float, float]]]:
    """The (eye, target) of each frame along a camera path (dolly, strafe or orbit) from
    the scene's camera, as ``texfilter compare --camera-path`` moves it."""
    ...
def temporal_error(
    frames: Sequence[Union[Image, np.ndarray]],
    reference: Sequence[Union[Image, np.ndarray]],
    masks: Sequence[ArrayLike],
) -> float:
    """Shimmer: the mean over frame pairs of the RMS (8-bit levels, RGB) of the frames'
    change minus the reference's change, over the pixels fully covered in both frames."""
    ...
def sample_pointwise(
    texture: Texture, sampler: Sampler, uv: ArrayLike, duv_dx: ArrayLike, duv_dy: ArrayLike
) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32], npt.NDArray[np.float32]]: ...
def filter_names() -> List[str]: ...
def scene_names() -> List[str]: ...
def threads() -> int: ...
