"""The outside tracker FMU (tests/opencv_tracker: C++ against the FMI 3.0 headers FMPy ships,
OpenCV's pyramidal Lucas-Kanade), built by scripts/build-opencv-tracker.

Here it is checked on its own, under FMPy, against frames whose motion is known exactly: a
speckle texture moved by cv2.warpAffine (rotation phi about the sensor centre plus a
translation t, in pixels), sent with the frame header of docs/MODEL.md ("Tracker"). With no lens
distortion and fx = fy = f the node's displacement is distance * t_x / f and its rotation -phi
(image y points down); the lever is zero. The camera loop with it in place of marths' tracker
is in test_fmi3_camera_loop.py.
"""
import re
import struct

import numpy as np
import pytest

from conftest import OPENCV_GROUP

cv2 = pytest.importorskip("cv2")
fmpy = pytest.importorskip("fmpy")
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi3 import FMU3Slave  # noqa: E402

# on the worker that builds the OpenCV tracker (conftest.opencv_tracker_fmu)
pytestmark = pytest.mark.xdist_group(OPENCV_GROUP)

W, H = 320, 240
F = 923.5
DISTANCE = 0.375


@pytest.fixture(scope="module")
def opencv_fmu(opencv_tracker_fmu):
    return opencv_tracker_fmu


def frame_bytes(index, image, x0=0, y0=0):
    h, w = image.shape
    return b"MGF1" + struct.pack("<IHHHHHH", index, W, H, x0, y0, w, h) + image.tobytes()


def texture():
    rng = np.random.default_rng(3)
    t = cv2.GaussianBlur(rng.uniform(0, 255, (2 * H, 2 * W)).astype(np.float32), (0, 0), 1.6)
    t = cv2.normalize(t, None, 20, 235, cv2.NORM_MINMAX)
    return cv2.resize(t, (W, H), interpolation=cv2.INTER_AREA)


def moved(tex, phi, t):
    c = np.array([(W - 1) / 2, (H - 1) / 2])
    r = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    m = np.hstack([r, (c + t - r @ c)[:, None]])
    img = cv2.warpAffine(tex, m, (W, H), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def open_tracker(path, messages=None):
    """An instance of the tracker with its intrinsics set; its log messages (status, text) go
    to `messages` if given (else fmpy prints them)."""
    md = fmpy.read_model_description(path, validate=True)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=fmpy.extract(path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="opencv")
    if messages is None:
        fmu.instantiate()
    else:
        fmu.instantiate(logMessage=lambda env, status, category, message: messages.append(
            (status, message.decode())))
    fmu.setFloat64([vr["fx"], vr["fy"], vr["k1"], vr["k2"]], [F, F, 0.0, 0.0])
    return fmu, vr


def test_fmpy_validates_it(opencv_fmu):
    from fmpy.validation import validate_fmu
    assert validate_fmu(opencv_fmu) == []


def test_it_measures_known_motion(opencv_fmu):
    tex = texture()
    fmu, vr = open_tracker(opencv_fmu)
    fmu.enterInitializationMode()
    fmu.setBinary([vr["image"]], [frame_bytes(0, moved(tex, 0.0, np.zeros(2)))])
    fmu.exitInitializationMode()
    h = 1 / 1024
    err_x, err_theta = [], []
    for k in range(1, 40):
        phi = 0.002 * np.sin(k / 5)
        t = np.array([8 * np.sin(k / 7), 1.5 * np.cos(k / 4) - 1.5])
        fmu.setBinary([vr["image"]], [frame_bytes(k, moved(tex, phi, t))])
        fmu.doStep((k - 1) * h, h)
        x, theta = fmu.getFloat64([vr["x_camera"], vr["theta_camera"]])
        assert fmu.getInt32([vr["frame"]]) == [k]
        err_x.append(x - DISTANCE * t[0] / F)
        err_theta.append(theta + phi)
    fmu.terminate()
    fmu.freeInstance()
    px = DISTANCE / F  # one pixel on the face [m]
    assert np.max(np.abs(err_x)) < 0.05 * px
    assert np.max(np.abs(err_theta)) < 2e-4


def test_it_refuses_a_frame_before_the_reference(opencv_fmu):
    messages = []
    fmu, vr = open_tracker(opencv_fmu, messages)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setBinary([vr["image"]], [frame_bytes(3, moved(texture(), 0.0, np.zeros(2)))])
    assert messages == []
    # fmi3Error from fmi3DoStep (fmpy raises it), with the tracker's reason logged
    with pytest.raises(FMICallException, match=re.escape("fmi3DoStep failed with status 3 (error).")):
        fmu.doStep(0.0, 1 / 1024)
    assert messages == [(3, "frame 3 arrived before the reference frame 0: the host must pass the plant's "
                            "image at initialization")], messages
    fmu.freeInstance()
