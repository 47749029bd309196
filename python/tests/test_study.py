"""cvr.study: a small study of each kind through Python, its rows equal to the CLI's
results.csv (timing columns, names ending in _s, left out: they are wall-clock seconds), the
files of output=DIR, the option spelling (underscores, lists, sizes), errors, and pandas never
required."""
import csv
import subprocess
import sys

import pytest

import cvr

SMALL = dict(grid="box:3x3x3", azimuth="0:30:30", methods=["incoherent", "tetra"], blends="linear",
             framebuffers=["u8", "f32"], size=(16, 16), jobs=1, threads=1)


def test_kinds_and_keys():
    kinds = cvr.study_kinds()
    assert set(kinds) >= {"methods", "precision", "blend"}
    keys = cvr.study_keys("blend")
    assert "single-cell" in keys and "jobs" in keys and "size" in keys


def test_methods_rows(tmp_path):
    rows = cvr.study("methods", frame=False, output=tmp_path / "out", **SMALL)
    assert isinstance(rows, list) and len(rows) == 2 * 2 * 2  # views x methods x framebuffers
    r = rows[0]
    assert "status" in r and any(k.endswith("_s") for k in r)
    assert all(isinstance(x["status"], str) for x in rows)
    numeric = [v for v in r.values() if isinstance(v, (int, float))]
    assert numeric
    with open(tmp_path / "out" / "results.csv") as f:
        table = list(csv.reader(f))
    assert table[0] == list(r.keys()) and len(table) == len(rows) + 1
    assert (tmp_path / "out" / "study.txt").is_file()


def test_rows_equal_cli(cli, tmp_path):
    out = tmp_path / "cli"
    subprocess.run([cli, "study", "methods", "--grid", "box:3x3x3", "--azimuth", "0:30:30", "--methods",
                    "incoherent,tetra", "--blends", "linear", "--framebuffers", "u8,f32", "--size", "16x16",
                    "--jobs", "1", "--threads", "1", "-o", str(out)], check=True, capture_output=True, timeout=300)
    with open(out / "results.csv") as f:
        table = list(csv.reader(f))
    rows = cvr.study("methods", frame=False, **SMALL)
    cols = table[0]
    assert cols == list(rows[0].keys())
    for line, row in zip(table[1:], rows):
        for c, text in zip(cols, line):
            if c.endswith("_s"):
                continue
            v = row[c]
            assert (text == "" and v is None) or text == (v if isinstance(v, str) else "%.9g" % v) \
                or float(text) == v, (c, text, v)


def test_blend_and_precision_kinds():
    rows = cvr.study("blend", frame=False, grid="box:3x3x3", single_cell=False, opacity=[0.1, 1],
                     blends=["linear", "exact"], size=(12, 12), threads=1)
    assert len(rows) == 2 * 2
    rows = cvr.study("precision", frame=False, grid="box:3x3x3", refine=[1, 2], opacity=1, extinction="none", dither="off",
                     product="round", size=(12, 12), threads=1)
    assert len(rows) == 2


def test_errors():
    with pytest.raises(cvr.CvrError) as e:
        cvr.study("nonsense")
    assert e.value.status == "CVR_ERR_ARG"
    with pytest.raises(cvr.CvrError) as e:
        cvr.study("methods", frame=False, bananas=3)
    assert e.value.status == "CVR_ERR_ARG" and "bananas" in e.value.message
    with pytest.raises(cvr.CvrError):
        cvr.study("methods", frame=False, views=-4)
    with pytest.raises(ValueError):
        cvr.study("methods", frame=False, grid="box\0")


def test_pandas_optional(monkeypatch):
    have = True
    try:
        import pandas  # noqa: F401
    except ImportError:
        have = False
    kw = dict(grid="box:2x2x2", azimuth="0", methods="tetra", blends="linear", framebuffers="u8", size=(8, 8),
              threads=1)
    got = cvr.study("methods", **kw)
    if have:
        assert type(got).__name__ == "DataFrame" and len(got) == 1
    else:
        assert isinstance(got, list) and len(got) == 1
        with pytest.raises(ImportError):
            cvr.study("methods", frame=True, **kw)
    monkeypatch.setitem(sys.modules, "pandas", None)  # as if not installed
    assert isinstance(cvr.study("methods", **kw), list)
