"""Byte-equality with the CLI of the same build (rule A5 of cvr/_api.py): `cvr render` PNGs and
EXRs, `cvr render --method raycast`, `cvr raster`, for every method and the blends, synthetic
grids and the NASA blunt fin."""
import os
import subprocess

import numpy as np
import pytest

import cvr
from conftest import REPO, nasa_path, raw


def run(cli, *args):
    p = subprocess.run([cli] + [str(a) for a in args], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    return p.stdout


VIEW = dict(azimuth=40.0, elevation=25.0)
SIZE = (48, 36)


def cli_view():
    return ["--azimuth", VIEW["azimuth"], "--elevation", VIEW["elevation"], "--size", "%dx%d" % SIZE]


CASES = [  # (method, blend, extra CLI options, extra render keywords)
    ("depthless", "linear", [], {}),
    ("depthless", "linear", ["--variant", "opacity"], {"variant": "opacity"}),
    ("faces-depth", "linear", [], {}),
    ("splat", "linear", ["--splat-overlap", "0.25"], {"splat_overlap": 0.25}),
    ("incoherent", "linear", [], {}),
    ("incoherent", "multipass", [], {}),
    ("incoherent", "multipass", ["--multipass-fit", "paper"], {"multipass_fit": "paper"}),
    ("tetra", "linear", ["--order", "centroid"], {"order": "centroid"}),
    ("tetra", "multipass", ["--dither", "on", "--product", "trunc"], {"dither": True, "product": "trunc"}),
    ("incoherent", "linear", ["--intensity", "1.5", "--opacity", "0.5", "--unit-distance", "0.3",
                              "--background", "0.1,0.2,0.3,1"],
     {"intensity": 1.5, "opacity": 0.5, "unit_distance": 0.3, "background": (0.1, 0.2, 0.3, 1)}),
]
if hasattr(cvr._lib.RenderOpts, "vertex_colour"):  # 0.3: the integral vertex rule (issue 15)
    CASES += [("incoherent", "linear", ["--vertex-colour", "integral"], {"vertex_colour": "integral"}),
              ("tetra", "multipass", ["--vertex-colour", "integral"], {"vertex_colour": "integral"})]


@pytest.mark.parametrize("method,blend,opts,kw", CASES)
def test_png_bytes_equal(cli, tmp_path, method, blend, opts, kw):
    out = tmp_path / "cli.png"
    run(cli, "render", "--grid", "warped:7x7x7", "--method", method, "--blend", blend, *cli_view(), *opts,
        "--threads", "2", "-o", out)
    grid = cvr.Grid.synthetic("warped:7x7x7")
    img, st = raw(cvr.render(grid, method, camera=cvr.Camera(size=SIZE, **VIEW), blend=blend, threads=2, **kw))
    assert img.dtype == np.uint8
    mine = tmp_path / "py.png"
    cvr.write_image(mine, img, channels=3)  # the CLI writes RGB PNGs from the u8 buffer
    assert mine.read_bytes() == out.read_bytes()
    assert np.array_equal(cvr.read_image(out)[..., :3], img[..., :3])


@pytest.mark.parametrize("method,blend", [("incoherent", "exact"), ("tetra", "linear"), ("faces-depth", "exact")])
def test_exr_float_equal(cli, tmp_path, method, blend):
    out = tmp_path / "cli.exr"
    run(cli, "render", "--grid", "ogrid:7x13x4", "--method", method, "--blend", blend, *cli_view(),
        "--framebuffer", "f32", "-o", out)
    img, _ = raw(cvr.render(cvr.Grid.synthetic("ogrid:7x13x4"), method, camera=cvr.Camera(size=SIZE, **VIEW),
                        blend=blend, framebuffer="f32"))
    assert np.array_equal(cvr.read_image(out), img)


def test_float_out_both(cli, tmp_path):
    png, exr = tmp_path / "a.png", tmp_path / "a.exr"
    run(cli, "render", "--grid", "graded:6x6x6", "--method", "splat", *cli_view(), "-o", png, "--float-out", exr)
    (u8, f32), _ = raw(cvr.render(cvr.Grid.synthetic("graded:6x6x6"), "splat", camera=cvr.Camera(size=SIZE, **VIEW),
                              framebuffer="both"))
    assert np.array_equal(cvr.read_image(png)[..., :3], u8[..., :3])
    assert np.array_equal(cvr.read_image(exr), f32)


def test_oracle_equal(cli, tmp_path):
    out = tmp_path / "t.exr"
    run(cli, "render", "--grid", "warped:6x6x6", "--method", "raycast", *cli_view(), "--supersample", "2",
        "--background", "0.2,0.1,0,0.5", "-o", out)
    t, st = raw(cvr.raycast(cvr.Grid.synthetic("warped:6x6x6"), camera=cvr.Camera(size=SIZE, **VIEW), supersample=2,
                        background=(0.2, 0.1, 0, 0.5)))
    assert st["rays"] == SIZE[0] * SIZE[1] * 4
    cli_img = cvr.read_image(out)
    if t.dtype == np.float64:  # R11: the doubles round to exactly the CLI's floats
        assert np.array_equal(t.astype(np.float32), cli_img)
        assert not np.array_equal(t, cli_img.astype(np.float64))
    else:
        assert np.array_equal(t, cli_img)


def test_tf_file_equal(cli, tmp_path):
    tfp = os.path.join(REPO, "data", "tf", "shock.txt")
    out = tmp_path / "s.png"
    run(cli, "render", "--grid", "warped:6x6x6", "--method", "incoherent", "--tf", tfp, *cli_view(), "-o", out)
    img, _ = raw(cvr.render(cvr.Grid.synthetic("warped:6x6x6"), "incoherent", cvr.TransferFunction.load(tfp),
                        cvr.Camera(size=SIZE, **VIEW)))
    assert np.array_equal(cvr.read_image(out)[..., :3], img[..., :3])


def test_raster_equal(cli, tmp_path):
    scene = os.path.join(REPO, "data", "scenes", "pipeline.txt")
    out = tmp_path / "r.png"
    run(cli, "raster", scene, "-o", out)
    img, _ = raw(cvr.raster(open(scene).read()))
    mine = tmp_path / "m.png"
    cvr.write_image(mine, cvr.raster(open(scene).read()))  # a raster result: RGBA, as cvr raster writes
    assert mine.read_bytes() == out.read_bytes()


def test_bluntfin_equal(cli, tmp_path):
    xyz, q = nasa_path("bluntfinxyz.bin"), nasa_path("bluntfinq.bin")
    out = tmp_path / "fin.png"
    run(cli, "render", "--xyz", xyz, "--q", q, "--method", "incoherent", "--size", "96x96", "--azimuth", "210",
        "--elevation", "30", "--unit-distance", "0.4", "-o", out)
    fin = cvr.Grid.plot3d(xyz, q)
    img, _ = raw(cvr.render(fin, "incoherent", camera=cvr.Camera(azimuth=210, elevation=30, size=(96, 96)),
                        unit_distance=0.4))
    mine = tmp_path / "py.png"
    cvr.write_image(mine, img, channels=3)
    assert mine.read_bytes() == out.read_bytes()
