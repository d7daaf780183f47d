"""Cross-check of the virtual calibration against OpenCV.

The Rust test `virtual_calibration_recovers_the_renderer_camera` renders the 200 x 200 mm
checkerboard (50 mm squares) in 9 poses at 375 mm and calibrates with our detector and Zhang
implementation; with MARTHS_CALIBRATION_DUMP it also writes the 9 pictures and its result. Here
OpenCV (an independent oracle) finds the corners in the same PNG files itself
(findChessboardCornersSB, else findChessboardCorners + cornerSubPix) and runs calibrateCamera
with the same model (k1, k2, p1, p2; k3 fixed at 0). Each must reach the renderer's camera
(f = 923.365 / 923.802 px, principal point at the image centre, k1 = -0.008, k2 = 0.074, no
tangential distortion) within 3 of its own standard deviations (the least-squares fit's:
OpenCV's calibrateCameraExtended, ours in calibration.json), and the two must agree within
their combined deviations.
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
        # --release --workspace: the build scripts/test already made (same profile and features);
        # the camera's integration tests are one binary, this test its module calibration
        ["cargo", "test", "--quiet", "--release", "--workspace", "--test", "integration",
         "calibration::virtual_calibration_recovers_the_renderer_camera"],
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
    result = json.loads((dump / "calibration.json").read_text())
    ours, ours_sd = result["intrinsics"], result["std_dev"]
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
    rms, K, dist, _, _, sd_intrinsics, _, _ = cv2.calibrateCameraExtended(obj, img_pts, size, None, None, flags=flags)
    names = ("fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2")
    cv = dict(zip(names, [K[0, 0], K[1, 1], K[0, 2], K[1, 2], *dist.ravel()[:4]]))
    # OpenCV's standard deviations of its estimate (stdDeviationsIntrinsics: fx, fy, cx, cy,
    # k1, k2, p1, p2, k3, ...), from its fit's residual variance through (J^T J)^-1
    cv_sd = dict(zip(names, sd_intrinsics.ravel()[:8]))
    print(f"OpenCV ({len(obj)} views): rms {rms:.4f} px, {cv}, sd {cv_sd}")
    print(f"ours: {ours}, sd {ours_sd}")
    assert rms < 0.1
    # each calibration reaches the renderer's camera (no tangential distortion) within 3 of its
    # own standard deviations: the tolerance is the method's, not chosen here
    truth = dict(TRUTH, p1=0.0, p2=0.0)
    for who, k, sd in (("ours", ours, ours_sd), ("OpenCV", cv, cv_sd)):
        for c in names:
            assert np.isfinite(sd[c]) and sd[c] > 0, (who, c, sd[c])
            z = (k[c] - truth[c]) / sd[c]
            assert abs(z) < 3, f"{who}: {c} = {k[c]} vs the renderer's {truth[c]}: {z:+.2f} sd ({sd[c]:.3g})"
    # our corners (0.017 px rms against OpenCV's 0.024) pin the lens down well enough to tell
    # each distortion coefficient's sign: a lost or flipped one lies beyond the bound
    for c in ("k1", "k2"):
        assert 3 * ours_sd[c] < abs(truth[c]), (c, ours_sd[c])
    # ours and OpenCV's agree within their combined deviations (independent corner finders on
    # the same pictures)
    for c in names:
        both = np.hypot(ours_sd[c], cv_sd[c])
        assert abs(ours[c] - cv[c]) < 3 * both, (c, ours[c], cv[c], both)
