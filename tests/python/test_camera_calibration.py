"""Cross-check of the virtual calibration against OpenCV.

The Rust test `virtual_calibration_recovers_the_renderer_camera` renders the 200 x 200 mm
checkerboard (50 mm squares) in 9 poses at 375 mm and calibrates with our detector and Zhang
implementation; with MARTHS_CALIBRATION_DUMP it also writes the 9 pictures and its result. Here
OpenCV (an independent oracle) finds the corners in the same PNG files itself
(findChessboardCornersSB, else findChessboardCorners + cornerSubPix) and runs calibrateCamera
with the same model (k1, k2, p1, p2; k3 fixed at 0). Both must agree with each other and with
the renderer's camera (f = 923.365 / 923.802 px, principal point at the image centre).
"""
import json
import os
import subprocess

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2", reason="pip install opencv-python-headless")

from conftest import ROOT

# the renderer's lens (marths_camera::intrinsics::Intrinsics::seed(640, 480))
TRUTH = {"fx": 923.365, "fy": 923.802, "cx": 319.5, "cy": 239.5, "k1": -0.008, "k2": 0.074}
SQUARE_M = 0.05
INNER = (3, 3)


@pytest.fixture(scope="module")
def dump(tmp_path_factory):
    out = tmp_path_factory.mktemp("calibration")
    env = dict(os.environ, MARTHS_CALIBRATION_DUMP=str(out), XDG_RUNTIME_DIR=os.environ.get("XDG_RUNTIME_DIR", "/tmp"))
    subprocess.run(
        # --release --workspace: the build scripts/test already made (same profile and features)
        ["cargo", "test", "--quiet", "--release", "--workspace", "--test", "calibration",
         "virtual_calibration_recovers_the_renderer_camera"],
        cwd=ROOT, env=env, check=True, capture_output=True, timeout=1800)
    return out


def opencv_corners(img):
    ok, corners = cv2.findChessboardCornersSB(img, INNER, flags=cv2.CALIB_CB_ACCURACY)
    if ok:
        return corners.reshape(-1, 2)
    ok, corners = cv2.findChessboardCorners(img, INNER)
    if ok:
        crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_MAX_ITER, 100, 1e-4)
        return cv2.cornerSubPix(img, corners, (8, 8), (-1, -1), crit).reshape(-1, 2)
    return None


def test_opencv_agrees_with_our_calibration(dump):
    ours = json.loads((dump / "calibration.json").read_text())["intrinsics"]
    objp = np.array([[i * SQUARE_M, j * SQUARE_M, 0.0] for j in range(INNER[1]) for i in range(INNER[0])], np.float32)
    obj, img_pts, size = [], [], None
    for k in range(9):
        img = cv2.imread(str(dump / f"board_{k}.png"), cv2.IMREAD_GRAYSCALE)
        size = img.shape[::-1]
        c = opencv_corners(img)
        if c is not None:
            obj.append(objp)
            img_pts.append(c.astype(np.float32))
    assert len(obj) >= 6, f"OpenCV found the board in only {len(obj)} of 9 pictures"
    flags = cv2.CALIB_FIX_K3
    rms, K, dist, _, _ = cv2.calibrateCamera(obj, img_pts, size, None, None, flags=flags)
    cv = {"fx": K[0, 0], "fy": K[1, 1], "cx": K[0, 2], "cy": K[1, 2], "k1": dist[0, 0], "k2": dist[0, 1]}
    print(f"OpenCV ({len(obj)} views): rms {rms:.4f} px, {cv}")
    print(f"ours: {ours}")
    # OpenCV itself reaches the renderer's focal length (independent check of the renderer).
    assert abs(cv["fx"] / TRUTH["fx"] - 1) < 2e-3 and abs(cv["fy"] / TRUTH["fy"] - 1) < 2e-3
    assert rms < 0.1
    # Ours and OpenCV's agree (focal length within 0.2 %, principal point within 2 px).
    assert abs(ours["fx"] / cv["fx"] - 1) < 2e-3 and abs(ours["fy"] / cv["fy"] - 1) < 2e-3
    assert abs(ours["cx"] - cv["cx"]) < 2.0 and abs(ours["cy"] - cv["cy"]) < 2.0
    # both reach the renderer's principal point (2 px) and lens (k1, k2 within half their true
    # values: a distortion of the wrong sign, or lost, fails)
    for who, k in (("ours", ours), ("OpenCV", cv)):
        assert abs(k["cx"] - TRUTH["cx"]) < 2.0 and abs(k["cy"] - TRUTH["cy"]) < 2.0, (who, k)
        for c in ("k1", "k2"):
            assert abs(k[c] - TRUTH[c]) < 0.5 * abs(TRUTH[c]), (who, c, k[c], TRUTH[c])
