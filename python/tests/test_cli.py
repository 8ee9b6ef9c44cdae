"""The Python results equal the command line's, number for number and byte for byte."""

import numpy as np
import pytest

import linedraw
from conftest import decode_png, model, run_cli

EYE = (0.9, 0.6, 1.7)


def parse_tsv(text):
    """`linedraw lines` TSV: (feature size, type names, p0, p1, alpha) as float32 arrays."""
    fs, names, nums = None, [], []
    for line in text.decode().splitlines():
        if line.startswith("# feature_size"):
            fs = np.float32(line.split()[2])
        if line.startswith("#"):
            continue
        cols = line.split("\t")
        names.append(cols[0])
        nums.append(cols[1:])
    a = np.array(nums, dtype=np.float32).reshape(-1, 8)
    return fs, names, a[:, 0:3], a[:, 3:6], a[:, 6:8]


@pytest.mark.parametrize(
    "name, eye, options, flags",
    [
        ("spot.ply", EYE, {}, []),
        ("spot.ply", None, {}, []),
        ("stanford-bunny.ply", (0.1, 0.2, 0.5), {"lines": ["c", "sc", "bdy"], "sug_thresh": 0.02}, ["--lines", "c,sc,bdy", "--sug-thresh", "0.02"]),
        ("builtin:torus", (3, 2, 1), {"lines": "c,sc", "theta_c": 5, "fade": 0}, ["--lines", "c,sc", "--theta-c", "5", "--fade", "0"]),
    ],
)
def test_lines_equal_the_cli(name, eye, options, flags):
    spec = name if name.startswith("builtin:") else model(name)
    args = ["lines", spec, *flags]
    if eye is not None:
        args += ["--eye", ",".join(map(str, eye))]
    fs, names, p0, p1, alpha = parse_tsv(run_cli(*args))
    surf = linedraw.load(spec).prepare()
    got = surf.lines(eye=eye, **options)
    assert len(names) > 100, "a view with lines"
    assert np.float32(surf.feature_size) == fs
    assert got["type"].tolist() == names
    np.testing.assert_array_equal(got["p0"], p0)
    np.testing.assert_array_equal(got["p1"], p1)
    np.testing.assert_array_equal(got["alpha"], alpha)
    assert [linedraw.LINE_TYPES[i] for i in got["type_id"]] == names
    assert got["face"].max() < surf.face_count
    assert got["edge"].min() >= -1


@pytest.mark.parametrize(
    "fmt, kwargs, flags",
    [
        ("png", {}, []),
        ("png", {"hidden": "dashed", "shading": "gooch", "lines": "c,sc,ridge"}, ["--hidden", "dashed", "--shading", "gooch", "--lines", "c,sc,ridge"]),
        ("svg", {}, []),
        ("svg", {"hidden": "show"}, ["--hidden", "show"]),
        ("pdf", {}, []),
        ("svg", {"ortho": True, "fov": 30, "taper": True}, ["--ortho", "--fov", "30", "--taper"]),
        ("png", {"width": 2.5, "lines": ["c", "bdy", "crease"], "crease_angle": 40}, ["--width", "2.5", "--lines", "c,bdy,crease", "--crease-angle", "40"]),
    ],
)
def test_render_bytes_equal_the_cli(tmp_path, fmt, kwargs, flags):
    path = model("spot.ply")
    out = tmp_path / f"spot.{fmt}"
    run_cli("render", path, "-o", out, "--size", "400x300", "--eye", "0.9,0.6,1.7", *flags)
    surf = linedraw.load(path).prepare()
    got = surf.render(format=fmt, size=(400, 300), eye=EYE, **kwargs)
    assert isinstance(got, bytes)
    assert got == out.read_bytes()


def test_rgba_array_is_the_decoded_png():
    surf = linedraw.load(model("spot.ply")).prepare()
    png = surf.render(format="png", size=(160, 120), shading="gray")
    rgba = surf.render(format="rgba", size=(160, 120), shading="gray")
    w, h, ch, rows = decode_png(png)
    assert rgba.shape == (h, w, 4) == (120, 160, 4) and rgba.dtype == np.uint8
    rgb = np.frombuffer(b"".join(rows), dtype=np.uint8).reshape(h, w, ch)[:, :, :3]
    np.testing.assert_array_equal(rgba[:, :, :3], rgb)
    assert (rgba[:, :, 3] == 255).all()
    # Not blank: gray shading covers the middle, the background the corners.
    assert (rgb[0, 0] != rgb[h // 2, w // 2]).any()


def test_curvature_equals_the_cli():
    path = model("spot.ply")
    text = run_cli("curvature", path).decode().splitlines()
    cols = np.array([l.split("\t") for l in text[1:]], dtype=np.float32)
    k = linedraw.load(path).prepare().curvature()
    np.testing.assert_array_equal(k["positions"], cols[:, 1:4])
    np.testing.assert_array_equal(k["normals"], cols[:, 4:7])
    np.testing.assert_array_equal(k["curv1"], cols[:, 7])
    np.testing.assert_array_equal(k["curv2"], cols[:, 8])
    np.testing.assert_array_equal(k["pdir1"], cols[:, 9:12])
    np.testing.assert_array_equal(k["pdir2"], cols[:, 12:15])
    np.testing.assert_array_equal(k["dcurv"], cols[:, 15:19])


def test_jupyter_reprs_draw_the_default_view():
    surf = linedraw.load("builtin:sphere").prepare()
    svg = surf._repr_svg_()
    assert svg.lstrip().startswith("<") and "<svg" in svg and "</svg>" in svg
    png = surf._repr_png_()
    w, h, _, _ = decode_png(png)
    assert (w, h) == (720, 450)
