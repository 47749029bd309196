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
  A6  A multi-block grid (issue 31; include/cvr/multiblock.h) is a Grid too: a PLOT3D multi-grid
      file or a VTK .vtm loads every block unless block= picks one (never one block of several,
      silently: the CLI's MB7), and render/raycast draw every block as `cvr render` does a
      multi-block input (MB8 of tools/cvr/cmd_render.c: the camera fits the bounds of every
      block, the transfer function spans the scalar range of every block, the default unit
      distance is the whole grid's). What needs one grid's cells or arrays (select=, dims, xyz(),
      scalar(), iblank(), to_pyvista()) is refused with a CvrValueError that names it and says
      to use grid.blocks[b]; grid.blocks[b] is a view of block b, owned by the multi-block grid.
"""

import ctypes
import math
import os
import threading

from typing import Any, Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

PathLike = Union[str, bytes, "os.PathLike[str]", "os.PathLike[bytes]"]

from . import _lib
from ._result import RenderResult
from ._lib import CvrError, CvrValueError, CvrTypeError, lib, padded, cint, cstr, cpath, cdouble

__all__ = ["Grid", "Interface", "TransferFunction", "Camera", "render", "raycast", "diff", "raster", "study",
           "read_image", "write_image", "study_kinds", "study_keys"]

_FB = {"u8": 1, "f32": 2, "both": 3}
_PIXEL_U8, _PIXEL_F32 = 0, 1
_ORDERS = {"bfsdfs": 0, "centroid": 1}
_VARIANTS = {"additive": 0, "opacity": 1}
_FITS = {"consistent": 0, "paper": 1}
_PRODUCTS = {"round": 0, "trunc": 1}


def _choice(value, table, name):
    if value not in table:
        raise CvrValueError("cvr: %s must be one of %s, got %r" % (name, ", ".join(sorted(table)), value))
    return table[value]


def _dptr(arr):
    return arr.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def _handle_at(ctx: Any, kind: str, call: Callable[[Any], int]) -> Any:
    """call(&out) for a library call whose out-parameter is not its last, *out wrapped as a Handle
    of `kind` (raising on failure), as _lib.new_handle does for the others."""
    out = ctypes.c_void_p()
    ctx.check(call(ctypes.byref(out)))
    if not out:
        raise _lib.CvrMemoryError("CVR_ERR_NOMEM", 2, "no handle returned")
    return _lib.Handle(kind, out.value)


def _need_multiblock(what: str) -> None:
    if not _lib.HAVE_MULTIBLOCK:
        raise NotImplementedError("%s needs a libcvr with cvr_multiblock_create (include/cvr/multiblock.h); "
                                  "loaded: %s" % (what, _lib.library_path()))


class _InterfaceFields(NamedTuple):
    block_a: int
    face_a: str
    block_b: int
    face_b: str
    orientation: int
    points: int
    matched: int


class Interface(_InterfaceFields):
    """A point-matched interface between two block faces of a multi-block grid
    (cvr_mb_interface, rules MB2-MB4 of src/grid/multiblock.c), as :attr:`Grid.interfaces`
    lists them.

    Parameters
    ----------
    block_a : int
        The first block (0-based).
    face_a : str
        Its face: "-i" (i = 0), "+i" (i = ni - 1), "-j", "+j", "-k" or "+k".
    block_b : int
        The second block, >= block_a (equal for a block joined to itself, as an O-grid's seam).
    face_b : str
        Its face.
    orientation : int
        0 .. 7: bit 0 swaps face b's axes, bit 1 reverses its first, bit 2 its second.
    points : int
        The points of the face.
    matched : int
        Of them, those that coincide (within 1e-6 x the smallest nonzero edge of face a).

    Notes
    -----
    ``full`` is True when every point matches (``matched == points``); a partial interface is
    one the library's check (``cvr info``) reports. A named tuple: it unpacks, compares and
    ``_asdict()`` as one.
    """

    __slots__ = ()

    def __init__(self, block_a: int, face_a: str, block_b: int, face_b: str, orientation: int, points: int,
                 matched: int) -> None:
        super().__init__()  # the values are the tuple's (_InterfaceFields.__new__)

    @property
    def full(self) -> bool:
        """True when every point of the face coincides (matched == points)."""
        return self.matched == self.points


# ---- grids ---------------------------------------------------------------------------------------

class Grid:
    """A finalized curvilinear grid held by the library (read-only once built, rule A4).

    Build one with :meth:`from_arrays`, :meth:`load`, :meth:`plot3d`, :meth:`synthetic`,
    :meth:`from_pyvista` or :meth:`from_blocks`; ``cvr.Grid(...)`` itself is not for users. Point
    (i, j, k) is the library's point i + ni*(j + nj*k) (include/cvr/grid.h). ``close()`` (or
    ``with``) frees the library's grid at once; otherwise it goes with the object.

    Parameters
    ----------
    handle : cvr._lib.Handle
        The library's grid or multi-block grid, owned from then on (the constructors pass it;
        anything else is a :class:`cvr.CvrTypeError`).

    Notes
    -----
    A grid may hold several blocks (rule A6 of this package): a PLOT3D multi-grid file, a VTK
    ``.vtm`` or :meth:`from_blocks` give one grid of every block, which :func:`cvr.render` and
    :func:`cvr.raycast` draw whole. :attr:`num_blocks` counts them (1 for a grid of one block),
    :attr:`blocks` gives each as a Grid of its own, :attr:`interfaces` the point-matched faces
    between them. :attr:`bounds`, :attr:`scalar_range`, :attr:`num_cells` and :attr:`num_points`
    cover every block; what is one block's (:attr:`dims`, :meth:`xyz`, :meth:`scalar`,
    :meth:`iblank`, :meth:`to_pyvista`) is refused on a grid of several blocks with a
    :class:`cvr.CvrValueError` naming it: take ``grid.blocks[b]``.
    """

    def __init__(self, handle: Any) -> None:
        if not isinstance(handle, _lib.Handle):
            raise CvrTypeError("cvr.Grid: use Grid.from_arrays, Grid.plot3d or Grid.synthetic")
        self._h = handle
        self._users = 0
        self._lock = threading.Lock()
        self._parent: Optional["Grid"] = None  # a block view: the multi-block grid that owns the block
        self._index = 0
        self._mb_source = ""
        self._ifaces: "Optional[List[Interface]]" = None

    @classmethod
    def _multi(cls, h: Any, source: str) -> "Grid":
        g = cls(h)
        g._mb_source = source
        return g

    # -- construction
    @classmethod
    def from_arrays(cls, xyz: Any, scalar: "ArrayLike", iblank: "Optional[ArrayLike]" = None, *, order: str,
                    name: str = "scalar", source: str = "numpy arrays",
                    limits: Optional[Dict[str, int]] = None) -> "Grid":
        """A grid from numpy arrays (copied, rule A1).

        Parameters
        ----------
        xyz : array_like, shape (n0, n1, n2, 3), or a tuple (x, y, z) of three (n0, n1, n2) arrays
            The points' coordinates, real numbers; a tuple of three arrays is x, y and z apart
            (as numpy.meshgrid gives them).
        scalar : array_like, shape (n0, n1, n2)
            The scalar per point: real numbers or booleans (0 / 1).
        iblank : array_like or None, default None
            None (no IBLANK) or integers or booleans per point, shape (n0, n1, n2): 0 (False) is a
            hole, and the cells touching it are not drawn.
        order : {"ijk", "kji"}
            "ijk": (n0, n1, n2) = (ni, nj, nk), ``xyz[i, j, k]`` is point (i, j, k) (the order of
            ``numpy.meshgrid(..., indexing="ij")``); "kji": (nk, nj, ni), the memory order of PLOT3D
            and VTK files (i fastest). No default: a cube of points reads either way.
        name : str, default "scalar"
            The scalar's name.
        source : str, default "numpy arrays"
            What messages call the grid.
        limits : dict or None, default None
            The library's limits (``max_points``, ...).

        Notes
        -----
        Each of ni, nj, nk must be >= 2. Checked when made, as a render would check (rule G1 of
        this package): non-finite coordinates or scalars are CVR_ERR_NONFINITE, coordinates beyond
        1e100 in magnitude (the exact oracle's range, cvr/raycast.h) CVR_ERR_UNSUPPORTED, both
        :class:`cvr.CvrValueError`.
        """
        if order not in ("ijk", "kji"):
            raise CvrValueError("cvr.Grid.from_arrays: order must be 'ijk' or 'kji', got %r" % (order,))
        if isinstance(xyz, tuple) and len(xyz) == 3 and all(np.ndim(c) == 3 for c in xyz):
            parts = [np.asarray(c) for c in xyz]
            if not parts[0].shape == parts[1].shape == parts[2].shape:
                raise CvrValueError("cvr.Grid.from_arrays: x, y, z must have one shape, got %s"
                                    % ", ".join(str(c.shape) for c in parts))
            xyz = np.stack(parts, axis=-1)
        xyz = np.asarray(xyz)
        if xyz.ndim != 4 or xyz.shape[3] != 3:
            raise CvrValueError("cvr.Grid.from_arrays: xyz must have shape (n0, n1, n2, 3), got %s" % (xyz.shape,))
        if not (np.issubdtype(xyz.dtype, np.floating) or np.issubdtype(xyz.dtype, np.integer)):
            raise CvrTypeError("cvr.Grid.from_arrays: xyz must be real numbers, got dtype %s" % xyz.dtype)
        shape = xyz.shape[:3]
        scalar = np.asarray(scalar)
        if scalar.dtype == np.bool_:
            scalar = scalar.astype(np.uint8)
        if scalar.shape != shape:
            raise CvrValueError("cvr.Grid.from_arrays: scalar must have shape %s (as xyz), got %s" % (shape, scalar.shape))
        if not (np.issubdtype(scalar.dtype, np.floating) or np.issubdtype(scalar.dtype, np.integer)):
            raise CvrTypeError("cvr.Grid.from_arrays: scalar must be real numbers, got dtype %s" % scalar.dtype)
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
                raise CvrValueError("cvr.Grid.from_arrays: iblank must have shape %s (as xyz), got %s" % (shape, iblank.shape))
            if not (np.issubdtype(iblank.dtype, np.integer) or iblank.dtype == np.bool_):
                raise CvrTypeError("cvr.Grid.from_arrays: iblank must be integers, got dtype %s" % iblank.dtype)
            if iblank.size and (iblank.min() < -2 ** 31 or iblank.max() > 2 ** 31 - 1):
                raise CvrValueError("cvr.Grid.from_arrays: iblank values must fit int32")
            ib = np.ascontiguousarray(iblank.transpose(2, 1, 0) if order == "ijk" else iblank, dtype=np.int32)
        for n, what in ((ni, "ni"), (nj, "nj"), (nk, "nk")):
            cint(n, what)
        big = np.isfinite(pts) & (np.abs(pts) > 1e100)  # G1: the oracle's range (raycast.c); NaN, inf: the library's check
        if big.any():
            at = int(np.argmax(big.reshape(-1)) // 3)
            raise CvrValueError("CVR_ERR_UNSUPPORTED", None, "%s: point %d has coordinate %g, beyond the 1e100 the "
                                "exact ray predicates allow" % (source, at, pts.reshape(-1)[np.argmax(big.reshape(-1))]))
        bname, bsource = cstr(name, "name"), cstr(source, "source")
        with _lib.Context(limits) as ctx:
            h = _lib.new_handle(ctx, "grid", lib.cvr_grid_create, ctx.ptr, ni, nj, nk)
            try:
                g = h.ptr
                n = lib.cvr_grid_num_points(g)
                if n != ni * nj * nk:  # cannot happen; never copy past the library's arrays
                    raise CvrValueError("CVR_ERR_DIMS", 6, "grid of %d points for %dx%dx%d" % (n, ni, nj, nk))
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
    def plot3d(cls, xyz_path: "PathLike", q_path: "Optional[PathLike]" = None, function: int = 100, *,
               gamma: float = 1.4, gas_r: float = 1.0, block: Optional[int] = None, byte_order: Optional[str] = None,
               real_size: Optional[int] = None, record_markers: Optional[bool] = None,
               iblank: Optional[bool] = None, multi_grid: Optional[bool] = None,
               limits: Optional[Dict[str, int]] = None) -> "Grid":
        """A grid from PLOT3D files (cvr_plot3d_load).

        Parameters
        ----------
        xyz_path : str or os.PathLike
            The XYZ (grid) file.
        q_path : str, os.PathLike or None, default None
            The Q (solution) file; None: no scalar.
        function : int, default 100
            The Q function made the scalar: 100 density, 110 pressure, 111 pressure coefficient,
            112 Mach number, 113 sound speed, 120 temperature, 130 enthalpy, 140 internal energy,
            144 kinetic energy, 153 velocity magnitude (``cvr help info``).
        gamma, gas_r : float, default 1.4, 1.0
            The ratio of specific heats and the gas constant of the derived functions.
        block : int or None, default None
            The block (0-based) of a multi-grid file to read alone; None: every block of a
            multi-grid file (a grid of :attr:`num_blocks` blocks, rule A6), the grid of a
            single-grid file.
        byte_order : {None, "big", "little"}, default None
            None: detected.
        real_size : {None, 4, 8}, default None
            Bytes per real; None: detected.
        record_markers, iblank, multi_grid : bool or None, default None
            Fortran record markers, an IBLANK array, a multi-grid file; None: detected.
        limits : dict or None, default None
            The library's limits.

        Raises
        ------
        CvrFileNotFoundError
            A file that is not there (also ``FileNotFoundError``).
        CvrValueError
            A bad file: CVR_ERR_TRUNCATED, _FORMAT, _DIMS, _NONFINITE, _MISMATCH, ...
        """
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
        s.block = 0 if block is None else cint(block, "block", 0)
        s.function = cint(function, "function", 0)
        s.gamma = cdouble(gamma, "gamma")
        s.gas_r = cdouble(gas_r, "gas_r")
        x = cpath(xyz_path, "xyz_path")
        q = None if q_path is None else cpath(q_path, "q_path")
        with _lib.Context(limits) as ctx:
            ctx.inputs = (x, q)
            if block is not None or not _lib.HAVE_MULTIBLOCK:
                h = _lib.new_handle(ctx, "grid", lib.cvr_plot3d_load, ctx.ptr, x, q, ctypes.byref(o))
                return cls(h)
            # A6: block 0 first, as a single-grid file always read; a file of several grids is
            # then read whole (block 0 twice: the price of a single-grid file read unchanged)
            lay = padded(_lib.Plot3dLayout)
            h = _handle_at(ctx, "grid", lambda out: lib.cvr_plot3d_load_ex(ctx.ptr, x, q, ctypes.byref(o), out,
                                                                            ctypes.byref(lay), None))
            if lay.s.ngrids <= 1:
                return cls(h)
            h.destroy()
            m = _handle_at(ctx, "multiblock", lambda out: lib.cvr_multiblock_load_plot3d(ctx.ptr, x, q, ctypes.byref(o),
                                                                                          out, None, None))
        return cls._multi(m, os.fsdecode(x))

    @classmethod
    def load(cls, path: "PathLike", array: Union[str, int, None] = None, *, q_path: "Optional[PathLike]" = None,
             limits: Optional[Dict[str, int]] = None, **plot3d_options: Any) -> "Grid":
        """A grid from a file, its format told by the content: a VTK structured grid (legacy
        ``.vtk`` or XML ``.vts``, through cvr_vtk_load), a VTK multi-block file (``.vtm`` of
        ``.vts`` / ``.pvts`` blocks, every block: cvr_multiblock_load_vtm, rule A6) or a PLOT3D
        XYZ file (every block of a multi-grid file unless ``block=`` picks one).

        Parameters
        ----------
        path : str or os.PathLike
            The file (VTK), or the PLOT3D XYZ file.
        array : str, int or None, default None
            VTK: the point array to render, "NAME", "NAME:magnitude" or "NAME:C" (cvr/vtk.h; None:
            the first 1-component array that is not a blanking array; a .vtm: in every block). PLOT3D: the Q function, a
            number (100 density, ...) or its name ("density"); None: 100.
        q_path : str, os.PathLike or None, default None
            PLOT3D: the Q file (None: no scalar).
        limits : dict or None, default None
            The library's limits.
        **plot3d_options
            PLOT3D: the keywords of :meth:`plot3d` (byte_order, real_size, block, ...).

        Notes
        -----
        Blanking comes along: VTK's IBLANK, vtkGhostType or vtkValidPointMask (rule K1 of
        src/grid/vtk.c), PLOT3D's IBLANK.
        """
        b = cpath(path)
        try:
            with open(b, "rb") as f:
                head = f.read(1024)
        except FileNotFoundError:
            raise _lib.CvrFileNotFoundError("CVR_ERR_IO", None, "%s: cannot open: No such file or directory"
                                            % os.fsdecode(b), os.fsdecode(b)) from None
        except OSError as e:
            raise _lib.CvrOSError("CVR_ERR_IO", None, "%s: cannot open: %s" % (os.fsdecode(b), e.strerror),
                                  os.fsdecode(b)) from None
        is_vtm = _lib.HAVE_MULTIBLOCK and lib.cvr_vtm_detect(head, len(head)) != 0
        is_vtk = is_vtm or (hasattr(lib, "cvr_vtk_detect") and lib.cvr_vtk_detect(head, len(head)) != 0)
        if is_vtm:  # A6: every block of a vtkMultiBlockDataSet (cvr_multiblock_load_vtm, MV1-MV4)
            if q_path is not None or plot3d_options:
                raise CvrValueError("cvr.Grid.load: %s is a VTK multi-block file (.vtm); q_path and PLOT3D options "
                                    "do not apply" % os.fsdecode(b))
            ab = None if array is None else cstr(str(array), "array")
            with _lib.Context(limits) as ctx:
                ctx.inputs = (b,)
                m = _lib.new_handle(ctx, "multiblock", lib.cvr_multiblock_load_vtm, ctx.ptr, b, ab)
            return cls._multi(m, os.fsdecode(b))
        if is_vtk:
            if q_path is not None or plot3d_options:
                raise CvrValueError("cvr.Grid.load: %s is a VTK file; q_path and PLOT3D options do not apply"
                                    % os.fsdecode(b))
            ab = None if array is None else cstr(str(array), "array")
            with _lib.Context(limits) as ctx:
                ctx.inputs = (b,)
                h = _lib.new_handle(ctx, "grid", lib.cvr_vtk_load, ctx.ptr, b, ab)
            return cls(h)
        function = 100
        if isinstance(array, str):
            names = {lib.cvr_q_function_name(i).decode(): i for i in range(100, 200) if lib.cvr_q_function_name(i)}
            if array not in names:
                raise CvrValueError("cvr.Grid.load: %r is not a PLOT3D Q function; known: %s"
                                    % (array, ", ".join(sorted(names))))
            function = names[array]
        elif array is not None:
            function = cint(array, "array")
        return cls.plot3d(path, q_path, function, limits=limits, **plot3d_options)

    @classmethod
    def synthetic(cls, spec: str, limits: Optional[Dict[str, int]] = None) -> "Grid":
        """A built-in synthetic grid.

        Parameters
        ----------
        spec : str
            "NAME" or "NAME:NIxNJxNK": box, warped, ogrid, graded, degenerate, degenerate-bad
            (include/cvr/synthetic.h gives the formulas).
        limits : dict or None, default None
            The library's limits.
        """
        b = cstr(spec, "spec")
        with _lib.Context(limits) as ctx:
            h = _lib.new_handle(ctx, "grid", lib.cvr_grid_synthetic, ctx.ptr, b)
        return cls(h)

    @classmethod
    def from_blocks(cls, blocks: Sequence["Grid"], *, source: str = "blocks",
                    limits: Optional[Dict[str, int]] = None) -> "Grid":
        """A multi-block grid of copies of the given grids, block b the b-th (rule A6).

        Parameters
        ----------
        blocks : sequence of Grid
            The blocks, at least one (at most 4096, CVR_MULTIBLOCK_MAX_BLOCKS); each copied whole
            (cvr_grid_extract of its full range: points, scalar, IBLANK, hidden cells, Q), so the
            grids stay the caller's and may be closed. A grid of several blocks gives each.
        source : str, default "blocks"
            What :attr:`source` and ``repr`` call the grid.
        limits : dict or None, default None
            The library's limits while copying (``max_points``, ...).

        Notes
        -----
        Blocks that share a face point for point (within 1e-6 of the face's smallest edge) render
        as the one grid they were cut from (docs/python.md, "Multi-block grids").
        """
        _need_multiblock("cvr.Grid.from_blocks")
        if isinstance(blocks, Grid):
            raise CvrTypeError("cvr.Grid.from_blocks: blocks must be a sequence of cvr.Grid, got one Grid")
        items = []
        for g in blocks:
            if not isinstance(g, Grid):
                raise CvrTypeError("cvr.Grid.from_blocks: every block must be a cvr.Grid, got %r" % type(g).__name__)
            items.extend(g.blocks)
        if not items:
            raise CvrValueError("cvr.Grid.from_blocks: no blocks")
        src = cstr(source, "source").decode("utf-8")
        with _lib.Context(limits) as ctx:
            m = _lib.new_handle(ctx, "multiblock", lib.cvr_multiblock_create, ctx.ptr)
            try:
                for g in items:
                    gp = g._acquire()
                    try:
                        ni, nj, nk = g.dims
                        lo, hi = (ctypes.c_int * 3)(0, 0, 0), (ctypes.c_int * 3)(ni - 1, nj - 1, nk - 1)
                        out = ctypes.c_void_p()
                        ctx.check(lib.cvr_grid_extract(ctx.ptr, gp, lo, hi, ctypes.byref(out)))
                    finally:
                        g._release()
                    ctx.check(lib.cvr_multiblock_add(ctx.ptr, m.ptr, out))  # owns the copy, also on failure
            except BaseException:
                m.destroy()
                raise
        return cls._multi(m, src)

    @classmethod
    def from_pyvista(cls, grid: Any, array: Optional[str] = None, *,
                     limits: Optional[Dict[str, int]] = None) -> "Grid":
        """A grid from a ``pyvista.StructuredGrid`` (PyVista is optional; this needs it only as the
        object passed), copied.

        Parameters
        ----------
        grid : pyvista.StructuredGrid
            Its points (VTK order, i fastest) and dimensions.
        array : str or None, default None
            The point array to render; None: the active scalars, else the first 1-component point
            array that is not a blanking array (IBLANK, vtkGhostType, vtkValidPointMask).
        limits : dict or None, default None
            The library's limits.

        Notes
        -----
        Blanking as cvr_vtk_load reads it (rule K1 of src/grid/vtk.c): an "IBLANK" point array as
        it is, else vtkGhostType's HIDDENPOINT bit (2; ``grid.hide_points``) gives IBLANK 0, else
        vtkValidPointMask 0 gives IBLANK 0.
        """
        dims = tuple(int(d) for d in getattr(grid, "dimensions", ()))
        if len(dims) != 3 or not hasattr(grid, "points") or not hasattr(grid, "point_data"):
            raise CvrTypeError("cvr.Grid.from_pyvista: expected a pyvista.StructuredGrid, got %r" % type(grid).__name__)
        ni, nj, nk = dims
        pts = np.asarray(grid.points, dtype=np.float64).reshape(nk, nj, ni, 3)
        pd = grid.point_data
        blanking = ("IBLANK", "vtkGhostType", "vtkValidPointMask")
        if array is None:
            active = getattr(grid, "active_scalars_name", None)
            if active and active in pd and active not in blanking and np.ndim(pd[active]) == 1:
                array = active
            else:
                array = next((k for k in pd.keys() if k not in blanking and np.ndim(pd[k]) == 1), None)
        if array is None:
            scalar, name = np.zeros((nk, nj, ni)), "none"
        else:
            if array not in pd:
                raise CvrValueError("cvr.Grid.from_pyvista: no point array %r (there are: %s)"
                                    % (array, ", ".join(pd.keys()) or "none"))
            v = np.asarray(pd[array])
            if v.ndim != 1:
                raise CvrValueError("cvr.Grid.from_pyvista: point array %r has %d components; pick one "
                                    "(grid.point_data[%r][:, c]) or its magnitude first" % (array, v.shape[1], array))
            scalar, name = v.reshape(nk, nj, ni), array
        ib = None
        if "IBLANK" in pd:
            ib = np.asarray(pd["IBLANK"]).reshape(nk, nj, ni)
        elif "vtkGhostType" in pd:
            ib = ((np.asarray(pd["vtkGhostType"]).astype(np.int64) & 2) == 0).astype(np.int32).reshape(nk, nj, ni)
        elif "vtkValidPointMask" in pd:
            ib = (np.asarray(pd["vtkValidPointMask"]) != 0).astype(np.int32).reshape(nk, nj, ni)
        return cls.from_arrays(pts, scalar, ib, order="kji", name=name, source="pyvista.StructuredGrid",
                               limits=limits)

    def to_pyvista(self) -> Any:
        """A ``pyvista.StructuredGrid`` of this grid (needs PyVista: pip install pyvista).

        Its point data: the scalar under the grid's scalar name (active), and where the grid has
        IBLANK, "IBLANK" (int32, as it is) and "vtkGhostType" (uint8, HIDDENPOINT where IBLANK is
        0: ParaView and PyVista blank the same points), as cvr_vts_write writes a .vts.
        """
        self._one("to_pyvista")
        try:
            import pyvista
        except ImportError:
            raise ImportError("cvr.Grid.to_pyvista needs PyVista: pip install pyvista") from None
        ni, nj, nk = self.dims
        xyz = self.xyz("kji").reshape(-1, 3)
        sg = pyvista.StructuredGrid()
        sg.points = xyz
        sg.dimensions = (ni, nj, nk)
        name = self.scalar_name or "scalar"
        sg.point_data[name] = self.scalar("kji").reshape(-1)
        ib = self.iblank("kji")
        if ib is not None:
            flat = ib.reshape(-1).astype(np.int32)
            sg.point_data["IBLANK"] = flat
            sg.point_data["vtkGhostType"] = np.where(flat == 0, 2, 0).astype(np.uint8)
        sg.set_active_scalars(name)
        return sg

    # -- lifetime
    def _acquire(self):
        """The library's pointer (a cvr_grid, or a cvr_multiblock: _is_multi), counted in use."""
        if self._parent is not None:  # a block view: the multi-block grid is what is in use
            mp = self._parent._acquire()
            return lib.cvr_multiblock_block(mp, self._index)
        with self._lock:
            if self._h.ptr is None:
                raise CvrValueError("cvr.Grid: the grid is closed")
            self._users += 1
            return self._h.ptr

    def _release(self):
        if self._parent is not None:
            self._parent._release()
            return
        with self._lock:
            self._users -= 1

    def close(self) -> None:
        """Free the library's grid now (also done when the object is collected); a block of
        :attr:`blocks` frees nothing (its multi-block grid owns it)."""
        if self._parent is not None:
            return
        with self._lock:
            if self._users:
                raise RuntimeError("cvr.Grid.close: the grid is in use by a render in another thread")
            self._h.destroy()

    def __enter__(self) -> "Grid":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    @property
    def _is_multi(self) -> bool:
        return self._parent is None and self._h.kind == "multiblock"

    @property
    def _ptr(self):
        """The library's pointer: a cvr_grid, or for a grid of several blocks its cvr_multiblock."""
        if self._parent is not None:
            return lib.cvr_multiblock_block(self._parent._ptr, self._index)
        if self._h.ptr is None:
            raise CvrValueError("cvr.Grid: the grid is closed")
        return self._h.ptr

    def _one(self, what: str) -> Any:
        """A6: the cvr_grid of a one-block grid; for several blocks, the refusal naming `what`."""
        p = self._ptr
        if self._is_multi:
            raise CvrValueError("cvr.Grid.%s: the grid is multi-block (%d blocks, %s) and %s is one block's; use "
                                "grid.blocks[b].%s" % (what, self.num_blocks, self._mb_source, what, what))
        return p

    def _block_ptrs(self) -> List[Any]:
        p = self._ptr
        if not self._is_multi:
            return [p]
        return [lib.cvr_multiblock_block(p, b) for b in range(lib.cvr_multiblock_num_blocks(p))]

    # -- what it is
    @property
    def num_blocks(self) -> int:
        """The blocks of the grid: several for a multi-block grid (rule A6), else 1."""
        p = self._ptr
        return lib.cvr_multiblock_num_blocks(p) if self._is_multi else 1

    @property
    def blocks(self) -> Tuple["Grid", ...]:
        """Each block as a Grid, block b the b-th: ``(self,)`` for a grid of one block; for a
        multi-block grid views owned by it (read-only, valid while it is open; ``close()`` on a
        view frees nothing)."""
        p = self._ptr
        if not self._is_multi:
            return (self,)
        views = []
        for b in range(lib.cvr_multiblock_num_blocks(p)):
            v = Grid.__new__(Grid)
            v._h, v._users, v._lock = self._h, 0, threading.Lock()
            v._parent, v._index, v._mb_source, v._ifaces = self, b, "", None
            views.append(v)
        return tuple(views)

    @property
    def interfaces(self) -> List[Interface]:
        """The point-matched interfaces between block faces (a block joined to itself, as an
        O-grid's seam, included), in order of (block_a, face_a, block_b, face_b), as
        :class:`cvr.Interface` records (cvr_multiblock_find_interfaces; found once, on first use).
        A grid of one block lists its own seams."""
        _need_multiblock("cvr.Grid.interfaces")
        if self._parent is not None:
            return self._parent._iface_of_block(self._index)
        with self._lock:
            if self._ifaces is not None:
                return list(self._ifaces)
        p = self._acquire()
        try:
            with _lib.Context() as ctx:
                if self._is_multi:
                    with self._lock:  # the one mutation of a multi-block grid; draws do not read it
                        ctx.check(lib.cvr_multiblock_find_interfaces(ctx.ptr, p))
                        found = _interfaces_of(p)
                else:  # a one-block multi-block grid of a copy of this grid
                    m = _lib.new_handle(ctx, "multiblock", lib.cvr_multiblock_create, ctx.ptr)
                    try:
                        ni, nj, nk = self.dims
                        lo, hi = (ctypes.c_int * 3)(0, 0, 0), (ctypes.c_int * 3)(ni - 1, nj - 1, nk - 1)
                        out = ctypes.c_void_p()
                        ctx.check(lib.cvr_grid_extract(ctx.ptr, p, lo, hi, ctypes.byref(out)))
                        ctx.check(lib.cvr_multiblock_add(ctx.ptr, m.ptr, out))
                        ctx.check(lib.cvr_multiblock_find_interfaces(ctx.ptr, m.ptr))
                        found = _interfaces_of(m.ptr)
                    finally:
                        m.destroy()
        finally:
            self._release()
        with self._lock:
            self._ifaces = found
        return list(found)

    def _iface_of_block(self, b: int) -> List[Interface]:
        """A block view's interfaces: those of its multi-block grid joining it to itself, renumbered
        block 0 (as the block alone has them)."""
        return [f._replace(block_a=0, block_b=0) for f in self.interfaces if f.block_a == b and f.block_b == b]

    @property
    def dims(self) -> Tuple[int, int, int]:
        """(ni, nj, nk); one block's (refused for several blocks: ``grid.blocks[b].dims``)."""
        a, b, c = ctypes.c_int(), ctypes.c_int(), ctypes.c_int()
        lib.cvr_grid_dims(self._one("dims"), ctypes.byref(a), ctypes.byref(b), ctypes.byref(c))
        return a.value, b.value, c.value

    @property
    def num_points(self) -> int:
        """ni * nj * nk, summed over the blocks."""
        return sum(lib.cvr_grid_num_points(g) for g in self._block_ptrs())

    @property
    def num_cells(self) -> int:
        """(ni - 1) * (nj - 1) * (nk - 1), summed over the blocks."""
        p = self._ptr
        return lib.cvr_multiblock_num_cells(p) if self._is_multi else lib.cvr_grid_num_cells(p)

    @property
    def bounds(self) -> Tuple[Tuple[float, float, float], Tuple[float, float, float]]:
        """((xmin, ymin, zmin), (xmax, ymax, zmax)) over all points (of every block)."""
        lo, hi = (ctypes.c_double * 3)(), (ctypes.c_double * 3)()
        p = self._ptr
        (lib.cvr_multiblock_bounds if self._is_multi else lib.cvr_grid_bounds)(p, lo, hi)
        return tuple(lo), tuple(hi)

    @property
    def scalar_range(self) -> Tuple[float, float]:
        """(min, max) of the scalar over the points of unblanked cells (of every block)."""
        a, b = ctypes.c_double(), ctypes.c_double()
        p = self._ptr
        (lib.cvr_multiblock_scalar_range if self._is_multi else lib.cvr_grid_scalar_range)(p, ctypes.byref(a),
                                                                                            ctypes.byref(b))
        return a.value, b.value

    @property
    def scalar_name(self) -> str:
        """The scalar's name ("density", a VTK array's name, ...); a multi-block grid's: its
        first block's."""
        return lib.cvr_grid_scalar_name(self._block_ptrs()[0]).decode("utf-8", "replace")

    @property
    def source(self) -> str:
        """Where the grid came from (a file name, "numpy arrays", a synthetic spec; a block of a
        PLOT3D multi-grid file "FILE (block b)")."""
        p = self._ptr
        if self._is_multi:
            return self._mb_source
        return lib.cvr_grid_source(p).decode("utf-8", "replace")

    @property
    def function(self) -> int:
        """The PLOT3D function number of the scalar (0 when not derived from Q); a multi-block
        grid's: its first block's."""
        return lib.cvr_grid_function(self._block_ptrs()[0])

    def _shape(self, order):
        ni, nj, nk = self.dims
        if order == "ijk":
            return (ni, nj, nk)
        if order == "kji":
            return (nk, nj, ni)
        raise CvrValueError("cvr.Grid: order must be 'ijk' or 'kji', got %r" % (order,))

    def xyz(self, order: str = "ijk") -> "NDArray[np.float64]":
        """A copy of the coordinates, float64.

        Parameters
        ----------
        order : {"ijk", "kji"}, default "ijk"
            "ijk": shape (ni, nj, nk, 3), ``xyz[i, j, k]`` is point (i, j, k); "kji": shape
            (nk, nj, ni, 3), the memory order of PLOT3D and VTK (i fastest). As
            :meth:`from_arrays` takes them.
        """
        self._one("xyz")
        ni, nj, nk = self.dims
        self._shape(order)
        a = np.ctypeslib.as_array(lib.cvr_grid_xyz_const(self._one("xyz")), shape=(nk, nj, ni, 3)).copy()
        return np.ascontiguousarray(a.transpose(2, 1, 0, 3)) if order == "ijk" else a

    def scalar(self, order: str = "ijk") -> "NDArray[np.float64]":
        """A copy of the active scalar, float64.

        Parameters
        ----------
        order : {"ijk", "kji"}, default "ijk"
            "ijk": shape (ni, nj, nk); "kji": shape (nk, nj, ni) (i fastest).
        """
        self._one("scalar")
        ni, nj, nk = self.dims
        self._shape(order)
        a = np.ctypeslib.as_array(lib.cvr_grid_scalar_const(self._one("scalar")), shape=(nk, nj, ni)).copy()
        return np.ascontiguousarray(a.transpose(2, 1, 0)) if order == "ijk" else a

    def iblank(self, order: str = "ijk") -> "Optional[NDArray[np.int32]]":
        """A copy of IBLANK (int32; 0 a hole), or None when the grid has none.

        Parameters
        ----------
        order : {"ijk", "kji"}, default "ijk"
            "ijk": shape (ni, nj, nk); "kji": shape (nk, nj, ni) (i fastest).
        """
        self._one("iblank")
        ni, nj, nk = self.dims
        self._shape(order)
        p = lib.cvr_grid_iblank(self._one("iblank"))
        if not p:
            return None
        a = np.ctypeslib.as_array(p, shape=(nk, nj, ni)).copy()
        return np.ascontiguousarray(a.transpose(2, 1, 0)) if order == "ijk" else a

    def default_unit_distance(self) -> float:
        """The grid's default unit distance: its bounding-box diagonal / 8 (of every block)."""
        p = self._ptr
        if not self._is_multi:
            return lib.cvr_renderer_default_unit_distance(p)
        lo, hi = self.bounds  # MBO5 of src/methods/renderer_multiblock.c, the same operations in order
        d2 = 0.0
        for a in range(3):
            d2 += (hi[a] - lo[a]) * (hi[a] - lo[a])
        d = math.sqrt(d2) / 8.0
        return d if d > 0.0 and math.isfinite(d) else 1.0

    def __repr__(self):
        if self._parent is None and self._h.ptr is None:
            return "<cvr.Grid closed>"
        if self._is_multi:
            return "<cvr.Grid %s, %d blocks, %d cells, scalar %r>" % (self.source, self.num_blocks, self.num_cells,
                                                                      self.scalar_name)
        return "<cvr.Grid %s %dx%dx%d, scalar %r>" % ((self.source,) + self.dims + (self.scalar_name,))


def _interfaces_of(mp: Any) -> List[Interface]:
    out = []
    rec = padded(_lib.MbInterface)
    for i in range(lib.cvr_multiblock_num_interfaces(mp)):
        if lib.cvr_multiblock_interface(mp, i, ctypes.byref(rec)) != 0:
            break
        f = rec.s
        out.append(Interface(int(f.block_a), lib.cvr_mb_face_name(f.face_a).decode(), int(f.block_b),
                             lib.cvr_mb_face_name(f.face_b).decode(), int(f.orientation), int(f.points), int(f.matched)))
    return out


def _grid(g):
    if not isinstance(g, Grid):
        raise CvrTypeError("cvr: expected a cvr.Grid, got %r" % type(g).__name__)
    return g


# ---- transfer functions --------------------------------------------------------------------------

class TransferFunction:
    """A piecewise-linear transfer function: points (s, r, g, b, opacity), sorted by s.

    Parameters
    ----------
    points : array_like, shape (n, 5)
        Rows s, r, g, b, opacity (n >= 1): colours in [0, 1], opacity >= 0 the extinction per unit
        distance (cvr/transfer.h); all finite.
    normalized : bool, default True
        True: s in [0, 1], mapped onto the grid's scalar range at each render (then every s
        must lie in [0, 1]); False: s are absolute scalar values.

    Notes
    -----
    Checked when made (rule T8 of this package): a value the library or a render would refuse
    raises :class:`cvr.CvrValueError` at once. Files and text go through separate constructors,
    never guessed: :meth:`load` (a path), :meth:`parse` (text), :meth:`from_colormap` (a colour
    map), :meth:`default`. Holds no library handle: every render makes its own (rule A4).
    """

    def __init__(self, points: "ArrayLike", normalized: bool = True) -> None:
        pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64))  # held until the copy is made (A1)
        if pts.ndim != 2 or pts.shape[1] != 5 or pts.shape[0] < 1:
            raise CvrValueError("cvr.TransferFunction: points must have shape (n, 5): s, r, g, b, opacity; got %s"
                                % (pts.shape,))
        if not np.isfinite(pts).all():
            raise CvrValueError("CVR_ERR_ARG", None, "cvr.TransferFunction: points must be finite")
        if ((pts[:, 1:4] < 0) | (pts[:, 1:4] > 1)).any():
            raise CvrValueError("CVR_ERR_ARG", None, "cvr.TransferFunction: r, g, b must be in [0, 1]")
        if (pts[:, 4] < 0).any():
            raise CvrValueError("CVR_ERR_ARG", None, "cvr.TransferFunction: opacity must be >= 0")
        if normalized and ((pts[:, 0] < 0) | (pts[:, 0] > 1)).any():
            raise CvrValueError("CVR_ERR_ARG", None, "cvr.TransferFunction: a normalized function's s must be in [0, 1] (got %g .. %g); "
                                "pass normalized=False for absolute scalar values" % (pts[:, 0].min(), pts[:, 0].max()))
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
    def load(cls, path: "PathLike", preset: Optional[str] = None, *,
             limits: Optional[Dict[str, int]] = None) -> "TransferFunction":
        """Read a transfer function file: cvr's text format (docs/formats.md, ``cvr render --tf``) or
        a ParaView colour-map preset file (JSON, told by a ``.json`` name or a first ``[``/``{``).

        Parameters
        ----------
        path : str or os.PathLike
            The file.
        preset : str or None, default None
            The Name of the preset to take from a ParaView file of several; None: the file's only one.
        limits : dict or None, default None
            The library's limits (``max_file_bytes``, ...), docs/reliability.md.

        Raises
        ------
        CvrFileNotFoundError
            The file is not there (also ``FileNotFoundError``).
        CvrValueError
            A parse error (the message names the line), or a preset that is not in the file (the
            message lists those that are).
        """
        b = cpath(path)
        if preset is not None and not hasattr(lib, "cvr_tf_load_preset"):
            raise NotImplementedError("cvr.TransferFunction.load: preset= needs a libcvr with cvr_tf_load_preset")
        pb = None if preset is None else cstr(preset, "preset")
        tf = cls.__new__(cls)

        def make(ctx: Any) -> Any:
            ctx.inputs = (b,)
            if pb is None:
                return _lib.new_handle(ctx, "tf", lib.cvr_tf_load, ctx.ptr, b)
            return _lib.new_handle(ctx, "tf", lib.cvr_tf_load_preset, ctx.ptr, b, pb)

        tf._set_from(make, limits=limits)
        return tf

    @classmethod
    def parse(cls, text: Union[str, bytes], name: Optional[str] = None, *, preset: Optional[str] = None,
              limits: Optional[Dict[str, int]] = None) -> "TransferFunction":
        """Parse the text of a transfer function file (cvr's format, or a ParaView preset's JSON when
        the text starts with ``[`` or ``{``).

        Parameters
        ----------
        text : str or bytes
            The file's contents.
        name : str or None, default None
            The name messages give it (default "transfer function").
        preset : str or None, default None
            JSON: the preset's Name, where the text holds several.
        limits : dict or None, default None
            The library's limits.
        """
        t = cstr(text, "text")
        n = cstr(name if name is not None else "transfer function", "name")
        pb = None if preset is None else cstr(preset, "preset")
        tf = cls.__new__(cls)
        if t.lstrip()[:1] in (b"[", b"{") and hasattr(lib, "cvr_tf_parse_preset"):
            tf._set_from(lambda ctx: _lib.new_handle(ctx, "tf", lib.cvr_tf_parse_preset, ctx.ptr, t, len(t), n, pb),
                         limits=limits)
        else:
            if pb is not None:
                raise CvrValueError("cvr.TransferFunction.parse: preset= applies to a ParaView preset's JSON text")
            tf._set_from(lambda ctx: _lib.new_handle(ctx, "tf", lib.cvr_tf_parse, ctx.ptr, t, n), limits=limits)
        return tf

    @classmethod
    def from_colormap(cls, cmap: Any, opacity: Union[float, "ArrayLike", Callable[[Any], Any], None] = None, *,
                      n: int = 256, presets: "Optional[PathLike]" = None,
                      limits: Optional[Dict[str, int]] = None) -> "TransferFunction":
        """A normalized transfer function from a colour map: matplotlib's, a ParaView preset's, or
        an array of colours.

        Parameters
        ----------
        cmap : str, matplotlib.colors.Colormap or array_like
            Which colour map (rule T10 of this package: told by the form, never guessed):
            ``"paraview:NAME"`` is the ParaView preset of that Name ("paraview:Cool to Warm",
            "paraview:Viridis (matplotlib)"), read by the library (cvr_tf_parse_preset, the rules
            of docs/formats.md "ParaView colour maps") from the presets file that ships in the
            package (ParaView 6.0.1's ``ColorMaps.json``, its licence beside it:
            ``cvr/data/PARAVIEW-LICENSE.txt``) or from ``presets``; any other str is the name of
            a colour map in matplotlib's registry ("viridis"), as is a Colormap (matplotlib is
            needed only for these two and is optional); an (m, 3) or (m, 4) array of RGB(A) in
            [0, 1] is taken as the colours of a ListedColormap, without matplotlib.
        opacity : float, array_like, callable or None, default None
            The extinction per unit distance: a number (constant), m values spread evenly over
            [0, 1] (interpolated), a function of s in [0, 1] (numpy in and out), or None: rising
            linearly 0 .. 1 as cvr's default function, and for a ParaView preset the preset's own
            opacity (its ``Points``, else that same ramp: rule PV5 of src/view/tf_paraview.c).
            Given for a ParaView preset, it replaces the preset's opacity at the preset's points
            and at its own positions (an array's m, a function's n), the colours there
            interpolated linearly between the preset's points; refused for an absolute preset
            (a categorical one), whose s is not in [0, 1].
        n : int, default 256
            Points sampled from a continuous matplotlib colour map (a listed one gives its own
            colours), and positions at which a function ``opacity`` is sampled for a ParaView
            preset; 2 .. 65536.
        presets : str, os.PathLike or None, default None
            A ParaView presets file (JSON, as ParaView exports it) to take ``"paraview:NAME"`` from
            instead of the package's own; given, ``cmap`` must be a ParaView preset name (with or
            without the ``paraview:`` prefix).
        limits : dict or None, default None
            The library's limits while the presets file is read (``max_file_bytes``, ...).

        Raises
        ------
        CvrValueError
            No such colour map or preset (the library's message lists the presets of the file),
            a refused preset (Lab/CIEDE2000, categorical without Annotations), a bad opacity.
        CvrFileNotFoundError
            ``presets`` is not there, or the package holds no presets file (a checkout without
            tests/data, an install without its data).
        """
        n = cint(n, "n", 2, 1 << 16)
        name = cmap.decode() if isinstance(cmap, bytes) else cmap
        if presets is not None or (isinstance(name, str) and name.startswith(_PARAVIEW_PREFIX)):
            if not isinstance(name, str):
                raise CvrTypeError("cvr.TransferFunction.from_colormap: with presets= the colour map must be a "
                                   "ParaView preset's name, got %r" % type(cmap).__name__)
            return cls._from_paraview(name[len(_PARAVIEW_PREFIX):] if name.startswith(_PARAVIEW_PREFIX) else name,
                                      opacity, n, presets, limits)
        if isinstance(cmap, (str, bytes)) or hasattr(cmap, "N") and callable(cmap):
            colours = _colormap_colours(cmap, n)
        else:
            colours = np.asarray(cmap, dtype=np.float64)
            if colours.ndim != 2 or colours.shape[1] not in (3, 4) or colours.shape[0] < 2:
                raise CvrValueError("cvr.TransferFunction.from_colormap: colours must have shape (m, 3) or (m, 4), "
                                    "m >= 2; got %s" % (colours.shape,))
        s = np.linspace(0.0, 1.0, colours.shape[0])
        op = s.copy() if opacity is None else _opacity_at(opacity, s)
        pts = np.column_stack([s, colours[:, :3], op])
        return cls(pts, normalized=True)

    @classmethod
    def _from_paraview(cls, name: str, opacity: Any, n: int, presets: Any, limits: Any) -> "TransferFunction":
        """T10: a ParaView preset by Name from the package's presets file or ``presets``."""
        path = _paraview_presets_file(presets)
        nb = cstr(name, "preset")
        tf = cls.__new__(cls)

        def make(ctx: Any) -> Any:
            ctx.inputs = (path,)
            return _lib.new_handle(ctx, "tf", lib.cvr_tf_load_preset, ctx.ptr, path, nb)

        tf._set_from(make, limits=limits)
        if opacity is None:
            return tf
        if not tf._normalized:
            raise CvrValueError("cvr.TransferFunction.from_colormap: opacity= applies to a normalized preset; "
                                "ParaView preset %r is absolute (categorical): its s is not in [0, 1]" % name)
        pts = tf._points
        sk = pts[:, 0]
        o = np.asarray(opacity, dtype=np.float64) if not callable(opacity) else None
        if callable(opacity):
            extra = np.linspace(0.0, 1.0, n)
        elif o is not None and o.ndim == 1 and o.size >= 2:
            extra = np.linspace(0.0, 1.0, o.size)
        else:
            extra = np.empty(0)
        extra = extra[~np.isin(extra, sk)]
        # colours at the new positions: linear between the two points around each (no new position
        # equals a point's s, so a step of two points at one s is never split)
        i = np.clip(np.searchsorted(sk, extra, side="right") - 1, 0, len(sk) - 1)
        j = np.minimum(i + 1, len(sk) - 1)
        span = sk[j] - sk[i]
        u = np.where(span > 0, (extra - sk[i]) / np.where(span > 0, span, 1.0), 0.0)[:, None]
        rgb = pts[i, 1:4] * (1.0 - u) + pts[j, 1:4] * u
        s = np.concatenate([sk, extra])
        colours = np.concatenate([pts[:, 1:4], np.clip(rgb, 0.0, 1.0)])
        keep = np.argsort(s, kind="stable")
        s, colours = s[keep], colours[keep]
        return cls(np.column_stack([s, colours, _opacity_at(opacity, s)]), normalized=True)

    @classmethod
    def default(cls) -> "TransferFunction":
        """cvr's default: blue, green, red with opacity rising 0 .. 1, normalized."""
        tf = cls.__new__(cls)
        tf._set_from(lambda ctx: _lib.new_handle(ctx, "tf", lib.cvr_tf_create_default, ctx.ptr))
        return tf

    @property
    def points(self) -> "NDArray[np.float64]":
        """A copy of the points, shape (n, 5): s, r, g, b, opacity, sorted by s."""
        return self._points.copy()

    @property
    def normalized(self) -> bool:
        """True when s in [0, 1] is mapped onto the grid's scalar range at each render."""
        return self._normalized

    def _make(self, ctx, grid_ptr, multi=False):
        """A fresh library handle bound to the grid's scalar range (as cvr render binds it; a
        multi-block grid's: every block's, MB8)."""
        h = _lib.new_handle(ctx, "tf", lib.cvr_tf_create, ctx.ptr, _dptr(self._points), self._points.shape[0],
                            1 if self._normalized else 0)
        a, b = ctypes.c_double(), ctypes.c_double()
        (lib.cvr_multiblock_scalar_range if multi else lib.cvr_grid_scalar_range)(grid_ptr, ctypes.byref(a),
                                                                                  ctypes.byref(b))
        lib.cvr_tf_set_range(h.ptr, a.value, b.value)
        return h

    def __repr__(self):
        return "<cvr.TransferFunction %d points, %s>" % (len(self._points),
                                                         "normalized" if self._normalized else "absolute")


_PARAVIEW_PREFIX = "paraview:"
_PARAVIEW_PACKAGE = ("data", "paraview-ColorMaps.json")             # put there by setup.py (B6)
_PARAVIEW_CHECKOUT = ("tests", "data", "paraview-6.0.1-ColorMaps.json")


def _paraview_presets_file(presets: Any) -> bytes:
    """T10: the ParaView presets file: ``presets`` when given; else the package's own copy,
    cvr/data/paraview-ColorMaps.json (ParaView 6.0.1's ColorMaps.json, copied in by setup.py, rule
    B6, with PARAVIEW-LICENSE.txt); else, for the package run from a checkout, the checkout's
    tests/data/paraview-6.0.1-ColorMaps.json (the same file)."""
    if presets is not None:
        return cpath(presets, "presets")
    here = os.path.dirname(os.path.abspath(__file__))
    own = os.path.join(here, *_PARAVIEW_PACKAGE)
    if os.path.isfile(own):
        return os.fsencode(own)
    repo = os.path.dirname(os.path.dirname(here))
    co = os.path.join(repo, *_PARAVIEW_CHECKOUT)
    if os.path.isfile(os.path.join(repo, "include", "cvr.h")) and os.path.isfile(co):
        return os.fsencode(co)
    raise _lib.CvrFileNotFoundError("CVR_ERR_IO", None, "%s: cannot open: No such file or directory (the package's "
                                    "ParaView presets; reinstall with pip install ./python, or pass presets=PATH)"
                                    % own, own)


def _opacity_at(opacity: Any, s: "NDArray[np.float64]") -> "NDArray[np.float64]":
    """from_colormap's opacity at positions s in [0, 1]: a number, values spread evenly over [0, 1]
    (linear between them), or a function of s."""
    if callable(opacity):
        return np.array(np.broadcast_to(np.asarray(opacity(s), dtype=np.float64), s.shape))
    o = np.asarray(opacity, dtype=np.float64)
    if o.ndim == 0:
        return np.full(s.shape, float(o))
    if o.ndim == 1 and o.size >= 2:
        return np.interp(s, np.linspace(0.0, 1.0, o.size), o)
    raise CvrValueError("cvr.TransferFunction.from_colormap: opacity must be a number, >= 2 values or "
                        "a function of s; got shape %s" % (o.shape,))


def _colormap_colours(cmap: Any, n: int) -> "NDArray[np.float64]":
    if isinstance(cmap, bytes):
        cmap = cmap.decode()
    if isinstance(cmap, str):
        try:
            import matplotlib
        except ImportError:
            raise CvrValueError("cvr: colour map %r: a colour map by name needs matplotlib (pip install matplotlib); "
                                "for a ParaView preset by name \"paraview:NAME\", for a file "
                                "TransferFunction.load(path)" % cmap) from None
        try:
            cmap = matplotlib.colormaps[cmap]
        except KeyError:
            raise CvrValueError("cvr: no matplotlib colour map named %r (a ParaView preset is \"paraview:NAME\"; "
                                "for a file use TransferFunction.load(path) or a pathlib.Path)" % cmap) from None
    listed = getattr(cmap, "colors", None)
    if listed is not None and len(listed) >= 2 and np.ndim(listed) == 2:
        return np.asarray(listed, dtype=np.float64)[:, :3]
    return np.asarray(cmap(np.linspace(0.0, 1.0, n)), dtype=np.float64)[:, :3]


def _tf(tf: Any) -> TransferFunction:
    """tf= of render and raycast (rule T9 of this package: never guessed): None (the default), a
    TransferFunction, an (n, 5) array of points, a colour map name ("viridis", "paraview:Jet") or
    matplotlib Colormap (from_colormap), or an os.PathLike (a file: load). A str is a colour map
    name, never a path."""
    if tf is None:
        return TransferFunction.default()
    if isinstance(tf, TransferFunction):
        return tf
    if isinstance(tf, os.PathLike):
        return TransferFunction.load(tf)
    if isinstance(tf, str) or (hasattr(tf, "N") and callable(tf)):
        return TransferFunction.from_colormap(tf)
    if isinstance(tf, bytes):
        raise CvrTypeError("cvr: tf must be a TransferFunction, points, a colour map name or a pathlib.Path; got bytes")
    return TransferFunction(tf)


# ---- cameras -------------------------------------------------------------------------------------

class Camera:
    """The view, fitted to the grid's bounding box at each render (include/cvr/view.h V1-V7).

    Parameters
    ----------
    azimuth, elevation : float, default 30, 20
        Degrees; the viewer on +x at (0, 0), elevation up towards +z (V1).
    size : (int, int), default (512, 512)
        Image (width, height), each 1 .. 16384.
    perspective : float or None, default None
        Vertical field of view in degrees, in (0, 170); None or 0: orthographic.
    roll : float, default 0
        Degrees about the view direction.
    zoom : float, default 1
        > 0; 2 shows half the width.
    eye, look_at : (float, float, float) or None, default None
        Place the eye instead of fitting the view (V7, a fly-through view; the eye may be inside
        the grid): both or neither, and a perspective; azimuth and elevation are then unused.
    up : (float, float, float), default (0, 0, 1)
        The up vector of a placed eye; not parallel to look_at - eye.

    Notes
    -----
    Every value is checked when the camera is made and when an attribute is assigned, by the
    library's own cvr_camera_fit (the checks a render would make), so a camera that exists renders;
    a refused value raises :class:`cvr.CvrValueError` (or :class:`cvr.CvrTypeError` for a
    value that is not a number) and leaves the camera as it was.
    """

    _FIELDS = ("size", "azimuth", "elevation", "roll", "zoom", "perspective", "eye", "look_at", "up")

    def __init__(self, azimuth: float = 30.0, elevation: float = 20.0, size: Tuple[int, int] = (512, 512),
                 perspective: Optional[float] = None, roll: float = 0.0, zoom: float = 1.0, *,
                 eye: Optional[Sequence[float]] = None, look_at: Optional[Sequence[float]] = None,
                 up: Sequence[float] = (0.0, 0.0, 1.0)) -> None:
        values = {"size": size, "azimuth": azimuth, "elevation": elevation, "roll": roll, "zoom": zoom,
                  "perspective": perspective, "eye": eye, "look_at": look_at, "up": up}
        state = {k: _camera_value(k, v) for k, v in values.items()}
        _camera_check(state)
        object.__setattr__(self, "_state", state)

    def __getattr__(self, name: str) -> Any:
        st = self.__dict__.get("_state")
        if st is not None and name in st:
            return st[name]
        raise AttributeError("cvr.Camera has no attribute %r" % name)

    def __setattr__(self, name: str, value: Any) -> None:
        if name not in Camera._FIELDS:
            raise AttributeError("cvr.Camera has no attribute %r (it has: %s)" % (name, ", ".join(Camera._FIELDS)))
        state = dict(self._state)
        state[name] = _camera_value(name, value)
        _camera_check(state)  # refused: the camera stays as it was
        object.__setattr__(self, "_state", state)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Camera) and self._state == other._state

    __hash__ = None  # type: ignore[assignment]

    def __reduce__(self) -> Any:
        return (_camera_from_state, (dict(self._state),))

    def _params(self) -> Any:
        vp = padded(_lib.ViewParams)
        v = vp.s
        st = self._state
        v.width, v.height = st["size"]
        v.azimuth, v.elevation, v.roll, v.zoom = st["azimuth"], st["elevation"], st["roll"], st["zoom"]
        v.fov = st["perspective"] or 0.0
        if _lib.HAVE_PLACED:  # CVR_VIEW_PARAMS_INIT's up is +z
            v.up[:] = st["up"]
            if st["eye"] is not None:
                v.placed = 1
                v.eye[:] = st["eye"]
                v.look_at[:] = st["look_at"]
        return vp

    def _fit(self, ctx: Any, grid_ptr: Any, multi: bool = False) -> Any:
        vp = self._params()
        lo, hi = (ctypes.c_double * 3)(), (ctypes.c_double * 3)()
        (lib.cvr_multiblock_bounds if multi else lib.cvr_grid_bounds)(grid_ptr, lo, hi)  # MB8: every block
        cam = padded(_lib.Camera)
        ctx.check(lib.cvr_camera_fit(ctx.ptr, ctypes.byref(vp), lo, hi, ctypes.byref(cam)))
        return cam

    def __repr__(self) -> str:
        st = self._state
        placed = "" if st["eye"] is None else ", eye=%r, look_at=%r, up=%r" % (st["eye"], st["look_at"], st["up"])
        return "cvr.Camera(azimuth=%r, elevation=%r, size=%r, perspective=%r, roll=%r, zoom=%r%s)" % (
            st["azimuth"], st["elevation"], st["size"], st["perspective"], st["roll"], st["zoom"], placed)


def _camera_from_state(state: Dict[str, Any]) -> Camera:
    cam = Camera.__new__(Camera)
    _camera_check(state)
    object.__setattr__(cam, "_state", state)
    return cam


_camera_from_state.__module__ = "cvr._api"


def _camera_value(name: str, v: Any) -> Any:
    """One camera value, converted and checked for its type (the ranges: _camera_check)."""
    if name == "size":
        try:
            w, h = v
        except (TypeError, ValueError):
            raise CvrValueError("cvr.Camera: size must be (width, height), got %r" % (v,)) from None
        return (cint(w, "width", 1, 16384), cint(h, "height", 1, 16384))
    if name == "perspective":
        return None if v is None or (not isinstance(v, str) and v == 0) else cdouble(v, "perspective")
    if name in ("eye", "look_at"):
        return None if v is None else _vec3(v, name)
    if name == "up":
        return _vec3(v, "up")
    if isinstance(v, bool):
        raise CvrTypeError("cvr.Camera: %s must be a number, got %r" % (name, v))
    return cdouble(v, name)


def _camera_check(st: Dict[str, Any]) -> None:
    """Rule V8 of this package: a camera is checked by cvr_camera_fit on the unit box, the calls a
    render makes (the library's ranges: viewport, finite angles, zoom > 0, field of view in
    [0, 170), a placed eye's perspective, up and distinct look-at)."""
    if (st["eye"] is None) != (st["look_at"] is None):
        raise CvrValueError("cvr.Camera: eye and look_at go together")
    if st["eye"] is not None and not _lib.HAVE_PLACED:
        raise NotImplementedError("cvr.Camera: eye/look_at need a libcvr of 0.3 or later; loaded %s (%s)"
                                  % (_lib.library_path(), lib.cvr_version_string().decode()))
    cam = Camera.__new__(Camera)
    object.__setattr__(cam, "_state", st)
    vp = cam._params()
    lo, hi = (ctypes.c_double * 3)(0, 0, 0), (ctypes.c_double * 3)(1, 1, 1)
    out = padded(_lib.Camera)
    with _lib.Context() as ctx:
        code = lib.cvr_camera_fit(ctx.ptr, ctypes.byref(vp), lo, hi, ctypes.byref(out))
        if code:
            e = ctx.error(code)
            raise CvrValueError(e.status, e.code, "cvr.Camera: " + e.message) from None


def _vec3(v: Any, name: str) -> Tuple[float, float, float]:
    if isinstance(v, (str, bytes)):
        raise CvrTypeError("cvr.Camera: %s must be 3 numbers, got %r" % (name, v))
    try:
        t = tuple(float(x) for x in v)
    except (TypeError, ValueError):
        raise CvrValueError("cvr.Camera: %s must be 3 numbers, got %r" % (name, v)) from None
    if len(t) != 3:
        raise CvrValueError("cvr.Camera: %s must be 3 numbers, got %r" % (name, v))
    return t


def _camera(camera):
    if camera is None:
        return Camera()
    if not isinstance(camera, Camera):
        raise CvrTypeError("cvr: camera must be a cvr.Camera, got %r" % type(camera).__name__)
    return camera


def _background(bg):
    try:
        vals = [float(x) for x in bg]
    except (TypeError, ValueError):
        raise CvrValueError("cvr: background must be (r, g, b, a), got %r" % (bg,)) from None
    if len(vals) != 4 or not all(0.0 <= x <= 1.0 for x in vals):
        raise CvrValueError("cvr: background must be 4 values in [0, 1], got %r" % (bg,))
    return vals


def _scale(v, name, positive=False):
    v = cdouble(v, name)
    if not math.isfinite(v) or (v <= 0.0 if positive else v < 0.0):
        raise CvrValueError("cvr: %s must be finite and %s 0, got %r" % (name, ">" if positive else ">=", v))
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

def render(grid: Grid, method: str = "incoherent", tf: Any = None, camera: Optional[Camera] = None,
           framebuffer: Optional[str] = None, blend: str = "linear", threads: int = 0, *,
           intensity: float = 1.0, opacity: float = 1.0, unit_distance: Optional[float] = None,
           variant: Optional[str] = None, splat_overlap: Optional[float] = None, order: str = "bfsdfs",
           background: Sequence[float] = (0.0, 0.0, 0.0, 1.0), dither: Optional[bool] = None,
           product: Optional[str] = None, multipass_fit: str = "consistent", vertex_colour: Optional[str] = None,
           select: "Optional[ArrayLike]" = None, limits: Optional[Dict[str, int]] = None) -> RenderResult:
    """Render a grid with one of the paper's projection methods through the emulated VGX pipeline,
    exactly as ``cvr render`` does (rule A5: the same bytes).

    Parameters
    ----------
    grid : Grid
        The grid; of several blocks, every block, drawn back to front (rule A6:
        cvr_renderer_draw_multiblock, MBO5-MBO7: one order across blocks).
    method : {"incoherent", "tetra", "faces-depth", "splat", "depthless"}, default "incoherent"
        The paper's method (§2).
    tf : TransferFunction, array_like, str, os.PathLike or None, default None
        A TransferFunction; (n, 5) points (normalized); a colour map name as
        :meth:`TransferFunction.from_colormap` takes it, matplotlib's ("viridis") or a ParaView
        preset's ("paraview:Cool to Warm"), or a matplotlib Colormap; a pathlib.Path of a TF
        file; None: cvr's default. A str is never a path.
    camera : Camera or None, default None
        The view; None: ``Camera()``.
    framebuffer : {None, "u8", "f32", "both"}, default None
        "u8" the VGX's 8 bits, "f32" the float shadow buffer, "both"; None: "f32" for
        blend="exact", else "u8".
    blend : {"linear", "multipass", "exact"}, default "linear"
        The blend of each primitive (docs/pipeline.md).
    threads : int, default 0
        Raster threads, 0: every core; the image is the same for any.
    intensity, opacity : float, default 1.0
        Scales of colour and opacity, >= 0.
    unit_distance : float or None, default None
        The transfer function's unit distance, > 0; None: the grid's default (diagonal / 8).
    variant : {None, "additive", "opacity"}, default None
        method="depthless" only.
    splat_overlap : float or None, default None
        method="splat" only: the splat's size relative to the cell.
    order : {"bfsdfs", "centroid"}, default "bfsdfs"
        The visibility order.
    background : (float, float, float, float), default (0, 0, 0, 1)
        RGBA in [0, 1].
    dither : bool or None, default None
        The VGX's dither of the 8-bit buffer; None: the pipeline's default.
    product : {None, "round", "trunc"}, default None
        The 8-bit product rule; None: the pipeline's default.
    multipass_fit : {"consistent", "paper"}, default "consistent"
        The multipass blend's fit.
    vertex_colour : str or None, default None
        The vertex colour rule ("mean", "integral", ...); None: the library's default.
    select : array_like of bool or None, default None
        One entry per cell; only those cells are drawn. Refused for a multi-block grid.
    limits : dict or None, default None
        The library's limits ({"max_pixels": ..., ...}, docs/reliability.md).

    Returns
    -------
    RenderResult
        ``.rgb`` the (H, W, 3) uint8 image the CLI writes to its PNG (also what ``numpy.asarray``,
        ``plt.imshow`` and ``PIL.Image.fromarray`` take from it); ``.rgba`` the raw framebuffer
        (H, W, 4), row 0 at the top, uint8 or float32; ``.u8`` and ``.f32`` each buffer;
        ``.stats`` the pipeline's counters and Table 1's timings (seconds); for a multi-block
        grid the raster's counters and the sums over the blocks (cvr_mb_draw_info: ``blocks``,
        ``block_order``, ``cycles_broken``, ``cells_drawn``, ``cells_skipped``, ``cycles``,
        ``runs``, ``components``, ``sort_s``, ``structures_s``, ``render_s``).

    Raises
    ------
    CvrValueError, CvrTypeError
        A refused argument (also ``ValueError`` / ``TypeError``).
    CvrError
        A failed render (CVR_ERR_CYCLE, _DEGENERATE, ...).
    """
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
        raise CvrValueError("cvr.render: variant applies to method='depthless' only (got %r)" % (method,))
    o.variant = _choice(variant or "additive", _VARIANTS, "variant")
    o.order = _choice(order, _ORDERS, "order")
    bg = _background(background)
    for c in range(4):
        o.background[c] = bg[c]
    if splat_overlap is not None and method != "splat":
        raise CvrValueError("cvr.render: splat_overlap applies to method='splat' only (got %r)" % (method,))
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
    multi = grid._is_multi
    if multi and select is not None:  # A6, as `cvr render` refuses --box, --list-cells, ... (MB8)
        raise CvrValueError("cvr.render: select does not apply to a multi-block grid (%d blocks): it selects one "
                            "grid's cells; render grid.blocks[b] with select=, or Grid.from_blocks of the "
                            "blocks wanted" % grid.num_blocks)
    gp = grid._acquire()
    try:
        if select is not None:
            sel = np.ascontiguousarray(np.asarray(select), dtype=np.uint8)
            if sel.shape != (lib.cvr_grid_num_cells(gp),):
                raise CvrValueError("cvr.render: select must have one entry per cell (%d), got shape %s"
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
                cam = camera._fit(ctx, gp, multi)
                th = tf._make(ctx, gp, multi)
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
                if multi:  # MB8: every block, back to front, each in its own visibility order
                    lib.cvr_fb_clear(fb.ptr, o.background[0], o.background[1], o.background[2], o.background[3])
                    info = padded(_lib.MbDrawInfo)
                    ctx.check(lib.cvr_renderer_draw_multiblock(ctx.ptr, gp, o.method, th.ptr, ctypes.byref(ro),
                                                               ctypes.byref(cam), threads, ra.ptr, ctypes.byref(info)))
                    u8 = _image_out(ctx, fb.ptr, _PIXEL_U8) if fbmode & 1 else None
                    f32 = _image_out(ctx, fb.ptr, _PIXEL_F32) if fbmode & 2 else None
                    stats = _mb_render_stats(info.s, ra.ptr, method, blend, framebuffer, w, h)
                    return RenderResult(u8 if u8 is not None else f32, stats, u8=u8, f32=f32)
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
    return RenderResult(u8 if u8 is not None else f32, stats, u8=u8, f32=f32)


def _raster_totals(ra, s):
    last, total = padded(_lib.RasterStats), padded(_lib.RasterStats)
    lib.cvr_raster_get_stats(ra, ctypes.byref(last), ctypes.byref(total))
    for f, _ in _lib.RasterStats._fields_:
        s[f] = int(getattr(total.s, f))
    if s.get("lost") == 2**64 - 1:  # R16b, as _render_stats
        s["lost"] = None


def _mb_render_stats(info, ra, method, blend, framebuffer, w, h):
    """A multi-block render's stats: the raster's, and cvr_mb_draw_info's sums over the blocks;
    what is one renderer's (cells_ordered, load_s, the degenerate report) is left out."""
    s = {"method": method, "blend": blend, "framebuffer": framebuffer, "width": w, "height": h}
    _raster_totals(ra, s)
    s["blocks"] = int(info.blocks)
    s["block_order"] = [int(info.order[i]) for i in range(min(int(info.blocks), _lib.MB_DRAW_LISTED))]
    s["cycles_broken"] = int(info.cycles_broken)
    s["cells_drawn"] = int(info.cells_drawn)
    s["cells_skipped"] = int(info.cells_skipped)
    s["cycles"] = int(info.cycles)
    s["runs"] = int(info.runs)
    s["components"] = int(info.components)
    for f in ("sort_s", "structures_s", "render_s"):
        s[f] = float(getattr(info, f))
    return s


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
    # R16b (include/cvr/raster.h): the lost count needs both buffers; CVR_RASTER_NOT_COUNTED
    # (UINT64_MAX) otherwise, shown here as None, never as a number
    if s.get("lost") == 2**64 - 1:
        s["lost"] = None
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

def raycast(grid: Grid, tf: Any = None, camera: Optional[Camera] = None, *, unit_distance: Optional[float] = None,
            supersample: int = 1, threads: int = 0, background: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
            min_transmittance: float = 1e-12, intensity: float = 1.0, opacity: float = 1.0,
            limits: Optional[Dict[str, int]] = None) -> RenderResult:
    """The exact oracle: emission-absorption ray integration in double precision
    (include/cvr/raycast.h), as ``cvr render --method raycast`` computes it.

    Parameters
    ----------
    grid : Grid
        The grid; of several blocks, every block (rule A6: cvr_multiblock_raycast_render, each
        ray's segments of every block composited in entry order, overset overlaps by the finest cell, MR1-MR5).
    tf : TransferFunction, array_like, str, os.PathLike or None, default None
        As :func:`render`.
    camera : Camera or None, default None
        The view; None: ``Camera()``.
    unit_distance : float or None, default None
        > 0; None: the grid's default.
    supersample : int, default 1
        Rays per pixel side, 1 .. 16.
    threads : int, default 0
        0: every core; the image is the same for any.
    background : (float, float, float, float), default (0, 0, 0, 1)
        RGBA in [0, 1] (passed through float32, as cvr render).
    min_transmittance : float, default 1e-12
        A ray stops below this transmittance.
    intensity, opacity : float, default 1.0
        Scales, >= 0.
    limits : dict or None, default None
        The library's limits.

    Returns
    -------
    RenderResult
        ``.rgb`` as the CLI's PNG; ``.rgba`` (and ``.f32``) the (H, W, 4) image premultiplied over
        the background, row 0 at the top, float64 (float32 from a library without
        cvr_raycast_render_f64); ``.stats``: rays, rays_hit, entries, tets, pieces, lost, seconds
        (and ``blocks`` for a multi-block grid).
    """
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
    multi = grid._is_multi
    gp = grid._acquire()
    try:
        # a multi-block grid's default (0 here) is the library's: the whole grid's diagonal / 8 (MB8)
        o.unit_distance = u if u is not None else (0.0 if multi else lib.cvr_renderer_default_unit_distance(gp))
        f64 = lib.cvr_multiblock_raycast_render_f64 if multi else lib.cvr_raycast_render_f64 if _lib.HAVE_F64 else None
        f32 = lib.cvr_multiblock_raycast_render if multi else lib.cvr_raycast_render
        with _lib.Context(limits) as ctx:
            cam = camera._fit(ctx, gp, multi)
            th = tf._make(ctx, gp, multi)
            try:
                w, h = camera.size
                stats = padded(_lib.RaycastStats)
                if f64 is not None:
                    out = np.empty((h, w, 4), dtype=np.float64)
                    ctx.check(f64(ctx.ptr, gp, th.ptr, ctypes.byref(cam), ctypes.byref(ro), out.ctypes.data, out.size,
                                  ctypes.byref(stats)))
                else:
                    img = padded(_lib.Image)
                    ctx.check(f32(ctx.ptr, gp, th.ptr, ctypes.byref(cam), ctypes.byref(ro), ctypes.byref(img),
                                  ctypes.byref(stats)))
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
    s["method"] = "raycast"
    if multi:
        s["blocks"] = grid.num_blocks
    return RenderResult(out, s, f32=out)


# ---- images and metrics --------------------------------------------------------------------------

class _InImage:
    """A cvr_image viewing a C-contiguous copy of an array, kept alive with it (A1)."""

    def __init__(self, a, name):
        arr = np.asarray(a)
        if arr.ndim != 3 or arr.shape[2] not in (3, 4):
            raise CvrValueError("cvr: %s must have shape (H, W, 4) or (H, W, 3), got %s" % (name, arr.shape))
        if arr.shape[0] < 1 or arr.shape[1] < 1 or arr.shape[0] > 65535 or arr.shape[1] > 65535:
            raise CvrValueError("cvr: %s: width and height must be in 1 .. 65535, got %s" % (name, arr.shape[:2]))
        if arr.dtype == np.uint8:
            t, one = _PIXEL_U8, 255
        elif arr.dtype in (np.float32, np.float64, np.float16):
            t, one = _PIXEL_F32, 1.0
            arr = arr.astype(np.float32)
        else:
            raise CvrTypeError("cvr: %s must be uint8 or floating point, got dtype %s" % (name, arr.dtype))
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


def read_image(path: "PathLike", limits: Optional[Dict[str, int]] = None) -> "NDArray[Any]":
    """Read an image file by the library's readers: a PNG (-> uint8 RGBA) or an EXR (-> float32
    RGBA), (H, W, 4), row 0 at the top (an RGB or grey file is given alpha 1).

    Parameters
    ----------
    path : str or os.PathLike
        The file, told by its content.
    limits : dict or None, default None
        The library's limits (``max_pixels``, ``max_file_bytes``, ...), docs/reliability.md.

    Returns
    -------
    numpy.ndarray
        (H, W, 4), uint8 or float32, owning its memory.

    Raises
    ------
    CvrFileNotFoundError
        The file is not there (also ``FileNotFoundError``).
    CvrValueError
        A file that is not a PNG or EXR, truncated or over the limits.
    """
    p = cpath(path)
    img = padded(_lib.Image)
    with _lib.Context(limits) as ctx:
        ctx.inputs = (p,)
        ctx.check(lib.cvr_image_read(ctx.ptr, p, ctypes.byref(img)))
    try:
        s = img.s
        if s.type == _PIXEL_U8:
            return np.ctypeslib.as_array(s.u8, shape=(s.height, s.width, 4)).copy()
        return np.ctypeslib.as_array(s.f32, shape=(s.height, s.width, 4)).copy()
    finally:
        lib.cvr_image_free(ctypes.byref(img))


def write_image(path: "PathLike", image: Any, channels: Optional[int] = None, half: bool = False) -> None:
    """Write an image file by the library's writers, as the CLI writes its output.

    Parameters
    ----------
    path : str or os.PathLike
        ``.png`` (8-bit), ``.exr`` (float RGBA); another extension is the library's choice.
    image : RenderResult or numpy.ndarray
        A result of render/raycast/raster (rule O1 of the CLI: a PNG from its 8-bit buffer when it
        has one, an EXR from its float buffer when it has one), or an (H, W, 4) or (H, W, 3)
        array, uint8 or floating point (floats rounded to 8 bits by rule I1 for a PNG).
    channels : {None, 3, 4}, default None
        PNG channels. None: what the CLI writes: 3 (RGB) as ``cvr render -o out.png``, or for a
        raster result 4, as ``cvr raster``; 4 keeps the alpha.
    half : bool, default False
        EXR: HALF (16-bit float) channels instead of FLOAT.
    """
    p = cpath(path)
    ext = os.path.splitext(os.fsdecode(p))[1].lower()
    if isinstance(image, RenderResult):
        if channels is None:
            channels = image.png_channels
        if ext == ".exr":
            image = image.f32 if image.f32 is not None else image.rgba
        else:
            image = image.u8 if image.u8 is not None else image.rgba
    im = _InImage(image, "image")
    with _lib.Context() as ctx:
        if ext == ".png":
            n = 3 if channels is None else _choice(channels, {3: 3, 4: 4}, "channels")
            ctx.check(lib.cvr_image_write_png(ctx.ptr, p, im.ref, n))
        elif ext == ".exr":
            ctx.check(lib.cvr_image_write_exr(ctx.ptr, p, im.ref, 1 if half else 0))
        else:
            ctx.check(lib.cvr_image_write(ctx.ptr, p, im.ref))


def _as_image(x, name):
    if isinstance(x, RenderResult):
        return _InImage(x.rgba, name)
    if isinstance(x, (str, bytes, os.PathLike)):
        return _InImage(read_image(x), name)
    return _InImage(x, name)


def diff(a: Any, b: Any, channels: str = "rgb", threshold: float = 0.0) -> Dict[str, Any]:
    """Image metrics between two images, as ``cvr diff`` computes them (the library's
    cvr_image_metrics_channels, include/cvr/metrics.h M1-M4, S1).

    Parameters
    ----------
    a, b : RenderResult, numpy.ndarray, str or os.PathLike
        The images: a result (its raw framebuffer ``.rgba``), an (H, W, 4) or (H, W, 3) array,
        uint8 (0 .. 255 read as 0 .. 1) or floating point (float64 compared as float32, the
        library's image type), or the path of a PNG or EXR file. The same width and height.
    channels : {"rgb", "rgba"}, default "rgb"
        The channels of the overall figures: "rgb" leaves alpha out, as ``cvr diff`` and the
        studies do (alpha is not coverage, docs/oracle.md); "rgba" takes all four.
    threshold : float, default 0
        ``over_count`` and ``over_fraction`` count the values whose absolute difference is over it.

    Returns
    -------
    dict
        rmse, psnr, max_abs, mean_abs, over_count, over_fraction (overall, over the compared
        channels), ssim, threshold, channels, width, height, and per_channel: {"r": {...}, "g",
        "b", "a"} with the same six figures for each channel.
    """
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

def raster(scene: Union[str, bytes], framebuffer: str = "u8", threads: int = 0, name: Optional[str] = None,
           limits: Optional[Dict[str, int]] = None) -> RenderResult:
    """Run a ``cvr raster`` scene through the emulated VGX pipeline, as ``cvr raster`` does.

    Parameters
    ----------
    scene : str or bytes
        The scene's text: size, clear, blend, tri, quad, poly, point, line, ... (docs/pipeline.md,
        ``cvr help raster``).
    framebuffer : {"u8", "f32", "both"}, default "u8"
        The 8-bit buffer, the float one, or both.
    threads : int, default 0
        Raster threads, 0 .. 256 (0: every core); the image is the same for any.
    name : str or None, default None
        What messages call the scene (None: the library's default).
    limits : dict or None, default None
        The library's limits (``max_pixels``, ``max_primitives``, ...).

    Returns
    -------
    RenderResult
        ``.rgb`` as the CLI's PNG, ``.rgba`` the framebuffer (the 8-bit one unless
        framebuffer="f32"), ``.u8`` / ``.f32``, ``.stats``: primitives, fragments, lost,
        saturated, dropped, framebuffer. ``write_image`` writes its PNG in RGBA, as ``cvr raster``.
    """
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
    return RenderResult(u8 if u8 is not None else f32, stats, u8=u8, f32=f32, png_channels=4)


# ---- studies ---------------------------------------------------------------------------------------

def study_kinds() -> List[str]:
    """The study kinds the library has."""
    return [k for k in ("methods", "precision", "blend") if _lib.HAVE_STUDY and lib.cvr_study_help(k.encode())]


def study_keys(kind: str) -> List[str]:
    """The option keys of a study kind (its own, then those every kind has), as ``cvr help study``
    lists them ("-" in them; :func:`study` takes them with "_").

    Parameters
    ----------
    kind : str
        A study kind (:func:`study_kinds`: "methods", "precision", "blend").
    """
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


def study(kind: str, *, output: "Optional[PathLike]" = None, frame: Optional[bool] = None,
          limits: Optional[Dict[str, int]] = None, **options: Any) -> Any:
    """Run a study (include/cvr/study.h) as ``cvr study`` does, and return its rows.

    Parameters
    ----------
    kind : str
        "methods", "precision" or "blend" (:func:`study_kinds`).
    output : str, os.PathLike or None, default None
        A folder to write results.csv, study.txt and the SVG plots into (cvr_study_write); None:
        nothing written.
    frame : bool or None, default None
        True: a pandas DataFrame; False: a list of dicts; None: a DataFrame when pandas can be
        imported, else the list (pandas is never required).
    limits : dict or None, default None
        The library's limits.
    **options
        The study's keys (``cvr help study``; :func:`study_keys`) with "-" written "_":
        ``grid="box:5x5x5", views=6, methods=["incoherent", "tetra"], size=(64, 64), jobs=2``;
        lists become comma-separated, booleans on/off, a (w, h) size "WxH". A key the kind does
        not have is refused (:class:`cvr.CvrValueError`).

    Returns
    -------
    list of dict or pandas.DataFrame
        One row per case in case order, columns as in results.csv: numbers as int or float, text
        as str, empty as None.
    """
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
