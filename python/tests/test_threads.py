"""Threads (rule A4 of cvr/_api.py): two Python threads rendering two grids — and one shared
grid and transfer function — give the same bytes as the serial renders, and the GIL is
released while the library works (ctypes.CDLL calls run without it)."""
import threading
import time

import numpy as np

import cvr
from conftest import raw


def jobs(grid, cam, tf):
    return [lambda: raw(cvr.render(grid, "incoherent", tf, cam, threads=1))[0],
            lambda: raw(cvr.render(grid, "tetra", tf, cam, framebuffer="f32", blend="exact", threads=1))[0],
            lambda: raw(cvr.render(grid, "faces-depth", tf, cam, blend="multipass", threads=2))[0],
            lambda: raw(cvr.raycast(grid, tf, cam, threads=1))[0]]


def run_in_threads(work):
    """work: one list of callables per thread; returns their results, per thread, in order."""
    results = [None] * len(work)
    errors = []
    barrier = threading.Barrier(len(work))

    def body(i):
        try:
            barrier.wait()
            results[i] = [f() for f in work[i] for _ in range(2)]
        except BaseException as e:  # noqa: B902 - reported below
            errors.append(e)

    ts = [threading.Thread(target=body, args=(i,)) for i in range(len(work))]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert not errors, errors
    return results


def test_two_threads_two_grids_same_bytes():
    g1, g2 = cvr.Grid.synthetic("warped:8x8x8"), cvr.Grid.synthetic("ogrid:7x17x4")
    cam = cvr.Camera(azimuth=50, elevation=35, size=(64, 48))
    tf = cvr.TransferFunction.default()
    serial = [[f() for f in jobs(g, cam, tf) for _ in range(2)] for g in (g1, g2)]
    threaded = run_in_threads([jobs(g1, cam, tf), jobs(g2, cam, tf)])
    for s, t in zip(serial, threaded):
        assert len(s) == len(t) == 8
        for a, b in zip(s, t):
            assert a.dtype == b.dtype and a.tobytes() == b.tobytes()


def test_shared_grid_and_tf_same_bytes():
    g = cvr.Grid.synthetic("graded:7x7x7")
    cam = cvr.Camera(size=(40, 40))
    tf = cvr.TransferFunction.default()
    serial = [f() for f in jobs(g, cam, tf) for _ in range(2)]
    for res in run_in_threads([jobs(g, cam, tf)] * 3):
        for a, b in zip(serial, res):
            assert a.tobytes() == b.tobytes()


def test_gil_released_during_render():
    """While one thread is inside a long oracle call (about a second), the main thread keeps
    running Python: the largest pause between its loop iterations stays far below the call's
    length. Held, the GIL would stop it for the whole call."""
    g = cvr.Grid.synthetic("warped:17x17x17")
    cam = cvr.Camera(size=(160, 160))
    t0 = time.monotonic()
    raw(cvr.raycast(g, camera=cam, threads=1))
    once = time.monotonic() - t0
    size = 160 if once > 0.25 else 320  # make the call long enough to see
    cam = cvr.Camera(size=(size, size))
    span = {}

    def worker():
        span["start"] = time.monotonic()
        raw(cvr.raycast(g, camera=cam, threads=1))
        span["end"] = time.monotonic()

    t = threading.Thread(target=worker)
    stamps = []
    t.start()
    while t.is_alive():
        stamps.append(time.monotonic())
        for _ in range(200):
            pass
    t.join()
    inside = np.array([s for s in stamps if span["start"] <= s <= span["end"]])
    length = span["end"] - span["start"]
    assert length > 0.1
    assert len(inside) > 10, "the main thread did not run during the render"
    gaps = np.diff(np.concatenate([[span["start"]], inside, [span["end"]]]))
    assert gaps.max() < 0.5 * length, (gaps.max(), length)
