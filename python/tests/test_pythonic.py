"""Issue 29: Python as a Python user expects. The loader's ImportError (L1), errors that are the
built-in exceptions and pickle (E1, E2), results that show as the CLI's PNG (R1-R4), checks when
built (Camera, TransferFunction, Grid), colour maps and presets, Grid.load, PyVista, typing.
Tests of PyPI-only peers (pyvista, matplotlib, PIL, mypy) skip when those are absent; the venv of
tools/python_wheel_check.sh has them all."""
import concurrent.futures
import multiprocessing
import os
import pickle
import shutil
import subprocess
import sys
import zlib

import numpy as np
import pytest

import cvr
from conftest import PYDIR, REPO, nasa_path

GRID = "warped:6x5x4"


def _clean_env():
    env = {k: v for k, v in os.environ.items() if k not in ("CVR_LIBRARY", "PYTHONPATH")}
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


# ---- L1: the loader ----

def test_import_error_lists_every_place_tried(tmp_path):
    pkg = tmp_path / "cvr"
    shutil.copytree(os.path.dirname(cvr.__file__), pkg, ignore=shutil.ignore_patterns("libcvr.so*", "__pycache__"))
    env = _clean_env()
    env["PKG_CONFIG_PATH"] = str(tmp_path)  # no cvr.pc here
    env["PKG_CONFIG_LIBDIR"] = str(tmp_path)
    env["LD_LIBRARY_PATH"] = str(tmp_path)
    p = subprocess.run([sys.executable, "-c", "import cvr"], cwd=str(tmp_path), env=env, capture_output=True,
                       text=True, timeout=60)
    if p.returncode == 0:
        pytest.skip("a libcvr.so.0 is installed system-wide here; the dynamic loader found it")
    err = p.stderr
    assert "ImportError: cvr: cannot load libcvr.so; tried, in order:" in err, err
    assert str(pkg / "libcvr.so") + " (inside the package): not there" in err, err
    assert "pkg-config --variable=libdir cvr:" in err and "libcvr.so.0 (the dynamic loader):" in err, err
    assert "pip install ./python" in err


def test_explicit_cvr_library_that_fails_is_named(tmp_path):
    env = _clean_env()
    env["CVR_LIBRARY"] = str(tmp_path / "nowhere.so")
    env["PYTHONPATH"] = PYDIR
    p = subprocess.run([sys.executable, "-c", "import cvr"], cwd=str(tmp_path), env=env, capture_output=True,
                       text=True, timeout=60)
    assert p.returncode != 0 and "nowhere.so ($CVR_LIBRARY):" in p.stderr, p.stderr


def test_version():
    assert cvr.__version__ == cvr.library_version() and cvr.__version__.count(".") == 2


# ---- E1, E2: errors ----

def test_errors_are_the_builtin_exceptions(tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        cvr.Grid.plot3d(tmp_path / "missing.xyz")
    assert isinstance(e.value, cvr.CvrError) and e.value.status == "CVR_ERR_IO"
    assert e.value.filename == str(tmp_path / "missing.xyz") and e.value.errno == 2
    with pytest.raises(FileNotFoundError):
        cvr.TransferFunction.load(tmp_path / "missing.txt")
    with pytest.raises(FileNotFoundError):
        cvr.read_image(tmp_path / "missing.png")
    with pytest.raises(FileNotFoundError):
        cvr.Grid.load(tmp_path / "missing.vts")
    with pytest.raises(OSError) as e:  # a folder that is not there: a write that fails
        cvr.write_image(tmp_path / "no" / "such" / "x.png", np.zeros((2, 2, 4), np.uint8))
    assert isinstance(e.value, cvr.CvrOSError) and not isinstance(e.value, FileNotFoundError)
    bad = tmp_path / "bad.xyz"
    bad.write_bytes(b"\x01\x02\x03")
    with pytest.raises(ValueError) as e:
        cvr.Grid.plot3d(bad)
    assert isinstance(e.value, cvr.CvrError) and e.value.status in ("CVR_ERR_TRUNCATED", "CVR_ERR_FORMAT")
    with pytest.raises(ValueError) as e:
        cvr.render(cvr.Grid.synthetic(GRID), "no-such-method")
    assert isinstance(e.value, cvr.CvrValueError) and e.value.status == "CVR_ERR_ARG"
    with pytest.raises(TypeError) as e:
        cvr.render("not a grid")
    assert isinstance(e.value, cvr.CvrError)


def test_public_names():
    for c in (cvr.CvrError, cvr.CvrValueError, cvr.CvrTypeError, cvr.CvrOSError, cvr.CvrFileNotFoundError,
              cvr.CvrMemoryError, cvr.RenderResult):
        assert c.__module__ == "cvr" and getattr(cvr, c.__name__) is c


def test_errors_pickle(tmp_path):
    errors = []
    for f in (lambda: cvr.Grid.plot3d(tmp_path / "missing.xyz"), lambda: cvr.Grid.synthetic("box:1x4x4"),
              lambda: cvr.Camera(zoom=0), lambda: cvr.Camera(azimuth="x")):
        with pytest.raises(cvr.CvrError) as e:
            f()
        errors.append(e.value)
    for e in errors:
        back = pickle.loads(pickle.dumps(e))
        assert type(back) is type(e) and str(back) == str(e)
        assert (back.status, back.code, back.message, back.filename) == (e.status, e.code, e.message, e.filename)


def _render_missing(path):
    return cvr.Grid.plot3d(path).num_cells


def test_error_in_a_process_pool_is_raised_in_the_parent(tmp_path):
    ctx = multiprocessing.get_context("spawn")  # the workers import cvr afresh
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=ctx) as pool:
        fut = pool.submit(cvr.Grid.synthetic, "box:1x4x4")
        with pytest.raises(cvr.CvrValueError) as e:
            fut.result(timeout=120)
        assert e.value.status == "CVR_ERR_DIMS"
        fut = pool.submit(cvr.Grid.plot3d, str(tmp_path / "missing.xyz"))
        with pytest.raises(FileNotFoundError) as e:
            fut.result(timeout=120)
        assert isinstance(e.value, cvr.CvrFileNotFoundError)
        assert pool.submit(cvr.library_version).result(timeout=120) == cvr.__version__  # the pool still works


def test_traceback_names_the_public_class():
    p = subprocess.run([sys.executable, "-c", "import cvr; cvr.Camera(zoom=0)"], env=dict(os.environ, PYTHONPATH=(
        "" if os.environ.get("CVR_TEST_INSTALLED") == "1" else PYDIR)), capture_output=True, text=True, timeout=60)
    assert "\ncvr.CvrValueError: CVR_ERR_ARG: cvr.Camera: camera: zoom must be" in p.stderr, p.stderr


# ---- R1-R4: results ----

def test_result_shows_as_the_cli_png(tmp_path):
    g = cvr.Grid.synthetic(GRID)
    cam = cvr.Camera(size=(20, 14))
    for fb in ("u8", "f32", "both"):
        r = cvr.render(g, "incoherent", camera=cam, framebuffer=fb)
        assert r.rgb.shape == (14, 20, 3) and r.rgb.dtype == np.uint8 and r.rgba.shape == (14, 20, 4)
        assert np.asarray(r).shape == (14, 20, 3) and np.array_equal(np.asarray(r), r.rgb)
        r.save(tmp_path / "a.png")  # the CLI's O1: the PNG from the 8-bit buffer, RGB
        back = cvr.read_image(tmp_path / "a.png")
        assert np.array_equal(back[..., :3], r.rgb) and (back[..., 3] == 255).all()
        png = r._repr_png_()
        (tmp_path / "n.png").write_bytes(png)
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and np.array_equal(cvr.read_image(tmp_path / "n.png")[..., :3], r.rgb)
    assert r.u8 is not None and r.f32 is not None and r.rgba is r.u8
    f = cvr.render(g, "incoherent", camera=cam, framebuffer="f32")
    want = np.floor(np.clip(f.f32[..., :3].astype(np.float64), 0, 1) * 255 + 0.5).astype(np.uint8)  # I1
    assert np.array_equal(f.rgb, want)
    o = cvr.raycast(g, camera=cam)
    assert o.rgba.dtype == np.float64 and o.rgb.shape == (14, 20, 3) and o.stats["rays"] == 280
    # diff takes results (their raw framebuffers)
    assert cvr.diff(f, o)["rmse"] == cvr.diff(f.rgba, o.rgba)["rmse"]


def test_result_in_pil_and_matplotlib(tmp_path):
    PIL = pytest.importorskip("PIL.Image")
    r = cvr.render(cvr.Grid.synthetic(GRID), camera=cvr.Camera(size=(16, 12)))
    im = PIL.fromarray(r)  # type: ignore[arg-type]
    assert im.mode == "RGB" and im.size == (16, 12)
    im.save(tmp_path / "pil.png")
    assert np.array_equal(cvr.read_image(tmp_path / "pil.png")[..., :3], r.rgb)
    plt = pytest.importorskip("matplotlib.pyplot")
    fig, ax = plt.subplots()
    art = ax.imshow(r)
    assert np.array_equal(np.asarray(art.get_array()), r.rgb)
    plt.close(fig)


# ---- checked when built ----

def test_camera_checked_at_construction_and_assignment():
    for kw in (dict(perspective=200), dict(zoom=0), dict(eye=(3, 0, 0), look_at=(0, 0, 0)),
               dict(size=(0, 10)), dict(azimuth=float("nan"))):
        with pytest.raises(cvr.CvrValueError):
            cvr.Camera(**kw)
    cam = cvr.Camera()
    with pytest.raises(cvr.CvrTypeError):
        cam.azimuth = "x"
    with pytest.raises(cvr.CvrValueError):
        cam.zoom = -1
    with pytest.raises(AttributeError):
        cam.azimut = 3
    assert cam.azimuth == 30.0 and cam.zoom == 1.0  # refused values leave it as it was
    cam.zoom = 2
    assert cam.zoom == 2.0
    placed = cvr.Camera(size=(8, 8), perspective=40, eye=(3, 0, 0), look_at=(0, 0, 0))
    with pytest.raises(cvr.CvrValueError):
        placed.perspective = None  # a placed eye needs a perspective
    assert pickle.loads(pickle.dumps(placed)) == placed


def test_transfer_function_checked():
    with pytest.raises(cvr.CvrValueError):
        cvr.TransferFunction([[1.5, 1, 0, 0, 1]])  # normalized s outside [0, 1]
    cvr.TransferFunction([[1.5, 1, 0, 0, 1]], normalized=False)
    for bad in ([[0, 2, 0, 0, 1]], [[0, 1, 0, 0, -1]], [[0, np.nan, 0, 0, 1]]):
        with pytest.raises(cvr.CvrValueError):
            cvr.TransferFunction(bad)


def test_grid_checked():
    g = cvr.Grid.synthetic("box:3x3x3")
    with pytest.raises(cvr.CvrValueError) as e:
        cvr.Grid.from_arrays(g.xyz() * 1e300, g.scalar(), order="ijk")
    assert e.value.status == "CVR_ERR_UNSUPPORTED"
    b = cvr.Grid.from_arrays(g.xyz(), g.scalar() > 0.5, g.scalar() < 2, order="ijk")  # bool scalar and iblank
    assert b.scalar_range == (0.0, 1.0)
    x, y, z = (g.xyz()[..., c] for c in range(3))
    s = cvr.Grid.from_arrays((x, y, z), g.scalar(), order="ijk")
    assert np.array_equal(s.xyz(), g.xyz())


# ---- colour maps and presets ----

def test_presets_and_text():
    path = os.path.join(REPO, "data", "tf", "cool-warm.json")
    with pytest.raises(cvr.CvrValueError):
        cvr.TransferFunction.load(path)  # two presets: pick one
    a = cvr.TransferFunction.load(path, preset="Cool to Warm")
    b = cvr.TransferFunction.load(path, preset="Black-Body Radiation")
    assert a.normalized and not np.array_equal(a.points, b.points)
    with pytest.raises(cvr.CvrValueError):
        cvr.TransferFunction.load(path, preset="No Such Preset")
    text = open(path, encoding="utf-8").read()
    assert np.array_equal(cvr.TransferFunction.parse(text, preset="Cool to Warm").points, a.points)
    t = cvr.TransferFunction.parse(open(os.path.join(REPO, "data", "tf", "default.txt")).read())
    assert t.points.shape[1] == 5


def test_from_colormap_arrays_and_names():
    t = cvr.TransferFunction.from_colormap([[0, 0, 1], [1, 0, 0]], opacity=0.5)
    assert np.array_equal(t.points, [[0, 0, 0, 1, 0.5], [1, 1, 0, 0, 0.5]])
    t = cvr.TransferFunction.from_colormap([[0, 0, 1], [0, 1, 0], [1, 0, 0]], opacity=[0, 2])
    assert np.allclose(t.points[:, 4], [0, 1, 2])
    t = cvr.TransferFunction.from_colormap([[0, 0, 1], [1, 0, 0]], opacity=lambda s: s * 3)
    assert np.allclose(t.points[:, 4], [0, 3])
    g = cvr.Grid.synthetic(GRID)
    with pytest.raises(cvr.CvrTypeError):
        cvr.render(g, tf=b"viridis")
    try:
        import matplotlib
    except ImportError:
        with pytest.raises(cvr.CvrValueError, match="needs matplotlib"):
            cvr.render(g, tf="viridis")
        return
    v = cvr.TransferFunction.from_colormap("viridis")
    assert v.points.shape == (256, 5)
    assert np.allclose(v.points[-1, 1:4], matplotlib.colormaps["viridis"].colors[-1])
    r = cvr.render(g, tf="viridis", camera=cvr.Camera(size=(8, 8)))
    assert np.array_equal(r.rgba, cvr.render(g, tf=v, camera=cvr.Camera(size=(8, 8))).rgba)
    with pytest.raises(cvr.CvrValueError, match="no matplotlib colour map"):
        cvr.render(g, tf="data/tf/default.txt")


# ---- Grid.load, PyVista ----

def _legacy_vtk(path, g, iblank=None):
    ni, nj, nk = g.dims
    pts = g.xyz("kji").reshape(-1, 3)
    lines = ["# vtk DataFile Version 3.0", "cvr test", "ASCII", "DATASET STRUCTURED_GRID",
             "DIMENSIONS %d %d %d" % (ni, nj, nk), "POINTS %d double" % len(pts)]
    lines += ["%r %r %r" % tuple(float(c) for c in p) for p in pts]
    lines += ["POINT_DATA %d" % len(pts), "SCALARS rho double 1", "LOOKUP_TABLE default"]
    lines += ["%r" % float(v) for v in g.scalar("kji").reshape(-1)]
    if iblank is not None:
        lines += ["SCALARS IBLANK int 1", "LOOKUP_TABLE default"] + ["%d" % int(v) for v in iblank.reshape(-1)]
    path.write_text("\n".join(lines) + "\n")


def test_grid_load_by_content(tmp_path):
    g = cvr.Grid.synthetic(GRID)
    ib = np.ones(g.dims, np.int32)
    ib[2, 2, 1] = 0
    f = tmp_path / "grid.dat"  # no extension to go by
    _legacy_vtk(f, g, ib.transpose(2, 1, 0))
    h = cvr.Grid.load(f)
    assert h.dims == g.dims and np.array_equal(h.xyz(), g.xyz()) and h.scalar_name == "rho"
    assert np.array_equal(h.iblank(), ib)
    with pytest.raises(cvr.CvrValueError):
        cvr.Grid.load(f, "nope")
    xyz = nasa_path("bluntfinxyz.bin")
    q = nasa_path("bluntfinq.bin")
    a = cvr.Grid.load(xyz, "pressure", q_path=q)
    assert a.function == 110 and a.dims == cvr.Grid.plot3d(xyz, q, 110).dims


def test_pyvista_round_trip(tmp_path):
    pv = pytest.importorskip("pyvista")
    g = cvr.Grid.synthetic(GRID)
    ib = np.ones(g.dims, np.int32)
    ib[1, 2, 1] = 0
    h = cvr.Grid.from_arrays(g.xyz(), g.scalar(), ib, order="ijk", name="rho")
    sg = h.to_pyvista()
    assert isinstance(sg, pv.StructuredGrid) and tuple(sg.dimensions) == h.dims
    assert sg.n_points == h.num_points and "rho" in sg.point_data
    back = cvr.Grid.from_pyvista(sg)
    assert np.array_equal(back.xyz(), h.xyz()) and np.array_equal(back.scalar(), h.scalar())
    assert np.array_equal(back.iblank(), ib)
    cam = cvr.Camera(size=(16, 16))
    assert np.array_equal(cvr.render(back, camera=cam).rgba, cvr.render(h, camera=cam).rgba)
    del sg.point_data["IBLANK"]  # vtkGhostType alone gives the same blanking
    assert np.array_equal(cvr.Grid.from_pyvista(sg).iblank(), ib)
    sg.save(str(tmp_path / "g.vts"))  # VTK's own writer, read back by cvr_vtk_load
    v = cvr.Grid.load(tmp_path / "g.vts")
    assert np.array_equal(v.xyz(), h.xyz()) and np.array_equal(v.iblank(), ib)
    plain = pv.StructuredGrid(*(g.xyz()[..., c] for c in range(3)))
    plain.point_data["t"] = np.arange(plain.n_points, dtype=float)
    assert np.array_equal(cvr.Grid.from_pyvista(plain).xyz(), g.xyz())


# ---- typing ----

def test_typed_package():
    assert os.path.isfile(os.path.join(os.path.dirname(cvr.__file__), "py.typed"))
    for name in ("render", "raycast", "diff", "raster", "read_image", "write_image", "study"):
        ann = getattr(cvr, name).__annotations__
        assert "return" in ann, name
    assert "RenderResult" in str(cvr.render.__annotations__["return"])
    doc = cvr.render.__doc__
    for kw in ("framebuffer", "blend", "threads", "unit_distance", "select", "limits", "Returns"):
        assert kw in doc, kw


def test_mypy_strict_on_the_examples():
    api = pytest.importorskip("mypy.api")
    if os.environ.get("CVR_TEST_INSTALLED") != "1":
        pytest.skip("mypy runs on the installed package (tools/python_wheel_check.sh)")
    ex = os.path.join(PYDIR, "examples")
    out, err, rc = api.run(["--strict", "--no-incremental", "--cache-dir", os.devnull,
                            os.path.join(ex, "bluntfin.py"), os.path.join(ex, "test_golden.py"),
                            os.path.join(PYDIR, "tests", "typing_user.py")])  # the whole public API
    assert rc == 0, out + err
