"""Errors are Python exceptions, never a crash: cvr.CvrError with the library's status name and
message for what the library refuses (bad files, bad options, limits), ValueError / TypeError
for what Python can see first (shapes, dtypes, out-of-range integers, NUL in strings). The same
bad inputs as the C tests: the fuzz corpora and crashers of tests/fuzz/, truncations and byte
flips of files written here and of the NASA blunt fin."""
import os
import struct

import numpy as np
import pytest

import cvr
from conftest import REPO, nasa_path, raw


def status_of(fn, *a, **k):
    with pytest.raises(cvr.CvrError) as e:
        fn(*a, **k)
    err = e.value
    assert err.status.startswith("CVR_ERR_") and err.message and str(err).startswith(err.status + ": ")
    assert isinstance(err.code, int) and err.code > 0
    return err


def write_plot3d(path_xyz, path_q, dims, xyz_kji, q=None):
    """Single-grid little-endian float32 PLOT3D without record markers (cvr/plot3d.h layout)."""
    ni, nj, nk = dims
    with open(path_xyz, "wb") as f:
        f.write(struct.pack("<3i", ni, nj, nk))
        for c in range(3):
            f.write(np.ascontiguousarray(xyz_kji[..., c], dtype="<f4").tobytes())
    if path_q is not None:
        with open(path_q, "wb") as f:
            f.write(struct.pack("<3i", ni, nj, nk))
            f.write(struct.pack("<4f", 0.5, 0.0, 1e6, 0.0))
            f.write(np.ascontiguousarray(q, dtype="<f4").tobytes())


def small_plot3d(tmp_path):
    g = cvr.Grid.synthetic("warped:4x3x5")
    xyz = g.xyz("kji")
    q = np.stack([np.full(xyz.shape[:3], 1.0) + xyz[..., 0], xyz[..., 0] * 0.1, xyz[..., 1] * 0.1,
                  xyz[..., 2] * 0.1, np.full(xyz.shape[:3], 3.0)])
    px, pq = tmp_path / "g.xyz", tmp_path / "g.q"
    write_plot3d(px, pq, g.dims, xyz, q)
    return g, px, pq


def test_plot3d_written_here_loads(tmp_path):
    g, px, pq = small_plot3d(tmp_path)
    h = cvr.Grid.plot3d(px, pq)
    assert h.dims == g.dims and h.scalar_name == "density"
    assert np.array_equal(h.xyz(), g.xyz().astype(np.float32).astype(np.float64))
    h2 = cvr.Grid.plot3d(px, pq, function=110, byte_order="little", real_size=4, record_markers=False)
    assert h2.function == 110
    assert cvr.Grid.plot3d(px).scalar_name == "none"


def test_bad_files(tmp_path):
    g, px, pq = small_plot3d(tmp_path)
    e = status_of(cvr.Grid.plot3d, tmp_path / "missing.xyz")
    assert e.status == "CVR_ERR_IO" and "missing.xyz" in e.message
    data = px.read_bytes()
    (tmp_path / "t.xyz").write_bytes(data[: len(data) - 7])
    e = status_of(cvr.Grid.plot3d, tmp_path / "t.xyz")
    assert e.status in ("CVR_ERR_TRUNCATED", "CVR_ERR_FORMAT") and "t.xyz" in e.message
    (tmp_path / "z.xyz").write_bytes(struct.pack("<3i", 0, 3, 3))
    assert status_of(cvr.Grid.plot3d, tmp_path / "z.xyz").status in ("CVR_ERR_DIMS", "CVR_ERR_FORMAT")
    # a Q file of other dimensions
    other = cvr.Grid.synthetic("box:4x3x4")
    write_plot3d(tmp_path / "o.xyz", tmp_path / "o.q", other.dims, other.xyz("kji"), np.ones((5, 4, 3, 4)))
    assert status_of(cvr.Grid.plot3d, px, tmp_path / "o.q").status == "CVR_ERR_MISMATCH"
    assert status_of(cvr.Grid.plot3d, px, pq, function=999).status == "CVR_ERR_ARG"
    assert status_of(cvr.Grid.plot3d, px, pq, block=3).status == "CVR_ERR_ARG"
    # non-finite coordinates in a file
    bad = g.xyz("kji").copy()
    bad[1, 1, 1, 0] = np.nan
    write_plot3d(tmp_path / "n.xyz", None, g.dims, bad)
    assert status_of(cvr.Grid.plot3d, tmp_path / "n.xyz").status == "CVR_ERR_NONFINITE"
    # transfer functions
    (tmp_path / "bad.tf").write_text("space normalized\n0 0 0 1 0\n0.5 2 0 0 1\n")
    e = status_of(cvr.TransferFunction.load, tmp_path / "bad.tf")
    assert e.status == "CVR_ERR_PARSE" and "bad.tf:3" in e.message
    assert status_of(cvr.TransferFunction.load, tmp_path / "none.tf").status == "CVR_ERR_IO"
    assert status_of(cvr.TransferFunction.parse, "1 2 3\n", name="t").status == "CVR_ERR_PARSE"
    assert status_of(cvr.TransferFunction, [[0, 0, 0, 0, -1]]).status == "CVR_ERR_ARG"
    assert status_of(cvr.TransferFunction, [[0, np.nan, 0, 0, 1]]).status == "CVR_ERR_ARG"
    # images
    (tmp_path / "x.png").write_bytes(b"not an image at all")
    assert status_of(cvr.read_image, tmp_path / "x.png").status == "CVR_ERR_FORMAT"
    u8, _ = raw(cvr.render(cvr.Grid.synthetic("box:3x3x3"), "tetra", camera=cvr.Camera(size=(9, 7))))
    cvr.write_image(tmp_path / "ok.png", u8)
    png = (tmp_path / "ok.png").read_bytes()
    (tmp_path / "cut.png").write_bytes(png[:40])
    assert status_of(cvr.read_image, tmp_path / "cut.png").status in ("CVR_ERR_TRUNCATED", "CVR_ERR_LIB")
    assert status_of(cvr.diff, tmp_path / "ok.png", tmp_path / "missing.png").status == "CVR_ERR_IO"
    assert status_of(cvr.write_image, tmp_path / "no" / "dir.png", u8).status == "CVR_ERR_IO"
    assert status_of(cvr.write_image, tmp_path / "x.bmp", u8).status == "CVR_ERR_ARG"


def test_bad_arguments():
    g = cvr.Grid.synthetic("box:3x3x3")
    cam = cvr.Camera(size=(8, 8))
    assert status_of(cvr.render, g, "phong", camera=cam).status == "CVR_ERR_ARG"
    assert status_of(cvr.render, g, "tetra", camera=cam, blend="magic").status == "CVR_ERR_ARG"
    assert status_of(cvr.render, g, "tetra", camera=cam, blend="exact", framebuffer="u8").status == \
        "CVR_ERR_UNSUPPORTED"
    assert status_of(cvr.render, g, "depthless", camera=cam, blend="multipass").status == "CVR_ERR_UNSUPPORTED"
    assert status_of(cvr.Grid.synthetic, "sphere").status == "CVR_ERR_ARG"
    assert status_of(cvr.Grid.synthetic, "box:1x4x4").status == "CVR_ERR_DIMS"
    e = status_of(cvr.Grid.synthetic, "box:50x50x50", limits={"max_points": 1000})
    assert e.status == "CVR_ERR_LIMIT" and "max_points" in e.message
    assert status_of(cvr.render, g, "tetra", camera=cvr.Camera(size=(64, 64)),
                     limits={"max_pixels": 100}).status == "CVR_ERR_LIMIT"
    assert status_of(cvr.raycast, g, camera=cvr.Camera(size=(64, 64)),
                     limits={"max_pixels": 100}).status == "CVR_ERR_LIMIT"
    # checked when the camera is made, by the library's cvr_camera_fit (issue 29)
    assert status_of(cvr.Camera, size=(8, 8), perspective=175).status == "CVR_ERR_ARG"
    assert status_of(cvr.raycast, g, camera=cam, min_transmittance=1.5).status == "CVR_ERR_ARG"
    # a constant scalar under a normalized TF (SC2) and a grid without a scalar (SC1)
    xyz = g.xyz()
    flat = cvr.Grid.from_arrays(xyz, np.zeros(xyz.shape[:3]), order="ijk")
    status_of(cvr.render, flat, "incoherent", camera=cam)
    status_of(cvr.raycast, flat, camera=cam)
    assert status_of(cvr.raster, "size 4 4\ntri 1 2\n").status == "CVR_ERR_PARSE"
    e = status_of(cvr.raster, "size 99999 4\n", name="scene.txt")
    assert "scene.txt" in e.message
    assert status_of(cvr.raster, "size 64 64\n", limits={"max_pixels": 16}).status == "CVR_ERR_LIMIT"
    assert status_of(cvr.diff, np.zeros((4, 4, 4), np.uint8), np.zeros((4, 5, 4), np.uint8)).status == \
        "CVR_ERR_MISMATCH"
    nan = np.zeros((4, 4, 4), np.float32)
    nan[0, 0, 0] = np.nan
    assert status_of(cvr.diff, nan, nan).status == "CVR_ERR_NONFINITE"
    # from arrays
    bad = xyz.copy()
    bad[0, 0, 0, 1] = np.inf
    assert status_of(cvr.Grid.from_arrays, bad, g.scalar(), order="ijk").status == "CVR_ERR_NONFINITE"
    s = g.scalar()
    s[1, 1, 1] = np.nan
    assert status_of(cvr.Grid.from_arrays, xyz, s, order="ijk").status == "CVR_ERR_NONFINITE"
    assert status_of(cvr.Grid.from_arrays, np.zeros((1, 3, 3, 3)), np.zeros((1, 3, 3)), order="ijk").status == \
        "CVR_ERR_DIMS"


def test_python_side_checks():
    g = cvr.Grid.synthetic("box:3x3x3")
    xyz, s = g.xyz(), g.scalar()
    with pytest.raises(TypeError):
        cvr.Grid.from_arrays(xyz, s)  # order is required
    with pytest.raises(ValueError):
        cvr.Grid.from_arrays(xyz, s, order="xyz")
    with pytest.raises(ValueError):
        cvr.Grid.from_arrays(xyz[..., :2], s, order="ijk")
    with pytest.raises(ValueError):
        cvr.Grid.from_arrays(xyz, s[:2], order="ijk")
    with pytest.raises(TypeError):
        cvr.Grid.from_arrays(xyz.astype(object), s, order="ijk")
    with pytest.raises(ValueError):
        cvr.Grid.from_arrays(xyz, s, np.full(s.shape, 2 ** 40), order="ijk")
    with pytest.raises(ValueError):
        cvr.Grid.from_arrays(np.zeros((2 ** 31, 0, 1, 3)), np.zeros((2 ** 31, 0, 1)), order="ijk")
    with pytest.raises(ValueError):
        cvr.Camera(size=(0, 10))
    with pytest.raises(ValueError):
        cvr.Camera(size=(2 ** 32 + 8, 8))  # would wrap to 8 in a C int
    with pytest.raises(ValueError):
        cvr.Camera(size=10)
    with pytest.raises(ValueError):
        raw(cvr.render(g, "tetra", threads=2 ** 32))
    with pytest.raises(ValueError):
        raw(cvr.render(g, "tetra", threads=-1))
    with pytest.raises(ValueError):
        raw(cvr.render(g, "tetra", framebuffer="u16"))
    with pytest.raises(ValueError):
        raw(cvr.render(g, "tetra", background=(0, 0, 0)))
    with pytest.raises(ValueError):
        raw(cvr.render(g, "tetra", background=(0, 0, 0, 2)))
    with pytest.raises(ValueError):
        raw(cvr.render(g, "tetra", opacity=-1))
    with pytest.raises(ValueError):
        raw(cvr.render(g, "tetra", intensity=float("nan")))
    with pytest.raises(ValueError):
        raw(cvr.render(g, "tetra", variant="opacity"))  # depthless only, as cvr render says
    with pytest.raises(ValueError):
        raw(cvr.render(g, "tetra", select=np.ones(3)))
    with pytest.raises(ValueError):
        raw(cvr.render(g, "tet\0ra"))
    with pytest.raises(ValueError):
        cvr.Grid.synthetic("box\0:3x3x3")
    with pytest.raises(ValueError):
        cvr.Grid.plot3d("a\0b")
    with pytest.raises(TypeError):
        raw(cvr.render("not a grid"))
    with pytest.raises(TypeError):
        cvr.diff(np.zeros((2, 2, 4), np.int64), np.zeros((2, 2, 4), np.int64))
    with pytest.raises(ValueError):
        cvr.diff(np.zeros((2, 2)), np.zeros((2, 2)))
    with pytest.raises(ValueError):
        cvr.diff(np.zeros((2, 2, 4)), np.zeros((2, 2, 4)), channels="rg")
    with pytest.raises(ValueError):
        cvr.Grid.synthetic("box:3x3x3", limits={"max_bananas": 3})
    with pytest.raises(TypeError):
        cvr.Grid(object())
    h = cvr.Grid.synthetic("box:3x3x3")
    h.close()
    h.close()  # twice is fine
    with pytest.raises(ValueError):
        raw(cvr.render(h, "tetra"))
    with pytest.raises(ValueError):
        h.dims
    assert "closed" in repr(h)


def test_select_cells():
    g = cvr.Grid.synthetic("box:3x3x3")
    cam = cvr.Camera(size=(16, 16))
    sel = np.zeros(g.num_cells, dtype=bool)
    _, st = raw(cvr.render(g, "tetra", camera=cam, select=sel))
    assert st["cells_drawn"] == 0 and st["fragments"] == 0
    sel[:3] = True
    _, st = raw(cvr.render(g, "tetra", camera=cam, select=sel))
    assert st["cells_drawn"] == 3


def _fuzz_files(kind, pattern=None):
    out = []
    for sub in ("corpus", "crashers"):
        d = os.path.join(REPO, "tests", "fuzz", sub, kind)
        if os.path.isdir(d):
            out += [os.path.join(d, f) for f in sorted(os.listdir(d)) if pattern is None or f.endswith(pattern)]
    return out


def _mutations(data, n=24):
    """Deterministic damage: cuts at n offsets, and bytes flipped at n offsets."""
    if not data:
        return
    for i in range(n):
        yield data[: len(data) * i // n]
    for i in range(n):
        at = (len(data) - 1) * i // max(n - 1, 1)
        b = bytearray(data)
        b[at] ^= 0xFF if i % 2 else 0x01
        yield bytes(b)


def _ok_or_cvr_error(fn, *a, **k):
    try:
        return fn(*a, **k)
    except cvr.CvrError as e:
        assert e.status.startswith("CVR_ERR_") and e.message
        return None


def test_fuzz_corpora_images(tmp_path):
    files = _fuzz_files("image")
    assert files
    for f in files:
        data = open(f, "rb").read()
        for k, d in enumerate([data] + list(_mutations(data, 12))):
            p = tmp_path / ("m%d" % k)
            p.write_bytes(d)
            img = _ok_or_cvr_error(cvr.read_image, p, limits={"max_pixels": 1 << 20})
            if img is not None:
                assert img.ndim == 3 and img.shape[2] == 4 and img.flags.owndata


def test_fuzz_corpora_text():
    tfs = _fuzz_files("tf", ".txt") + [os.path.join(REPO, "data", "tf", f) for f in ("default.txt", "shock.txt")]
    scenes = _fuzz_files("scene", ".txt") + [os.path.join(REPO, "data", "scenes", "pipeline.txt")]
    assert tfs and scenes
    for f in tfs:
        text = open(f, "rb").read().decode("latin-1").replace("\0", " ")
        for d in [text] + [m.decode("latin-1").replace("\0", " ") for m in _mutations(text.encode("latin-1"), 16)]:
            tf = _ok_or_cvr_error(cvr.TransferFunction.parse, d, name="tf")
            if tf is not None:
                p = tf.points
                assert np.isfinite(p).all() and (p[:, 1:4] >= 0).all() and (p[:, 1:4] <= 1).all()
    for f in scenes:
        text = open(f, "rb").read().decode("latin-1").replace("\0", " ")
        for d in [text] + [m.decode("latin-1").replace("\0", " ") for m in _mutations(text.encode("latin-1"), 16)]:
            r = _ok_or_cvr_error(cvr.raster, d, framebuffer="both", threads=1,
                                 limits={"max_pixels": 1 << 16, "max_primitives": 1000})
            if r is not None:
                (a, b), _ = raw(r)
                assert a.shape == b.shape


def test_plot3d_damaged(tmp_path):
    _, px, pq = small_plot3d(tmp_path)
    xyz, q = px.read_bytes(), pq.read_bytes()
    for k, d in enumerate(_mutations(xyz, 32)):
        p = tmp_path / ("x%d" % k)
        p.write_bytes(d)
        g = _ok_or_cvr_error(cvr.Grid.plot3d, p, pq)
        if g is not None:
            assert np.isfinite(g.xyz()).all() and np.isfinite(g.scalar()).all()
    for k, d in enumerate(_mutations(q, 32)):
        p = tmp_path / ("q%d" % k)
        p.write_bytes(d)
        g = _ok_or_cvr_error(cvr.Grid.plot3d, px, p, function=170)
        if g is not None:
            assert np.isfinite(g.scalar()).all()


def test_bluntfin_damaged(tmp_path):
    xyz = open(nasa_path("bluntfinxyz.bin"), "rb").read()
    q = nasa_path("bluntfinq.bin")
    for k, d in enumerate(_mutations(xyz, 20)):
        p = tmp_path / ("fin%d" % k)
        p.write_bytes(d)
        g = _ok_or_cvr_error(cvr.Grid.plot3d, p, q)
        if g is not None:
            assert g.dims == (40, 32, 32) and np.isfinite(g.xyz()).all()
