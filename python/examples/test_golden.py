# test_golden.py — README example: a golden-image test with pytest and cvr.diff. The incoherent
# projection of a synthetic O-grid, rendered into the float framebuffer, against the exact oracle
# of the same grid and view stored once (the C example data/examples/golden.c uses the same file).
import os
import pytest
import cvr

GOLDEN = os.path.join(os.path.dirname(__file__), "..", "..", "data", "examples", "golden-ogrid.exr")
CAMERA = cvr.Camera(azimuth=30, elevation=20, size=(128, 96))      # cvr's default view, 128 x 96
TOLERANCE = 0.005                                                  # RGB RMSE; measured 0.0027


def test_incoherent_against_the_oracle() -> None:
    grid = cvr.Grid.synthetic("ogrid:9x17x5")
    if not os.path.exists(GOLDEN):                                 # the first run writes the golden
        cvr.write_image(GOLDEN, cvr.raycast(grid, camera=CAMERA))  # the oracle's floats
        pytest.skip("golden image written: " + GOLDEN)
    image = cvr.render(grid, "incoherent", camera=CAMERA, framebuffer="f32")
    m = cvr.diff(image, GOLDEN, channels="rgb")                    # alpha is not coverage: left out
    assert m["rmse"] <= TOLERANCE, m
