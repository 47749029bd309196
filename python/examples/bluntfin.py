# bluntfin.py — README example: the blunt fin by incoherent projection and by the oracle, RMSE.
import os, cvr
data = os.environ.get("CVR_DATA", "../shared/data")  # VTK's PLOT3D files (docs/getting-started.md)
fin = cvr.Grid.plot3d(f"{data}/bluntfinxyz.bin", f"{data}/bluntfinq.bin", function=100)  # density
cam = cvr.Camera(azimuth=210, elevation=30, size=(256, 256))
image = cvr.render(fin, "incoherent", camera=cam, framebuffer="f32", unit_distance=0.4)
truth = cvr.raycast(fin, camera=cam, unit_distance=0.4)   # the exact oracle, float64
m = cvr.diff(image, truth, channels="rgb")  # .rgb: the CLI's PNG; .rgba: the buffer, alpha not coverage
print(f"blunt fin, incoherent vs oracle: rgb rmse {m['rmse']:.6f}, psnr {m['psnr']:.2f} dB "
      f"({image.stats['cells_drawn']} cells, {image.stats['render_s']:.3f} s)")
