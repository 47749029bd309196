"""TransferFunction.from_colormap("paraview:NAME") and presets= (rule T10 of cvr/_api.py, issue 29):
ParaView presets by name from the file the package ships (ParaView 6.0.1's ColorMaps.json,
setup.py B6) or from a file given, the same function as `cvr render --tf FILE --preset NAME`
reads, opacity= replacing a preset's opacity, and the errors."""
import json
import os
import subprocess

import numpy as np
import pytest

import cvr
from conftest import REPO, INSTALLED

PRESETS = os.path.join(REPO, "tests", "data", "paraview-6.0.1-ColorMaps.json")
GRID = "warped:6x6x6"


def preset_file(tmp_path, presets):
    p = tmp_path / "mine.json"
    p.write_text(json.dumps(presets), encoding="utf-8")
    return p


def test_the_package_finds_the_presets_it_ships():
    path = os.fsdecode(cvr._api._paraview_presets_file(None))
    with open(path, "rb") as f, open(PRESETS, "rb") as g:
        assert f.read() == g.read()  # B6: ParaView 6.0.1's file, unchanged
    if INSTALLED:  # the wheel's copy, with its licence beside it
        assert path.startswith(os.path.dirname(cvr.__file__)), path
    lic = os.path.join(os.path.dirname(path), "PARAVIEW-LICENSE.txt")  # beside it in both places
    assert "Kitware" in open(lic, encoding="utf-8").read()


def test_a_preset_by_name_is_the_library_s_reading_of_it():
    a = cvr.TransferFunction.from_colormap("paraview:Cool to Warm")
    b = cvr.TransferFunction.load(PRESETS, preset="Cool to Warm")
    assert a.normalized and np.array_equal(a.points, b.points)
    c = cvr.TransferFunction.from_colormap("paraview:Black-Body Radiation")
    assert not np.allclose(a.points[-1, 1:4], c.points[-1, 1:4])  # another preset, other colours
    g = cvr.Grid.synthetic(GRID)
    cam = cvr.Camera(size=(16, 12))
    r = cvr.render(g, tf="paraview:Cool to Warm", camera=cam)  # tf= takes the same names
    assert np.array_equal(r.rgba, cvr.render(g, tf=b, camera=cam).rgba)
    assert r.rgba[..., :3].any()


def test_the_same_bytes_as_the_cli(cli, tmp_path):
    out = tmp_path / "cli.png"
    p = subprocess.run([cli, "render", "--grid", GRID, "--method", "incoherent", "--tf", PRESETS, "--preset", "Jet", "--size", "24x20",
                        "--threads", "1", "-o", str(out)], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    r = cvr.render(cvr.Grid.synthetic(GRID), tf="paraview:Jet", camera=cvr.Camera(size=(24, 20)), threads=1)
    mine = tmp_path / "py.png"
    r.save(mine)
    assert mine.read_bytes() == out.read_bytes()


def test_presets_given(tmp_path):
    f = preset_file(tmp_path, [{"Name": "two", "ColorSpace": "RGB", "RGBPoints": [0, 0, 0, 1, 10, 1, 0, 0]},
                               {"Name": "other", "ColorSpace": "RGB", "RGBPoints": [0, 1, 1, 1, 1, 0, 0, 0]}])
    a = cvr.TransferFunction.from_colormap("two", presets=f)
    assert np.array_equal(a.points, cvr.TransferFunction.from_colormap("paraview:two", presets=str(f)).points)
    assert np.allclose(a.points[[0, -1], 0], [0, 1]) and np.allclose(a.points[-1, 1:4], [1, 0, 0])
    with pytest.raises(cvr.CvrValueError, match="no preset named 'three'.*'two', 'other'"):
        cvr.TransferFunction.from_colormap("three", presets=f)
    with pytest.raises(cvr.CvrTypeError, match="ParaView preset's name"):
        cvr.TransferFunction.from_colormap([[0, 0, 0], [1, 1, 1]], presets=f)
    with pytest.raises(cvr.CvrFileNotFoundError) as e:
        cvr.TransferFunction.from_colormap("two", presets=tmp_path / "none.json")
    assert isinstance(e.value, FileNotFoundError) and e.value.filename == str(tmp_path / "none.json")
    with pytest.raises(cvr.CvrValueError, match="no preset named 'No Such'"):
        cvr.TransferFunction.from_colormap("paraview:No Such")
    with pytest.raises(cvr.CvrValueError, match="max_file_bytes|limit"):
        cvr.TransferFunction.from_colormap("paraview:Jet", limits={"max_file_bytes": 1000})


def test_opacity_replaces_the_preset_s():
    base = cvr.TransferFunction.from_colormap("paraview:Cool to Warm")
    k = base.points
    t = cvr.TransferFunction.from_colormap("paraview:Cool to Warm", opacity=0.25)
    assert np.array_equal(t.points[:, :4], k[:, :4]) and (t.points[:, 4] == 0.25).all()
    t = cvr.TransferFunction.from_colormap("paraview:Cool to Warm", opacity=[0.0, 2.0, 1.0])
    assert np.allclose(np.interp([0.0, 0.5, 1.0], t.points[:, 0], t.points[:, 4]), [0, 2, 1])
    t = cvr.TransferFunction.from_colormap("paraview:Cool to Warm", opacity=lambda s: 3 * s, n=7)
    s = t.points[:, 0]
    assert np.allclose(t.points[:, 4], 3 * s)
    assert set(np.round(np.linspace(0, 1, 7), 12)) <= set(np.round(s, 12))
    for c in range(1, 4):  # colours unchanged: the preset's points kept, new ones on its segments
        assert np.allclose(np.interp(s, k[:, 0], k[:, c]), t.points[:, c], atol=1e-12)
    with pytest.raises(cvr.CvrValueError, match="opacity must be"):
        cvr.TransferFunction.from_colormap("paraview:Cool to Warm", opacity=[[1, 2]])
    with pytest.raises(cvr.CvrValueError, match="opacity must be >= 0"):
        cvr.TransferFunction.from_colormap("paraview:Cool to Warm", opacity=-1.0)


def test_opacity_is_refused_for_an_absolute_preset(tmp_path):
    f = preset_file(tmp_path, [{"Name": "abs", "ColorSpace": "RGB", "cvrSpace": "absolute",
                                "RGBPoints": [2, 0, 0, 1, 5, 1, 0, 0]}])
    a = cvr.TransferFunction.from_colormap("abs", presets=f)
    assert not a.normalized and np.allclose(a.points[[0, -1], 0], [2, 5])
    with pytest.raises(cvr.CvrValueError, match="absolute"):
        cvr.TransferFunction.from_colormap("abs", presets=f, opacity=0.5)


def test_an_unprefixed_name_is_matplotlib_s():
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        with pytest.raises(cvr.CvrValueError, match="paraview:NAME"):
            cvr.TransferFunction.from_colormap("Cool to Warm")
        return
    with pytest.raises(cvr.CvrValueError, match="no matplotlib colour map.*paraview:NAME"):
        cvr.TransferFunction.from_colormap("Cool to Warm")
