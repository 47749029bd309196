"""The Python API of cvr over the ctypes layer (_lib.py): grids, transfer functions, cameras,
renders of the paper's methods, the exact oracle, image metrics, raster scenes and studies.

Rules (cited by the tests):
  A1  Arrays passed in are copied into library memory before the call returns (grids) or read
      in place from a C-contiguous copy held alive for the call (images given to diff, write);
      the library never keeps a pointer into a numpy array.
  A2  Arrays returned own their memory (copied out of the library's buffers, or — the oracle's
      double image — written by the library straight into a numpy array allocated here).
  A3  Images are (H, W, 4) RGBA with row 0 at the top (the order of PNG and EXR files):
      uint8 for the 8-bit framebuffer, float32 for the float one, float64 for the oracle when
      the library has cvr_raycast_render_f64 (float32 otherwise).
  A4  Every call makes its own cvr_ctx, and a render its own transfer function handle bound to
      the grid's range, so a Grid and a TransferFunction may be used by any number of Python
      threads at once (the library's rule: a finished grid is read-only shareable); ctypes
      releases the GIL during each library call, so renders in threads run in parallel.
  A5  A render does exactly what `cvr render` does for the same options (tools/cvr/cmd_render.c),
      in the same order, so its image is byte-identical to the CLI's output.
"""

import ctypes
import math
import os
import threading

import numpy as np

from . import _lib
from ._lib import CvrError, lib, padded, cint, cstr, cpath, cdouble

__all__ = ["Grid", "TransferFunction", "Camera", "render", "raycast", "diff", "raster", "study",
           "read_image", "write_image", "study_kinds", "study_keys"]

_FB = {"u8": 1, "f32": 2, "both": 3}
_PIXEL_U8, _PIXEL_F32 = 0, 1
_ORDERS = {"bfsdfs": 0, "centroid": 1}
_VARIANTS = {"additive": 0, "opacity": 1}
_FITS = {"consistent": 0, "paper": 1}
_PRODUCTS = {"round": 0, "trunc": 1}


def _choice(value, table, name):
    if value not in table:
        raise ValueError("cvr: %s must be one of %s, got %r" % (name, ", ".join(sorted(table)), value))
    return table[value]


def _dptr(arr):
    return arr.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


# ---- grids ---------------------------------------------------------------------------------------

class Grid:
    """A finalized curvilinear grid held by the library (read-only once built, rule A4).

    Build one with Grid.from_arrays, Grid.plot3d or Grid.synthetic. Point (i, j, k) is the
    library's point i + ni*(j + nj*k) (include/cvr/grid.h)."""

    def __init__(self, handle):
        if not isinstance(handle, _lib.Handle):
            raise TypeError("cvr.Grid: use Grid.from_arrays, Grid.plot3d or Grid.synthetic")
        self._h = handle
        self._users = 0
        self._lock = threading.Lock()

    # -- construction
    @classmethod
    def from_arrays(cls, xyz, scalar, iblank=None, *, order, name="scalar", source="numpy arrays", limits=None):
        """A grid from numpy arrays (copied, rule A1).

        order="ijk": xyz has shape (ni, nj, nk, 3) and xyz[i, j, k] is point (i, j, k)
                     (numpy.meshgrid(..., indexing="ij") order); scalar and iblank (ni, nj, nk).
        order="kji": xyz has shape (nk, nj, ni, 3), the memory order of PLOT3D and VTK files
                     (i fastest); scalar and iblank (nk, nj, ni).
        There is no default: a cube of points reads either way, so the caller says which.
        iblank: None (no IBLANK) or integers per point (0 = hole, cells touching it are not
        drawn). Each of ni, nj, nk must be >= 2. Non-finite coordinates or scalars raise
        CvrError CVR_ERR_NONFINITE."""
        if order not in ("ijk", "kji"):
            raise ValueError("cvr.Grid.from_arrays: order must be 'ijk' or 'kji', got %r" % (order,))
        xyz = np.asarray(xyz)
        if xyz.ndim != 4 or xyz.shape[3] != 3:
            raise ValueError("cvr.Grid.from_arrays: xyz must have shape (n0, n1, n2, 3), got %s" % (xyz.shape,))
        if not (np.issubdtype(xyz.dtype, np.floating) or np.issubdtype(xyz.dtype, np.integer)):
            raise TypeError("cvr.Grid.from_arrays: xyz must be real numbers, got dtype %s" % xyz.dtype)
        shape = xyz.shape[:3]
        scalar = np.asarray(scalar)
        if scalar.shape != shape:
            raise ValueError("cvr.Grid.from_arrays: scalar must have shape %s (as xyz), got %s" % (shape, scalar.shape))
        if not (np.issubdtype(scalar.dtype, np.floating) or np.issubdtype(scalar.dtype, np.integer)):
            raise TypeError("cvr.Grid.from_arrays: scalar must be real numbers, got dtype %s" % scalar.dtype)
        if order == "ijk":
            ni, nj, nk = shape
            pts = np.ascontiguousarray(xyz.transpose(2, 1, 0, 3), dtype=np.float64)
            sc = np.ascontiguousarray(scalar.transpose(2, 1, 0), dtype=np.float64)
        else:
            nk, nj, ni = shape
            pts = np.ascontiguousarray(xyz, dtype=np.float64)
            sc = np.ascontiguousarray(scalar, dtype=np.float64)
        ib = None
        if iblank is not None:
            iblank = np.asarray(iblank)
            if iblank.shape != shape:
                raise ValueError("cvr.Grid.from_arrays: iblank must have shape %s (as xyz), got %s" % (shape, iblank.shape))
            if not (np.issubdtype(iblank.dtype, np.integer) or iblank.dtype == np.bool_):
                raise TypeError("cvr.Grid.from_arrays: iblank must be integers, got dtype %s" % iblank.dtype)
            if iblank.size and (iblank.min() < -2 ** 31 or iblank.max() > 2 ** 31 - 1):
                raise ValueError("cvr.Grid.from_arrays: iblank values must fit int32")
            ib = np.ascontiguousarray(iblank.transpose(2, 1, 0) if order == "ijk" else iblank, dtype=np.int32)
        for n, what in ((ni, "ni"), (nj, "nj"), (nk, "nk")):
            cint(n, what)
        bname, bsource = cstr(name, "name"), cstr(source, "source")
        with _lib.Context(limits) as ctx:
            h = _lib.new_handle(ctx, "grid", lib.cvr_grid_create, ctx.ptr, ni, nj, nk)
            try:
                g = h.ptr
                n = lib.cvr_grid_num_points(g)
                if n != ni * nj * nk:  # cannot happen; never copy past the library's arrays
                    raise CvrError("CVR_ERR_DIMS", 6, "grid of %d points for %dx%dx%d" % (n, ni, nj, nk))
                ctypes.memmove(lib.cvr_grid_xyz(g), pts.ctypes.data, pts.nbytes)
                ctypes.memmove(lib.cvr_grid_scalar(g), sc.ctypes.data, sc.nbytes)
                if ib is not None:
                    out = ctypes.POINTER(ctypes.c_int32)()
                    ctx.check(lib.cvr_grid_enable_iblank(ctx.ptr, g, ctypes.byref(out)))
                    ctypes.memmove(out, ib.ctypes.data, ib.nbytes)
                lib.cvr_grid_set_scalar_name(g, bname)
                lib.cvr_grid_set_source(g, bsource)
                ctx.check(lib.cvr_grid_finalize(ctx.ptr, g))
            except BaseException:
                h.destroy()
                raise
        return cls(h)

    @classmethod
    def plot3d(cls, xyz_path, q_path=None, function=100, *, gamma=1.4, gas_r=1.0, block=0, byte_order=None,
               real_size=None, record_markers=None, iblank=None, multi_grid=None, limits=None):
        """A grid from PLOT3D files (cvr_plot3d_load): the scalar is Q function `function`
        (100 density, 110 pressure, ..., 153 velocity magnitude; see cvr help info) when a Q
        file is given. Layout detection is automatic; byte_order ("big"/"little"), real_size
        (4/8), record_markers, iblank and multi_grid (True/False) override it, None = detect.
        Bad files raise CvrError (CVR_ERR_IO, _TRUNCATED, _FORMAT, _DIMS, _NONFINITE, ...)."""
        o = padded(_lib.Plot3dOpts)
        s = o.s
        auto = -1
        s.big_endian = auto if byte_order is None else _choice(byte_order, {"big": 1, "little": 0}, "byte_order")
        s.real_size = 0 if real_size is None else _choice(real_size, {4: 4, 8: 8}, "real_size")

        def tri(v, name):
            return auto if v is None else (1 if _choice(bool(v), {True: 1, False: 0}, name) else 0)

        s.record_markers = tri(record_markers, "record_markers")
        s.iblank = tri(iblank, "iblank")
        s.multi_grid = tri(multi_grid, "multi_grid")
        s.block = cint(block, "block", 0)
        s.function = cint(function, "function", 0)
        s.gamma = cdouble(gamma, "gamma")
        s.gas_r = cdouble(gas_r, "gas_r")
        x = cpath(xyz_path, "xyz_path")
        q = None if q_path is None else cpath(q_path, "q_path")
        with _lib.Context(limits) as ctx:
            h = _lib.new_handle(ctx, "grid", lib.cvr_plot3d_load, ctx.ptr, x, q, ctypes.byref(o))
        return cls(h)

    @classmethod
    def synthetic(cls, spec, limits=None):
        """A built-in synthetic grid, "NAME" or "NAME:NIxNJxNK" (box, warped, ogrid, graded,
        degenerate, degenerate-bad; include/cvr/synthetic.h gives the formulas)."""
        b = cstr(spec, "spec")
        with _lib.Context(limits) as ctx:
            h = _lib.new_handle(ctx, "grid", lib.cvr_grid_synthetic, ctx.ptr, b)
        return cls(h)

    # -- lifetime
    def _acquire(self):
        with self._lock:
            if self._h.ptr is None:
                raise ValueError("cvr.Grid: the grid is closed")
            self._users += 1
            return self._h.ptr

    def _release(self):
        with self._lock:
            self._users -= 1

    def close(self):
        """Free the library's grid now (also done when the object is collected)."""
        with self._lock:
            if self._users:
                raise RuntimeError("cvr.Grid.close: the grid is in use by a render in another thread")
            self._h.destroy()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def _ptr(self):
        if self._h.ptr is None:
            raise ValueError("cvr.Grid: the grid is closed")
        return self._h.ptr

    # -- what it is
    @property
    def dims(self):
        """(ni, nj, nk)."""
        a, b, c = ctypes.c_int(), ctypes.c_int(), ctypes.c_int()
        lib.cvr_grid_dims(self._ptr, ctypes.byref(a), ctypes.byref(b), ctypes.byref(c))
        return a.value, b.value, c.value

    @property
    def num_points(self):
        return lib.cvr_grid_num_points(self._ptr)

    @property
    def num_cells(self):
        return lib.cvr_grid_num_cells(self._ptr)

    @property
    def bounds(self):
        """((xmin, ymin, zmin), (xmax, ymax, zmax)) over all points."""
        lo, hi = (ctypes.c_double * 3)(), (ctypes.c_double * 3)()
        lib.cvr_grid_bounds(self._ptr, lo, hi)
        return tuple(lo), tuple(hi)

    @property
    def scalar_range(self):
        """(min, max) of the scalar over the points of unblanked cells."""
        a, b = ctypes.c_double(), ctypes.c_double()
        lib.cvr_grid_scalar_range(self._ptr, ctypes.byref(a), ctypes.byref(b))
        return a.value, b.value

    @property
    def scalar_name(self):
        return lib.cvr_grid_scalar_name(self._ptr).decode("utf-8", "replace")

    @property
    def source(self):
        return lib.cvr_grid_source(self._ptr).decode("utf-8", "replace")

    @property
    def function(self):
        """The PLOT3D function number of the scalar (0 when not derived from Q)."""
        return lib.cvr_grid_function(self._ptr)

    def _shape(self, order):
        ni, nj, nk = self.dims
        if order == "ijk":
            return (ni, nj, nk)
        if order == "kji":
            return (nk, nj, ni)
        raise ValueError("cvr.Grid: order must be 'ijk' or 'kji', got %r" % (order,))

    def xyz(self, order="ijk"):
        """A copy of the coordinates, shape (ni, nj, nk, 3) for "ijk", (nk, nj, ni, 3) for "kji"."""
        ni, nj, nk = self.dims
        self._shape(order)
        a = np.ctypeslib.as_array(lib.cvr_grid_xyz_const(self._ptr), shape=(nk, nj, ni, 3)).copy()
        return np.ascontiguousarray(a.transpose(2, 1, 0, 3)) if order == "ijk" else a

    def scalar(self, order="ijk"):
        """A copy of the active scalar, shape (ni, nj, nk) or (nk, nj, ni)."""
        ni, nj, nk = self.dims
        self._shape(order)
        a = np.ctypeslib.as_array(lib.cvr_grid_scalar_const(self._ptr), shape=(nk, nj, ni)).copy()
        return np.ascontiguousarray(a.transpose(2, 1, 0)) if order == "ijk" else a

    def iblank(self, order="ijk"):
        """A copy of IBLANK (int32), or None when the grid has none."""
        ni, nj, nk = self.dims
        self._shape(order)
        p = lib.cvr_grid_iblank(self._ptr)
        if not p:
            return None
        a = np.ctypeslib.as_array(p, shape=(nk, nj, ni)).copy()
        return np.ascontiguousarray(a.transpose(2, 1, 0)) if order == "ijk" else a

    def default_unit_distance(self):
        """The grid's default unit distance: its bounding-box diagonal / 8."""
        return lib.cvr_renderer_default_unit_distance(self._ptr)

    def __repr__(self):
        if self._h.ptr is None:
            return "<cvr.Grid closed>"
        return "<cvr.Grid %s %dx%dx%d, scalar %r>" % ((self.source,) + self.dims + (self.scalar_name,))


def _grid(g):
    if not isinstance(g, Grid):
        raise TypeError("cvr: expected a cvr.Grid, got %r" % type(g).__name__)
    return g


# ---- transfer functions --------------------------------------------------------------------------

class TransferFunction:
    """A piecewise-linear transfer function: points (s, r, g, b, opacity), sorted by s; in
    normalized space s in [0, 1] is mapped onto the grid's scalar range at each render. Holds
    no library handle: every render makes its own (rule A4)."""

    def __init__(self, points, normalized=True):
        pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64))  # held until the copy is made (A1)
        if pts.ndim != 2 or pts.shape[1] != 5 or pts.shape[0] < 1:
            raise ValueError("cvr.TransferFunction: points must have shape (n, 5): s, r, g, b, opacity; got %s"
                             % (pts.shape,))
        self._set_from(lambda ctx: _lib.new_handle(ctx, "tf", lib.cvr_tf_create, ctx.ptr, _dptr(pts), pts.shape[0],
                                                   1 if normalized else 0))

    def _set_from(self, make, limits=None):
        with _lib.Context(limits) as ctx:
            h = make(ctx)
            try:
                n = lib.cvr_tf_num_points(h.ptr)
                p = lib.cvr_tf_points_abs(h.ptr)  # never bound: the points as given, sorted (T1)
                arr = np.ctypeslib.as_array(ctypes.cast(p, ctypes.POINTER(ctypes.c_double)), shape=(n, 5)).copy()
                self._points = arr
                self._normalized = bool(lib.cvr_tf_is_normalized(h.ptr))
            finally:
                h.destroy()

    @classmethod
    def load(cls, path, limits=None):
        """Read a transfer function file (the format of `cvr render --tf`)."""
        b = cpath(path)
        tf = cls.__new__(cls)
        tf._set_from(lambda ctx: _lib.new_handle(ctx, "tf", lib.cvr_tf_load, ctx.ptr, b), limits=limits)
        return tf

    @classmethod
    def parse(cls, text, name=None, limits=None):
        """Parse the text of a transfer function file; `name` appears in messages."""
        t = cstr(text, "text")
        n = cstr(name if name is not None else "transfer function", "name")
        tf = cls.__new__(cls)
        tf._set_from(lambda ctx: _lib.new_handle(ctx, "tf", lib.cvr_tf_parse, ctx.ptr, t, n), limits=limits)
        return tf

    @classmethod
    def default(cls):
        """cvr's default: blue, green, red with opacity rising 0 .. 1, normalized."""
        tf = cls.__new__(cls)
        tf._set_from(lambda ctx: _lib.new_handle(ctx, "tf", lib.cvr_tf_create_default, ctx.ptr))
        return tf

    @property
    def points(self):
        """A copy of the points, shape (n, 5): s, r, g, b, opacity, sorted by s."""
        return self._points.copy()

    @property
    def normalized(self):
        return self._normalized

    def _make(self, ctx, grid_ptr):
        """A fresh library handle bound to the grid's scalar range (as cvr render binds it)."""
        h = _lib.new_handle(ctx, "tf", lib.cvr_tf_create, ctx.ptr, _dptr(self._points), self._points.shape[0],
                            1 if self._normalized else 0)
        a, b = ctypes.c_double(), ctypes.c_double()
        lib.cvr_grid_scalar_range(grid_ptr, ctypes.byref(a), ctypes.byref(b))
        lib.cvr_tf_set_range(h.ptr, a.value, b.value)
        return h

    def __repr__(self):
        return "<cvr.TransferFunction %d points, %s>" % (len(self._points),
                                                         "normalized" if self._normalized else "absolute")


def _tf(tf):
    if tf is None:
        return TransferFunction.default()
    if isinstance(tf, TransferFunction):
        return tf
    if isinstance(tf, (str, bytes, os.PathLike)):
        return TransferFunction.load(tf)
    return TransferFunction(tf)


# ---- cameras -------------------------------------------------------------------------------------

class Camera:
    """The view: azimuth and elevation in degrees (include/cvr/view.h V1-V6), roll, zoom, image
    size (width, height), and perspective = vertical field of view in degrees (None or 0:
    orthographic). The camera is fitted to the grid's bounding box at each render.

    eye=(x, y, z) with look_at=(x, y, z) (and up, default +z) places the eye instead (view.h V7,
    a fly-through view, the eye anywhere, inside the grid included; perspective only, azimuth and
    elevation unused); it needs a libcvr of 0.3 or later."""

    def __init__(self, azimuth=30.0, elevation=20.0, size=(512, 512), perspective=None, roll=0.0, zoom=1.0, *,
                 eye=None, look_at=None, up=(0.0, 0.0, 1.0)):
        try:
            w, h = size
        except (TypeError, ValueError):
            raise ValueError("cvr.Camera: size must be (width, height), got %r" % (size,)) from None
        self.size = (cint(w, "width", 1, 16384), cint(h, "height", 1, 16384))
        self.azimuth = cdouble(azimuth, "azimuth")
        self.elevation = cdouble(elevation, "elevation")
        self.roll = cdouble(roll, "roll")
        self.zoom = cdouble(zoom, "zoom")
        self.perspective = None if perspective in (None, 0) else cdouble(perspective, "perspective")
        if (eye is None) != (look_at is None):
            raise ValueError("cvr.Camera: eye and look_at go together")
        self.eye = None if eye is None else _vec3(eye, "eye")
        self.look_at = None if look_at is None else _vec3(look_at, "look_at")
        self.up = _vec3(up, "up")
        if self.eye is not None and not _lib.HAVE_PLACED:
            raise NotImplementedError("cvr.Camera: eye/look_at need a libcvr of 0.3 or later; loaded %s (%s)"
                                      % (_lib.library_path(), lib.cvr_version_string().decode()))

    def _fit(self, ctx, grid_ptr):
        vp = padded(_lib.ViewParams)
        v = vp.s
        v.width, v.height = self.size
        v.azimuth, v.elevation, v.roll, v.zoom = self.azimuth, self.elevation, self.roll, self.zoom
        v.fov = self.perspective or 0.0
        if _lib.HAVE_PLACED:  # CVR_VIEW_PARAMS_INIT's up is +z
            v.up[:] = self.up
            if self.eye is not None:
                v.placed = 1
                v.eye[:] = self.eye
                v.look_at[:] = self.look_at
        lo, hi = (ctypes.c_double * 3)(), (ctypes.c_double * 3)()
        lib.cvr_grid_bounds(grid_ptr, lo, hi)
        cam = padded(_lib.Camera)
        ctx.check(lib.cvr_camera_fit(ctx.ptr, ctypes.byref(vp), lo, hi, ctypes.byref(cam)))
        return cam

    def __repr__(self):
        placed = "" if self.eye is None else ", eye=%r, look_at=%r, up=%r" % (self.eye, self.look_at, self.up)
        return "cvr.Camera(azimuth=%r, elevation=%r, size=%r, perspective=%r, roll=%r, zoom=%r%s)" % (
            self.azimuth, self.elevation, self.size, self.perspective, self.roll, self.zoom, placed)


def _vec3(v, name):
    try:
        t = tuple(float(x) for x in v)
    except (TypeError, ValueError):
        raise ValueError("cvr.Camera: %s must be 3 numbers, got %r" % (name, v)) from None
    if len(t) != 3:
        raise ValueError("cvr.Camera: %s must be 3 numbers, got %r" % (name, v))
    return t


def _camera(camera):
    if camera is None:
        return Camera()
    if not isinstance(camera, Camera):
        raise TypeError("cvr: camera must be a cvr.Camera, got %r" % type(camera).__name__)
    return camera


def _background(bg):
    try:
        vals = [float(x) for x in bg]
    except (TypeError, ValueError):
        raise ValueError("cvr: background must be (r, g, b, a), got %r" % (bg,)) from None
    if len(vals) != 4 or not all(0.0 <= x <= 1.0 for x in vals):
        raise ValueError("cvr: background must be 4 values in [0, 1], got %r" % (bg,))
    return vals


def _scale(v, name, positive=False):
    v = cdouble(v, name)
    if not math.isfinite(v) or (v <= 0.0 if positive else v < 0.0):
        raise ValueError("cvr: %s must be finite and %s 0, got %r" % (name, ">" if positive else ">=", v))
    return v


def _image_out(ctx, fb, which):
    """Copy a framebuffer out as an (H, W, 4) array, row 0 at the top (A2, A3)."""
    img = padded(_lib.Image)
    ctx.check(lib.cvr_fb_to_image(ctx.ptr, fb, which, ctypes.byref(img)))
    try:
        s = img.s
        if which == _PIXEL_U8:
            return np.ctypeslib.as_array(s.u8, shape=(s.height, s.width, 4)).copy()
        return np.ctypeslib.as_array(s.f32, shape=(s.height, s.width, 4)).copy()
    finally:
        lib.cvr_image_free(ctypes.byref(img))


# ---- render --------------------------------------------------------------------------------------

def render(grid, method="incoherent", tf=None, camera=None, framebuffer=None, blend="linear", threads=0, *,
           intensity=1.0, opacity=1.0, unit_distance=None, variant=None, splat_overlap=None, order="bfsdfs",
           background=(0.0, 0.0, 0.0, 1.0), dither=None, product=None, multipass_fit="consistent",
           vertex_colour=None, select=None, limits=None):
    """Render `grid` with one of the paper's projection methods through the emulated VGX
    pipeline, exactly as `cvr render` does (rule A5).

    method: depthless, faces-depth, splat, incoherent, tetra. framebuffer: "u8" (the VGX's 8
    bits), "f32" (the float shadow buffer) or "both"; None = "f32" for blend="exact", else "u8".
    blend: linear, multipass or exact. threads: 0 = all cores; the image is the same for any.
    tf: a TransferFunction, a path to a TF file, an (n, 5) array, or None (the default).
    select: optional per-cell booleans (num_cells), only those cells are drawn.
    Returns (image, stats): image (H, W, 4), row 0 at the top, uint8 or float32 — for "both"
    a tuple (u8_image, f32_image); stats a dict of counters and timings (seconds)."""
    grid = _grid(grid)
    tf = _tf(tf)
    camera = _camera(camera)
    if framebuffer is None:
        framebuffer = "f32" if blend == "exact" else "u8"
    fbmode = _choice(framebuffer, _FB, "framebuffer")
    threads = cint(threads, "threads", 0, 256)
    m = cstr(method, "method")
    ro = padded(_lib.RenderOpts)
    o = ro.s
    o.intensity = _scale(intensity, "intensity")
    o.opacity = _scale(opacity, "opacity")
    o.unit_distance = 0.0 if unit_distance is None else _scale(unit_distance, "unit_distance", positive=True)
    if variant is not None and method != "depthless":
        raise ValueError("cvr.render: variant applies to method='depthless' only (got %r)" % (method,))
    o.variant = _choice(variant or "additive", _VARIANTS, "variant")
    o.order = _choice(order, _ORDERS, "order")
    bg = _background(background)
    for c in range(4):
        o.background[c] = bg[c]
    if splat_overlap is not None and method != "splat":
        raise ValueError("cvr.render: splat_overlap applies to method='splat' only (got %r)" % (method,))
    o.splat_overlap = 0.0 if splat_overlap is None else cdouble(splat_overlap, "splat_overlap")
    o.multipass_fit = _choice(multipass_fit, _FITS, "multipass_fit")
    b = cstr(blend, "blend")
    if dither is not None:
        dither = 1 if _choice(bool(dither), {True: 1, False: 0}, "dither") else 0
    if product is not None:
        product = _choice(product, _PRODUCTS, "product")
    vc = None
    if vertex_colour is not None:
        if not hasattr(_lib.RenderOpts, "vertex_colour"):
            raise NotImplementedError("cvr.render: vertex_colour needs a libcvr with cvr_vertex_colour_from_name "
                                      "(0.3 or later); loaded: %s" % _lib.library_path())
        vc = cstr(vertex_colour, "vertex_colour")
    sel = None
    gp = grid._acquire()
    try:
        if select is not None:
            sel = np.ascontiguousarray(np.asarray(select), dtype=np.uint8)
            if sel.shape != (lib.cvr_grid_num_cells(gp),):
                raise ValueError("cvr.render: select must have one entry per cell (%d), got shape %s"
                                 % (lib.cvr_grid_num_cells(gp), sel.shape))
        with _lib.Context(limits) as ctx:
            mid, bid = ctypes.c_int(), ctypes.c_int()
            ctx.check(lib.cvr_method_from_name(ctx.ptr, m, ctypes.byref(mid)))
            ctx.check(lib.cvr_blend_from_name(ctx.ptr, b, ctypes.byref(bid)))
            o.method, o.blend = mid.value, bid.value
            if vc is not None:
                vid = ctypes.c_int()
                ctx.check(lib.cvr_vertex_colour_from_name(ctx.ptr, vc, ctypes.byref(vid)))
                o.vertex_colour = vid.value
            handles = []
            try:
                cam = camera._fit(ctx, gp)
                th = tf._make(ctx, gp)
                handles.append(th)
                w, h = camera.size
                fb = _lib.new_handle(ctx, "fb", lib.cvr_fb_create, ctx.ptr, w, h, fbmode)
                handles.append(fb)
                ra = _lib.new_handle(ctx, "raster", lib.cvr_raster_create, ctx.ptr, fb.ptr)
                handles.append(ra)
                ctx.check(lib.cvr_raster_threads(ra.ptr, threads))
                if dither is not None:
                    ctx.check(lib.cvr_raster_dither(ra.ptr, dither))
                if product is not None:
                    ctx.check(lib.cvr_raster_product_rule(ra.ptr, product))
                r = _lib.new_handle(ctx, "renderer", lib.cvr_renderer_create, ctx.ptr, gp, o.method)
                handles.append(r)
                ctx.check(lib.cvr_renderer_set_threads(r.ptr, threads))
                lib.cvr_fb_clear(fb.ptr, o.background[0], o.background[1], o.background[2], o.background[3])
                ctx.check(lib.cvr_renderer_set_view(r.ptr, ctypes.byref(cam), o.order))
                ctx.check(lib.cvr_renderer_draw(r.ptr, th.ptr, ctypes.byref(ro), ra.ptr,
                                                None if sel is None else sel.ctypes.data))
                u8 = _image_out(ctx, fb.ptr, _PIXEL_U8) if fbmode & 1 else None
                f32 = _image_out(ctx, fb.ptr, _PIXEL_F32) if fbmode & 2 else None
                stats = _render_stats(r.ptr, ra.ptr, method, blend, framebuffer, w, h)
            finally:
                for hd in reversed(handles):
                    hd.destroy()
    finally:
        grid._release()
    image = (u8, f32) if fbmode == 3 else (u8 if u8 is not None else f32)
    return image, stats


def _render_stats(r, ra, method, blend, framebuffer, w, h):
    last, total = padded(_lib.RasterStats), padded(_lib.RasterStats)
    lib.cvr_raster_get_stats(ra, ctypes.byref(last), ctypes.byref(total))
    cn = padded(_lib.RenderCounters)
    lib.cvr_renderer_counters(r, ctypes.byref(cn))
    t = padded(_lib.RenderTimings)
    lib.cvr_renderer_timings(r, ctypes.byref(t))
    cycles, count = ctypes.c_size_t(), ctypes.c_size_t()
    lib.cvr_renderer_order(r, ctypes.byref(count), ctypes.byref(cycles))
    s = {"method": method, "blend": blend, "framebuffer": framebuffer, "width": w, "height": h}
    for f, _ in _lib.RasterStats._fields_:
        s[f] = int(getattr(total.s, f))
    s["cells_drawn"] = int(cn.s.cells_drawn)
    s["cells_skipped"] = int(cn.s.cells_skipped)
    s["cells_ordered"] = int(count.value)
    s["cycles"] = int(cycles.value)
    for f, _ in _lib.RenderTimings._fields_:
        s[f] = float(getattr(t.s, f))
    dr = padded(_lib.DegenerateReport)
    if lib.cvr_renderer_degenerate(r, ctypes.byref(dr)) == 0:
        d = dr.s
        s["polygons"] = int(d.polygons)
        s["vertices"] = int(d.vertices)
        s["degenerate_cells"] = int(d.degenerate)
        s["hull_fan"] = int(d.hull_fan)
        s["degenerate_list"] = [int(d.cell[i]) for i in range(min(int(d.listed), _lib.DEGENERATE_LIST))]
    return s


# ---- the oracle ------------------------------------------------------------------------------------

def raycast(grid, tf=None, camera=None, *, unit_distance=None, supersample=1, threads=0,
            background=(0.0, 0.0, 0.0, 1.0), min_transmittance=1e-12, intensity=1.0, opacity=1.0, limits=None):
    """The exact oracle (exact emission-absorption ray integration in double precision,
    include/cvr/raycast.h), as `cvr render --method raycast` computes it.

    Returns (image, stats): image (H, W, 4) premultiplied RGBA over the background, row 0 at
    the top, float64 when the library has cvr_raycast_render_f64, else float32; stats a dict
    (rays, rays_hit, entries, tets, pieces, lost, seconds, dtype)."""
    grid = _grid(grid)
    tf = _tf(tf)
    camera = _camera(camera)
    ro = padded(_lib.RaycastOpts)
    o = ro.s
    o.supersample = cint(supersample, "supersample", 1, 16)
    o.threads = cint(threads, "threads", 0, 256)
    bg = _background(background)
    for c in range(4):
        o.background[c] = float(np.float32(bg[c]))  # as cvr render: the background passes through float
    o.min_transmittance = cdouble(min_transmittance, "min_transmittance")
    o.intensity = _scale(intensity, "intensity")
    o.opacity = _scale(opacity, "opacity")
    u = None if unit_distance is None else _scale(unit_distance, "unit_distance", positive=True)
    gp = grid._acquire()
    try:
        o.unit_distance = u if u is not None else lib.cvr_renderer_default_unit_distance(gp)
        with _lib.Context(limits) as ctx:
            cam = camera._fit(ctx, gp)
            th = tf._make(ctx, gp)
            try:
                w, h = camera.size
                stats = padded(_lib.RaycastStats)
                if _lib.HAVE_F64:
                    out = np.empty((h, w, 4), dtype=np.float64)
                    ctx.check(lib.cvr_raycast_render_f64(ctx.ptr, gp, th.ptr, ctypes.byref(cam), ctypes.byref(ro),
                                                         out.ctypes.data, out.size, ctypes.byref(stats)))
                else:
                    img = padded(_lib.Image)
                    ctx.check(lib.cvr_raycast_render(ctx.ptr, gp, th.ptr, ctypes.byref(cam), ctypes.byref(ro),
                                                     ctypes.byref(img), ctypes.byref(stats)))
                    try:
                        out = np.ctypeslib.as_array(img.s.f32, shape=(h, w, 4)).copy()
                    finally:
                        lib.cvr_image_free(ctypes.byref(img))
            finally:
                th.destroy()
    finally:
        grid._release()
    s = {f: (float(getattr(stats.s, f)) if f == "seconds" else int(getattr(stats.s, f)))
         for f, _ in _lib.RaycastStats._fields_}
    s["dtype"] = str(out.dtype)
    s["width"], s["height"] = w, h
    return out, s


# ---- images and metrics --------------------------------------------------------------------------

class _InImage:
    """A cvr_image viewing a C-contiguous copy of an array, kept alive with it (A1)."""

    def __init__(self, a, name):
        arr = np.asarray(a)
        if arr.ndim != 3 or arr.shape[2] not in (3, 4):
            raise ValueError("cvr: %s must have shape (H, W, 4) or (H, W, 3), got %s" % (name, arr.shape))
        if arr.shape[0] < 1 or arr.shape[1] < 1 or arr.shape[0] > 65535 or arr.shape[1] > 65535:
            raise ValueError("cvr: %s: width and height must be in 1 .. 65535, got %s" % (name, arr.shape[:2]))
        if arr.dtype == np.uint8:
            t, one = _PIXEL_U8, 255
        elif arr.dtype in (np.float32, np.float64, np.float16):
            t, one = _PIXEL_F32, 1.0
            arr = arr.astype(np.float32)
        else:
            raise TypeError("cvr: %s must be uint8 or floating point, got dtype %s" % (name, arr.dtype))
        if arr.shape[2] == 3:
            full = np.empty(arr.shape[:2] + (4,), dtype=arr.dtype)
            full[..., :3] = arr
            full[..., 3] = one
            arr = full
        self.arr = np.ascontiguousarray(arr)
        self.img = padded(_lib.Image)
        s = self.img.s
        s.height, s.width = self.arr.shape[:2]
        s.type = t
        if t == _PIXEL_U8:
            s.u8 = self.arr.ctypes.data_as(ctypes.POINTER(ctypes.c_uint8))
        else:
            s.f32 = self.arr.ctypes.data_as(ctypes.POINTER(ctypes.c_float))

    @property
    def ref(self):
        return ctypes.byref(self.img)


def read_image(path, limits=None):
    """Read a PNG (-> uint8 RGBA) or an EXR (-> float32 RGBA), (H, W, 4), row 0 at the top."""
    p = cpath(path)
    img = padded(_lib.Image)
    with _lib.Context(limits) as ctx:
        ctx.check(lib.cvr_image_read(ctx.ptr, p, ctypes.byref(img)))
    try:
        s = img.s
        if s.type == _PIXEL_U8:
            return np.ctypeslib.as_array(s.u8, shape=(s.height, s.width, 4)).copy()
        return np.ctypeslib.as_array(s.f32, shape=(s.height, s.width, 4)).copy()
    finally:
        lib.cvr_image_free(ctypes.byref(img))


def write_image(path, image, channels=4, half=False):
    """Write (H, W, 4) (or 3) uint8 or float to .png (8-bit, `channels` 3 or 4; floats rounded by
    rule I1) or .exr (float RGBA, half=True for HALF), by the library's writers."""
    im = _InImage(image, "image")
    p = cpath(path)
    ext = os.path.splitext(os.fsdecode(p))[1].lower()
    with _lib.Context() as ctx:
        if ext == ".png":
            ctx.check(lib.cvr_image_write_png(ctx.ptr, p, im.ref, _choice(channels, {3: 3, 4: 4}, "channels")))
        elif ext == ".exr":
            ctx.check(lib.cvr_image_write_exr(ctx.ptr, p, im.ref, 1 if half else 0))
        else:
            ctx.check(lib.cvr_image_write(ctx.ptr, p, im.ref))


def _as_image(x, name):
    if isinstance(x, (str, bytes, os.PathLike)):
        return _InImage(read_image(x), name)
    return _InImage(x, name)


def diff(a, b, channels="rgb", threshold=0.0):
    """Image metrics between a and b (arrays (H, W, 4|3) uint8 or float, or paths to PNG/EXR
    files), by the library's cvr_image_metrics_channels (include/cvr/metrics.h M1-M4, S1):
    channels "rgb" (alpha left out of the overall figures, as cvr diff and the studies) or
    "rgba". float64 arrays are compared as float32 (the library's image type).

    Returns a dict: rmse, psnr, max_abs, mean_abs, over_count, over_fraction (overall, over the
    compared channels), ssim, threshold, channels, width, height, and per_channel: {"r": {...},
    "g", "b", "a"} with the same six figures for each channel."""
    n = _choice(channels, {"rgb": 3, "rgba": 4}, "channels")
    t = cdouble(threshold, "threshold")
    ia, ib = _as_image(a, "a"), _as_image(b, "b")
    m = padded(_lib.Metrics)
    with _lib.Context() as ctx:
        ctx.check(lib.cvr_image_metrics_channels(ctx.ptr, ia.ref, ib.ref, t, n, ctypes.byref(m)))
    s = m.s
    figures = ("rmse", "psnr", "max_abs", "mean_abs", "over_count", "over_fraction")

    def at(i):
        d = {f: float(getattr(s, f)[i]) for f in figures}
        d["over_count"] = int(s.over_count[i])
        return d

    out = at(4)
    out.update(ssim=float(s.ssim), threshold=float(s.threshold), channels=channels, width=int(s.width),
               height=int(s.height), per_channel={c: at(i) for i, c in enumerate("rgba")})
    return out


# ---- raster scenes -------------------------------------------------------------------------------

def raster(scene, framebuffer="u8", threads=0, name=None, limits=None):
    """Run a `cvr raster` scene (its text: size, clear, blend, tri, quad, poly, point, line,
    ...) through the emulated pipeline. Returns (image, stats) as render does."""
    text = cstr(scene, "scene")
    nm = None if name is None else cstr(name, "name")
    fbmode = _choice(framebuffer, _FB, "framebuffer")
    threads = cint(threads, "threads", 0, 256)
    st = padded(_lib.RasterStats)
    with _lib.Context(limits) as ctx:
        out = ctypes.c_void_p()
        ctx.check(lib.cvr_raster_script_run(ctx.ptr, text, nm, fbmode, threads, ctypes.byref(out), ctypes.byref(st)))
        fb = _lib.Handle("fb", out.value)
        try:
            u8 = _image_out(ctx, fb.ptr, _PIXEL_U8) if fbmode & 1 else None
            f32 = _image_out(ctx, fb.ptr, _PIXEL_F32) if fbmode & 2 else None
        finally:
            fb.destroy()
    stats = {f: int(getattr(st.s, f)) for f, _ in _lib.RasterStats._fields_}
    stats["framebuffer"] = framebuffer
    image = (u8, f32) if fbmode == 3 else (u8 if u8 is not None else f32)
    return image, stats


# ---- studies ---------------------------------------------------------------------------------------

def study_kinds():
    """The study kinds the library has."""
    return [k for k in ("methods", "precision", "blend") if _lib.HAVE_STUDY and lib.cvr_study_help(k.encode())]


def study_keys(kind):
    """The option keys of a study kind (its own, then those every kind has)."""
    _need_study()
    k = cstr(kind, "kind")
    keys, i = [], 0
    while True:
        s = lib.cvr_study_key(k, i)
        if not s:
            return keys
        keys.append(s.decode())
        i += 1


def _need_study():
    if not _lib.HAVE_STUDY:
        raise NotImplementedError("cvr.study needs a libcvr with cvr_study_create (include/cvr/study.h)")


def _study_value(key, v):
    if isinstance(v, bool):
        return "on" if v else "off"
    if key == "size" and isinstance(v, (tuple, list)) and len(v) == 2:
        return "%dx%d" % (cint(v[0], "size width"), cint(v[1], "size height"))
    if isinstance(v, (list, tuple)):
        return ",".join(_study_value(key, x) for x in v)
    if isinstance(v, os.PathLike):
        return os.fspath(v)
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _cell(text):
    if text == "":
        return None
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def study(kind, *, output=None, frame=None, limits=None, **options):
    """Run a study (include/cvr/study.h: "methods", "precision", "blend") and return its rows,
    one dict per case in case order (columns as in results.csv; numbers as int or float, text
    as str, empty as None) — or a pandas DataFrame when frame is True, or when frame is None and
    pandas can be imported (pandas is never required).

    options are the study's keys (cvr help study; study_keys(kind)) with "-" written "_":
    grid="box:5x5x5", views=6, methods=["incoherent", "tetra"], size=(64, 64), jobs=2, ...;
    lists become comma-separated, booleans on/off. output=DIR also writes results.csv, study.txt
    and the SVG plots there (cvr_study_write)."""
    _need_study()
    k = cstr(kind, "kind")
    settings = [(cstr(key.replace("_", "-"), "option"), cstr(_study_value(key, v), key))
                for key, v in options.items()]
    out_dir = None if output is None else cpath(output, "output")
    with _lib.Context(limits) as ctx:
        s = _lib.new_handle(ctx, "study", lib.cvr_study_create, ctx.ptr, k)
        try:
            for key, v in settings:
                code = lib.cvr_study_set(s.ptr, key, v)
                if code:
                    raise ctx.error(code)
            ctx.check(lib.cvr_study_run(s.ptr, None, None))
            nr, nc = lib.cvr_study_num_rows(s.ptr), lib.cvr_study_num_columns(s.ptr)
            cols = [lib.cvr_study_column(s.ptr, c).decode("utf-8", "replace") for c in range(nc)]
            rows = []
            for r in range(nr):
                row = {}
                for c in range(nc):
                    v = lib.cvr_study_value(s.ptr, r, c)
                    row[cols[c]] = _cell(v.decode("utf-8", "replace")) if v is not None else None
                rows.append(row)
            if out_dir is not None:
                ctx.check(lib.cvr_study_write(s.ptr, out_dir))
        finally:
            s.destroy()
    if frame is None:
        try:
            import pandas
        except ImportError:
            return rows
        return pandas.DataFrame(rows, columns=cols)
    if frame:
        import pandas
        return pandas.DataFrame(rows, columns=cols)
    return rows
