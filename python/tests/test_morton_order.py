"""scripts/morton-order.py (the renumbering experiment of issue #13): the mesh it writes is the
same mesh, and with its faces kept in order it prepares to the same bits, permuted."""

import subprocess
import sys

import numpy as np
import pytest

import linedraw
from conftest import REPO, model

SCRIPT = REPO / "scripts" / "morton-order.py"


def renumbered(src, tmp_path, mode):
    out = tmp_path / f"{mode}.ply"
    subprocess.run([sys.executable, str(SCRIPT), str(src), str(out), mode], check=True)
    return linedraw.load(out)


def file_ids(a, b):
    """For each vertex of `b`, the vertex of `a` at the same position (positions unique)."""
    va, vb = a.vertices, b.vertices
    assert len(np.unique(va, axis=0)) == len(va), "the test needs distinct positions"
    ia, ib = np.lexsort(va.T), np.lexsort(vb.T)
    np.testing.assert_array_equal(va[ia], vb[ib])
    order = np.empty(len(vb), np.int64)
    order[ib] = ia
    return order


def test_vertices_mode_prepares_to_the_same_bits_permuted(tmp_path):
    src = model("igea.ply")
    a = linedraw.load(src)
    b = renumbered(src, tmp_path, "vertices")
    order = file_ids(a, b)
    assert not np.array_equal(order, np.arange(len(order))), "nothing was renumbered"
    np.testing.assert_array_equal(order[b.faces], a.faces)
    ca, cb = a.prepare().curvature(), b.prepare().curvature()
    assert ca.keys() == cb.keys()
    for k in ca:
        np.testing.assert_array_equal(ca[k][order], cb[k], err_msg=k)


def test_both_mode_keeps_the_triangles(tmp_path):
    src = model("igea.ply")
    a = linedraw.load(src)
    c = renumbered(src, tmp_path, "both")
    order = file_ids(a, c)
    faces = order[c.faces]
    assert not np.array_equal(faces, a.faces), "the faces kept their order"

    def rows(f):
        return f[np.lexsort(f.T[::-1])]

    np.testing.assert_array_equal(rows(faces), rows(a.faces.astype(np.int64)))
    ca, cc = a.prepare().curvature(), c.prepare().curvature()
    # Other sum orders: the last bits only.
    np.testing.assert_allclose(ca["curv1"][order], cc["curv1"], rtol=1e-3, atol=1e-2)


def test_refuses_what_it_cannot_read(tmp_path):
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"not a mesh")
    r = subprocess.run(
        [sys.executable, str(SCRIPT), str(bad), str(tmp_path / "out.ply"), "both"],
        capture_output=True,
        text=True,
    )
    assert r.returncode != 0 and "not a PLY file" in r.stderr
    assert not (tmp_path / "out.ply").exists()


@pytest.mark.parametrize("args", [[], ["a.ply", "b.ply", "faces"]])
def test_usage(args):
    r = subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True)
    assert r.returncode != 0 and "morton-order.py IN.ply OUT.ply" in r.stderr
