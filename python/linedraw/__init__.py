"""linedraw: line drawings of triangle meshes (contours, suggestive contours, ridges, ...).

>>> import linedraw
>>> surf = linedraw.load("builtin:torus").prepare()
>>> lines = surf.lines(eye=(0, 0, 5), lines="c,sc")      # dict of numpy arrays
>>> png = surf.render(format="png", size=(640, 400))       # bytes, as `linedraw render`
>>> rgba = surf.render(format="rgba", size=(640, 400))     # (400, 640, 4) uint8

Meshes come from files (``linedraw.load``: every format the command line reads, or
``"builtin:NAME"``) or from numpy arrays (``linedraw.Mesh(vertices, faces)``,
``linedraw.Mesh.from_trimesh(tm)``). ``Mesh.prepare()`` computes curvature, feature size and
bounding sphere once; ``Surface.lines`` and ``Surface.render`` then take the command line's
options by their flag names. ``linedraw.batch.run`` draws many models and views like
``linedraw batch``, locally or on Ray or Dask.
"""

from ._errors import LinedrawError, LoadError, ParamError, ViewError
from ._linedraw import Mesh, Surface, line_type_names, load
from . import cameras

#: The short names of every line type, in type-id order (``lines()["type_id"]`` indexes it).
LINE_TYPES = tuple(line_type_names())

__all__ = [
    "LINE_TYPES",
    "batch",
    "cameras",
    "LinedrawError",
    "LoadError",
    "Mesh",
    "ParamError",
    "Surface",
    "ViewError",
    "load",
]
from . import batch  # noqa: E402  (after the names batch.py uses)
