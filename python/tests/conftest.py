"""pytest set-up for python/tests: import the package from this checkout (python/), find the CLI
and the NASA data. The library comes from $CVR_LIBRARY when set (make test sets it to its own
build), else the package's own search (cvr/_lib.py, rule L1). CVR_TEST_INSTALLED=1
(tools/python_wheel_check.sh) tests the installed package instead of python/cvr."""
import os
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
PYDIR = os.path.dirname(HERE)
REPO = os.path.dirname(PYDIR)
INSTALLED = os.environ.get("CVR_TEST_INSTALLED") == "1"
if not INSTALLED and PYDIR not in sys.path:
    sys.path.insert(0, PYDIR)

import cvr  # noqa: E402


def raw(result):
    """(image, stats) of a render, raycast or raster result as the 0.3 API returned them: the raw
    framebuffer (a tuple (u8, f32) for framebuffer="both") and the stats."""
    if result.u8 is not None and result.f32 is not None and result.stats.get("framebuffer") == "both":
        return (result.u8, result.f32), result.stats
    return result.rgba, result.stats


def data_dir():
    return os.environ.get("CVR_DATA") or os.path.join(REPO, "..", "shared", "data")


def nasa_path(name):
    p = os.path.join(data_dir(), name)
    if not os.path.isfile(p):
        pytest.skip("NASA file %s not found (set CVR_DATA)" % p)
    return p


def cli_path():
    """The CLI of the same build as the library: $CVR_CLI, $CVR_BUILD/cvr, or next to libcvr.so."""
    cands = []
    if os.environ.get("CVR_CLI"):
        cands.append(os.environ["CVR_CLI"])
    if os.environ.get("CVR_BUILD"):
        b = os.environ["CVR_BUILD"]
        cands.append(os.path.join(b if os.path.isabs(b) else os.path.join(REPO, b), "cvr"))
    cands.append(os.path.join(os.path.dirname(os.path.realpath(cvr.library_path())), "cvr"))
    for c in cands:
        if os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    return None


@pytest.fixture(scope="session")
def cli():
    c = cli_path()
    if not c:
        pytest.skip("the cvr CLI of this build was not found (set CVR_CLI)")
    return c


@pytest.fixture(scope="session")
def repo():
    return REPO
