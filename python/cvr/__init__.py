"""cvr — the 1993 curvilinear volume renderer (Van Gelder & Wilhelms) and its exact oracle,
from numpy. A thin ctypes layer over libcvr.so: nothing is compiled at install time.

    import cvr
    grid = cvr.Grid.synthetic("warped:9x9x9")
    cam = cvr.Camera(azimuth=30, elevation=20, size=(256, 256))
    image, stats = cvr.render(grid, method="incoherent", camera=cam, framebuffer="f32")
    truth, _ = cvr.raycast(grid, camera=cam)
    print(cvr.diff(image, truth)["rmse"])

The library is found through $CVR_LIBRARY, the repository's build/ (when this package sits in
a checkout of cvr), pkg-config (an installed cvr) or the dynamic loader (cvr/_lib.py, rule L1).
Errors are cvr.CvrError with .status (the library's status name) and .message.
"""

from ._lib import CvrError, library_path, live_handles, lib as _clib
from ._api import (Grid, TransferFunction, Camera, render, raycast, diff, raster, study, read_image, write_image,
                   study_kinds, study_keys)

__version__ = "0.3.0"

__all__ = ["CvrError", "Grid", "TransferFunction", "Camera", "render", "raycast", "diff", "raster", "study",
           "read_image", "write_image", "study_kinds", "study_keys", "library_path", "library_version",
           "live_handles", "METHODS", "BLENDS", "FRAMEBUFFERS"]

METHODS = ("depthless", "faces-depth", "splat", "incoherent", "tetra")
BLENDS = ("linear", "multipass", "exact")
FRAMEBUFFERS = ("u8", "f32", "both")


def library_version():
    """The loaded libcvr's version string ("0.3.0")."""
    return _clib.cvr_version_string().decode()
