"""Multi-block grids in Python (issue 31, rule A6 of cvr/_api.py): a PLOT3D multi-grid file and a
VTK .vtm load every block, block= keeps selecting one, and a grid split into point-matched blocks
renders as the one grid — the oracle to 1e-12 RMSE, the depth methods' u8 bytes equal where the C
tests (tests/test_multiblock_render.c) show them equal — with what needs one grid's cells refused.
The PLOT3D files are written here by a small numpy writer (whole-file binary, little-endian,
8-byte reals, no record markers: a layout cvr/plot3d.h detects)."""
import os
import subprocess

import numpy as np
import pytest

import cvr
from cvr import _lib

pytestmark = pytest.mark.skipif(not _lib.HAVE_MULTIBLOCK, reason="libcvr without cvr/multiblock.h")

CAM = cvr.Camera(azimuth=30, elevation=20, size=(40, 36))
DEPTH_METHODS = ("faces-depth", "splat", "incoherent", "tetra", "depthless")  # depthless: shared faces once (MBO8)


def q_of(xyz, rho):
    """Q arrays (rho, rhou, rhov, rhow, e0) of shape (5, ni, nj, nk): rho as given, a uniform
    flow beside it (density, function 100, is rho itself)."""
    q = np.empty((5,) + rho.shape)
    q[0] = rho
    q[1] = 0.1 * rho
    q[2] = 0.0
    q[3] = 0.0
    q[4] = 2.5 * rho
    return q


def write_plot3d(xyz_path, q_path, blocks, multi=True):
    """blocks: [(xyz (ni, nj, nk, 3), rho (ni, nj, nk))]; XYZ and Q files, i fastest."""
    dims = np.array([b[0].shape[:3] for b in blocks], dtype="<i4")
    head = (np.array([len(blocks)], dtype="<i4").tobytes() if multi else b"") + dims.tobytes()
    with open(xyz_path, "wb") as f:
        f.write(head)
        for xyz, _ in blocks:
            for c in range(3):
                f.write(np.ascontiguousarray(xyz[..., c].transpose(2, 1, 0), dtype="<f8").tobytes())
    with open(q_path, "wb") as f:
        f.write(head)
        for xyz, rho in blocks:
            f.write(np.array([0.5, 0.0, 1e6, 0.0], dtype="<f8").tobytes())  # Mach, alpha, Re, time
            for a in q_of(xyz, rho):
                f.write(np.ascontiguousarray(a.transpose(2, 1, 0), dtype="<f8").tobytes())


def pieces(n, cuts):
    """Point ranges [a, b) of blocks cut at the given point indices (neighbours share a layer)."""
    edges = [0] + list(cuts) + [n - 1]
    return [(edges[k], edges[k + 1] + 1) for k in range(len(edges) - 1)]


def split(grid, axis, cuts):
    xyz, sc = grid.xyz(), grid.scalar()
    out = []
    for a, b in pieces(grid.dims[axis], cuts):
        idx = [slice(None)] * 3
        idx[axis] = slice(a, b)
        out.append((xyz[tuple(idx)], sc[tuple(idx)]))
    return out


def files(tmp_path, name, blocks, multi=True):
    x, q = tmp_path / (name + "xyz.bin"), tmp_path / (name + "q.bin")
    write_plot3d(x, q, blocks, multi)
    return x, q


def rmse(a, b):
    return float(np.sqrt(np.mean((np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)) ** 2)))


# ---- loading -------------------------------------------------------------------------------------

def test_a_multigrid_file_loads_every_block(tmp_path):
    g = cvr.Grid.synthetic("box:9x9x9")
    blocks = split(g, 0, [2, 6])
    x, q = files(tmp_path, "m", blocks)
    mb = cvr.Grid.plot3d(x, q)
    assert mb.num_blocks == 3
    assert [b.dims for b in mb.blocks] == [(3, 9, 9), (5, 9, 9), (3, 9, 9)]
    assert mb.num_cells == g.num_cells == sum(b.num_cells for b in mb.blocks)
    assert mb.num_points == sum(b.num_points for b in mb.blocks)
    assert mb.bounds == g.bounds
    assert mb.scalar_range == g.scalar_range
    assert mb.scalar_name == "density" and mb.function == 100
    assert mb.source == str(x) and "block 1" in mb.blocks[1].source
    np.testing.assert_array_equal(mb.blocks[1].xyz(), blocks[1][0])
    np.testing.assert_array_equal(mb.blocks[2].scalar(), blocks[2][1])
    assert "3 blocks" in repr(mb)
    assert mb.default_unit_distance() == g.default_unit_distance()
    # the interfaces: +i of each block against -i of the next, every point matched
    faces = [(f.block_a, f.face_a, f.block_b, f.face_b, f.full) for f in mb.interfaces]
    assert faces == [(0, "+i", 1, "-i", True), (1, "+i", 2, "-i", True)]
    assert all(isinstance(f, cvr.Interface) and f.points == 81 == f.matched for f in mb.interfaces)
    assert mb.blocks[0].interfaces == []  # a box block has no seam of its own
    # block= keeps reading one block
    one = cvr.Grid.plot3d(x, q, block=1)
    assert one.num_blocks == 1 and one.dims == (5, 9, 9) and one.blocks == (one,)
    np.testing.assert_array_equal(one.xyz(), blocks[1][0])
    assert cvr.Grid.load(x, "density", q_path=x.with_name("mq.bin")).num_blocks == 3  # load as plot3d
    with pytest.raises(ValueError, match="block"):
        cvr.Grid.plot3d(x, q, block=3)


def test_a_single_grid_file_is_one_grid(tmp_path):
    g = cvr.Grid.synthetic("warped:5x4x3")
    x, q = files(tmp_path, "s", [(g.xyz(), g.scalar())], multi=False)
    s = cvr.Grid.plot3d(x, q)
    assert s.num_blocks == 1 and s.dims == (5, 4, 3) and s.source == str(x)
    np.testing.assert_array_equal(s.scalar(), g.scalar())


def test_an_ogrid_block_lists_its_seam():
    g = cvr.Grid.synthetic("ogrid:9x17x5")
    seams = g.interfaces
    assert seams and all(f.block_a == f.block_b == 0 and f.full for f in seams)
    assert {(f.face_a, f.face_b) for f in seams} == {("-j", "+j")}
    mb = cvr.Grid.from_blocks([g])
    assert mb.num_blocks == 1 and mb.interfaces == seams and mb.blocks[0].interfaces == seams


def test_one_block_arrays_are_refused_on_several(tmp_path):
    g = cvr.Grid.synthetic("box:5x5x5")
    mb = cvr.Grid.from_blocks([cvr.Grid.from_arrays(x, s, order="ijk") for x, s in split(g, 2, [2])])
    for what, call in (("dims", lambda: mb.dims), ("xyz", mb.xyz), ("scalar", mb.scalar), ("iblank", mb.iblank),
                       ("to_pyvista", mb.to_pyvista)):
        with pytest.raises(cvr.CvrValueError, match=r"cvr\.Grid\.%s: .*multi-block \(2 blocks.*blocks\[b\]\.%s"
                           % (what, what)):
            call()
    with pytest.raises(TypeError):
        cvr.Grid.from_blocks(g)  # one Grid, not a sequence
    with pytest.raises(ValueError, match="no blocks"):
        cvr.Grid.from_blocks([])
    with pytest.raises(TypeError):
        cvr.Grid.from_blocks([g, "x"])


def test_blocks_are_views_of_their_grid():
    g = cvr.Grid.synthetic("box:5x5x5")
    mb = cvr.Grid.from_blocks([g, g])
    b0 = mb.blocks[0]
    b0.close()  # a view frees nothing
    assert b0.dims == (5, 5, 5)
    h0 = dict(cvr.live_handles())
    mb.close()
    assert cvr.live_handles().get("multiblock", 0) == h0["multiblock"] - 1
    with pytest.raises(ValueError, match="closed"):
        b0.dims
    assert g.dims == (5, 5, 5)  # from_blocks copied


def test_a_vtm_of_vts_blocks_loads(tmp_path):
    g = cvr.Grid.synthetic("warped:9x9x9")
    parts = [cvr.Grid.from_arrays(x, s, order="ijk", name="rho") for x, s in split(g, 1, [4])]
    (tmp_path / "parts").mkdir()
    with _lib.Context() as ctx:
        for b, p in enumerate(parts):
            path = os.fsencode(tmp_path / "parts" / ("p_%d.vts" % b))
            ctx.check(_lib.lib.cvr_vts_write(ctx.ptr, path, p._ptr, None))
    vtm = tmp_path / "all.vtm"
    vtm.write_text('<?xml version="1.0"?>\n'
                   '<VTKFile type="vtkMultiBlockDataSet" version="1.0" byte_order="LittleEndian">\n'
                   '  <vtkMultiBlockDataSet>\n'
                   '    <DataSet index="0" file="parts/p_0.vts"/>\n'
                   '    <Block index="1"><DataSet index="0" file="parts/p_1.vts"/></Block>\n'
                   '  </vtkMultiBlockDataSet>\n'
                   '</VTKFile>\n')
    mb = cvr.Grid.load(vtm)
    assert mb.num_blocks == 2 and mb.source == str(vtm) and mb.scalar_name == "rho"
    assert [b.dims for b in mb.blocks] == [(9, 5, 9), (9, 5, 9)]
    assert [(f.block_a, f.face_a, f.block_b, f.face_b, f.full) for f in mb.interfaces] == [(0, "+j", 1, "-j", True)]
    assert rmse(cvr.raycast(mb, camera=CAM).rgba, cvr.raycast(g, camera=CAM).rgba) <= 1e-12
    assert np.array_equal(cvr.render(mb, "incoherent", camera=CAM).rgba, cvr.render(g, "incoherent", camera=CAM).rgba)
    with pytest.raises(ValueError, match="do not apply"):
        cvr.Grid.load(vtm, q_path=tmp_path / "q.bin")
    bad = tmp_path / "bad.vtm"
    bad.write_text('<VTKFile type="vtkMultiBlockDataSet"><vtkMultiBlockDataSet>\n'
                   '<DataSet index="0" file="../outside.vts"/>\n</vtkMultiBlockDataSet></VTKFile>\n')
    with pytest.raises(cvr.CvrError, match="line 2"):
        cvr.Grid.load(bad)
    missing = tmp_path / "missing.vtm"
    missing.write_text(bad.read_text().replace("../outside.vts", "parts/nope.vts"))
    with pytest.raises(cvr.CvrError, match="nope.vts"):
        cvr.Grid.load(missing)


# ---- rendering as the one grid -------------------------------------------------------------------

SPLITS = [("box:9x9x9", 0, [2, 6]), ("box:9x9x9", 1, [4]), ("box:9x9x9", 2, [2, 4, 6]),
          ("warped:9x9x9", 0, [4])]


@pytest.mark.parametrize("spec,axis,cuts", SPLITS, ids=["%s-%s" % (s, "ijk"[a]) for s, a, _ in SPLITS])
def test_split_renders_as_the_one_grid(tmp_path, spec, axis, cuts):
    g = cvr.Grid.synthetic(spec)
    blocks = split(g, axis, cuts)
    x, q = files(tmp_path, "m", blocks)
    mb = cvr.Grid.plot3d(x, q)
    xs, qs = files(tmp_path, "s", [(g.xyz(), g.scalar())], multi=False)
    one = cvr.Grid.plot3d(xs, qs)
    assert mb.num_blocks == len(cuts) + 1 and one.num_blocks == 1
    truth = cvr.raycast(one, camera=CAM)
    got = cvr.raycast(mb, camera=CAM)
    assert got.rgba.dtype == truth.rgba.dtype
    assert got.stats["rays_hit"] > 0 and got.stats["blocks"] == mb.num_blocks
    assert rmse(got.rgba, truth.rgba) <= 1e-12
    for method in DEPTH_METHODS:  # planes separate the blocks (MBO2): the same fragments in the same order
        a = cvr.render(one, method, camera=CAM, framebuffer="both")
        b = cvr.render(mb, method, camera=CAM, framebuffer="both")
        assert a.u8 is not None and a.u8.max() > 0
        assert np.array_equal(a.u8, b.u8), method
        assert np.array_equal(a.f32, b.f32), method
        assert b.stats["blocks"] == mb.num_blocks and b.stats["cycles_broken"] == 0
        assert b.stats["cells_drawn"] == a.stats["cells_drawn"] == one.num_cells
        assert b.stats["fragments"] == a.stats["fragments"]
        assert sorted(b.stats["block_order"]) == list(range(mb.num_blocks))


def test_ogrid_sectors_oracle():
    g = cvr.Grid.synthetic("ogrid:9x25x5")
    mb = cvr.Grid.from_blocks([cvr.Grid.from_arrays(x, s, order="ijk") for x, s in split(g, 1, [8, 16])])
    assert mb.num_blocks == 3
    cam = cvr.Camera(azimuth=90, elevation=30, size=(40, 36))
    assert rmse(cvr.raycast(mb, camera=cam).rgba, cvr.raycast(g, camera=cam).rgba) <= 1e-12
    placed = cvr.Camera(eye=(0.0, 0.0, 0.5), look_at=(1.0, 0.2, 0.5), perspective=60.0, size=(24, 20))
    assert rmse(cvr.raycast(mb, camera=placed).rgba, cvr.raycast(g, camera=placed).rgba) <= 1e-12


def test_options_act_on_every_block():
    g = cvr.Grid.synthetic("box:9x9x9")
    mb = cvr.Grid.from_blocks([cvr.Grid.from_arrays(x, s, order="ijk") for x, s in split(g, 0, [4])])
    kw = dict(camera=CAM, tf="paraview:Cool to Warm", unit_distance=0.3, background=(0.1, 0.2, 0.3, 1.0),
              intensity=0.8, opacity=1.5, threads=2)
    for method in ("incoherent", "tetra"):
        assert np.array_equal(cvr.render(mb, method, order="centroid", **kw).rgba,
                              cvr.render(g, method, order="centroid", **kw).rgba)
    assert rmse(cvr.raycast(mb, supersample=2, **kw).rgba, cvr.raycast(g, supersample=2, **kw).rgba) <= 1e-12


def test_refusals():
    g = cvr.Grid.synthetic("box:5x5x5")
    mb = cvr.Grid.from_blocks([cvr.Grid.from_arrays(x, s, order="ijk") for x, s in split(g, 0, [2])])
    with pytest.raises(cvr.CvrValueError, match="select does not apply to a multi-block grid"):
        cvr.render(mb, select=np.ones(mb.num_cells, dtype=bool))
    with pytest.raises(ValueError, match="variant"):
        cvr.render(mb, "incoherent", variant="opacity")
    # a block of the grid takes select= as any grid does
    sel = np.zeros(mb.blocks[0].num_cells, dtype=bool)
    r = cvr.render(mb.blocks[0], camera=CAM, select=sel)
    assert r.stats["cells_drawn"] == 0


def test_bad_q_file_names_the_block(tmp_path):
    g = cvr.Grid.synthetic("box:5x5x5")
    blocks = split(g, 0, [2])
    x, q = files(tmp_path, "m", blocks)
    x2, q2 = files(tmp_path, "o", [blocks[0], (blocks[1][0][:, :4], blocks[1][1][:, :4])])
    with pytest.raises(cvr.CvrValueError, match="block 1"):
        cvr.Grid.plot3d(x, q2)  # block 1's Q is 3x4x5, its XYZ 3x5x5
    x1, q1 = files(tmp_path, "one", blocks[:1])
    with pytest.raises(cvr.CvrValueError, match="Q file has 1 grid"):
        cvr.Grid.plot3d(x, q1)  # 2 grids of XYZ, 1 of Q


def test_no_handles_left(tmp_path):
    import gc
    gc.collect()
    before = cvr.live_handles()
    g = cvr.Grid.synthetic("box:5x5x5")
    mb = cvr.Grid.from_blocks([g, g])
    cvr.render(mb, camera=cvr.Camera(size=(8, 8)))
    cvr.raycast(mb, camera=cvr.Camera(size=(8, 8)))
    mb.interfaces
    del g, mb
    gc.collect()
    assert cvr.live_handles() == before


@pytest.mark.parametrize("method", ["depthless", "tetra", "raycast"])
def test_the_cli_bytes(cli, tmp_path, method):
    """A5: render and raycast of a multi-grid file give `cvr render`'s bytes for the same input (MB8)."""
    g = cvr.Grid.synthetic("warped:7x7x7")
    x, q = files(tmp_path, "m", split(g, 2, [2, 4]))
    out = tmp_path / ("cli.exr" if method == "raycast" else "cli.png")
    p = subprocess.run([cli, "render", "--xyz", str(x), "--q", str(q), "--method", method, "--azimuth", "40",
                        "--elevation", "25", "--size", "48x36", "--threads", "2", "-o", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "3 blocks" in p.stdout
    mb = cvr.Grid.plot3d(x, q)
    cam = cvr.Camera(azimuth=40, elevation=25, size=(48, 36))
    if method == "raycast":
        t = cvr.raycast(mb, camera=cam, threads=2).rgba
        assert np.array_equal(t.astype(np.float32), cvr.read_image(out))
    else:
        r = cvr.render(mb, method, camera=cam, threads=2)
        mine = tmp_path / "py.png"
        cvr.write_image(mine, r)
        assert mine.read_bytes() == out.read_bytes()


def test_threads_share_a_multiblock_grid():
    """A4 for several blocks: one multi-block grid and its block views rendered from threads (its
    interfaces found meanwhile) give the serial bytes."""
    from concurrent.futures import ThreadPoolExecutor
    g = cvr.Grid.synthetic("warped:9x9x9")
    mb = cvr.Grid.from_blocks([cvr.Grid.from_arrays(x, s, order="ijk") for x, s in split(g, 0, [4])])
    want = cvr.render(mb, "tetra", camera=CAM).rgba
    with ThreadPoolExecutor(4) as ex:
        jobs = [ex.submit(cvr.render, mb if k % 2 else mb.blocks[k % 2], "tetra", camera=CAM) for k in range(6)]
        faces = ex.submit(lambda: mb.interfaces)
        got = [j.result().rgba for j in jobs]
    assert len(faces.result()) == 1
    assert all(np.array_equal(got[k], want) for k in range(1, 6, 2))
    assert all(np.array_equal(got[k], got[0]) for k in range(0, 6, 2))
