"""Heavy calls release the GIL: another Python thread keeps counting meanwhile."""

import threading
import time

import linedraw
import numpy as np


def counting_while(work):
    ticks, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.02)
    before = ticks[0]
    t0 = time.perf_counter()
    work()
    elapsed = time.perf_counter() - t0
    during = ticks[0] - before
    stop.set()
    t.join()
    return during, elapsed


def big_sphere(n=600):
    """A latitude-longitude sphere of 2 n (n - 1) triangles (about 720k for n = 600): one
    preparation and one large drawing of it take long enough to count ticks during a single
    call, on a fast machine too."""
    th = np.linspace(0.0, np.pi, n + 1)[1:-1]
    ph = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    t, p = np.meshgrid(th, ph, indexing="ij")
    ring = np.stack([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)], -1).reshape(-1, 3)
    v = np.vstack([[0.0, 1.0, 0.0], ring, [0.0, -1.0, 0.0]])
    rows, cols = n - 1, n
    idx = lambda i, j: 1 + i * cols + (j % cols)  # noqa: E731
    f = []
    for j in range(cols):
        f.append([0, idx(0, j + 1), idx(0, j)])
        f.append([len(v) - 1, idx(rows - 1, j), idx(rows - 1, j + 1)])
    i, j = np.meshgrid(np.arange(rows - 1), np.arange(cols), indexing="ij")
    a, b, c, d = idx(i, j), idx(i, j + 1), idx(i + 1, j), idx(i + 1, j + 1)
    quads = np.concatenate([np.stack([a, b, c], -1), np.stack([b, d, c], -1)]).reshape(-1, 3)
    return linedraw.Mesh(v, np.vstack([np.array(f), quads]))


def test_prepare_and_render_release_the_gil():
    mesh = big_sphere()
    surf = [None]

    def prepare():
        surf[0] = mesh.prepare()

    # One call each: with the GIL held the counter could not move at all while Rust works
    # (a run holding it was seen to give 2 ticks in 1.4 s); released, it ticks about once a
    # millisecond (allow a wide margin for a loaded machine).
    during, elapsed = counting_while(prepare)
    assert elapsed > 0.05, "too fast to tell"
    assert during >= 5, f"only {during} ticks in {elapsed:.3f} s"
    during, elapsed = counting_while(lambda: surf[0].render(format="png", size=(4096, 4096)))
    assert elapsed > 0.05, "too fast to tell"
    assert during >= 5, f"only {during} ticks in {elapsed:.3f} s"
