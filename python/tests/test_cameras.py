"""View sets: where their cameras are and what their matrices do to points."""

import math

import numpy as np
import pytest

import linedraw


@pytest.fixture(scope="module")
def torus():
    return linedraw.load("builtin:torus").prepare()


def ndc(cam, p):
    """Object-space point → normalised device coordinates by the camera's matrices."""
    clip = cam["projection_matrix"] @ cam["view_matrix"] @ np.append(np.asarray(p, np.float32), 1)
    return clip[:3] / clip[3]


def pixel(cam, p):
    """Object-space point → pixel (x right, y down from the top-left corner)."""
    x, y, _ = ndc(cam, p)
    return ((x + 1) / 2 * cam["width"], (1 - y) / 2 * cam["height"])


def test_fibonacci_eyes_lie_on_the_sphere_of_views(torus):
    (c, r) = torus.bsphere
    cams = linedraw.cameras.fibonacci(torus, 16, distance=4, size=(320, 200))
    assert len(cams) == 16
    dirs = []
    for cam in cams:
        d = np.subtract(cam["eye"], c)
        assert np.linalg.norm(d) == pytest.approx(4 * r, rel=1e-5)
        np.testing.assert_allclose(cam["target"], c, atol=1e-6)
        dirs.append(d / np.linalg.norm(d))
    # Spread over the whole sphere: the mean direction is near zero, all distinct.
    assert np.linalg.norm(np.mean(dirs, axis=0)) < 0.1
    assert min(np.linalg.norm(a - b) for i, a in enumerate(dirs) for b in dirs[i + 1 :]) > 0.3


def test_matrices_project_points_to_the_expected_pixels(torus):
    (c, r) = torus.bsphere
    for cam in linedraw.cameras.orbit(torus, 5, elevation=25, size=(400, 300)):
        w, h = cam["width"], cam["height"]
        # The target is the image centre.
        np.testing.assert_allclose(pixel(cam, cam["target"]), (w / 2, h / 2), atol=1e-3)
        # A point half a field of view above the target (along the image's up) is on the top
        # edge; one to the right by tan(fov/2) * aspect is on the right edge.
        eye, tgt = np.array(cam["eye"]), np.array(cam["target"])
        f = (tgt - eye) / np.linalg.norm(tgt - eye)
        right = np.cross(f, cam["up"])
        right /= np.linalg.norm(right)
        up = np.cross(right, f)
        t = math.tan(math.radians(cam["fov_y_deg"]) / 2) * np.linalg.norm(tgt - eye)
        np.testing.assert_allclose(pixel(cam, tgt + t * up), (w / 2, 0), atol=1e-2)
        np.testing.assert_allclose(pixel(cam, tgt + t * w / h * right), (w, h / 2), atol=1e-2)
        # Depth: the near and far planes map to -1 and +1.
        assert ndc(cam, eye + cam["near"] * f)[2] == pytest.approx(-1, abs=1e-4)
        assert ndc(cam, eye + cam["far"] * f)[2] == pytest.approx(1, abs=1e-4)
        # The whole bounding sphere lies between them.
        assert cam["near"] <= np.linalg.norm(tgt - eye) - r + 1e-4
        assert cam["far"] >= np.linalg.norm(tgt - eye) + r - 1e-4


def test_grid_orders_azimuths_within_elevations(torus):
    cams = linedraw.cameras.grid(torus, 4, [0, 30], size=(64, 64))
    assert len(cams) == 8
    (c, _) = torus.bsphere
    elev = [math.degrees(math.asin((cam["eye"][1] - c[1]) / np.linalg.norm(np.subtract(cam["eye"], c)))) for cam in cams]
    np.testing.assert_allclose(elev, [0] * 4 + [30] * 4, atol=1e-3)
    # Azimuth 0 looks from +z.
    assert cams[0]["eye"][2] > 0 and abs(cams[0]["eye"][0] - c[0]) < 1e-4


def test_render_from_a_camera_is_the_camera_drawing(torus):
    cam = linedraw.cameras.orbit(torus, 3, elevation=10, size=(200, 120))[1]
    by_camera = torus.render(format="png", camera=cam)
    by_keywords = torus.render(
        format="png", size=(200, 120), eye=cam["eye"], target=cam["target"], up=cam["up"], fov=cam["fov_y_deg"]
    )
    assert by_camera == by_keywords
    assert torus.render(format="rgba", camera=cam).shape == (120, 200, 4)


def test_bad_view_sets_raise():
    s = linedraw.load("builtin:sphere").prepare()
    with pytest.raises(linedraw.ParamError, match="distance"):
        linedraw.cameras.fibonacci(s, 4, distance=0.5)
    with pytest.raises(linedraw.ParamError, match="views"):
        linedraw.cameras.fibonacci(s, 0)
    with pytest.raises(linedraw.ParamError, match="elevations"):
        linedraw.cameras.grid(s, 4, [100])


def test_lines_from_a_camera_are_those_of_its_eye(torus):
    cam = linedraw.cameras.fibonacci(torus, 3)[2]
    a = torus.lines(camera=cam, lines="c,sc")
    b = torus.lines(eye=cam["eye"], target=cam["target"], up=cam["up"], lines="c,sc")
    assert len(a["p0"]) > 100
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    with pytest.raises(linedraw.ViewError, match="eye"):
        torus.lines(camera={"target": [0, 0, 0]})
