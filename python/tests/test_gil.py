"""Heavy calls release the GIL: another Python thread keeps counting meanwhile."""

import threading
import time

import linedraw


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


def test_prepare_and_render_release_the_gil():
    mesh = linedraw.load("builtin:torus")
    surf = [None]

    def prepare():
        for _ in range(3):
            surf[0] = mesh.prepare()

    during, elapsed = counting_while(prepare)
    # With the GIL held the counter could not move at all while Rust works; released, it
    # ticks about once a millisecond (allow a wide margin for a loaded machine).
    assert elapsed > 0.05, "too fast to tell"
    assert during >= 5, f"only {during} ticks in {elapsed:.3f} s"
    during, elapsed = counting_while(lambda: surf[0].render(format="png", size=(1440, 900)))
    assert during >= 5, f"only {during} ticks in {elapsed:.3f} s"
