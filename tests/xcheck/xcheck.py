#!/usr/bin/env python3
"""xcheck.py — cvr against VTK itself (issue 28), run by `make xcheck` in the VTK venv.

usage: xcheck.py BUILD_DIR WORK_DIR            (CVR_DATA: the NASA files; optional)

VTK (PyPI's vtk, never a dependency of the library) writes the files; cvr (BUILD_DIR/cvr) reads
them. Checks, each line printed as PASS/FAIL/XFAIL with its reason:
  X1  the NASA blunt fin and LOx post through vtkMultiBlockPLOT3DReader, written by
      vtkXMLStructuredGridWriter in every data mode (ascii, binary, appended raw, appended
      base64) x compressor (none, zlib, LZ4, LZMA) x header type (UInt32, UInt64) x byte order,
      and by vtkStructuredGridWriter in ASCII and BINARY: cvr loads each and renders it
      byte-identical to the PLOT3D load (`cvr render --method incoherent`). The legacy ASCII
      writer keeps 6 significant digits (VTK reading it back differs from its binary twin
      too), so that file is compared with what VTK reads from it instead (X2).
  X2  `cvr convert --grid-file F -o F.cvr.vts --compress C` for each compressor cvr writes (none,
      zlib, lz4, lzma; cvr writes one header type, UInt64, and one byte order, little): VTK
      reads the result back to the same points and the same point, cell and field arrays, bit
      for bit, and the same blanking (IsPointVisible, IsCellVisible of every point and cell), as
      VTK reads F.
  X3  grids blanked through vtkStructuredGrid::BlankPoint and BlankCell (point and cell
      vtkGhostType), written XML and legacy: cvr's blanked cells are VTK's invisible cells
      (IsCellVisible), and a VTK -> cvr -> VTK round trip keeps them, with each compressor.
  X4  every preset of ParaView's presets files (tests/data/), as cvr reads it (`cvr tf export`:
      the piecewise-linear function cvr renders with), against vtkColorTransferFunction at 2,000
      scalar values: within 1/512 per channel, or refused by cvr with its reason.
  X5  .pvts: the NASA files (through vtkMultiBlockPLOT3DReader, then a .vts read back by
      vtkXMLStructuredGridReader so the pipeline can stream extents) written by
      vtkXMLPStructuredGridWriter as 4 pieces (appended zlib, binary, ascii; GhostLevel 0 and 1):
      cvr renders each byte-identical to the PLOT3D load; pieces written by StartPiece/EndPiece
      0..1 only (VTK lists just those) are refused as not tiling the WholeExtent, and a piece
      file removed is refused by name; `cvr info --json` says "VTK XML PStructuredGrid (.pvts)"
      and "pieces": 4.
  X6  `cvr convert --xyz --q --function N` read by VTK: the point arrays vtkMultiBlockPLOT3DReader
      makes (IBlank, Density, Momentum, StagnationEnergy and the function's name) are there, the
      Q arrays and IBlank bit for bit as VTK's PLOT3D reader has them, the function within 1e-6
      (VTK computes it in float, cvr in double); with each compressor `cvr convert` writes, the
      same blanking as VTK's PLOT3D reader (IsPointVisible, IsCellVisible).
  X7  .vtm: the NASA blunt fin (through vtkMultiBlockPLOT3DReader) cut by vtkExtractGrid into 3
      point-matched blocks along k (points 0..10, 10..20, 20..31: neighbours share the cut
      plane) and written by vtkXMLMultiBlockDataWriter (a .vtm and a folder of .vts): `cvr info`
      lists 3 blocks and 2 full interfaces; `cvr raycast` and `cvr render --method raycast` of
      the .vtm equal the single grid's oracle (RMSE <= 1e-12); `cvr render --method incoherent`
      of the .vtm gives the PLOT3D render's PNG bytes (a cut across depth: the blocks back to
      front, src/methods/renderer_multiblock.c).
  X8  cvr writing multi-block files (issue 31, C5 of tools/cvr/cmd_convert.c): the blunt fin's 3
      k-blocks (as X7 cuts them) written as a PLOT3D multi-grid XYZ + Q (float32, little-endian,
      no record markers); `cvr convert` of it to PLOT3D again (--real-size 4) gives the same
      bytes, and vtkMultiBlockPLOT3DReader reads cvr's files as 3 blocks whose points and
      Density, Momentum, StagnationEnergy equal those written, bit for bit; `cvr convert` to a
      .vtm (--compress none, zlib, lz4, lzma) is read by vtkXMLMultiBlockDataReader as 3 blocks
      with the same points and arrays, bit for bit, as VTK's PLOT3D reader has them; and X7's
      VTK-written .vtm converted by cvr to .vtm keeps each block's points and its Density.
Exit status 0 when nothing FAILs (XFAIL lines are known gaps, named as such), 1 otherwise.
"""
import json
import os
import subprocess
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

BUILD, WORK = sys.argv[1], sys.argv[2]
CVR = os.path.join(BUILD, "cvr")
DATA = os.environ.get("CVR_DATA", "")
os.makedirs(WORK, exist_ok=True)
results = {"PASS": 0, "FAIL": 0, "XFAIL": 0}


def report(status, what, why=""):
    results[status] += 1
    if status != "PASS" or os.environ.get("XCHECK_VERBOSE"):
        print(f"{status}: {what}{': ' + why if why else ''}", flush=True)


def cvr(*args):
    p = subprocess.run([CVR, *args], capture_output=True, text=True, env=dict(os.environ, CVR_THREADS="1"))
    return p.returncode, p.stdout + p.stderr


def render(out, *grid_args):
    rc, msg = cvr("render", "--method", "incoherent", "--size", "64x64", "--threads", "1", *grid_args, "-o", out)
    return rc, msg


def read_vtk(path):
    r = vtk.vtkXMLStructuredGridReader() if path.endswith(".vts") else vtk.vtkStructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def arrays_of(data):
    out = {}
    for i in range(data.GetNumberOfArrays()):
        a = data.GetAbstractArray(i)
        if isinstance(a, vtk.vtkDataArray):
            out[a.GetName()] = vtk_to_numpy(a)
    return out


def same_data(a, b):
    """'' when a and b hold the same points and arrays bit for bit, else what differs."""
    pa, pb = vtk_to_numpy(a.GetPoints().GetData()), vtk_to_numpy(b.GetPoints().GetData())
    if pa.dtype != pb.dtype or not np.array_equal(pa, pb):
        return f"points differ ({pa.dtype} vs {pb.dtype})"
    for kind, da, db in (("point", a.GetPointData(), b.GetPointData()), ("cell", a.GetCellData(), b.GetCellData()),
                         ("field", a.GetFieldData(), b.GetFieldData())):
        xa, xb = arrays_of(da), arrays_of(db)
        if set(xa) != set(xb):
            return f"{kind} arrays {sorted(xa)} vs {sorted(xb)}"
        for n in xa:
            if xa[n].dtype != xb[n].dtype or xa[n].shape != xb[n].shape or not np.array_equal(xa[n], xb[n]):
                return f"{kind} array {n} differs ({xa[n].dtype}{xa[n].shape} vs {xb[n].dtype}{xb[n].shape})"
    return ""


# the compressors `cvr convert --compress` offers (VTK's vtkZLib/LZ4/LZMADataCompressor)
COMPRESSORS = ("none", "zlib", "lz4", "lzma")


def visibility(data):
    """each point's and each cell's visibility as VTK decides it (IsPointVisible, IsCellVisible)"""
    return (np.array([data.IsPointVisible(p) for p in range(data.GetNumberOfPoints())], dtype=bool),
            np.array([data.IsCellVisible(c) for c in range(data.GetNumberOfCells())], dtype=bool))


def same_blanking(a, b):
    """'' when VTK sees the same points and cells of a and b hidden, else what differs"""
    (pa, ca), (pb, cb) = visibility(a), visibility(b)
    if pa.shape != pb.shape or ca.shape != cb.shape:
        return f"{pa.size} points, {ca.size} cells vs {pb.size}, {cb.size}"
    if not np.array_equal(pa, pb) or not np.array_equal(ca, cb):
        return (f"hidden points {int((~pa).sum())} vs {int((~pb).sum())} ({int((pa != pb).sum())} differ), "
                f"hidden cells {int((~ca).sum())} vs {int((~cb).sum())} ({int((ca != cb).sum())} differ)")
    return ""


def round_trip(path, what):
    theirs = read_vtk(path)
    for comp in COMPRESSORS:
        out = path + f".cvr-{comp}.vts"
        rc, msg = cvr("convert", "--grid-file", path, "-o", out, "--compress", comp)
        if rc:
            report("FAIL", f"X2 {what} --compress {comp}", "cvr convert: " + msg.strip())
            continue
        mine = read_vtk(out)
        why = same_data(theirs, mine) or same_blanking(theirs, mine)
        report("FAIL" if why else "PASS", f"X2 {what}: VTK reads back cvr convert --compress {comp}'s file "
               "(same bits, same blanking)", why)
        os.remove(out)


# ---- X1, X2: the NASA files through VTK's PLOT3D reader and every writer mode ----
def nasa(name, xyz, q, function, array):
    if not DATA or not os.path.exists(os.path.join(DATA, xyz)):
        report("FAIL", f"X1 {name}", f"no NASA data ({DATA or 'CVR_DATA unset'})")
        return
    r = vtk.vtkMultiBlockPLOT3DReader()
    r.SetXYZFileName(os.path.join(DATA, xyz))
    r.SetQFileName(os.path.join(DATA, q))
    r.AutoDetectFormatOn()
    r.SetScalarFunctionNumber(function)
    r.Update()
    grid = r.GetOutput().GetBlock(0)
    ref = os.path.join(WORK, f"{name}_plot3d.png")
    rc, msg = render(ref, "--xyz", os.path.join(DATA, xyz), "--q", os.path.join(DATA, q), "--function", str(function))
    if rc:
        report("FAIL", f"X1 {name}: PLOT3D render", msg.strip())
        return
    with open(ref, "rb") as f:
        want = f.read()
    modes = [("ascii", None), ("binary", None), ("appended", False), ("appended", True)]
    comps = ["None", "ZLib", "LZ4", "LZMA"]
    for mode, b64 in modes:
        for comp in (comps if mode != "ascii" else ["None"]):
            for header in ("UInt32", "UInt64"):
                for big in (False, True):
                    tag = f"{name} {mode}{'-base64' if b64 else ''} {comp} {header} {'BE' if big else 'LE'}"
                    path = os.path.join(WORK, tag.replace(" ", "_") + ".vts")
                    w = vtk.vtkXMLStructuredGridWriter()
                    w.SetInputData(grid)
                    w.SetFileName(path)
                    {"ascii": w.SetDataModeToAscii, "binary": w.SetDataModeToBinary,
                     "appended": w.SetDataModeToAppended}[mode]()
                    if b64 is not None:
                        w.SetEncodeAppendedData(b64)
                    getattr(w, f"SetCompressorTypeTo{comp}")()
                    getattr(w, f"SetHeaderTypeTo{header}")()
                    w.SetByteOrderToBigEndian() if big else w.SetByteOrderToLittleEndian()
                    w.Write()
                    png = path + ".png"
                    rc, msg = render(png, "--grid-file", path, "--array", array)
                    if rc:
                        report("FAIL", f"X1 {tag}", msg.strip())
                    else:
                        with open(png, "rb") as f:
                            same = f.read() == want
                        report("PASS" if same else "FAIL", f"X1 {tag}: render = PLOT3D render", "" if same else "PNG bytes differ")
                        os.remove(png)
                    if mode == "appended" and comp == "ZLib" and header == "UInt64" and not big and not b64:
                        round_trip(path, tag)
                    os.remove(path)
    for ftype in ("ASCII", "BINARY"):
        tag = f"{name} legacy {ftype}"
        path = os.path.join(WORK, tag.replace(" ", "_") + ".vtk")
        w = vtk.vtkStructuredGridWriter()
        w.SetInputData(grid)
        w.SetFileName(path)
        w.SetFileTypeToASCII() if ftype == "ASCII" else w.SetFileTypeToBinary()
        w.Write()
        if ftype == "BINARY":
            png = path + ".png"
            rc, msg = render(png, "--grid-file", path, "--array", array)
            with open(png, "rb") as f:
                same = rc == 0 and f.read() == want
            report("PASS" if same else "FAIL", f"X1 {tag}: render = PLOT3D render", "" if same else msg.strip() or "PNG bytes differ")
            os.remove(png)
        else:
            # 6 significant digits: lossy in VTK too; what cvr reads must be what VTK reads (X2)
            report("PASS", f"X1 {tag}: not compared with the PLOT3D render (VTK's legacy ASCII keeps 6 digits)")
        round_trip(path, tag)
        os.remove(path)
    os.remove(ref)


# ---- X5: .pvts from vtkXMLPStructuredGridWriter ----
def plot3d_grid(xyz, q, function):
    r = vtk.vtkMultiBlockPLOT3DReader()
    r.SetXYZFileName(os.path.join(DATA, xyz))
    r.SetQFileName(os.path.join(DATA, q))
    r.AutoDetectFormatOn()
    r.SetScalarFunctionNumber(function)
    r.Update()
    return r.GetOutput().GetBlock(0)


def pvts(name, xyz, q, function, array):
    if not DATA or not os.path.exists(os.path.join(DATA, xyz)):
        report("FAIL", f"X5 {name}", f"no NASA data ({DATA or 'CVR_DATA unset'})")
        return
    ref = os.path.join(WORK, f"{name}_plot3d5.png")
    rc, msg = render(ref, "--xyz", os.path.join(DATA, xyz), "--q", os.path.join(DATA, q), "--function", str(function))
    if rc:
        report("FAIL", f"X5 {name}: PLOT3D render", msg.strip())
        return
    with open(ref, "rb") as f:
        want = f.read()
    one = os.path.join(WORK, f"{name}_one.vts")
    w = vtk.vtkXMLStructuredGridWriter()
    w.SetInputData(plot3d_grid(xyz, q, function))
    w.SetFileName(one)
    w.Write()
    for mode, ghost, first, last in (("appended", 0, 0, 3), ("binary", 0, 0, 3), ("ascii", 0, 0, 3),
                                     ("appended", 1, 0, 3), ("appended", 0, 0, 1)):
        tag = f"{name} .pvts 4 pieces {mode} GhostLevel {ghost}" + (f" pieces {first}..{last} only" if last < 3 else "")
        d = os.path.join(WORK, tag.replace(" ", "_").replace(".", ""))
        os.makedirs(d, exist_ok=True)
        path = os.path.join(d, f"{name}.pvts")
        rd = vtk.vtkXMLStructuredGridReader()
        rd.SetFileName(one)
        pw = vtk.vtkXMLPStructuredGridWriter()
        pw.SetInputConnection(rd.GetOutputPort())
        pw.SetFileName(path)
        pw.SetNumberOfPieces(4)
        pw.SetStartPiece(first)
        pw.SetEndPiece(last)
        pw.SetGhostLevel(ghost)
        {"ascii": pw.SetDataModeToAscii, "binary": pw.SetDataModeToBinary, "appended": pw.SetDataModeToAppended}[mode]()
        pw.Write()
        png = path + ".png"
        rc, msg = render(png, "--grid-file", path, "--array", array)
        if last < 3:  # VTK lists only the pieces it wrote: they do not tile the WholeExtent
            ok = rc == 2 and "the pieces do not cover the whole extent" in msg
            report("PASS" if ok else "FAIL", f"X5 {tag}: refused (the pieces do not tile the WholeExtent)",
                   "" if ok else msg.strip())
        elif rc:
            report("FAIL", f"X5 {tag}", msg.strip())
        else:
            with open(png, "rb") as f:
                same = f.read() == want
            report("PASS" if same else "FAIL", f"X5 {tag}: render = PLOT3D render", "" if same else "PNG bytes differ")
            rc, msg = cvr("info", "--grid-file", path, "--array", array, "--json")
            got = (lambda j: (j.get("format"), j.get("pieces")))(json.loads(msg)) if rc == 0 else msg.strip()
            want_info = ("VTK XML PStructuredGrid (.pvts)", 4)
            report("PASS" if got == want_info else "FAIL", f"X5 {tag}: cvr info says {want_info[0]}, pieces: 4",
                   "" if got == want_info else f"cvr info: {got}")
            if mode == "binary":  # a piece file gone: refused, naming it
                os.remove(os.path.join(d, f"{name}_2.vts"))
                rc, msg = render(png, "--grid-file", path, "--array", array)
                ok = rc == 2 and f"piece 2 '{name}_2.vts' cannot be read" in msg
                report("PASS" if ok else "FAIL", f"X5 {tag}, piece 2 removed: refused, naming it", "" if ok else msg.strip())
        subprocess.run(["rm", "-rf", d])
    os.remove(one)
    os.remove(ref)


# ---- X6: cvr convert's arrays named as vtkMultiBlockPLOT3DReader names them ----
def plot3d_names(name, xyz, q, function):
    if not DATA or not os.path.exists(os.path.join(DATA, xyz)):
        report("FAIL", f"X6 {name}", f"no NASA data ({DATA or 'CVR_DATA unset'})")
        return
    grid = plot3d_grid(xyz, q, function)
    theirs = arrays_of(grid.GetPointData())
    for comp in COMPRESSORS:
        out = os.path.join(WORK, f"{name}_names_{comp}.vts")
        rc, msg = cvr("convert", "--xyz", os.path.join(DATA, xyz), "--q", os.path.join(DATA, q), "--function",
                      str(function), "-o", out, "--compress", comp)
        if rc:
            report("FAIL", f"X6 {name} --compress {comp}: cvr convert", msg.strip())
            continue
        back = read_vtk(out)
        mine = arrays_of(back.GetPointData())
        os.remove(out)
        what = f"X6 {name} --compress {comp}"
        missing = sorted(set(theirs) - set(mine))
        report("FAIL" if missing else "PASS", f"{what}: VTK reads cvr convert's file with the PLOT3D reader's arrays {sorted(theirs)}",
               f"missing {missing} (cvr wrote {sorted(mine)})" if missing else "")
        for n in sorted(set(theirs) & set(mine)):
            a, b = theirs[n], mine[n]
            if n in ("IBlank", "Density", "Momentum", "StagnationEnergy"):
                same = a.shape == b.shape and np.array_equal(a.astype(np.float64), b.astype(np.float64))
                why = "" if same else f"differs ({a.dtype}{a.shape} vs {b.dtype}{b.shape})"
            else:
                err = float(np.max(np.abs(a.astype(np.float64) - b.astype(np.float64)) / np.maximum(np.abs(a.astype(np.float64)), 1e-30)))
                same, why = err <= 1e-6, f"relative error {err:.3g}"
            report("PASS" if same else "FAIL", f"{what}: array {n} as VTK's PLOT3D reader has it", why)
        why = same_blanking(grid, back)
        report("FAIL" if why else "PASS", f"{what}: the same blanking as VTK's PLOT3D reader", why)


# ---- X3: blanking through BlankPoint / BlankCell ----
def blanked():
    n = (7, 6, 5)
    g = vtk.vtkStructuredGrid()
    g.SetDimensions(*n)
    pts = vtk.vtkPoints()
    pts.SetDataTypeToFloat()
    s = vtk.vtkFloatArray()
    s.SetName("s")
    for k in range(n[2]):
        for j in range(n[1]):
            for i in range(n[0]):
                pts.InsertNextPoint(i + 0.1 * j, j + 0.05 * k * k, k + 0.02 * i)
                s.InsertNextValue(i * 0.25 + j * j * 0.125 + k)
    g.SetPoints(pts)
    g.GetPointData().AddArray(s)
    for p in (3, 40, 41, 100):
        g.BlankPoint(p)
    for c in (0, 7, 33, 50, 51, 119):
        g.BlankCell(c)
    hidden = sum(1 for c in range(g.GetNumberOfCells()) if not g.IsCellVisible(c))
    for tag, writer in (("vts appended", vtk.vtkXMLStructuredGridWriter), ("vts ascii", vtk.vtkXMLStructuredGridWriter),
                        ("legacy binary", vtk.vtkStructuredGridWriter), ("legacy ascii", vtk.vtkStructuredGridWriter)):
        path = os.path.join(WORK, "blank_" + tag.replace(" ", "_") + (".vts" if "vts" in tag else ".vtk"))
        w = writer()
        w.SetInputData(g)
        w.SetFileName(path)
        if "ascii" in tag:
            w.SetDataModeToAscii() if "vts" in tag else w.SetFileTypeToASCII()
        elif "legacy" in tag:
            w.SetFileTypeToBinary()
        w.Write()
        rc, msg = cvr("info", "--grid-file", path, "--array", "s", "--json")
        got = json.loads(msg)["blanked_cells"] if rc == 0 else msg.strip()
        report("PASS" if got == hidden else "FAIL", f"X3 blanked grid {tag}: cvr's blanked cells = VTK's invisible cells ({hidden})",
               "" if got == hidden else f"cvr: {got}")
        for comp in COMPRESSORS:
            out = path + f".cvr-{comp}.vts"
            rc, msg = cvr("convert", "--grid-file", path, "-o", out, "--compress", comp)
            why = same_blanking(g, read_vtk(out)) if rc == 0 else msg.strip()
            report("FAIL" if why else "PASS",
                   f"X3 blanked grid {tag}: VTK -> cvr (--compress {comp}) -> VTK keeps every point's and cell's visibility", why)
            if os.path.exists(out):
                os.remove(out)
        os.remove(path)


# ---- X4: presets against vtkColorTransferFunction ----
def vtk_ctf(p):
    ctf = vtk.vtkColorTransferFunction()
    cs = p.get("ColorSpace", "RGB")
    {"RGB": ctf.SetColorSpaceToRGB, "Lab": ctf.SetColorSpaceToLab, "Diverging": ctf.SetColorSpaceToDiverging,
     "HSV": ctf.SetColorSpaceToHSV, "Lab/CIEDE2000": ctf.SetColorSpaceToLabCIEDE2000,
     "Step": ctf.SetColorSpaceToStep}.get(cs, ctf.SetColorSpaceToRGB)()
    # ParaView's lookup tables have HSVWrap off (vtkColorTransferFunction's default is on): a
    # preset sets it only when it carries the key
    ctf.SetHSVWrap(int(p.get("HSVWrap", 0)))
    ctf.AllowDuplicateScalarsOn()
    if "RGBPoints" not in p:  # categorical: the indexed colours as nodes, the annotations looked up
        c = p["IndexedColors"]
        for k in range(0, len(c), 3):
            ctf.AddRGBPoint(k // 3, c[k], c[k + 1], c[k + 2])
        a = p.get("Annotations", [])
        for k in range(0, len(a), 2):
            ctf.SetAnnotation(vtk.vtkVariant(float(a[k])), str(a[k + 1]))
        ctf.IndexedLookupOn()
        vals = sorted(float(v) for v in a[0::2])
        return ctf, vals[0], vals[-1]
    q = p["RGBPoints"]
    for k in range(0, len(q), 4):
        ctf.AddRGBPoint(q[k], q[k + 1], q[k + 2], q[k + 3])
    return ctf, q[0], q[-4]


def cvr_eval(ex, ey, t, left):
    """cvr_tf_eval's colour of the exported points at t: linear between points, clamped outside; at
    a step (points with equal x) the later point's colour at and above it, or (left) the earlier
    one's at the step's own position (rule T3)."""
    j = np.searchsorted(ex, t, side="left" if left else "right") - (0 if left else 1)
    if left:  # the first point at or after t; the value just below t
        j = np.clip(j, 1, len(ex) - 1)
        lo, hi = j - 1, j
    else:
        j = np.clip(j, 0, len(ex) - 2) if len(ex) > 1 else np.zeros_like(j)
        lo, hi = j, np.minimum(j + 1, len(ex) - 1)
    w = np.where(ex[hi] > ex[lo], (t - ex[lo]) / np.where(ex[hi] > ex[lo], ex[hi] - ex[lo], 1.0), 1.0)
    w = np.clip(w, 0.0, 1.0)
    return ey[lo] + w * (ey[hi] - ey[lo])


def presets(path, label, known_gaps):
    with open(path) as f:
        text = f.read()
    rc, listing = cvr("tf", "list", path)
    if rc:
        report("FAIL", f"X4 {label}", listing.strip())
        return
    lines = [l.split("\t") for l in listing.splitlines()]
    # the file itself, trailing commas allowed (PV9); same order as cvr's list
    import re
    entries = json.loads(re.sub(r",(\s*[\]}])", r"\1", text))
    if len(entries) != len(lines):
        report("FAIL", f"X4 {label}", f"cvr lists {len(lines)} presets, the file has {len(entries)}")
        return
    for (sel, cs, status), p in zip(lines, entries):
        what = f"X4 {label} '{sel}' ({cs})"
        if status != "read":
            report("XFAIL", what, status.split(": ", 1)[-1][:160])
            continue
        out = os.path.join(WORK, "preset.json")
        rc, msg = cvr("tf", "export", out, "--tf", path, "--preset", sel)
        if rc:
            report("FAIL", what, msg.strip())
            continue
        with open(out) as f:
            e = json.load(f)[0]["RGBPoints"]
        os.remove(out)
        ctf, x0, x1 = vtk_ctf(p)
        xs = np.linspace(x0, x1, 2000) if x1 > x0 else np.full(2000, x0)
        ex = np.array(e[0::4])
        if "RGBPoints" not in p:
            # categorical (PV11): absolute; each annotated value its colour (VTK's indexed lookup),
            # and between them cvr draws the nearer annotated value's colour where VTK draws
            # NanColor: the 2,000 values are compared with VTK's colour of the nearest annotated one
            vals = np.array(sorted(float(v) for v in p["Annotations"][0::2]))
            xs = np.concatenate([vals, xs])
            near = vals[np.clip(np.searchsorted(vals, xs), 0, len(vals) - 1)]
            below = vals[np.clip(np.searchsorted(vals, xs) - 1, 0, len(vals) - 1)]
            near = np.where(np.abs(xs - below) < np.abs(near - xs), below, near)
            ref = np.array([ctf.GetColor(x) for x in near])
            t = xs
        else:
            t = (xs - x0) / (x1 - x0) if x1 > x0 else np.zeros(2000)
            ref = np.array([ctf.GetColor(x) for x in xs])
        # at a preset node's own position VTK draws the segment below it (Step: that node's own
        # colour, where cvr's step gives the next one at and above it): compared there with cvr's
        # value just below (a single scalar value, rule PV4b)
        at_node = np.isin(xs, np.array(p.get("RGBPoints", [np.nan])[0::4]))
        mine = np.stack([np.where(at_node, cvr_eval(ex, np.array(e[c::4]), t, True),
                                  cvr_eval(ex, np.array(e[c::4]), t, False)) for c in (1, 2, 3)], axis=1)
        err = float(np.max(np.abs(mine - ref)))
        if err <= 1 / 512:
            report("PASS", what, f"max error {err:.5f}")
        elif sel in known_gaps:
            report("XFAIL", what, f"max error {err:.4f} > 1/512: {known_gaps[sel]}")
        else:
            report("FAIL", what, f"max error {err:.4f} > 1/512 at x = {xs[int(np.argmax(np.max(np.abs(mine - ref), axis=1)))]:.4f}")


# ---- X7: .vtm from vtkXMLMultiBlockDataWriter (issue 31) ----
def vtm(name, xyz, q, function, array):
    if not DATA or not os.path.exists(os.path.join(DATA, xyz)):
        report("FAIL", f"X7 {name}", f"no NASA data ({DATA or 'CVR_DATA unset'})")
        return
    d = os.path.join(WORK, f"{name}_vtm")
    os.makedirs(d, exist_ok=True)
    grid = plot3d_grid(xyz, q, function)
    dims = [0, 0, 0]
    grid.GetDimensions(dims)
    nk = dims[2]
    cuts = [0, nk // 3, 2 * nk // 3, nk - 1]
    mb = vtk.vtkMultiBlockDataSet()
    for b in range(3):
        ex = vtk.vtkExtractGrid()
        ex.SetInputData(grid)
        ex.SetVOI(0, dims[0] - 1, 0, dims[1] - 1, cuts[b], cuts[b + 1])
        ex.Update()
        block = vtk.vtkStructuredGrid()
        block.DeepCopy(ex.GetOutput())
        mb.SetBlock(b, block)
    path = os.path.join(d, f"{name}.vtm")
    w = vtk.vtkXMLMultiBlockDataWriter()
    w.SetInputData(mb)
    w.SetFileName(path)
    w.Write()
    plot3d = ["--xyz", os.path.join(DATA, xyz), "--q", os.path.join(DATA, q), "--function", str(function)]
    blocks = ["--grid-file", path, "--array", array]
    rc, msg = cvr("info", *blocks, "--json")
    got = None
    if rc == 0:
        j = json.loads(msg)
        got = (j.get("blocks"), sum(1 for i in j.get("interfaces", []) if i.get("full")))
    report("PASS" if got == (3, 2) else "FAIL", f"X7 {name} .vtm of 3 blocks: cvr info lists 3 blocks, 2 full interfaces",
           "" if got == (3, 2) else f"cvr info: {got if got else msg.strip()}")
    truth = os.path.join(d, "truth.exr")
    rc, msg = cvr("raycast", *plot3d, "--size", "64x64", "--threads", "1", "-o", truth)
    if rc:
        report("FAIL", f"X7 {name}: PLOT3D raycast", msg.strip())
        return
    for sub in (["raycast"], ["render", "--method", "raycast"]):
        exr = os.path.join(d, "blocks.exr")
        rc, msg = cvr(*sub, *blocks, "--size", "64x64", "--threads", "1", "-o", exr)
        what = f"X7 {name} .vtm: cvr {' '.join(sub)} = the single grid's oracle (RMSE <= 1e-12)"
        if rc:
            report("FAIL", what, msg.strip())
            continue
        rc, msg = cvr("diff", exr, truth, "--json")
        rmse = json.loads(msg)["overall"]["rmse"] if rc in (0, 1) else None
        ok = rmse is not None and rmse <= 1e-12
        report("PASS" if ok else "FAIL", what, f"rmse {rmse}" if rmse is not None else msg.strip())
    ref, png = os.path.join(d, "plot3d.png"), os.path.join(d, "blocks.png")
    rc1, msg1 = render(ref, *plot3d)
    rc2, msg2 = render(png, *blocks)
    what = f"X7 {name} .vtm: cvr render --method incoherent = PLOT3D render (PNG bytes)"
    if rc1 or rc2:
        report("FAIL", what, (msg1 + msg2).strip())
    else:
        with open(ref, "rb") as f, open(png, "rb") as g:
            same = f.read() == g.read()
        report("PASS" if same else "FAIL", what, "" if same else "PNG bytes differ")
    subprocess.run(["rm", "-rf", d])


# ---- X8: cvr's .vtm and PLOT3D multi-grid files read by VTK (issue 31) ----
def k_blocks(grid, n=3):
    """the grid cut along k into n point-matched blocks (X7's cuts)"""
    dims = [0, 0, 0]
    grid.GetDimensions(dims)
    cuts = [0] + [(b + 1) * dims[2] // n for b in range(n - 1)] + [dims[2] - 1]
    out = []
    for b in range(n):
        ex = vtk.vtkExtractGrid()
        ex.SetInputData(grid)
        ex.SetVOI(0, dims[0] - 1, 0, dims[1] - 1, cuts[b], cuts[b + 1])
        ex.Update()
        block = vtk.vtkStructuredGrid()
        block.DeepCopy(ex.GetOutput())
        out.append(block)
    return out


def write_plot3d_multi(xyz_path, q_path, blocks):
    """PLOT3D multi-grid, little-endian, no record markers, float32, no IBLANK"""
    le_i, le_f = np.dtype("<i4"), np.dtype("<f4")
    dims = []
    for b in blocks:
        d = [0, 0, 0]
        b.GetDimensions(d)
        dims.append(d)
    head = np.array([len(blocks)] + [v for d in dims for v in d], dtype=le_i).tobytes()
    with open(xyz_path, "wb") as f:
        f.write(head)
        for b in blocks:
            pts = vtk_to_numpy(b.GetPoints().GetData()).astype(le_f)
            f.write(np.ascontiguousarray(pts.T).tobytes())
    with open(q_path, "wb") as f:
        f.write(head)
        for b in blocks:
            pd = b.GetPointData()
            f.write(np.array([0.5, 5.0, 1e6, 0.0], dtype=le_f).tobytes())  # Mach, alpha, Re, time
            rho = vtk_to_numpy(pd.GetArray("Density")).astype(le_f)
            mom = vtk_to_numpy(pd.GetArray("Momentum")).astype(le_f)
            e0 = vtk_to_numpy(pd.GetArray("StagnationEnergy")).astype(le_f)
            f.write(rho.tobytes() + np.ascontiguousarray(mom.T).tobytes() + e0.tobytes())


def same_block(mine, theirs, names):
    """'' when the points and the named point arrays are equal bit for bit (as float32), else what differs"""
    pa, pb = vtk_to_numpy(mine.GetPoints().GetData()), vtk_to_numpy(theirs.GetPoints().GetData())
    if pa.shape != pb.shape or not np.array_equal(pa.astype(np.float32), pb.astype(np.float32)):
        return f"points differ ({pa.dtype}{pa.shape} vs {pb.dtype}{pb.shape})"
    for n in names:
        a, b = mine.GetPointData().GetArray(n), theirs.GetPointData().GetArray(n)
        if a is None or b is None:
            return f"array {n} missing ({'cvr' if a is None else 'VTK'})"
        xa, xb = vtk_to_numpy(a), vtk_to_numpy(b)
        if xa.shape != xb.shape or not np.array_equal(xa.astype(np.float32), xb.astype(np.float32)):
            return f"array {n} differs ({xa.dtype}{xa.shape} vs {xb.dtype}{xb.shape})"
    return ""


def multiblock_blocks(out):
    it = out.NewIterator()
    it.InitTraversal()
    blocks = []
    while not it.IsDoneWithTraversal():
        blocks.append(it.GetCurrentDataObject())
        it.GoToNextItem()
    return blocks


def cvr_writes_multiblock(name, xyz, q, function):
    if not DATA or not os.path.exists(os.path.join(DATA, xyz)):
        report("FAIL", f"X8 {name}", f"no NASA data ({DATA or 'CVR_DATA unset'})")
        return
    d = os.path.join(WORK, f"{name}_mbwrite")
    os.makedirs(d, exist_ok=True)
    blocks = k_blocks(plot3d_grid(xyz, q, function))
    mx, mq = os.path.join(d, "mb.xyz"), os.path.join(d, "mb.q")
    write_plot3d_multi(mx, mq, blocks)
    q_arrays = ("Density", "Momentum", "StagnationEnergy")
    # PLOT3D -> cvr -> PLOT3D: the same bytes; VTK's PLOT3D reader reads cvr's files
    cx, cq = os.path.join(d, "cvr.xyz"), os.path.join(d, "cvr.q")
    rc, msg = cvr("convert", "--xyz", mx, "--q", mq, "-o", cx, "--q-out", cq, "--real-size", "4")
    what = f"X8 {name}: cvr convert of a 3-grid PLOT3D file to PLOT3D (float32) = its bytes"
    if rc:
        report("FAIL", what, msg.strip())
    else:
        with open(mx, "rb") as f, open(cx, "rb") as g, open(mq, "rb") as h, open(cq, "rb") as k:
            same = f.read() == g.read() and h.read() == k.read()
        report("PASS" if same else "FAIL", what, "" if same else "bytes differ")
        r = vtk.vtkMultiBlockPLOT3DReader()
        r.SetXYZFileName(cx)
        r.SetQFileName(cq)
        r.AutoDetectFormatOn()
        r.Update()
        got = multiblock_blocks(r.GetOutput())
        why = f"{len(got)} blocks" if len(got) != 3 else ""
        for b in range(min(3, len(got))):
            why = why or same_block(got[b], blocks[b], q_arrays)
        report("FAIL" if why else "PASS", f"X8 {name}: vtkMultiBlockPLOT3DReader reads cvr's multi-grid XYZ + Q "
               "as the 3 blocks written (points, Q arrays bit for bit)", why)
    # PLOT3D -> cvr -> .vtm, each compressor: vtkXMLMultiBlockDataReader
    for comp in COMPRESSORS:
        path = os.path.join(d, f"cvr_{comp}.vtm")
        rc, msg = cvr("convert", "--xyz", mx, "--q", mq, "--function", str(function), "-o", path, "--compress", comp)
        what = f"X8 {name}: vtkXMLMultiBlockDataReader reads cvr's .vtm (--compress {comp}) as the 3 blocks"
        if rc:
            report("FAIL", what, msg.strip())
            continue
        r = vtk.vtkXMLMultiBlockDataReader()
        r.SetFileName(path)
        r.Update()
        got = multiblock_blocks(r.GetOutput())
        why = f"{len(got)} blocks" if len(got) != 3 else ""
        for b in range(min(3, len(got))):
            why = why or same_block(got[b], blocks[b], q_arrays)
        report("FAIL" if why else "PASS", what, why)
    # X7's VTK-written .vtm -> cvr -> .vtm
    mbs = vtk.vtkMultiBlockDataSet()
    for b, blk in enumerate(blocks):
        mbs.SetBlock(b, blk)
    theirs = os.path.join(d, "vtk.vtm")
    w = vtk.vtkXMLMultiBlockDataWriter()
    w.SetInputData(mbs)
    w.SetFileName(theirs)
    w.Write()
    mine = os.path.join(d, "again.vtm")
    rc, msg = cvr("convert", "--grid-file", theirs, "--array", "Density", "-o", mine)
    what = f"X8 {name}: VTK's .vtm -> cvr convert -> .vtm keeps each block's points and Density"
    if rc:
        report("FAIL", what, msg.strip())
    else:
        r = vtk.vtkXMLMultiBlockDataReader()
        r.SetFileName(mine)
        r.Update()
        got = multiblock_blocks(r.GetOutput())
        why = f"{len(got)} blocks" if len(got) != 3 else ""
        for b in range(min(3, len(got))):
            why = why or same_block(got[b], blocks[b], ("Density",))
        report("FAIL" if why else "PASS", what, why)
    subprocess.run(["rm", "-rf", d])


print(f"xcheck: VTK {vtk.vtkVersion.GetVTKVersion()}, cvr {CVR}", flush=True)
# XCHECK_ONLY=X4 (or X1,X3, ...): run only those groups (a quick rerun while working; CI runs all)
ONLY = set(filter(None, os.environ.get("XCHECK_ONLY", "").split(",")))
if not ONLY or "X1" in ONLY or "X2" in ONLY:
    nasa("bluntfin", "bluntfinxyz.bin", "bluntfinq.bin", 100, "Density")
    nasa("post", "postxyz.bin", "postq.bin", 153, "VelocityMagnitude")
if not ONLY or "X3" in ONLY:
    blanked()
if not ONLY or "X5" in ONLY:
    pvts("bluntfin", "bluntfinxyz.bin", "bluntfinq.bin", 100, "Density")
    pvts("post", "postxyz.bin", "postq.bin", 153, "VelocityMagnitude")
if not ONLY or "X7" in ONLY:
    vtm("bluntfin", "bluntfinxyz.bin", "bluntfinq.bin", 100, "Density")
if not ONLY or "X8" in ONLY:
    cvr_writes_multiblock("bluntfin", "bluntfinxyz.bin", "bluntfinq.bin", 100)
if not ONLY or "X6" in ONLY:
    plot3d_names("bluntfin", "bluntfinxyz.bin", "bluntfinq.bin", 100)
    plot3d_names("post", "postxyz.bin", "postq.bin", 153)
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data")
# Presets cvr reads but knows to differ from VTK by more than 1/512, by name with the reason. Empty:
# the Diverging hue across +-pi (ParaView 6.0's "Viridis (matplotlib)", issue 28 item 4) now goes
# VTK 9.7's way (rule PV4a of src/view/tf_paraview.c).
known = {}
if not ONLY or "X4" in ONLY:
    presets(os.path.join(root, "paraview-6.0.1-ColorMaps.json"), "ParaView 6.0.1", known)
    presets(os.path.join(root, "paraview-master-ColorMaps.json"), "ParaView master", known)
print(f"xcheck: {results['PASS']} passed, {results['XFAIL']} known gaps (XFAIL), {results['FAIL']} failed", flush=True)
sys.exit(1 if results["FAIL"] else 0)
