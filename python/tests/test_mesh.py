"""Meshes from numpy arrays and files: layouts, dtypes and every kind of bad input."""

import numpy as np
import pytest

import linedraw
from conftest import model, need

# A unit octahedron: 6 vertices, 8 counter-clockwise faces.
OCTA_V = np.array(
    [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64
)
OCTA_F = np.array(
    [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]
)


def test_arrays_round_trip_in_every_layout_and_dtype():
    ref = linedraw.Mesh(OCTA_V, OCTA_F)
    assert (ref.vertex_count, ref.face_count) == (6, 8)
    np.testing.assert_array_equal(ref.vertices, OCTA_V.astype(np.float32))
    np.testing.assert_array_equal(ref.faces, OCTA_F)
    layouts = [
        (OCTA_V.astype(np.float32), OCTA_F.astype(np.int32)),
        (np.asfortranarray(OCTA_V), np.asfortranarray(OCTA_F)),
        (np.asfortranarray(OCTA_V.astype(np.float32)), OCTA_F.astype(np.uint16)),
        # Strided views: every other column of a wider array, reversed rows twice.
        (np.repeat(OCTA_V, 2, axis=1)[:, ::2], OCTA_F[::-1][::-1].astype(np.uint8)),
        (OCTA_V.tolist(), OCTA_F.tolist()),
    ]
    for v, f in layouts:
        m = linedraw.Mesh(v, f)
        np.testing.assert_array_equal(m.vertices, ref.vertices)
        np.testing.assert_array_equal(m.faces, ref.faces)


def test_fortran_order_prepares_like_c_order():
    m = linedraw.load("builtin:torus")
    v, f = m.vertices, m.faces
    a = linedraw.Mesh(v, f).prepare()
    b = linedraw.Mesh(np.asfortranarray(v.astype(np.float64)), np.asfortranarray(f.astype(np.int64))).prepare()
    assert a.feature_size == b.feature_size
    ca, cb = a.curvature(), b.curvature()
    for k in ca:
        np.testing.assert_array_equal(ca[k], cb[k])


@pytest.mark.parametrize(
    "v, f, exc, words",
    [
        (OCTA_V[:, :2], OCTA_F, ValueError, "shape (6, 2)"),
        (OCTA_V.ravel(), OCTA_F, ValueError, "shape (18,)"),
        (OCTA_V[None], OCTA_F, ValueError, "shape (1, 6, 3)"),
        (OCTA_V, OCTA_F[:, :2], ValueError, "faces must have shape (n, 3)"),
        (np.zeros((0, 3)), np.zeros((0, 3), dtype=int), ValueError, "vertices is empty"),
        (OCTA_V, np.zeros((0, 3), dtype=int), ValueError, "faces is empty"),
        (OCTA_V.astype(np.int64), OCTA_F, TypeError, "got dtype int64"),
        (OCTA_V.astype(np.float16), OCTA_F, TypeError, "float32 or float64"),
        (OCTA_V, OCTA_F.astype(np.float64), TypeError, "integer dtype"),
        (OCTA_V, OCTA_F.astype(bool), TypeError, "integer dtype"),
        (np.where(np.arange(18).reshape(6, 3) == 10, np.nan, OCTA_V), OCTA_F, ValueError, "vertex 3 is not finite"),
        (np.where(np.arange(18).reshape(6, 3) == 0, np.inf, OCTA_V), OCTA_F, ValueError, "vertex 0 is not finite"),
        (OCTA_V * 1e300, OCTA_F, ValueError, "not finite"),
        (OCTA_V, np.where(OCTA_F == 5, 6, OCTA_F), ValueError, "face 4 has vertex index 6 out of range"),
        (OCTA_V, np.where(OCTA_F == 3, -1, OCTA_F), ValueError, "face 2 has vertex index -1"),
        (OCTA_V, OCTA_F.astype(np.uint64) + np.uint64(2**40), ValueError, "out of range"),
    ],
)
def test_bad_arrays_raise_and_say_what(v, f, exc, words):
    with pytest.raises(exc) as e:
        linedraw.Mesh(v, f)
    assert words in str(e.value)


def test_from_trimesh():
    trimesh = need("trimesh")
    tm = trimesh.creation.icosphere(subdivisions=2)
    m = linedraw.Mesh.from_trimesh(tm)
    np.testing.assert_array_equal(m.vertices, tm.vertices.astype(np.float32))
    np.testing.assert_array_equal(m.faces, tm.faces)
    s = m.prepare()
    # An icosphere of radius 1: bounding sphere of radius 1 about the origin, and both
    # principal curvatures about 1 (a sphere's) at every vertex.
    (c, r) = s.bsphere
    assert abs(r - 1) < 1e-4 and max(abs(x) for x in c) < 1e-4
    k = s.curvature()
    assert np.allclose(np.abs(k["curv1"]), 1, atol=0.1)
    assert np.allclose(np.abs(k["curv2"]), 1, atol=0.1)


def test_load_errors_name_the_file(tmp_path):
    missing = tmp_path / "missing.ply"
    with pytest.raises(linedraw.LoadError, match="missing.ply"):
        linedraw.load(missing)
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(linedraw.LoadError, match="bad.obj"):
        linedraw.load(bad)
    junk = tmp_path / "junk.xyz"
    junk.write_bytes(b"\x00\x01 not a mesh")
    with pytest.raises(linedraw.LoadError, match="junk.xyz"):
        linedraw.load(junk)
    with pytest.raises(linedraw.LoadError, match="unknown built-in shape"):
        linedraw.load("builtin:nope")
    assert issubclass(linedraw.LoadError, linedraw.LinedrawError)
    assert issubclass(linedraw.LoadError, OSError)


def test_load_reads_what_the_cli_reads():
    m = linedraw.load(model("spot.ply"))
    # The shared models' README: spot has 2,930 vertices and 5,856 faces.
    assert (m.vertex_count, m.face_count) == (2930, 5856)
    assert m.name == "spot"


def test_bad_options_and_views():
    s = linedraw.load("builtin:sphere").prepare()
    with pytest.raises(linedraw.ParamError, match="unknown line type"):
        s.lines(lines="c,nope")
    with pytest.raises(linedraw.ParamError, match="bogus"):
        s.lines(bogus=1)
    with pytest.raises(ValueError, match="sug"):
        s.lines(sug_thresh=-1)
    with pytest.raises(linedraw.ParamError, match="format"):
        s.render(format="gif")
    with pytest.raises(linedraw.ViewError, match="same point"):
        s.lines(eye=(0, 0, 0), target=(0, 0, 0))
    with pytest.raises(linedraw.ViewError, match="parallel"):
        s.render(eye=(0, 5, 0), size=(10, 10))
    with pytest.raises(linedraw.ViewError, match="finite"):
        s.lines(eye=(float("nan"), 0, 5))
    for e in (linedraw.ParamError, linedraw.ViewError):
        assert issubclass(e, ValueError) and issubclass(e, linedraw.LinedrawError)
