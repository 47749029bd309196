"""Build of the cvr Python package: compiles libcvr.so from the C sources and puts it inside the
package (cvr/libcvr.so), so that `pip install ./python` works alone (issue 29).

Rules of this file:
  B1  The C tree is the repository (python/.. holding Makefile, include/cvr.h and src/) or, in an
      sdist, the copy of it under csrc/ that B3 put there; nothing else is looked at.
  B2  libcvr.so is made by the Makefile's own `$(BUILD)/libcvr.so` target (BUILD a folder under
      setuptools' build_temp), so the flags (-std=c11 -ffp-contract=off -fno-fast-math -O2
      -D_POSIX_C_SOURCE=200809L) and the link list (libpng, OpenEXRCore, expat, zlib, cJSON
      through pkg-config: LIBDEP_LIBS and PKG_LIBS) are read from one place. Only -Werror is left
      out (WARN without it): a newer compiler's new warning must not fail a user's install.
      A missing -dev package fails with the Makefile's own message (tools/check_deps.sh).
  B3  The sdist carries the C tree under csrc/: Makefile, include/, src/, tools/libcvr.map,
      tools/check_deps.sh (the files the B2 target reads), so `python -m build python/` builds its
      wheel from the sdist alone.
  B4  The wheel is a platform wheel tagged py3-none-PLATFORM: the library is C, the Python is
      pure (ctypes), so one wheel serves every CPython 3.8+ of that platform.
  B5  The version is the C library's (include/cvr/version.h, CVR_VERSION_STRING).
  B6  The package carries ParaView 6.0.1's presets file, tests/data/paraview-6.0.1-ColorMaps.json,
      as cvr/data/paraview-ColorMaps.json, with its licence notice, tests/data/PARAVIEW-LICENSE.txt,
      as cvr/data/PARAVIEW-LICENSE.txt (TransferFunction.from_colormap("paraview:NAME"), rule T10
      of cvr/_api.py); the sdist carries both under csrc/tests/data/ (B3). An editable install
      copies neither: the package runs from the checkout, which has them.
"""
import os
import re
import shutil
import subprocess

from setuptools import Command, Distribution, setup
from setuptools.command.build import build
from setuptools.command.sdist import sdist

try:
    from setuptools.command.bdist_wheel import bdist_wheel
except ImportError:  # setuptools < 70.1
    from wheel.bdist_wheel import bdist_wheel

HERE = os.path.dirname(os.path.abspath(__file__))
C_FILES = ("Makefile", "include", "src", os.path.join("tools", "libcvr.map"), os.path.join("tools", "check_deps.sh"))
# B6: (file of the C tree, its name in the package's cvr/data/)
DATA_FILES = ((os.path.join("tests", "data", "paraview-6.0.1-ColorMaps.json"), "paraview-ColorMaps.json"),
              (os.path.join("tests", "data", "PARAVIEW-LICENSE.txt"), "PARAVIEW-LICENSE.txt"))


def c_tree():
    """B1: the folder holding the C sources."""
    for d in (os.path.join(HERE, "csrc"), os.path.dirname(HERE)):
        if all(os.path.exists(os.path.join(d, f)) for f in ("Makefile", os.path.join("include", "cvr.h"), "src")):
            return d
    raise SystemExit("cvr: the C sources are not here: expected %s/.. (a checkout of cvr) or %s/csrc (an sdist)"
                     % (HERE, HERE))


def version():
    """B5."""
    with open(os.path.join(c_tree(), "include", "cvr", "version.h"), encoding="utf-8") as f:
        m = re.search(r'#define\s+CVR_VERSION_STRING\s+"([^"]+)"', f.read())
    if not m:
        raise SystemExit("cvr: no CVR_VERSION_STRING in include/cvr/version.h")
    return m.group(1)


class build_cvr(Command):
    """B2: make the library with the Makefile and copy it into the package."""
    description = "build libcvr.so from the C sources (the Makefile's target) into the package"
    user_options = []

    def initialize_options(self):
        self.build_temp = None
        self.build_lib = None
        self.editable_mode = False

    def finalize_options(self):
        self.set_undefined_options("build", ("build_temp", "build_temp"), ("build_lib", "build_lib"))

    def run(self):
        src = c_tree()
        out = os.path.abspath(os.path.join(self.build_temp, "libcvr"))
        jobs = str(os.cpu_count() or 1)
        cmd = ["make", "-C", src, "-j" + jobs, "BUILD=" + out, "WARN=-Wall -Wextra -Wpedantic", out + "/libcvr.so"]
        print("cvr: " + " ".join(cmd))
        try:  # stdin closed: the Makefile's $(shell ...) calls must never wait on a terminal
            subprocess.run(cmd, check=True, stdin=subprocess.DEVNULL)
        except FileNotFoundError:
            raise SystemExit("cvr: building libcvr needs make and a C compiler (Debian: build-essential) "
                             "and the -dev packages of docs/python.md") from None
        except subprocess.CalledProcessError as e:
            raise SystemExit("cvr: building libcvr.so failed (exit %d); the lines above say why" % e.returncode)
        dest_dir = os.path.join(HERE, "cvr") if self.editable_mode else os.path.join(self.build_lib, "cvr")
        os.makedirs(dest_dir, exist_ok=True)
        shutil.copyfile(os.path.join(out, "libcvr.so"), os.path.join(dest_dir, "libcvr.so"))
        os.chmod(os.path.join(dest_dir, "libcvr.so"), 0o755)
        if not self.editable_mode:  # B6
            data = os.path.join(dest_dir, "data")
            os.makedirs(data, exist_ok=True)
            for f, name in DATA_FILES:
                shutil.copyfile(os.path.join(src, f), os.path.join(data, name))

    def get_outputs(self):
        data = [] if self.editable_mode else [os.path.join(self.build_lib, "cvr", "data", n) for _, n in DATA_FILES]
        return [os.path.join(self.build_lib, "cvr", "libcvr.so")] + data

    def get_output_mapping(self):
        return {}

    def get_source_files(self):
        return []


class build_with_cvr(build):
    sub_commands = [("build_cvr", None)] + build.sub_commands


class sdist_with_c(sdist):
    """B3."""

    def make_release_tree(self, base_dir, files):
        super().make_release_tree(base_dir, files)
        src = c_tree()
        for f in C_FILES + tuple(f for f, _ in DATA_FILES):
            a, b = os.path.join(src, f), os.path.join(base_dir, "csrc", f)
            os.makedirs(os.path.dirname(b), exist_ok=True)
            if os.path.isdir(a):
                shutil.copytree(a, b, ignore=shutil.ignore_patterns("*.o", "*.d", "__pycache__"))
            else:
                shutil.copy2(a, b)


class BinaryDistribution(Distribution):
    """B4: the package holds a shared library (platlib, never purelib)."""

    def has_ext_modules(self):
        return True


class platform_wheel(bdist_wheel):
    """B4."""

    def finalize_options(self):
        super().finalize_options()
        self.root_is_pure = False

    def get_tag(self):
        _, _, plat = super().get_tag()
        return "py3", "none", plat


setup(version=version(), distclass=BinaryDistribution,
      cmdclass={"build": build_with_cvr, "build_cvr": build_cvr, "sdist": sdist_with_c, "bdist_wheel": platform_wheel})
