"""Nothing leaks over 1,000 renders: Python memory (tracemalloc), the library's handles (every
cvr_ctx, grid, transfer function, framebuffer, raster, renderer created by the package is
destroyed: cvr.live_handles(), rule L3 of cvr/_lib.py) and the C heap (glibc's mallinfo2, where
the C library has it) come back to where they started — also over failing calls."""
import ctypes
import gc
import tracemalloc

import numpy as np
import pytest

import cvr
from conftest import raw


class _Mallinfo2(ctypes.Structure):
    _fields_ = [(n, ctypes.c_size_t) for n in ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks",
                                               "fsmblks", "uordblks", "fordblks", "keepcost")]


def _c_heap():
    """Bytes in use on the C heap (small blocks + mmapped ones), or None without mallinfo2."""
    try:
        libc = ctypes.CDLL(None)
        f = libc.mallinfo2
    except (OSError, AttributeError):
        return None
    f.restype = _Mallinfo2
    m = f()
    return m.uordblks + m.hblkhd


def _work(i, grid, cam, tf):
    method = cvr.METHODS[i % len(cvr.METHODS)]
    fb = ("u8", "f32", "both")[i % 3]
    img, st = raw(cvr.render(grid, method, tf, cam, framebuffer=fb, threads=1))
    if i % 10 == 0:
        raw(cvr.raycast(grid, tf, cam, threads=1))
    if i % 25 == 0:
        cvr.diff(img[0] if isinstance(img, tuple) else img, img[0] if isinstance(img, tuple) else img)
        raw(cvr.raster("size 8 8\ntri 0 0 1 0 0 1  8 0 0 1 0 1  0 8 0 0 1 1\n", threads=1))
    return st["fragments"]


def test_no_leaks_over_1000_renders():
    grid = cvr.Grid.synthetic("warped:3x3x3")
    cam = cvr.Camera(size=(12, 10))
    tf = cvr.TransferFunction.default()
    for i in range(60):  # warm-up: caches, allocator pools
        _work(i, grid, cam, tf)
    gc.collect()
    handles0 = cvr.live_handles()
    heap0 = _c_heap()
    tracemalloc.start()
    try:
        snap0 = tracemalloc.take_snapshot()
        total = 0
        for i in range(1000):
            total += _work(i, grid, cam, tf)
        gc.collect()
        snap1 = tracemalloc.take_snapshot()
    finally:
        tracemalloc.stop()
    heap1 = _c_heap()
    assert total > 0
    assert cvr.live_handles() == handles0
    grown = sum(s.size_diff for s in snap1.compare_to(snap0, "filename") if s.size_diff > 0)
    assert grown < 256 * 1024, snap1.compare_to(snap0, "lineno")[:5]
    if heap0 is not None:
        assert heap1 - heap0 < 128 * 1024, (heap0, heap1)


def test_no_leaks_on_errors(tmp_path):
    grid = cvr.Grid.synthetic("box:3x3x3")
    bad = tmp_path / "bad.xyz"
    bad.write_bytes(b"\x03\x00\x00\x00" * 5)
    (tmp_path / "bad.tf").write_text("0 0 0 0\n")
    handles0 = cvr.live_handles()
    heap0 = _c_heap()
    for i in range(300):
        for call in (lambda: cvr.Grid.plot3d(bad), lambda: cvr.TransferFunction.load(tmp_path / "bad.tf"),
                     lambda: raw(cvr.render(grid, "tetra", camera=cvr.Camera(size=(64, 64)), limits={"max_pixels": 10})),
                     lambda: raw(cvr.render(grid, "tetra", blend="exact", framebuffer="u8", camera=cvr.Camera(size=(4, 4)))),
                     lambda: raw(cvr.raster("size 4 4\nbogus\n")),
                     lambda: cvr.Grid.synthetic("box:9x9x9", limits={"max_points": 8})):
            with pytest.raises(cvr.CvrError):
                call()
    gc.collect()
    assert cvr.live_handles() == handles0
    if heap0 is not None:
        assert _c_heap() - heap0 < 256 * 1024


def test_grids_freed():
    before = cvr.live_handles().get("grid", 0)
    grids = [cvr.Grid.synthetic("box:4x4x4") for _ in range(50)]
    assert cvr.live_handles()["grid"] == before + 50
    arrays = [g.xyz() for g in grids]
    del grids
    gc.collect()
    assert cvr.live_handles().get("grid", 0) == before
    assert all(a.shape == (4, 4, 4, 3) and a.flags.owndata for a in arrays)  # outputs outlive the grids
    with cvr.Grid.synthetic("box:3x3x3") as g:
        assert cvr.live_handles()["grid"] == before + 1
        xyz = g.xyz()
    assert cvr.live_handles().get("grid", 0) == before
    assert np.isfinite(xyz).all()
