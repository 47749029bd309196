"""bench_vtk.py -- issue 16's peer measurement for the projection methods (`make bench-peers`).

Reads a NASA PLOT3D grid with vtkMultiBlockPLOT3DReader (binary, one grid, big-endian, no
IBLANK, no byte counts: docs/getting-started.md "The NASA grids"; auto-detection on), splits it into tetrahedra
(vtkDataSetTriangleFilter), renders 512 x 512 offscreen with vtkProjectedTetrahedraMapper and a
transfer function like cvr's default (blue-green-red, opacity 0..1 over the scalar range,
function 100 density, or the one named: bench_peers.sh gives the post 153, velocity
magnitude, as tools/bench/bench_raycast.c does: its density is constant), and prints the median time of a re-render after a small camera turn
(context creation and the first render excluded); then the same for
vtkUnstructuredGridVolumeRayCastMapper (the oracle's peer), median of 3 turns.

Usage: bench_vtk.py DATA_DIR NAME[:FUNCTION]...   (NAME: bluntfin, post; FUNCTION default 100)
Prints per grid "vtk-pt NAME FN SECONDS CELLS TETS WINDOW VERSION" and "vtk-rc NAME FN SECONDS", or "VTK: not measured: REASON".
"""
import os
import statistics
import sys
import time


def median_turns(cam, win, n):
    """The median time of n re-renders, each after a 2-degree turn of the camera."""
    times = []
    for _ in range(n):
        cam.Azimuth(2.0)
        t0 = time.perf_counter()
        win.Render()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    data = sys.argv[1]
    names = sys.argv[2:]
    try:
        import vtk
    except Exception as e:  # noqa: BLE001
        print("VTK: not measured: import vtk failed: %s" % e)
        return 0
    vtk.vtkLogger.SetStderrVerbosity(vtk.vtkLogger.VERBOSITY_OFF)
    for arg in names:
        name, _, fn = arg.partition(":")
        fn = int(fn or 100)
        xyz = os.path.join(data, name + "xyz.bin")
        q = os.path.join(data, name + "q.bin")
        if not (os.path.exists(xyz) and os.path.exists(q)):
            print("VTK: not measured: %s: %s/%s missing" % (name, xyz, q))
            continue
        try:
            r = vtk.vtkMultiBlockPLOT3DReader()
            r.SetXYZFileName(xyz)
            r.SetQFileName(q)
            r.SetScalarFunctionNumber(fn)
            r.AutoDetectFormatOn()
            r.Update()
            grid = r.GetOutput().GetBlock(0)
            cells = grid.GetNumberOfCells()
            tf = vtk.vtkDataSetTriangleFilter()
            tf.SetInputData(grid)
            tf.Update()
            ug = tf.GetOutput()
            ug.GetPointData().SetActiveScalars(grid.GetPointData().GetScalars().GetName())
            lo, hi = ug.GetPointData().GetScalars().GetRange()
            ctf = vtk.vtkColorTransferFunction()
            ctf.AddRGBPoint(lo, 0, 0, 1)
            ctf.AddRGBPoint(0.5 * (lo + hi), 0, 1, 0)
            ctf.AddRGBPoint(hi, 1, 0, 0)
            otf = vtk.vtkPiecewiseFunction()
            otf.AddPoint(lo, 0.0)
            otf.AddPoint(hi, 1.0)
            prop = vtk.vtkVolumeProperty()
            prop.SetColor(ctf)
            prop.SetScalarOpacity(otf)
            prop.SetScalarOpacityUnitDistance(ug.GetLength() / 8.0)
            prop.SetInterpolationTypeToLinear()
            m = vtk.vtkProjectedTetrahedraMapper()
            m.SetInputData(ug)
            vol = vtk.vtkVolume()
            vol.SetMapper(m)
            vol.SetProperty(prop)
            ren = vtk.vtkRenderer()
            ren.AddVolume(vol)
            ren.SetBackground(0, 0, 0)
            win = vtk.vtkRenderWindow()
            win.SetOffScreenRendering(1)
            win.AddRenderer(ren)
            win.SetSize(512, 512)
            cam = ren.GetActiveCamera()
            ren.ResetCamera()
            cam.Azimuth(30)
            cam.Elevation(20)
            win.Render()  # context creation, first upload: untimed
            if not m.IsSupported(win):
                print("VTK: not measured: %s: vtkProjectedTetrahedraMapper unsupported on %s"
                      % (name, win.GetClassName()))
                continue
            print("vtk-pt %s %d %.4f %d %d %s %s" % (name, fn, median_turns(cam, win, 7), cells,
                                               ug.GetNumberOfCells(), win.GetClassName(),
                                               vtk.vtkVersion.GetVTKVersion()))
            sys.stdout.flush()
            # The oracle's peer: VTK's unstructured-grid ray caster (Bunyk, float, approximate).
            rc = vtk.vtkUnstructuredGridVolumeRayCastMapper()
            rc.SetInputData(ug)
            vol.SetMapper(rc)
            win.Render()  # builds its structures: untimed
            print("vtk-rc %s %d %.4f" % (name, fn, median_turns(cam, win, 3)))
            sys.stdout.flush()
        except Exception as e:  # noqa: BLE001
            print("VTK: not measured: %s: %s" % (name, e))
    return 0


if __name__ == "__main__":
    sys.exit(main())
