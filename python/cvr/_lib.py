"""The ctypes layer over libcvr.so: finding the library, the mirrored structs, the prototypes,
errors and handle bookkeeping. Nothing here is compiled; every call goes through ctypes.CDLL,
which releases the GIL for the duration of each foreign call.

Rules of this file (numbered so the tests can cite them):
  L1  The library is found, in order: $CVR_LIBRARY when set (a path to the .so, used as given and
      alone: an explicit choice, as `make test` makes it); the package's own copy, cvr/libcvr.so
      (put there by `pip install`: setup.py, rules B1-B5); the repository's build/libcvr.so when
      this package sits in a checkout of cvr (python/cvr/ next to include/cvr.h); `pkg-config
      --variable=libdir cvr` (an installed cvr, libcvr.so.MAJOR there); the dynamic loader's own
      search for libcvr.so.0. The ImportError names every place tried and why each failed.
  L2  Every struct mirrored here is copied field by field from include/cvr/*.h (same order, same
      C types); python/tests/test_structs.py compiles a small C program against the headers and
      checks sizeof and every field's offset. Fields appended in a later MINOR release are
      mirrored when the library exports the function that came with them, or, where none came
      (the placed camera of cvr_view_params), when cvr_camera_fit shows that it reads them
      (feature tests, not version numbers), and every struct handed to the library is followed by PAD zero bytes, so
      a newer library reading or writing fields this package does not know stays inside memory
      that belongs to the struct's owner here.
  L3  Each handle (cvr_ctx, cvr_grid, cvr_multiblock, cvr_tf, cvr_fb, cvr_raster, cvr_renderer, cvr_study) is
      counted when created and when destroyed (live_handles()); the leak test checks the count
      returns to its start.
  L4  Integers passed to int parameters are range-checked in Python first (ctypes would wrap
      them silently), strings must not hold NUL (ctypes would cut them).
"""

import ctypes
import errno
import os
import subprocess
import threading
from typing import Dict

__all__ = ["lib", "library_path", "CvrError", "CvrValueError", "CvrTypeError", "CvrMemoryError", "CvrOSError",
           "CvrFileNotFoundError", "live_handles"]

PAD = 256  # L2: zero bytes after every struct given to the library


# ---- L1: finding the library ------------------------------------------------------------------

def _candidates(tried):
    """L1: (path, how) in order; places that cannot hold a library are noted in `tried`."""
    env = os.environ.get("CVR_LIBRARY")
    if env:
        yield env, "$CVR_LIBRARY"
        return
    here = os.path.dirname(os.path.abspath(__file__))
    own = os.path.join(here, "libcvr.so")
    if os.path.exists(own):
        yield own, "inside the package"
    else:
        tried.append("%s (inside the package): not there (the package was not installed by pip install, "
                     "or from a checkout)" % own)
    repo = os.path.dirname(os.path.dirname(here))
    if os.path.isfile(os.path.join(repo, "include", "cvr.h")):
        so = os.path.join(repo, "build", "libcvr.so")
        if os.path.exists(so):
            yield so, "the checkout's build/"
        else:
            tried.append("%s (the checkout's build/): not built (make)" % so)
    try:
        out = subprocess.run(["pkg-config", "--variable=libdir", "cvr"], capture_output=True, text=True,
                             timeout=10, stdin=subprocess.DEVNULL)
        libdir = out.stdout.strip() if out.returncode == 0 else ""
        why = "no cvr.pc (make install)" if not libdir else ""
    except (OSError, subprocess.SubprocessError) as e:
        libdir, why = "", "pkg-config did not run (%s)" % e
    if libdir:
        for name in ("libcvr.so.0", "libcvr.so"):
            p = os.path.join(libdir, name)
            if os.path.exists(p):
                yield p, "pkg-config"
                break
        else:
            tried.append("%s (pkg-config cvr): no libcvr.so.0 there" % libdir)
    else:
        tried.append("pkg-config --variable=libdir cvr: " + why)
    yield "libcvr.so.0", "the dynamic loader"


def _load():
    tried = []
    for path, how in _candidates(tried):
        try:
            return ctypes.CDLL(path), path
        except OSError as e:
            tried.append("%s (%s): %s" % (path, how, e))
    raise ImportError("cvr: cannot load libcvr.so; tried, in order:\n  " + "\n  ".join(tried) +
                      "\nInstall the package with pip install ./python (it builds the library into the "
                      "package), or build it (make) and set CVR_LIBRARY=/path/to/libcvr.so")


lib, _path = _load()


def library_path() -> str:
    """The path of the libcvr.so this package loaded (rule L1 says where it looks)."""
    return _path


# ---- errors -----------------------------------------------------------------------------------

# E1  Every error this package raises for a failed call or a refused argument is a CvrError, and
#     also the built-in exception a Python user catches for it: FileNotFoundError (an input file
#     that is not there), OSError (other I/O), ValueError (bad arguments and bad file contents:
#     CVR_ERR_ARG, _DIMS, _NONFINITE, _MISMATCH, _PARSE, _FORMAT, _TRUNCATED, _LIMIT,
#     _UNSUPPORTED), TypeError (an argument of the wrong type), MemoryError (CVR_ERR_NOMEM); the
#     rest (CVR_ERR_CYCLE, _DEGENERATE, _LIB, _STATE) are CvrError alone.
# E2  Errors pickle (to the same class and fields: a failure in a worker process of
#     ProcessPoolExecutor or multiprocessing.Pool is raised as itself in the parent) and are named
#     by their public name, cvr.CvrError, cvr.CvrValueError, ..., in tracebacks.

STATUS_CODES = {"CVR_OK": 0, "CVR_ERR_ARG": 1, "CVR_ERR_NOMEM": 2, "CVR_ERR_IO": 3, "CVR_ERR_TRUNCATED": 4,
                "CVR_ERR_FORMAT": 5, "CVR_ERR_DIMS": 6, "CVR_ERR_NONFINITE": 7, "CVR_ERR_MISMATCH": 8,
                "CVR_ERR_UNSUPPORTED": 9, "CVR_ERR_PARSE": 10, "CVR_ERR_CYCLE": 11, "CVR_ERR_DEGENERATE": 12,
                "CVR_ERR_LIB": 13, "CVR_ERR_STATE": 14, "CVR_ERR_LIMIT": 15}  # cvr/status.h


class CvrError(Exception):
    """A cvr call failed, or an argument was refused before the call.

    Attributes
    ----------
    status : str
        The library's status name, ``"CVR_ERR_TRUNCATED"`` (``"CVR_ERR_ARG"`` for an argument
        refused in Python).
    code : int
        Its number (cvr/status.h).
    message : str
        The library's message: file, offset, what was expected.
    filename : str or None
        The file concerned, where one is known.

    Parameters
    ----------
    status : str
        The status name (``"CVR_ERR_PARSE"``); alone, with code and message None, it is the
        message of an argument error instead, and the status is ``"CVR_ERR_ARG"``.
    code : int or None, default None
        The status number; None: the number of ``status`` (cvr/status.h), -1 for a name that is
        not one.
    message : str or None, default None
        The library's message; str(error) is ``"STATUS: message"``.
    filename : str or None, default None
        The file concerned (an ``OSError``'s ``filename`` for :class:`CvrOSError`).

    Notes
    -----
    Built as ``CvrError(message)`` (an argument error) or ``CvrError(status, code, message,
    filename=None)``; the subclasses take the same parameters. The subclasses are also the
    built-in exceptions (rule E1); all pickle (E2).
    """

    def __init__(self, status, code=None, message=None, filename=None):
        if code is None and message is None:  # CvrError("cvr: width must be ...")
            status, message, text = "CVR_ERR_ARG", status, status
        else:
            message = message or ""
            text = "%s: %s" % (status, message) if message else status
        self.status = status
        self.code = STATUS_CODES.get(status, -1) if code is None else code
        self.message = message
        self._text = text
        self._init_builtin(text, filename)
        if not isinstance(self, OSError):
            self.filename = filename

    def _init_builtin(self, text, filename):
        Exception.__init__(self, text)

    def __str__(self):
        return self._text

    def __reduce__(self):  # E2
        return (type(self), (self.status, self.code, self.message, self.filename), self.__dict__.copy())

    def __setstate__(self, state):
        self.__dict__.update(state)


class CvrValueError(CvrError, ValueError):
    """A bad argument or bad file contents (CVR_ERR_ARG, _DIMS, _NONFINITE, _MISMATCH, _PARSE,
    _FORMAT, _TRUNCATED, _LIMIT, _UNSUPPORTED): a :class:`CvrError` and a ``ValueError``."""


class CvrTypeError(CvrError, TypeError):
    """An argument of the wrong type: a :class:`CvrError` and a ``TypeError``."""


class CvrMemoryError(CvrError, MemoryError):
    """CVR_ERR_NOMEM: a :class:`CvrError` and a ``MemoryError``."""


class CvrOSError(CvrError, OSError):
    """CVR_ERR_IO: a file could not be opened, read or written; a :class:`CvrError` and an
    ``OSError`` (``.errno`` where known, ``.filename``)."""

    def _init_builtin(self, text, filename):
        eno = errno.ENOENT if isinstance(self, FileNotFoundError) else None
        if filename is None:
            OSError.__init__(self, eno, text)
        else:
            OSError.__init__(self, eno, text, filename)

    def __str__(self):
        return self._text


class CvrFileNotFoundError(CvrOSError, FileNotFoundError):
    """An input file that is not there: a :class:`CvrOSError` and a ``FileNotFoundError``."""


_VALUE_STATUSES = {"CVR_ERR_ARG", "CVR_ERR_DIMS", "CVR_ERR_NONFINITE", "CVR_ERR_MISMATCH", "CVR_ERR_PARSE",
                   "CVR_ERR_FORMAT", "CVR_ERR_TRUNCATED", "CVR_ERR_LIMIT", "CVR_ERR_UNSUPPORTED"}

for _c in (CvrError, CvrValueError, CvrTypeError, CvrMemoryError, CvrOSError, CvrFileNotFoundError):
    _c.__module__ = "cvr"  # E2: the public name in tracebacks and pickles


def error_for(status, code, message, inputs=()):
    """E1: the exception for a failed library call; `inputs` are the paths the call reads."""
    if status == "CVR_ERR_IO":
        for p in inputs:
            if p is not None and not os.path.exists(p):
                return CvrFileNotFoundError(status, code, message, os.fsdecode(p))
        named = [os.fsdecode(p) for p in inputs if p is not None and os.fsdecode(p) in message]
        return CvrOSError(status, code, message, named[0] if named else None)
    if status == "CVR_ERR_NOMEM":
        return CvrMemoryError(status, code, message)
    if status in _VALUE_STATUSES:
        return CvrValueError(status, code, message)
    return CvrError(status, code, message)


# ---- L2: mirrored structs -------------------------------------------------------------------

c_int, c_double, c_float, c_size_t = ctypes.c_int, ctypes.c_double, ctypes.c_float, ctypes.c_size_t
c_u8, c_u32, c_u64, c_void_p, c_char_p = ctypes.c_uint8, ctypes.c_uint32, ctypes.c_uint64, ctypes.c_void_p, ctypes.c_char_p
c_enum = ctypes.c_int  # C enums whose values fit int are int-sized on every ABI cvr supports


def _has(name):
    return hasattr(lib, name)


class Limits(ctypes.Structure):  # cvr/limits.h
    _fields_ = [("max_pixels", c_u64), ("max_points", c_u64), ("max_file_bytes", c_u64),
                ("max_primitives", c_u64), ("max_view_bytes", c_u64)]


class Plot3dOpts(ctypes.Structure):  # cvr/plot3d.h
    _fields_ = [("big_endian", c_int), ("real_size", c_int), ("record_markers", c_int), ("iblank", c_int),
                ("multi_grid", c_int), ("block", c_int), ("function", c_int), ("gamma", c_double),
                ("gas_r", c_double)]


class Image(ctypes.Structure):  # cvr/image.h
    _fields_ = [("width", c_int), ("height", c_int), ("type", c_enum), ("u8", ctypes.POINTER(c_u8)),
                ("f32", ctypes.POINTER(c_float))]


class Metrics(ctypes.Structure):  # cvr/metrics.h
    _fields_ = [("width", c_int), ("height", c_int), ("rmse", c_double * 5), ("psnr", c_double * 5),
                ("max_abs", c_double * 5), ("mean_abs", c_double * 5), ("over_count", c_u64 * 5),
                ("over_fraction", c_double * 5), ("threshold", c_double), ("ssim", c_double)]


class RasterStats(ctypes.Structure):  # cvr/raster.h
    _fields_ = [("primitives", c_u64), ("fragments", c_u64), ("lost", c_u64), ("saturated", c_u64),
                ("dropped", c_u64)]


_view_fields = [("width", c_int), ("height", c_int), ("azimuth", c_double), ("elevation", c_double),
                ("roll", c_double), ("zoom", c_double), ("fov", c_double)]
_placed_fields = [("placed", c_int), ("eye", c_double * 3), ("look_at", c_double * 3), ("up", c_double * 3)]


def _probe_placed():
    """The placed camera (view.h V7, appended to cvr_view_params in 0.3) comes with no function
    to test for: ask cvr_camera_fit itself. placed = 2 is refused (CVR_ERR_ARG) by a library
    that reads the field; one that does not fits the otherwise valid orthographic view."""
    vp_type = type("ViewParamsProbe", (ctypes.Structure,), {"_fields_": _view_fields + _placed_fields})
    vp = padded(vp_type)
    vp.s.width = vp.s.height = 8
    vp.s.zoom = 1.0
    vp.s.placed = 2
    vp.s.up[2] = 1.0
    lo, hi = (c_double * 3)(0, 0, 0), (c_double * 3)(1, 1, 1)
    cam = padded(Camera)
    f = lib.cvr_camera_fit
    f.restype, f.argtypes = c_int, [c_void_p, c_void_p, ctypes.POINTER(c_double), ctypes.POINTER(c_double), c_void_p]
    return f(None, ctypes.byref(vp), lo, hi, ctypes.byref(cam)) != 0




class Camera(ctypes.Structure):  # cvr/view.h
    _fields_ = [("width", c_int), ("height", c_int), ("perspective", c_int), ("right", c_double * 3),
                ("up", c_double * 3), ("back", c_double * 3), ("eye", c_double * 3), ("center", c_double * 3),
                ("scale", c_double), ("focal", c_double), ("cx", c_double), ("cy", c_double)]


class TfPoint(ctypes.Structure):  # cvr/transfer.h
    _fields_ = [("s", c_double), ("r", c_double), ("g", c_double), ("b", c_double), ("opacity", c_double)]


_render_fields = [("method", c_enum), ("intensity", c_double), ("opacity", c_double), ("unit_distance", c_double),
                  ("variant", c_enum), ("order", c_enum), ("background", c_float * 4), ("splat_overlap", c_double),
                  ("blend", c_enum), ("multipass_fit", c_enum)]
if _has("cvr_vertex_colour_from_name"):  # appended in 0.3 with the vertex colour rule (issue 15)
    _render_fields.append(("vertex_colour", c_enum))


class RenderOpts(ctypes.Structure):  # cvr/method.h
    _fields_ = _render_fields


class RenderTimings(ctypes.Structure):  # cvr/method.h
    _fields_ = [("sort_s", c_double), ("structures_s", c_double), ("render_s", c_double), ("load_s", c_double)]


class RenderCounters(ctypes.Structure):  # cvr/method.h
    _fields_ = [("views", c_u64), ("structure_builds", c_u64), ("draws", c_u64), ("cells_drawn", c_u64),
                ("cells_skipped", c_u64), ("primitives", c_u64)]


DEGENERATE_LIST = 32  # CVR_DEGENERATE_LIST


class DegenerateReport(ctypes.Structure):  # cvr/method.h
    _fields_ = [("degenerate", c_u64), ("hull_fan", c_u64), ("listed", c_size_t), ("cell", c_u32 * DEGENERATE_LIST),
                ("polygons", c_u64), ("vertices", c_u64)]


class RaycastOpts(ctypes.Structure):  # cvr/raycast.h
    _fields_ = [("unit_distance", c_double), ("supersample", c_int), ("threads", c_int),
                ("background", c_double * 4), ("min_transmittance", c_double), ("progress", c_void_p),
                ("progress_user", c_void_p), ("intensity", c_double), ("opacity", c_double)]


class RaycastStats(ctypes.Structure):  # cvr/raycast.h
    _fields_ = [("rays", c_u64), ("rays_hit", c_u64), ("entries", c_u64), ("tets", c_u64), ("pieces", c_u64),
                ("lost", c_u64), ("seconds", c_double)]


_padded_types = {}


def padded(struct_type):
    """A zeroed instance of struct_type followed by PAD zero bytes (L2); use .s for the struct and
    pass ctypes.byref(instance) (its address is the struct's)."""
    t = _padded_types.get(struct_type)
    if t is None:
        t = type("Padded" + struct_type.__name__, (ctypes.Structure,),
                 {"_fields_": [("s", struct_type), ("_tail", ctypes.c_ubyte * PAD)]})
        _padded_types[struct_type] = t
    return t()


HAVE_PLACED = _probe_placed()


class ViewParams(ctypes.Structure):  # cvr/view.h
    _fields_ = _view_fields + (_placed_fields if HAVE_PLACED else [])


class Plot3dLayout(ctypes.Structure):  # cvr/plot3d.h
    _fields_ = [("big_endian", c_int), ("real_size", c_int), ("record_markers", c_int), ("iblank", c_int),
                ("multi_grid", c_int), ("ngrids", c_int), ("data_bytes", c_size_t), ("file_bytes", c_size_t)]


class MbInterface(ctypes.Structure):  # cvr/multiblock.h
    _fields_ = [("block_a", c_int), ("face_a", c_int), ("block_b", c_int), ("face_b", c_int),
                ("orientation", c_int), ("points", c_size_t), ("matched", c_size_t)]


MB_DRAW_LISTED = 64  # CVR_MB_DRAW_LISTED


class MbDrawInfo(ctypes.Structure):  # cvr/multiblock.h
    _fields_ = [("blocks", c_int), ("order", c_int * MB_DRAW_LISTED), ("cycles_broken", c_size_t),
                ("cells_drawn", c_u64), ("cells_skipped", c_u64), ("primitives", c_u64), ("cycles", c_size_t),
                ("sort_s", c_double), ("structures_s", c_double), ("render_s", c_double), ("runs", c_size_t),
                ("components", c_size_t), ("tet_nonconforming", c_size_t)]


MIRRORED = {  # C name -> ctypes mirror (python/tests/test_structs.py checks each)
    "cvr_limits": Limits, "cvr_plot3d_opts": Plot3dOpts, "cvr_image": Image, "cvr_metrics": Metrics,
    "cvr_raster_stats": RasterStats, "cvr_view_params": ViewParams, "cvr_camera": Camera, "cvr_tf_point": TfPoint,
    "cvr_render_opts": RenderOpts, "cvr_render_timings": RenderTimings, "cvr_render_counters": RenderCounters,
    "cvr_degenerate_report": DegenerateReport, "cvr_raycast_opts": RaycastOpts, "cvr_raycast_stats": RaycastStats,
}
if _has("cvr_multiblock_create"):  # multi-block grids (issue 31)
    MIRRORED.update({"cvr_plot3d_layout": Plot3dLayout, "cvr_mb_interface": MbInterface,
                     "cvr_mb_draw_info": MbDrawInfo})

# ---- prototypes ---------------------------------------------------------------------------------

P = ctypes.POINTER
pp = P(c_void_p)  # an out-parameter for a handle
st = c_int        # cvr_status


def _proto(name, restype, *argtypes, optional=False):
    if not _has(name):
        if optional:
            return
        raise ImportError("cvr: %s does not export %s (too old a library?)" % (_path, name))
    f = getattr(lib, name)
    f.restype = restype
    f.argtypes = list(argtypes)


_proto("cvr_status_str", c_char_p, c_int)
_proto("cvr_ctx_create", st, pp)
_proto("cvr_ctx_destroy", None, c_void_p)
_proto("cvr_ctx_errmsg", c_char_p, c_void_p)
_proto("cvr_ctx_last_status", st, c_void_p)
_proto("cvr_ctx_set_limits", st, c_void_p, c_void_p)
_proto("cvr_ctx_get_limits", None, c_void_p, c_void_p)
_proto("cvr_version", ctypes.c_ulong)
_proto("cvr_version_string", c_char_p)

_proto("cvr_grid_create", st, c_void_p, c_int, c_int, c_int, pp)
_proto("cvr_grid_destroy", None, c_void_p)
_proto("cvr_grid_dims", None, c_void_p, P(c_int), P(c_int), P(c_int))
_proto("cvr_grid_num_points", c_size_t, c_void_p)
_proto("cvr_grid_num_cells", c_size_t, c_void_p)
_proto("cvr_grid_xyz", P(c_double), c_void_p)
_proto("cvr_grid_xyz_const", P(c_double), c_void_p)
_proto("cvr_grid_scalar", P(c_double), c_void_p)
_proto("cvr_grid_scalar_const", P(c_double), c_void_p)
_proto("cvr_grid_scalar_name", c_char_p, c_void_p)
_proto("cvr_grid_set_scalar_name", None, c_void_p, c_char_p)
_proto("cvr_grid_source", c_char_p, c_void_p)
_proto("cvr_grid_set_source", None, c_void_p, c_char_p)
_proto("cvr_grid_iblank", P(ctypes.c_int32), c_void_p)
_proto("cvr_grid_enable_iblank", st, c_void_p, c_void_p, P(P(ctypes.c_int32)))
_proto("cvr_grid_finalize", st, c_void_p, c_void_p)
_proto("cvr_grid_is_finalized", c_int, c_void_p)
_proto("cvr_grid_scalar_range", None, c_void_p, P(c_double), P(c_double))
_proto("cvr_grid_bounds", None, c_void_p, P(c_double), P(c_double))
_proto("cvr_grid_function", c_int, c_void_p)
_proto("cvr_grid_has_q", c_int, c_void_p)
_proto("cvr_q_function_name", c_char_p, c_int)
_proto("cvr_plot3d_load", st, c_void_p, c_char_p, c_char_p, c_void_p, pp)
_proto("cvr_grid_synthetic", st, c_void_p, c_char_p, pp)
_proto("cvr_synthetic_names", c_char_p)
_proto("cvr_synthetic_volume", c_double, c_char_p)

_proto("cvr_image_free", None, c_void_p)
_proto("cvr_image_read", st, c_void_p, c_char_p, c_void_p)
_proto("cvr_image_write", st, c_void_p, c_char_p, c_void_p)
_proto("cvr_image_write_png", st, c_void_p, c_char_p, c_void_p, c_int)
_proto("cvr_image_write_exr", st, c_void_p, c_char_p, c_void_p, c_int)
_proto("cvr_image_metrics_channels", st, c_void_p, c_void_p, c_void_p, c_double, c_int, c_void_p)

_proto("cvr_fb_create", st, c_void_p, c_int, c_int, c_int, pp)
_proto("cvr_fb_destroy", None, c_void_p)
_proto("cvr_fb_size", None, c_void_p, P(c_int), P(c_int))
_proto("cvr_fb_clear", None, c_void_p, c_float, c_float, c_float, c_float)
_proto("cvr_fb_u8", c_void_p, c_void_p)
_proto("cvr_fb_f32", c_void_p, c_void_p)
_proto("cvr_fb_to_image", st, c_void_p, c_void_p, c_int, c_void_p)
_proto("cvr_raster_create", st, c_void_p, c_void_p, pp)
_proto("cvr_raster_destroy", None, c_void_p)
_proto("cvr_raster_threads", st, c_void_p, c_int)
_proto("cvr_raster_dither", st, c_void_p, c_int)
_proto("cvr_raster_product_rule", st, c_void_p, c_int)
_proto("cvr_raster_get_stats", None, c_void_p, c_void_p, c_void_p)
_proto("cvr_raster_script_run", st, c_void_p, c_char_p, c_char_p, c_int, c_int, pp, c_void_p)

_proto("cvr_camera_fit", st, c_void_p, c_void_p, P(c_double), P(c_double), c_void_p)
_proto("cvr_tf_create_default", st, c_void_p, pp)
_proto("cvr_tf_create", st, c_void_p, c_void_p, c_size_t, c_int, pp)
_proto("cvr_tf_parse", st, c_void_p, c_char_p, c_char_p, pp)
_proto("cvr_tf_load", st, c_void_p, c_char_p, pp)
_proto("cvr_tf_load_preset", st, c_void_p, c_char_p, c_char_p, pp, optional=True)
_proto("cvr_tf_parse_preset", st, c_void_p, c_char_p, c_size_t, c_char_p, c_char_p, pp, optional=True)
_proto("cvr_vtk_load", st, c_void_p, c_char_p, c_char_p, pp, optional=True)
_proto("cvr_vtk_detect", c_int, c_void_p, c_size_t, optional=True)
_proto("cvr_tf_destroy", None, c_void_p)
_proto("cvr_tf_set_range", None, c_void_p, c_double, c_double)
_proto("cvr_tf_is_normalized", c_int, c_void_p)
_proto("cvr_tf_num_points", c_size_t, c_void_p)
_proto("cvr_tf_points_abs", P(TfPoint), c_void_p)

_proto("cvr_method_name", c_char_p, c_int)
_proto("cvr_method_from_name", st, c_void_p, c_char_p, P(c_int))
_proto("cvr_blend_from_name", st, c_void_p, c_char_p, P(c_int))
_proto("cvr_vertex_colour_from_name", st, c_void_p, c_char_p, P(c_int), optional=True)
_proto("cvr_renderer_default_unit_distance", c_double, c_void_p)
_proto("cvr_renderer_create", st, c_void_p, c_void_p, c_int, pp)
_proto("cvr_renderer_destroy", None, c_void_p)
_proto("cvr_renderer_set_view", st, c_void_p, c_void_p, c_int)
_proto("cvr_renderer_draw", st, c_void_p, c_void_p, c_void_p, c_void_p, c_void_p)
_proto("cvr_renderer_timings", None, c_void_p, c_void_p)
_proto("cvr_renderer_counters", None, c_void_p, c_void_p)
_proto("cvr_renderer_order", c_void_p, c_void_p, P(c_size_t), P(c_size_t))
_proto("cvr_renderer_set_threads", st, c_void_p, c_int)
_proto("cvr_renderer_degenerate", st, c_void_p, c_void_p)

_proto("cvr_raycast_render", st, c_void_p, c_void_p, c_void_p, c_void_p, c_void_p, c_void_p, c_void_p)
_proto("cvr_raycast_render_f64", st, c_void_p, c_void_p, c_void_p, c_void_p, c_void_p, c_void_p, c_size_t,
       c_void_p, optional=True)
HAVE_F64 = _has("cvr_raycast_render_f64")

_proto("cvr_study_create", st, c_void_p, c_char_p, pp, optional=True)
HAVE_STUDY = _has("cvr_study_create")
if HAVE_STUDY:
    _proto("cvr_study_destroy", None, c_void_p)
    _proto("cvr_study_set", st, c_void_p, c_char_p, c_char_p)
    _proto("cvr_study_run", st, c_void_p, c_void_p, c_void_p)
    _proto("cvr_study_num_rows", c_size_t, c_void_p)
    _proto("cvr_study_num_columns", c_size_t, c_void_p)
    _proto("cvr_study_column", c_char_p, c_void_p, c_size_t)
    _proto("cvr_study_value", c_char_p, c_void_p, c_size_t, c_size_t)
    _proto("cvr_study_num_cases", c_size_t, c_void_p)
    _proto("cvr_study_write", st, c_void_p, c_char_p)
    _proto("cvr_study_help", c_char_p, c_char_p)
    _proto("cvr_study_key", c_char_p, c_char_p, c_size_t)

_proto("cvr_plot3d_load_ex", st, c_void_p, c_char_p, c_char_p, c_void_p, pp, c_void_p, c_void_p, optional=True)
_proto("cvr_vts_write", st, c_void_p, c_char_p, c_void_p, c_void_p, optional=True)
_proto("cvr_multiblock_create", st, c_void_p, pp, optional=True)
HAVE_MULTIBLOCK = _has("cvr_multiblock_create") and _has("cvr_plot3d_load_ex")
if HAVE_MULTIBLOCK:  # cvr/multiblock.h (issue 31)
    _proto("cvr_multiblock_destroy", None, c_void_p)
    _proto("cvr_multiblock_add", st, c_void_p, c_void_p, c_void_p)
    _proto("cvr_multiblock_num_blocks", c_int, c_void_p)
    _proto("cvr_multiblock_block", c_void_p, c_void_p, c_int)
    _proto("cvr_multiblock_bounds", None, c_void_p, P(c_double), P(c_double))
    _proto("cvr_multiblock_scalar_range", None, c_void_p, P(c_double), P(c_double))
    _proto("cvr_multiblock_num_cells", c_size_t, c_void_p)
    _proto("cvr_multiblock_find_interfaces", st, c_void_p, c_void_p)
    _proto("cvr_multiblock_num_interfaces", c_size_t, c_void_p)
    _proto("cvr_multiblock_interface", st, c_void_p, c_size_t, c_void_p)
    _proto("cvr_mb_face_name", c_char_p, c_int)
    _proto("cvr_grid_extract", st, c_void_p, c_void_p, P(c_int), P(c_int), pp)
    _proto("cvr_multiblock_load_plot3d", st, c_void_p, c_char_p, c_char_p, c_void_p, pp, c_void_p, c_void_p)
    _proto("cvr_multiblock_load_vtm", st, c_void_p, c_char_p, c_char_p, pp)
    _proto("cvr_vtm_detect", c_int, c_void_p, c_size_t)
    _proto("cvr_multiblock_raycast_render", st, c_void_p, c_void_p, c_void_p, c_void_p, c_void_p, c_void_p, c_void_p)
    _proto("cvr_multiblock_raycast_render_f64", st, c_void_p, c_void_p, c_void_p, c_void_p, c_void_p, c_void_p,
           c_size_t, c_void_p)
    _proto("cvr_renderer_draw_multiblock", st, c_void_p, c_void_p, c_int, c_void_p, c_void_p, c_void_p, c_int,
           c_void_p, c_void_p)


def status_name(code):
    return lib.cvr_status_str(code).decode()


# ---- L3: handles --------------------------------------------------------------------------------

_live = {}
_live_lock = threading.Lock()


def _count(kind, delta):
    with _live_lock:
        _live[kind] = _live.get(kind, 0) + delta


def live_handles() -> Dict[str, int]:
    """Library handles created by this package and not yet destroyed, by kind (rule L3):
    ``{"grid": 2}``; kinds with none are left out, so ``{}`` when every handle is freed."""
    with _live_lock:
        return {k: v for k, v in _live.items() if v}


_destroyers = {"ctx": lib.cvr_ctx_destroy, "grid": lib.cvr_grid_destroy, "tf": lib.cvr_tf_destroy,
               "fb": lib.cvr_fb_destroy, "raster": lib.cvr_raster_destroy, "renderer": lib.cvr_renderer_destroy}
if HAVE_STUDY:
    _destroyers["study"] = lib.cvr_study_destroy
if HAVE_MULTIBLOCK:
    _destroyers["multiblock"] = lib.cvr_multiblock_destroy


class Handle:
    """Owns one library handle; destroy() (or garbage collection) releases it exactly once."""
    __slots__ = ("kind", "ptr", "__weakref__")

    def __init__(self, kind, ptr):
        self.kind = kind
        self.ptr = ptr
        _count(kind, 1)

    def destroy(self):
        p, self.ptr = self.ptr, None
        if p:
            _destroyers[self.kind](p)
            _count(self.kind, -1)

    def __del__(self):
        try:
            self.destroy()
        except Exception:  # interpreter shutdown
            pass


class Context:
    """A cvr_ctx for one call (one thread of use); raises CvrError on a failed status.
    Use as `with Context() as ctx: ctx.check(lib.f(ctx.ptr, ...))`."""

    def __init__(self, limits=None):
        p = c_void_p()
        if lib.cvr_ctx_create(ctypes.byref(p)) != 0 or not p:
            raise MemoryError("cvr: cannot create a context")
        self.h = Handle("ctx", p.value)
        self.ptr = p.value
        self.inputs = ()  # E1: the paths the calls of this context read
        if limits:
            set_limits(self, limits)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self.h.destroy()
        self.ptr = None

    def error(self, code):
        msg = lib.cvr_ctx_errmsg(self.ptr)
        return error_for(status_name(code), code, msg.decode("utf-8", "replace") if msg else "", self.inputs)

    def check(self, code):
        if code != 0:
            raise self.error(code)


LIMIT_NAMES = ("max_pixels", "max_points", "max_file_bytes", "max_primitives", "max_view_bytes")


def set_limits(ctx, limits):
    lim = padded(Limits)
    for k, v in dict(limits).items():
        if k not in LIMIT_NAMES:
            raise CvrValueError("cvr: unknown limit %r (known: %s)" % (k, ", ".join(LIMIT_NAMES)))
        v = int(v)
        if not 0 <= v < 2 ** 64:
            raise CvrValueError("cvr: limit %s must be in 0 .. 2^64-1, got %d" % (k, v))
        setattr(lim.s, k, v)
    ctx.check(lib.cvr_ctx_set_limits(ctx.ptr, ctypes.byref(lim)))


def new_handle(ctx, kind, fn, *args):
    """Call fn(*args, &out) and wrap *out as a Handle of `kind` (raising on failure)."""
    out = c_void_p()
    ctx.check(fn(*args, ctypes.byref(out)))
    if not out:
        raise CvrMemoryError("CVR_ERR_NOMEM", 2, "no handle returned")
    return Handle(kind, out.value)


# ---- L4: argument checks ----------------------------------------------------------------------

def cint(value, name, lo=-2 ** 31, hi=2 ** 31 - 1):
    try:
        v = int(value)
    except (TypeError, ValueError):
        raise CvrTypeError("cvr: %s must be an integer, got %r" % (name, value)) from None
    if isinstance(value, float) and value != v:
        raise CvrValueError("cvr: %s must be a whole number, got %r" % (name, value))
    if not lo <= v <= hi:
        raise CvrValueError("cvr: %s must be in %d .. %d, got %d" % (name, lo, hi, v))
    return v


def cstr(value, name):
    if isinstance(value, bytes):
        b = value
    elif isinstance(value, str):
        b = value.encode("utf-8")
    else:
        raise CvrTypeError("cvr: %s must be a string, got %r" % (name, type(value).__name__))
    if b"\0" in b:
        raise CvrValueError("cvr: %s must not contain NUL characters" % name)
    return b


def cpath(value, name="path"):
    try:
        b = os.fsencode(value)
    except TypeError:
        raise CvrTypeError("cvr: %s must be a path, got %r" % (name, type(value).__name__)) from None
    if b"\0" in b:
        raise CvrValueError("cvr: %s must not contain NUL characters" % name)
    return b


def cdouble(value, name):
    if isinstance(value, (str, bytes)):
        raise CvrTypeError("cvr: %s must be a number, got %r" % (name, value))
    try:
        return float(value)
    except (TypeError, ValueError):
        raise CvrTypeError("cvr: %s must be a number, got %r" % (name, value)) from None
