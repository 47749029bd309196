"""Finding the library (rule L1 of cvr/_lib.py): $CVR_LIBRARY, the checkout's build/, pkg-config,
the dynamic loader; a library that cannot be loaded is an ImportError that says what was tried.
Each case runs a fresh interpreter on a copy of the package outside the checkout (so that the
checkout's build/ is not found by accident) unless the case is about the checkout."""
import os
import shutil
import subprocess
import sys

import cvr
from conftest import PYDIR, REPO


def _run(code, env_extra, pkg_dir, drop=("CVR_LIBRARY",)):
    env = {k: v for k, v in os.environ.items() if k not in drop}
    env.update(env_extra)
    env["PYTHONPATH"] = pkg_dir
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120,
                          cwd="/")


def _copy_package(tmp_path):
    d = tmp_path / "site"
    shutil.copytree(os.path.join(PYDIR, "cvr"), d / "cvr")
    return str(d)


SO = os.path.realpath(cvr.library_path())
PRINT = "import cvr; print(cvr.library_path()); print(cvr.library_version())"


def test_cvr_library(tmp_path):
    site = _copy_package(tmp_path)
    p = _run(PRINT, {"CVR_LIBRARY": SO}, site)
    assert p.returncode == 0 and p.stdout.split("\n")[0] == SO, p.stderr
    p = _run(PRINT, {"CVR_LIBRARY": str(tmp_path / "nope.so")}, site)
    assert p.returncode != 0 and "ImportError" in p.stderr and "nope.so" in p.stderr and "CVR_LIBRARY" in p.stderr


def test_pkg_config(tmp_path):
    if not shutil.which("pkg-config"):
        import pytest
        pytest.skip("no pkg-config")
    site = _copy_package(tmp_path)
    lib = tmp_path / "prefix" / "lib"
    pc = lib / "pkgconfig"
    pc.mkdir(parents=True)
    os.symlink(SO, lib / "libcvr.so.0")
    (pc / "cvr.pc").write_text("prefix=%s\nlibdir=${prefix}/lib\nincludedir=${prefix}/include\n\nName: cvr\n"
                               "Description: test\nVersion: 0.0.0\nLibs: -L${libdir} -lcvr\nCflags: -I${includedir}\n"
                               % (tmp_path / "prefix"))
    p = _run(PRINT, {"PKG_CONFIG_PATH": str(pc), "PKG_CONFIG_LIBDIR": str(pc)}, site)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split("\n")[0] == str(lib / "libcvr.so.0")


def test_nothing_found(tmp_path):
    site = _copy_package(tmp_path)
    empty = tmp_path / "pc"
    empty.mkdir()
    p = _run(PRINT, {"PKG_CONFIG_PATH": str(empty), "PKG_CONFIG_LIBDIR": str(empty), "LD_LIBRARY_PATH": ""}, site)
    if p.returncode == 0:  # an installed libcvr.so.0 on the loader's path
        assert p.stdout.strip()
        return
    assert "ImportError" in p.stderr and "make" in p.stderr and "CVR_LIBRARY" in p.stderr


def test_checkout_build(tmp_path):
    """From the checkout without CVR_LIBRARY: the checkout's build/libcvr.so, when it is built."""
    so = os.path.join(REPO, "build", "libcvr.so")
    p = _run(PRINT, {}, PYDIR)
    if os.path.exists(so):  # picked, whether that build is current (loads) or stale (says so)
        assert (p.returncode == 0 and p.stdout.split("\n")[0] == so) or (so in p.stderr and "ImportError" in p.stderr), \
            p.stderr
