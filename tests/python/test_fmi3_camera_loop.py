"""The camera loop with the tracker as its own FMI 3.0 FMU, fed the plant's frames as Binary.

systems/vmarths_virtual_camera_fmi3.ssd runs the FMI 3.0 structure, controller and virtual
plant with `tracker = external` and tracker.fmu between the plant's `image` and the controller;
the tracker asks the plant for the next frame's readout window (`aoi_*`), as the built-in
tracker places its window. Over 4 s of El Centro x0.8 from the start of the shaking, with the
improved controller and camera feedback:

- with the renderer's own lens (the tracker's defaults) the frames and the maths are the
  built-in tracker's, so the tracker indices and J2 equal those of the FMI 2.0 loop with the
  tracker inside the plant (to 1e-12);
- with the intrinsics `marths calibrate` estimates from virtual checkerboard views, bound to
  the tracker through an .ssv file, the tracker stays within its goals (normalised RMSE
  <= 0.2 % on displacement and rotation, J2 <= 5 %), and indices.json names the calibration;
- the outside OpenCV tracker (tests/opencv_tracker, built by scripts/build-opencv-tracker)
  runs in the same loop by a change of the SSP file only
  (systems/vmarths_virtual_camera_opencv_fmi3.ssd: its component, its lever, no aoi_*
  connections, so the plant draws the whole sensor) over 2 s (whole-sensor frames are slow to
  draw on a CPU); its tracker indices are printed beside ours and meet the same goals.
"""
import json
import re
import subprocess

import numpy as np
import pytest

from conftest import BENCH, OPENCV_GROUP, ROOT, marths_bin

# on the worker that builds the OpenCV tracker (conftest.opencv_tracker_fmu), its module fixtures once
pytestmark = pytest.mark.xdist_group(OPENCV_GROUP)

SYSTEM = ROOT / "systems" / "vmarths_virtual_camera_fmi3.ssd"


@pytest.fixture(scope="module")
def record(tmp_path_factory):
    """El Centro from 0.5 s before the shaking starts (the record has 5 s of zeros)."""
    rec = np.loadtxt(BENCH / "ground_motions" / "ElCentroAccelNoScaling.csv", delimiter=",",
                     comments="#")
    keep = (rec[:, 0] >= 4.5) & (rec[:, 0] <= 9.0)
    cut = tmp_path_factory.mktemp("record") / "elcentro_cut.csv"
    np.savetxt(cut, np.column_stack([rec[keep, 0] - 4.5, rec[keep, 1]]), delimiter=",",
               header="time_s,accel_m_per_s2", comments="")
    return cut


def run(out, record, *args, duration=4):
    r = subprocess.run([marths_bin(), "run", *args, "--record", str(record), "--scale", "0.8",
                        "--duration", str(duration), "--trials", "1",
                        "--set", "controller.mode=improved",
                        "--out", str(out), "--quiet", "--no-plots"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr + r.stdout
    return json.load(open(out / "indices.json"))


def numbers(d):
    return {k: v for k, v in d.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}


@pytest.fixture(scope="module")
def built_in(tmp_path_factory, record):
    return run(tmp_path_factory.mktemp("builtin"), record, "--plant", "virtual",
               "--feedback", "camera")


def test_separate_tracker_fmu_equals_the_built_in_tracker(tmp_path, record, built_in):
    d = run(tmp_path, record, "--system", str(SYSTEM))
    ours, theirs = numbers(d["tracker"]), numbers(built_in["tracker"])
    print(f"tracker.fmu: {d['tracker']}\nbuilt in:    {built_in['tracker']}")
    assert ours.keys() == theirs.keys() and ours
    for k in ours:
        assert ours[k] == pytest.approx(theirs[k], rel=1e-12, abs=1e-12), k
    assert d["trials"][0]["J2"] == pytest.approx(built_in["trials"][0]["J2"], rel=1e-12)


def with_calibration(ssv):
    """The camera system with the tracker's intrinsics bound to an .ssv file."""
    text = SYSTEM.read_text()
    binding = (f'<ssd:ParameterBindings><ssd:ParameterBinding source="{ssv}"/>'
               f'</ssd:ParameterBindings>')
    tracker = re.search(r'<ssd:Component name="tracker".*?</ssd:Component>', text, re.S).group(0)
    assert "<ssd:ParameterBindings>" not in tracker, "the tracker's defaults are its start values"
    return text.replace(tracker, tracker.replace("</ssd:Component>", binding + "</ssd:Component>"))


def test_calibrated_intrinsics_keep_the_tracker_within_its_goals(tmp_path, record):
    ssv = tmp_path / "calibration.ssv"
    r = subprocess.run([marths_bin(), "calibrate", "--out", str(ssv)], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr + r.stdout
    ssd = tmp_path / "calibrated.ssd"
    ssd.write_text(with_calibration(ssv).replace('source="../target/', f'source="{ROOT}/target/'))
    d = run(tmp_path / "run", record, "--system", str(ssd))
    t, j2 = d["tracker"], d["trials"][0]["J2"]
    print(f"calibrated intrinsics: tracker {t}, J2 {j2}")
    assert "marths calibrate" in json.dumps(t)
    assert t["disp_nrmse_pct"] <= 0.2 and t["rot_nrmse_pct"] <= 0.2, t
    assert max(j2) <= 5.0, j2


def test_the_opencv_tracker_swaps_in_through_the_ssp_file(tmp_path, record, opencv_tracker_fmu):
    opencv = ROOT / "systems" / "vmarths_virtual_camera_opencv_fmi3.ssd"
    theirs = run(tmp_path / "opencv", record, "--system", str(opencv), duration=2)["tracker"]
    ours = run(tmp_path / "ours", record, "--system", str(SYSTEM), duration=2)["tracker"]
    for name, t in (("tracker.fmu (marths)", ours), ("opencv_tracker.fmu", theirs)):
        print(f"{name:22} displacement NRMSE {t['disp_nrmse_pct']:.4f} %, rotation NRMSE "
              f"{t['rot_nrmse_pct']:.4f} %, delay {t['delay_samples']} samples")
    # ours over the same 2 s, marths' tracker.fmu: inline, as the built-in tracker it equals
    # (test above), so no delay (docs/REALTIME.md: the default camera is inline, delay 0);
    # displacement within the goal (normalised RMSE <= 0.2 %). Its rotation meets the 0.2 % goal
    # over the 4 s of the tests above, not over these 2 s (about 0.24 %, 0.07 % over 4 s): the
    # first 2 s rotate the node over a smaller range, which the normalisation divides by. Here it
    # must beat the seed study's tracker (rotation NRMSE 1.10 %, docs/RESULTS.md,
    # master/src/seed_study.rs)
    assert "tracker.fmu" in ours["source"] and "FMI 3.0" in ours["source"], ours
    assert ours["delay_samples"] == 0, ours
    assert ours["disp_nrmse_pct"] <= 0.2 and ours["rot_nrmse_pct"] < 1.10, ours
    assert "opencv_tracker" in theirs["source"], theirs
    assert theirs["disp_nrmse_pct"] <= 0.2 and theirs["rot_nrmse_pct"] <= 0.2, theirs
    assert theirs["delay_samples"] is not None and abs(theirs["delay_samples"]) <= 1, theirs
