"""cvr — the 1993 curvilinear volume renderer (Van Gelder & Wilhelms) and its exact oracle,
from numpy. Python over libcvr.so through ctypes; ``pip install`` builds the library into the
package (python/setup.py).

    import cvr
    grid = cvr.Grid.synthetic("warped:9x9x9")
    cam = cvr.Camera(azimuth=30, elevation=20, size=(256, 256))
    image = cvr.render(grid, method="incoherent", camera=cam, framebuffer="f32")
    truth = cvr.raycast(grid, camera=cam)
    print(cvr.diff(image, truth)["rmse"])    # image.rgb: the CLI's PNG; image.rgba: the framebuffer

The library is found inside the package first (cvr/_lib.py, rule L1). Errors are cvr.CvrError,
also FileNotFoundError / OSError / ValueError / TypeError as fits (rule E1), and pickle.
"""

from ._lib import (CvrError, CvrValueError, CvrTypeError, CvrMemoryError, CvrOSError, CvrFileNotFoundError,
                   library_path, live_handles, lib as _clib)
from ._result import RenderResult
from ._api import (Grid, Interface, TransferFunction, Camera, render, raycast, diff, raster, study, read_image, write_image,
                   study_kinds, study_keys)

__version__: str = _clib.cvr_version_string().decode()
"""The version of the loaded libcvr (include/cvr/version.h): the package is versioned with it."""

__all__ = ["CvrError", "CvrValueError", "CvrTypeError", "CvrMemoryError", "CvrOSError", "CvrFileNotFoundError",
           "RenderResult", "Grid", "Interface", "TransferFunction", "Camera", "render", "raycast", "diff", "raster", "study",
           "read_image", "write_image", "study_kinds", "study_keys", "library_path", "library_version",
           "live_handles", "METHODS", "BLENDS", "FRAMEBUFFERS", "__version__"]

METHODS = ("depthless", "faces-depth", "splat", "incoherent", "tetra")
BLENDS = ("linear", "multipass", "exact")
FRAMEBUFFERS = ("u8", "f32", "both")


def library_version() -> str:
    """The loaded libcvr's version string (e.g. "0.4.0")."""
    return str(_clib.cvr_version_string().decode())
