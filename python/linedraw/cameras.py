"""View sets: the cameras ``linedraw batch`` draws a model from, with their matrices.

Each camera is a dict: ``eye``, ``target``, ``up`` (object space), ``fov_y_deg``, ``ortho``,
``width``, ``height`` (pixels), ``near``, ``far`` (object units along the view axis, holding
the bounding sphere), ``view_matrix`` (object → eye space, right-handed, looking down -z) and
``projection_matrix`` (eye → OpenGL clip space, depth in [-1, 1]), both float32 ``(4, 4)``
arrays acting on column vectors. ``Surface.render(camera=c)`` and ``Surface.lines(camera=c)``
draw from it.

>>> cams = linedraw.cameras.fibonacci(surface, 8)           # 8 directions over the sphere
>>> cams = linedraw.cameras.orbit(surface, 36, elevation=20)  # a turntable
>>> cams = linedraw.cameras.grid(surface, 8, [-30, 0, 30])    # azimuths x elevations
"""

from __future__ import annotations

import json
from typing import Any, Sequence

import numpy as np

from . import _linedraw

__all__ = ["fibonacci", "orbit", "grid"]


def _cameras(surface, options) -> list[dict[str, Any]]:
    out = []
    for text in _linedraw.view_cameras(surface, **options):
        c = json.loads(text)
        for k in ("view_matrix", "projection_matrix"):
            c[k] = np.array(c[k], dtype=np.float32)
        out.append(c)
    return out


def _common(distance, size, fov, ortho):
    o = {"distance": distance, "size": tuple(size), "ortho": bool(ortho)}
    if fov is not None:
        o["fov"] = fov
    return o


def fibonacci(surface, n: int = 8, distance: float = 5.0, size=(1440, 900), fov=None, ortho=False):
    """``n`` views spread evenly over the sphere (a Fibonacci lattice), eyes ``distance``
    bounding radii from the centre looking at it; the field of view fits the bounding sphere
    unless ``fov`` (degrees) is given."""
    return _cameras(surface, {"views": n, **_common(distance, size, fov, ortho)})


def grid(
    surface,
    azimuths: int,
    elevations: Sequence[float],
    distance: float = 5.0,
    size=(1440, 900),
    fov=None,
    ortho=False,
):
    """Every one of ``azimuths`` equal steps about +y (from +z towards +x) at each elevation
    (degrees above the x-z plane), elevation by elevation."""
    return _cameras(
        surface,
        {"azimuths": azimuths, "elevations": list(elevations), **_common(distance, size, fov, ortho)},
    )


def orbit(surface, n: int, elevation: float = 0.0, distance: float = 5.0, size=(1440, 900), fov=None, ortho=False):
    """``n`` views turning about +y at one elevation (a turntable)."""
    return grid(surface, n, [elevation], distance, size, fov, ortho)
