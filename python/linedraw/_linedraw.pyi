"""Type stubs of the extension module ``linedraw._linedraw`` (see ``linedraw``'s docs)."""

import os
from typing import Any, Literal, Mapping, Sequence, overload

import numpy as np
import numpy.typing as npt

Vec3 = Sequence[float]
Camera = Mapping[str, Any]

class Mesh:
    """A triangle mesh: positions (object space) and counter-clockwise triangles."""

    def __init__(
        self, vertices: npt.ArrayLike, faces: npt.ArrayLike, name: str = "mesh"
    ) -> None: ...
    @staticmethod
    def from_trimesh(mesh: Any, name: str = "mesh") -> Mesh: ...
    @property
    def name(self) -> str: ...
    @property
    def vertices(self) -> npt.NDArray[np.float32]: ...
    @property
    def faces(self) -> npt.NDArray[np.uint32]: ...
    @property
    def vertex_count(self) -> int: ...
    @property
    def face_count(self) -> int: ...
    def prepare(self) -> Surface: ...

class Surface:
    """A prepared surface: curvature, feature size, bounding sphere."""

    @property
    def name(self) -> str: ...
    @property
    def vertex_count(self) -> int: ...
    @property
    def face_count(self) -> int: ...
    @property
    def feature_size(self) -> float: ...
    @property
    def bsphere(self) -> tuple[tuple[float, float, float], float]: ...
    def curvature(self) -> dict[str, npt.NDArray[np.float32]]: ...
    def lines(
        self,
        eye: Vec3 | None = None,
        target: Vec3 | None = None,
        up: Vec3 | None = None,
        camera: Camera | None = None,
        **options: Any,
    ) -> dict[str, np.ndarray]: ...
    @overload
    def render(
        self,
        format: Literal["png", "svg", "pdf"] = "png",
        size: tuple[int, int] = (1440, 900),
        eye: Vec3 | None = None,
        target: Vec3 | None = None,
        up: Vec3 | None = None,
        camera: Camera | None = None,
        **options: Any,
    ) -> bytes: ...
    @overload
    def render(
        self,
        format: Literal["rgba"],
        size: tuple[int, int] = (1440, 900),
        eye: Vec3 | None = None,
        target: Vec3 | None = None,
        up: Vec3 | None = None,
        camera: Camera | None = None,
        **options: Any,
    ) -> npt.NDArray[np.uint8]: ...
    def _repr_svg_(self) -> str: ...
    def _repr_png_(self) -> bytes: ...

def load(path: str | os.PathLike[str]) -> Mesh: ...
def line_type_names() -> list[str]: ...
def view_cameras(surface: Surface, **options: Any) -> list[str]: ...
def batch_settings(options: Mapping[str, Any]) -> list[tuple[str, str]]: ...
def batch_plan(inputs: Sequence[str]) -> list[str]: ...
def batch_shard(items: Sequence[str], k: int, n: int) -> list[str]: ...
def batch_item(
    item: str, pairs: Sequence[tuple[str, str]], out: str | os.PathLike[str], threads: int = 0
) -> list[str]: ...
def batch_local(
    items: Sequence[str],
    pairs: Sequence[tuple[str, str]],
    out: str | os.PathLike[str],
    shard: tuple[int, int] | None = None,
) -> list[str]: ...
def batch_index(
    out: str | os.PathLike[str], rows: Sequence[str], shard: tuple[int, int] | None = None
) -> str: ...
def remove_stale_temporaries(dir: str | os.PathLike[str]) -> int: ...
