"""The structs mirrored in cvr/_lib.py (rule L2) against the C headers: a small C program,
compiled here with $CC (default cc) against include/, prints sizeof of each struct and the
offset and size of each mirrored field, and the enum values the package spells as numbers; every
one must match ctypes. Without a compiler that part skips, and the round trips below (values set
through one field layout and read back through the library) still check the layouts."""
import ctypes
import math
import os
import shlex
import shutil
import subprocess

import pytest

import cvr
from cvr import _lib, _api
from conftest import REPO, raw

ENUMS = {  # C constant -> the value the package uses
    "CVR_FB_U8": _api._FB["u8"], "CVR_FB_F32": _api._FB["f32"], "CVR_FB_BOTH": _api._FB["both"],
    "CVR_PIXEL_U8": _api._PIXEL_U8, "CVR_PIXEL_F32": _api._PIXEL_F32,
    "CVR_ORDER_BFSDFS": _api._ORDERS["bfsdfs"], "CVR_ORDER_CENTROID": _api._ORDERS["centroid"],
    "CVR_DEPTHLESS_ADDITIVE": _api._VARIANTS["additive"], "CVR_DEPTHLESS_OPACITY": _api._VARIANTS["opacity"],
    "CVR_MULTIPASS_CONSISTENT": _api._FITS["consistent"], "CVR_MULTIPASS_PAPER": _api._FITS["paper"],
    "CVR_PRODUCT_ROUND": _api._PRODUCTS["round"], "CVR_PRODUCT_TRUNC": _api._PRODUCTS["trunc"],
    "CVR_DEGENERATE_LIST": _lib.DEGENERATE_LIST, "CVR_PLOT3D_AUTO": -1,
    "CVR_ERR_NOMEM": 2, "CVR_ERR_DIMS": 6,
}


def _c_program():
    lines = ["#include <stdio.h>", "#include <stddef.h>", '#include "cvr.h"', "int main(void)", "{"]
    for cname, st in sorted(_lib.MIRRORED.items()):
        lines.append('    printf("%s %%zu\\n", sizeof(%s));' % (cname, cname))
        for f, _ in st._fields_:
            lines.append('    printf("%s.%s %%zu %%zu\\n", offsetof(%s, %s), sizeof(((%s *)0)->%s));'
                         % (cname, f, cname, f, cname, f))
    for name in sorted(ENUMS):
        lines.append('    printf("%s %%ld\\n", (long)(%s));' % (name, name))
    lines += ["    return 0;", "}"]
    return "\n".join(lines) + "\n"


def _compiler():
    cc = shlex.split(os.environ.get("CC") or "cc")
    if not shutil.which(cc[0]):
        pytest.skip("no C compiler (%s) for the struct layout check" % cc[0])
    return cc


def _include_flags():
    inc = os.path.join(REPO, "include")
    if os.path.isfile(os.path.join(inc, "cvr.h")):
        return ["-I" + inc]
    p = subprocess.run(["pkg-config", "--cflags", "cvr"], capture_output=True, text=True)
    if p.returncode:
        pytest.skip("no cvr headers (neither the checkout's include/ nor pkg-config cvr)")
    return shlex.split(p.stdout)


def test_layouts_match_headers(tmp_path):
    cc = _compiler()
    src, exe = tmp_path / "layout.c", tmp_path / "layout"
    src.write_text(_c_program())
    p = subprocess.run(cc + ["-std=c11", "-Wall", "-Werror"] + _include_flags() + [str(src), "-o", str(exe)],
                       capture_output=True, text=True)
    assert p.returncode == 0, "a mirrored field is not in the headers?\n" + p.stderr
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split("\n")
    c = {}
    for line in filter(None, out):
        k, *v = line.split()
        c[k] = [int(x) for x in v]
    bad = []
    for cname, st in sorted(_lib.MIRRORED.items()):
        if c[cname][0] != ctypes.sizeof(st):
            bad.append("%s: sizeof %d in C, %d mirrored (fields added? mirror them in python/cvr/_lib.py)"
                       % (cname, c[cname][0], ctypes.sizeof(st)))
        for f, t in st._fields_:
            off, size = c["%s.%s" % (cname, f)]
            if off != getattr(st, f).offset or size != ctypes.sizeof(t):
                bad.append("%s.%s: offset %d size %d in C, %d %d mirrored"
                           % (cname, f, off, size, getattr(st, f).offset, ctypes.sizeof(t)))
    for name, v in ENUMS.items():
        if c[name][0] != v:
            bad.append("%s = %d in C, %d in the package" % (name, c[name][0], v))
    assert not bad, "\n".join(bad)


def test_padding_follows_every_struct():
    for st in _lib.MIRRORED.values():
        p = _lib.padded(st)
        assert ctypes.addressof(p) == ctypes.addressof(p.s)
        assert ctypes.sizeof(p) >= ctypes.sizeof(st) + _lib.PAD
        assert bytes(p) == bytes(ctypes.sizeof(p))  # all zero


def test_round_trips():
    # cvr_limits: set through the mirror, read back by the library
    with _lib.Context() as ctx:
        want = {"max_pixels": 11, "max_points": 22, "max_file_bytes": 33, "max_primitives": 44,
                "max_view_bytes": 2 ** 63 + 5}
        _lib.set_limits(ctx, want)
        got = _lib.padded(_lib.Limits)
        _lib.lib.cvr_ctx_get_limits(ctx.ptr, ctypes.byref(got))
        assert {f: getattr(got.s, f) for f, _ in _lib.Limits._fields_} == want
    # cvr_view_params in, cvr_camera out
    g = cvr.Grid.synthetic("box:2x2x2")
    with _lib.Context() as ctx:
        for persp in (None, 40.0):
            cam = cvr.Camera(azimuth=0, elevation=90, size=(30, 20), perspective=persp)._fit(ctx, g._ptr).s
            assert (cam.width, cam.height, cam.perspective) == (30, 20, 1 if persp else 0)
            assert (cam.cx, cam.cy) == (15.0, 10.0)
            assert abs(cam.back[2] - 1.0) < 1e-12 and abs(sum(v * v for v in cam.up) - 1.0) < 1e-12
            assert tuple(cam.center) == (0.5, 0.5, 0.5)
            assert (cam.focal > 0) if persp else (abs(cam.scale - 20 / math.sqrt(3.0)) < 1e-9)
    # cvr_metrics: the last fields
    import numpy as np
    a = np.zeros((3, 5, 4), np.uint8)
    m = cvr.diff(a, a, threshold=0.125)
    assert (m["width"], m["height"], m["threshold"], m["ssim"], m["over_count"]) == (5, 3, 0.125, 1.0, 0)
    # cvr_raycast_opts / stats: supersample and threads in, rays out
    _, st = raw(cvr.raycast(g, camera=cvr.Camera(size=(7, 5)), supersample=3, threads=2))
    assert st["rays"] == 7 * 5 * 9 and st["rays_hit"] > 0 and st["seconds"] > 0 and st["lost"] == 0
    # cvr_render_counters / timings
    _, st = raw(cvr.render(cvr.Grid.synthetic("box:3x3x3"), "incoherent", camera=cvr.Camera(size=(9, 9))))
    assert st["cells_drawn"] == 8 and st["cells_skipped"] == 0 and st["render_s"] >= 0
    assert st["polygons"] > 0 and st["degenerate_list"] == []
