"""The API through Python: the closed-form box (oracle and projection methods), grids from
arrays in both orders, transfer functions, cameras, renders' shapes and stats, diff, raster."""
import math

import numpy as np
import pytest

import cvr
from conftest import raw


def unit_box_arrays(n=2, order="ijk"):
    t = np.linspace(0.0, 1.0, n)
    x, y, z = np.meshgrid(t, t, t, indexing="ij")  # x[i, j, k]
    xyz = np.stack([x, y, z], axis=-1)
    scalar = x.copy()
    if order == "kji":
        return np.ascontiguousarray(xyz.transpose(2, 1, 0, 3)), np.ascontiguousarray(scalar.transpose(2, 1, 0))
    return xyz, scalar


FACE_ON = dict(azimuth=0.0, elevation=0.0)  # V1: the viewer on +x, rays along -x through the cube


def test_library_loaded():
    assert cvr.library_version().count(".") == 2
    assert cvr.library_path()


def test_from_arrays_orders_agree_with_synthetic():
    a = cvr.Grid.from_arrays(*unit_box_arrays(3, "ijk"), order="ijk")
    b = cvr.Grid.from_arrays(*unit_box_arrays(3, "kji"), order="kji")
    s = cvr.Grid.synthetic("box:3x3x3")
    for g in (a, b):
        assert g.dims == (3, 3, 3) and g.num_points == 27 and g.num_cells == 8
        assert np.array_equal(g.xyz("kji"), s.xyz("kji"))
        assert np.array_equal(g.scalar("ijk"), s.scalar("ijk"))
        assert g.bounds == ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
        assert g.scalar_range == (0.0, 1.0)
    # the two orders are the same points: ijk[i, j, k] == kji[k, j, i]
    assert np.array_equal(s.xyz("ijk").transpose(2, 1, 0, 3), s.xyz("kji"))
    cam = cvr.Camera(size=(24, 20))
    img_a, _ = raw(cvr.render(a, "incoherent", camera=cam))
    img_s, _ = raw(cvr.render(s, "incoherent", camera=cam))
    assert np.array_equal(img_a, img_s)


def test_from_arrays_non_cube_shape_and_order():
    # a 4 x 3 x 2 grid: (ni, nj, nk) in "ijk"; (nk, nj, ni) in "kji"
    i, j, k = np.meshgrid(np.arange(4.0), np.arange(3.0), np.arange(2.0), indexing="ij")
    xyz = np.stack([i, j * 2.0, k * 3.0], axis=-1)
    g = cvr.Grid.from_arrays(xyz, i + 10 * j + 100 * k, order="ijk", name="ijk-code")
    assert g.dims == (4, 3, 2) and g.scalar_name == "ijk-code"
    assert g.bounds == ((0.0, 0.0, 0.0), (3.0, 4.0, 3.0))
    sk = g.scalar("kji")
    assert sk.shape == (2, 3, 4) and sk[1, 2, 3] == 3 + 20 + 100
    flat = g.scalar("kji").ravel()  # point index i + ni*(j + nj*k)
    assert flat[1 + 4 * (2 + 3 * 1)] == 1 + 20 + 100
    g2 = cvr.Grid.from_arrays(xyz.transpose(2, 1, 0, 3), (i + 10 * j + 100 * k).transpose(2, 1, 0), order="kji")
    assert np.array_equal(g2.xyz("ijk"), xyz)


def test_iblank_holes():
    xyz, s = unit_box_arrays(4)
    ib = np.ones(s.shape, dtype=np.int32)
    g = cvr.Grid.from_arrays(xyz, s, ib, order="ijk")
    assert np.array_equal(g.iblank(), ib)
    ib[1, 1, 1] = 0  # 8 cells touch this point
    h = cvr.Grid.from_arrays(xyz, s, ib, order="ijk")
    _, st_full = raw(cvr.render(g, "faces-depth", camera=cvr.Camera(size=(16, 16))))
    _, st_hole = raw(cvr.render(h, "faces-depth", camera=cvr.Camera(size=(16, 16))))
    assert st_full["cells_ordered"] == 27 and st_hole["cells_ordered"] == 19
    assert cvr.Grid.synthetic("box:3x3x3").iblank() is None


def closed_form_ramp(c0, c1, tau):
    """Front to back along the ray the scalar x goes 1 -> 0 over length 1; colour linear in s,
    extinction tau constant: I = c1 (1 - e^-tau) - (c1 - c0) (1 - (1 + tau) e^-tau) / tau."""
    e = math.exp(-tau)
    return c1 * (1.0 - e) - (c1 - c0) * (1.0 - (1.0 + tau) * e) / tau


def test_oracle_closed_form_box():
    xyz, s = unit_box_arrays(2)
    g = cvr.Grid.from_arrays(xyz, s, order="ijk")
    u, op = 0.7, 1.5
    tf = cvr.TransferFunction([[0.0, 0.2, 0.9, 0.5, op], [1.0, 0.8, 0.1, 0.5, op]], normalized=False)
    bg = (0.1, 0.2, 0.3, 1.0)
    img, st = raw(cvr.raycast(g, tf, cvr.Camera(size=(16, 16), **FACE_ON), unit_distance=u, background=bg,
                          min_transmittance=0.0))
    assert img.dtype == np.float64 and img.shape == (16, 16, 4)
    assert st["rays"] == 256 and st["lost"] == 0
    tau = op / u
    T = math.exp(-tau)
    bgf = [float(np.float32(v)) for v in bg]
    want = [closed_form_ramp(0.2, 0.8, tau) + T * bgf[0], closed_form_ramp(0.9, 0.1, tau) + T * bgf[1],
            0.5 * (1.0 - T) + T * bgf[2], 1.0]
    centre = img[5:11, 5:11]
    for c in range(4):
        assert np.max(np.abs(centre[..., c] - want[c])) < 1e-13, c
    # in double, not just float: the float image would be 1e-8 away
    assert np.max(np.abs(centre[..., 0] - want[0])) < np.abs(np.float32(want[0]) - want[0]) + 1e-13


@pytest.mark.parametrize("method", ["incoherent", "tetra", "faces-depth"])
def test_methods_closed_form_box_exact_blend(method):
    """Face-on, a constant TF: thickness 1 everywhere, so exact alpha (R21) gives the closed form
    c (1 - T) + T bg in the float buffer."""
    g = cvr.Grid.synthetic("box:2x2x2")
    tf = cvr.TransferFunction([[0.0, 0.8, 0.4, 0.2, 1.5], [1.0, 0.8, 0.4, 0.2, 1.5]], normalized=False)
    bg = (0.1, 0.2, 0.3, 1.0)
    img, st = raw(cvr.render(g, method, tf, cvr.Camera(size=(16, 16), **FACE_ON), blend="exact", unit_distance=0.7,
                         background=bg))
    assert img.dtype == np.float32 and st["framebuffer"] == "f32"
    T = math.exp(-1.5 / 0.7)
    want = np.array([0.8 * (1 - T) + T * 0.1, 0.4 * (1 - T) + T * 0.2, 0.2 * (1 - T) + T * 0.3])
    assert np.max(np.abs(img[5:11, 5:11, :3] - want)) < 2e-5


def test_render_shapes_framebuffers_and_stats():
    g = cvr.Grid.synthetic("warped:6x6x6")
    cam = cvr.Camera(azimuth=40, elevation=25, size=(40, 30))
    u8, st = raw(cvr.render(g, "incoherent", camera=cam))
    assert u8.dtype == np.uint8 and u8.shape == (30, 40, 4) and u8.flags.owndata
    for k in ("primitives", "fragments", "lost", "saturated", "dropped", "cells_drawn", "sort_s", "structures_s",
              "render_s", "polygons", "degenerate_cells"):
        assert k in st
    assert st["cells_drawn"] == 125 and st["fragments"] > 0
    f32, _ = raw(cvr.render(g, "incoherent", camera=cam, framebuffer="f32"))
    assert f32.dtype == np.float32 and f32.shape == (30, 40, 4)
    (b8, b32), st2 = raw(cvr.render(g, "incoherent", camera=cam, framebuffer="both"))
    assert np.array_equal(b8, u8) and np.array_equal(b32, f32)
    assert st2["primitives"] == st["primitives"]
    # row 0 is the top: a grid seen from above with elevation 90 and its bright (high x) side on
    # the right; the u8 and f32 buffers agree within 8-bit rounding
    assert np.max(np.abs(b8[..., :3] / 255.0 - b32[..., :3])) < 0.05
    for method in cvr.METHODS:
        img, s = raw(cvr.render(g, method, camera=cam, threads=1))
        assert img.shape == (30, 40, 4) and s["method"] == method


def test_row_zero_is_top():
    """Seen from the side (azimuth 0, elevation 0: image up is world +z), a cube whose TF makes
    only z < 0.5 visible lights the lower image rows, which come last in the array."""
    t = np.linspace(0.0, 1.0, 3)
    x, y, z = np.meshgrid(t, t, t, indexing="ij")
    cube = cvr.Grid.from_arrays(np.stack([x, y, z], -1), z, order="ijk")
    tf = cvr.TransferFunction([[0, 1, 1, 1, 5], [0.5, 1, 1, 1, 5], [0.5, 0, 0, 0, 0], [1, 0, 0, 0, 0]],
                              normalized=False)
    cam = cvr.Camera(size=(32, 32), **FACE_ON)
    img, _ = raw(cvr.raycast(cube, tf, cam, background=(0, 0, 0, 0)))
    alpha = img[..., 3]
    assert alpha[-8:].max() > 0.1 and alpha[:8].max() == 0.0
    u8, _ = raw(cvr.render(cube, "incoherent", tf, cam, background=(0, 0, 0, 0)))
    assert u8[-8:, :, :3].max() > 0 and u8[:8, :, :3].max() == 0


def test_transfer_functions(tmp_path):
    d = cvr.TransferFunction.default()
    assert d.normalized and d.points.shape == (3, 5)
    p = tmp_path / "tf.txt"
    p.write_text("space absolute\n0.5 1 0 0 2\n0.1 0 0 1 0\n")
    t = cvr.TransferFunction.load(p)
    assert not t.normalized
    assert np.array_equal(t.points, [[0.1, 0, 0, 1, 0], [0.5, 1, 0, 0, 2]])  # sorted (T1)
    t2 = cvr.TransferFunction.parse(p.read_text(), name="x")
    assert np.array_equal(t2.points, t.points)
    xyz, x = unit_box_arrays(3)
    g = cvr.Grid.from_arrays(xyz, 2 * x - 0.5, order="ijk")  # scalar -0.5 .. 1.5
    cam = cvr.Camera(size=(16, 16))
    a, _ = raw(cvr.render(g, "tetra", t, cam))
    b, _ = raw(cvr.render(g, "tetra", p, cam))  # a pathlib.Path works too (a str is a colour map name)
    c, _ = raw(cvr.render(g, "tetra", t.points, cam))  # and points, normalized by default: differs here
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_camera():
    c = cvr.Camera()
    assert c.size == (512, 512) and c.azimuth == 30.0 and c.elevation == 20.0 and c.perspective is None
    g = cvr.Grid.synthetic("warped:5x5x5")
    cam = cvr.Camera(azimuth=10, elevation=60, size=(20, 10), perspective=30)
    img, _ = raw(cvr.render(g, "splat", camera=cam))
    assert img.shape == (10, 20, 4)
    ortho, _ = raw(cvr.render(g, "splat", camera=cvr.Camera(azimuth=10, elevation=60, size=(20, 10))))
    assert not np.array_equal(img, ortho)


def test_diff():
    g = cvr.Grid.synthetic("ogrid:9x17x5")
    cam = cvr.Camera(size=(48, 48))
    f32, _ = raw(cvr.render(g, "incoherent", camera=cam, framebuffer="f32"))
    truth, _ = raw(cvr.raycast(g, camera=cam))
    m = cvr.diff(f32, truth)
    assert 0.0 < m["rmse"] < 0.05 and m["channels"] == "rgb" and m["width"] == 48
    assert set(m["per_channel"]) == {"r", "g", "b", "a"}
    same = cvr.diff(f32, f32, channels="rgba")
    assert same["rmse"] == 0.0 and same["ssim"] == 1.0 and same["psnr"] == math.inf
    # rgb overall = sqrt(mean of the three channel MSEs)
    pc = m["per_channel"]
    assert abs(m["rmse"] - math.sqrt(sum(pc[c]["rmse"] ** 2 for c in "rgb") / 3)) < 1e-12
    # u8 against its own float conversion is exact (M1), and (H, W, 3) takes alpha 1
    u8, _ = raw(cvr.render(g, "incoherent", camera=cam))
    assert cvr.diff(u8, (u8 / np.float32(255)).astype(np.float32))["max_abs"] == 0.0
    assert cvr.diff(u8[..., :3], u8)["rmse"] == 0.0
    t = cvr.diff(u8, u8 // 2, threshold=1 / 255)
    assert t["over_count"] > 0 and t["threshold"] == 1 / 255


def test_images_round_trip(tmp_path):
    g = cvr.Grid.synthetic("warped:5x5x5")
    cam = cvr.Camera(size=(20, 12))
    u8, _ = raw(cvr.render(g, "tetra", camera=cam))
    f32, _ = raw(cvr.render(g, "tetra", camera=cam, framebuffer="f32"))
    cvr.write_image(tmp_path / "a.png", u8, channels=4)
    cvr.write_image(tmp_path / "a.exr", f32)
    assert np.array_equal(cvr.read_image(tmp_path / "a.png"), u8)
    cvr.write_image(tmp_path / "rgb.png", u8)  # the default: RGB, as cvr render writes
    back = cvr.read_image(tmp_path / "rgb.png")
    assert np.array_equal(back[..., :3], u8[..., :3]) and (back[..., 3] == 255).all()
    back = cvr.read_image(tmp_path / "a.exr")
    assert back.dtype == np.float32 and np.array_equal(back, f32)
    cvr.write_image(tmp_path / "b.png", u8, channels=3)
    rgb = cvr.read_image(tmp_path / "b.png")
    assert np.array_equal(rgb[..., :3], u8[..., :3]) and (rgb[..., 3] == 255).all()


def test_raster_scene(repo):
    import os
    text = open(os.path.join(repo, "data", "scenes", "pipeline.txt")).read()
    img, st = raw(cvr.raster(text))
    assert img.shape == (23, 37, 4) and img.dtype == np.uint8
    assert st["primitives"] == 7 and st["fragments"] > 0
    (a, b), _ = raw(cvr.raster(text, framebuffer="both", threads=2))
    assert np.array_equal(a, img) and b.dtype == np.float32
    tri, st = raw(cvr.raster("size 4 4\ntri 0 0 1 0 0 1  4 0 1 0 0 1  0 4 1 0 0 1\n"))
    assert tri[-1, 0, 0] == 255 and tri[0, 3, 0] == 0  # bottom-left covered; row 0 is the top


def test_plot3d_nasa():
    from conftest import nasa_path, raw
    fin = cvr.Grid.plot3d(nasa_path("bluntfinxyz.bin"), nasa_path("bluntfinq.bin"))
    assert fin.dims == (40, 32, 32) and fin.num_cells == 37479 and fin.scalar_name == "density"
    lo, hi = fin.scalar_range
    assert abs(lo - 0.1926) < 1e-4 and abs(hi - 4.9775) < 1e-4
    post = cvr.Grid.plot3d(nasa_path("postxyz.bin"), nasa_path("postq.bin"), function=153)
    assert post.dims == (38, 76, 38) and post.function == 153
    assert int((post.iblank() == -1).sum()) == 4332


@pytest.mark.skipif(not cvr._lib.HAVE_PLACED, reason="a libcvr before 0.3 has no placed camera")
def test_placed_camera():
    g = cvr.Grid.synthetic("warped:5x5x5")
    cam = cvr.Camera(size=(24, 24), perspective=50, eye=(3.0, 0.5, 0.5), look_at=(0.5, 0.5, 0.5))
    img, _ = raw(cvr.render(g, "tetra", camera=cam))
    assert img.shape == (24, 24, 4) and img[..., :3].max() > 0
    t, _ = raw(cvr.raycast(g, camera=cam))
    assert np.isfinite(t).all() and t[..., 3].max() > 0
    with pytest.raises(cvr.CvrError) as e:  # V7: perspective only
        raw(cvr.render(g, "tetra", camera=cvr.Camera(size=(8, 8), eye=(3, 0, 0), look_at=(0, 0, 0))))
    assert e.value.status == "CVR_ERR_ARG"
    with pytest.raises(ValueError):
        cvr.Camera(eye=(1, 2, 3))
