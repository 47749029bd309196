"""What render, raycast and raster return: an image that shows as the CLI's PNG shows, with the
raw framebuffer and the stats one attribute away (issue 29).

Rules (cited by the tests):
  R1  ``result.rgb`` (and ``numpy.asarray(result)``, ``matplotlib.pyplot.imshow(result)``,
      ``PIL.Image.fromarray(result)``) is the (H, W, 3) uint8 image the CLI writes to its PNG
      (tools/cvr/cmd_render.c, O1): the 8-bit buffer's RGB when there is one, else the float
      image's RGB rounded by rule I1 of cvr/image.h, u = floor(clamp(v, 0, 1) * 255 + 0.5), NaN 0.
      The alpha channel is left out, as the CLI leaves it out: under the paper's blends it is
      not coverage (docs/oracle.md), and a viewer that honours it shows the image washed out.
  R2  ``result.rgba`` is the raw framebuffer, (H, W, 4), row 0 at the top: uint8 for "u8", float32
      for "f32", float64 for the oracle (where the library has cvr_raycast_render_f64); for
      framebuffer="both" the 8-bit one, and ``.u8`` / ``.f32`` are each buffer (None when absent).
  R3  ``result.stats`` is the dict of counters and timings the call returned before.
  R4  ``_repr_png_`` is a PNG of ``rgb``, so a notebook shows the render when it is a cell's value.
"""
import struct
import zlib
from typing import Any, Dict, Optional, Tuple

import numpy as np

__all__ = ["RenderResult", "to_rgb8"]


def to_rgb8(a: "np.ndarray[Any, Any]") -> "np.ndarray[Any, np.dtype[np.uint8]]":
    """R1: (H, W, 3|4) uint8 or float -> (H, W, 3) uint8, floats by rule I1 (through float32, the
    library's float image type, as the CLI's PNG of the oracle)."""
    a = np.asarray(a)
    if a.dtype == np.uint8:
        return np.ascontiguousarray(a[..., :3])
    v = np.asarray(a[..., :3], dtype=np.float32).astype(np.float64)
    v = np.where(np.isnan(v), 0.0, np.clip(v, 0.0, 1.0))
    return np.floor(v * 255.0 + 0.5).astype(np.uint8)


def png_bytes(rgb: "np.ndarray[Any, Any]") -> bytes:
    """An 8-bit RGB PNG of an (H, W, 3) uint8 array (no filter, zlib level 6)."""
    h, w = rgb.shape[:2]
    raw = b"".join(b"\0" + rgb[y].tobytes() for y in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


class RenderResult:
    """The result of :func:`cvr.render`, :func:`cvr.raycast` and :func:`cvr.raster` (those calls
    make it; a user seldom does).

    It behaves as the CLI's PNG: ``numpy.asarray(result)``, ``plt.imshow(result)`` and
    ``PIL.Image.fromarray(result)`` give :attr:`rgb`, and a notebook shows it (``_repr_png_``).

    Parameters
    ----------
    rgba : numpy.ndarray
        The raw framebuffer, (H, W, 4), row 0 at the top: becomes :attr:`rgba`.
    stats : dict
        The call's counters and timings: becomes :attr:`stats`.
    u8 : numpy.ndarray or None, default None
        The 8-bit framebuffer, (H, W, 4) uint8, where the call kept one; :attr:`rgb` is taken
        from it when given, else from ``rgba``.
    f32 : numpy.ndarray or None, default None
        The float framebuffer, (H, W, 4) float32 (float64 for the oracle), where kept.
    png_channels : int, default 3
        The channels :func:`cvr.write_image` writes to a PNG of it by default: 3, or 4 for a
        raster result (as ``cvr raster``).

    Attributes
    ----------
    rgb : numpy.ndarray
        (H, W, 3) uint8, row 0 at the top: the image ``cvr render -o out.png`` writes (rule R1).
    rgba : numpy.ndarray
        The raw framebuffer (H, W, 4), row 0 at the top (rule R2): uint8 ("u8"), float32
        ("f32"), float64 (the oracle); the 8-bit one for framebuffer="both". Its alpha is the
        framebuffer's alpha (docs/oracle.md, "alpha"), not coverage.
    u8, f32 : numpy.ndarray or None
        Each framebuffer of the render, None where it was not kept.
    stats : dict
        Counters and timings (seconds) of the call (rule R3).
    png_channels : int
        The channels :func:`cvr.write_image` writes to a PNG of it by default, as the CLI does:
        3 for render and raycast (``cvr render``), 4 for raster (``cvr raster``).
    """

    __slots__ = ("rgba", "u8", "f32", "stats", "png_channels", "_rgb")

    def __init__(self, rgba: "np.ndarray[Any, Any]", stats: Dict[str, Any], *,
                 u8: "Optional[np.ndarray[Any, Any]]" = None, f32: "Optional[np.ndarray[Any, Any]]" = None,
                 png_channels: int = 3) -> None:
        self.rgba = rgba
        self.png_channels = png_channels
        self.u8 = u8
        self.f32 = f32
        self.stats = stats
        self._rgb: "Optional[np.ndarray[Any, Any]]" = None

    @property
    def rgb(self) -> "np.ndarray[Any, np.dtype[np.uint8]]":
        """(H, W, 3) uint8, read-only, row 0 at the top: the image the CLI writes to its PNG (rule R1:
        the 8-bit buffer's RGB, or the float image's rounded by u = floor(clamp(v, 0, 1) * 255 + 0.5))."""
        if self._rgb is None:
            self._rgb = to_rgb8(self.u8 if self.u8 is not None else self.rgba)
            self._rgb.setflags(write=False)
        return self._rgb

    @property
    def shape(self) -> Tuple[int, ...]:
        """The shape of :attr:`rgb`, (H, W, 3)."""
        return tuple(self.rgb.shape)

    @property
    def width(self) -> int:
        """W, the image's width in pixels."""
        return int(self.rgba.shape[1])

    @property
    def height(self) -> int:
        """H, the image's height in pixels."""
        return int(self.rgba.shape[0])

    def __array__(self, dtype: Any = None, copy: Optional[bool] = None) -> "np.ndarray[Any, Any]":
        a = self.rgb
        if dtype is not None and np.dtype(dtype) != a.dtype:
            return a.astype(dtype)
        return a.copy() if copy else a

    @property
    def __array_interface__(self) -> Dict[str, Any]:
        # PIL.Image.fromarray reads this; with strides given it takes the pixels from tobytes()
        d = dict(self.rgb.__array_interface__)
        d["strides"] = self.rgb.strides
        return d

    def tobytes(self) -> bytes:
        """The bytes of :attr:`rgb` (row by row, R, G, B)."""
        return self.rgb.tobytes()

    def _repr_png_(self) -> bytes:
        return png_bytes(self.rgb)

    def save(self, path: Any, **kwargs: Any) -> None:
        """Write the image as the CLI does: :func:`cvr.write_image` (``.png`` RGB from the 8-bit
        buffer, ``.exr`` RGBA floats from the float buffer).

        Parameters
        ----------
        path : str or os.PathLike
            The file; its extension picks the format (``.png``, ``.exr``).
        **kwargs
            The keywords of :func:`cvr.write_image`: ``channels`` (None, 3 or 4), ``half`` (bool).
        """
        from ._api import write_image
        write_image(path, self, **kwargs)

    def __repr__(self) -> str:
        kind = self.stats.get("method", "raster")
        return "<cvr.RenderResult %s %dx%d, rgba %s>" % (kind, self.width, self.height, self.rgba.dtype)


RenderResult.__module__ = "cvr"
