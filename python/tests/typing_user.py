"""A user's script over the whole public API, for `mypy --strict` only (never run, never
collected by pytest): test_pythonic.py's test_mypy_strict_on_the_examples and
tools/python_wheel_check.sh (W2) type-check it against the installed package, so a public name
whose hints a strict user cannot call fails there."""
import pathlib
from typing import Any, Dict, List

import numpy as np

import cvr


def use_everything(data: pathlib.Path) -> None:
    g = cvr.Grid.synthetic("warped:5x5x5")
    ib = g.iblank()
    g2 = cvr.Grid.from_arrays(g.xyz(), g.scalar(), ib, order="ijk")
    g3 = cvr.Grid.from_arrays((g.xyz()[..., 0], g.xyz()[..., 1], g.xyz()[..., 2]), g.scalar("kji"), order="kji")
    p3 = cvr.Grid.plot3d(data / "bluntfinxyz.bin", data / "bluntfinq.bin", function=100, byte_order="big")
    ld = cvr.Grid.load(data / "bluntfinxyz.bin", "density", q_path=data / "bluntfinq.bin")
    cam = cvr.Camera(azimuth=10, elevation=5, size=(16, 16), perspective=30.0, roll=0.0, zoom=1.5)
    cam.zoom = 2.0
    placed = cvr.Camera(eye=(3.0, 0.0, 0.0), look_at=(0.0, 0.0, 0.0), perspective=40.0)
    tfs = [cvr.TransferFunction([[0, 0, 0, 1, 0], [1, 1, 0, 0, 1]]),
           cvr.TransferFunction.default(),
           cvr.TransferFunction.load(data / "tf.json", preset="a"),
           cvr.TransferFunction.parse("0 0 0 1 0\n1 1 0 0 1\n"),
           cvr.TransferFunction.from_colormap("paraview:Cool to Warm", opacity=lambda s: s),
           cvr.TransferFunction.from_colormap("viridis", opacity=[0.0, 1.0], n=64),
           cvr.TransferFunction.from_colormap("x", presets=data / "presets.json", limits={"max_file_bytes": 1 << 20})]
    pts: np.ndarray = tfs[0].points
    r = cvr.render(g2, "tetra", tf=tfs[4], camera=cam, framebuffer="both", blend="multipass", threads=2,
                   unit_distance=0.5, background=(0, 0, 0, 1), select=np.ones(g2.num_cells, dtype=bool))
    t = cvr.raycast(g3, tf="viridis", camera=placed, supersample=2)
    m: Dict[str, Any] = cvr.diff(r, t, channels="rgba", threshold=0.01)
    rmse: float = m["rmse"]
    a: np.ndarray = np.asarray(r)
    rgb: np.ndarray = r.rgb
    r.save(data / "x.png")
    cvr.write_image(data / "y.png", r.rgba, channels=4)
    img: np.ndarray = cvr.read_image(data / "y.png")
    s = cvr.raster("size 4 4\n", framebuffer="f32")
    rows = cvr.study("methods", grid="box:3x3x3", views=1, frame=False)
    kinds: List[str] = cvr.study_kinds()
    keys: List[str] = cvr.study_keys("methods")
    version: str = cvr.__version__ + cvr.library_version() + cvr.library_path()
    live: Dict[str, int] = cvr.live_handles()
    print(p3.dims, ld.bounds, g.scalar_range, pts, rmse, a, rgb, img, s.stats, rows, kinds, keys, version, live,
          r.width, r.height, r.shape, r.u8, r.f32, r.png_channels, cvr.METHODS, cvr.BLENDS, cvr.FRAMEBUFFERS)
    try:
        cvr.Grid.synthetic("nope")
    except cvr.CvrFileNotFoundError as e:
        print(e.filename, e.errno)
    except cvr.CvrError as e:
        print(e.status, e.code, e.message, e.filename)
    with cvr.Grid.synthetic("box") as b:
        print(b.default_unit_distance(), b.num_points, b.scalar_name, b.source, b.function)
        sg = b.to_pyvista()
        print(cvr.Grid.from_pyvista(sg, array=None).dims)


def use_multiblock(data: pathlib.Path) -> None:
    """Multi-block grids (issue 31): every block of a PLOT3D multi-grid file or a .vtm, one Grid."""
    mb = cvr.Grid.plot3d(data / "multixyz.bin", data / "multiq.bin")
    one = cvr.Grid.plot3d(data / "multixyz.bin", data / "multiq.bin", block=1)
    vtm = cvr.Grid.load(data / "all.vtm", "density")
    made = cvr.Grid.from_blocks([one, cvr.Grid.synthetic("box")], source="two blocks", limits={"max_points": 1 << 20})
    n: int = mb.num_blocks + mb.num_cells + mb.num_points + len(made.blocks)
    dims = [b.dims for b in mb.blocks]
    faces: List[cvr.Interface] = vtm.interfaces
    full: bool = all(f.full and f.points == f.matched for f in faces)
    first: str = faces[0].face_a if faces else "-i"
    r = cvr.render(mb, "incoherent", camera=cvr.Camera(size=(16, 16)), framebuffer="both")
    order: List[int] = r.stats["block_order"]
    t = cvr.raycast(vtm, tf="viridis")
    print(n, dims, full, first, order, t.stats["blocks"], mb.bounds, mb.scalar_range, mb.default_unit_distance())
