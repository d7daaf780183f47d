"""The plant FMU in mode = virtual through fmpy and through the Rust master.

- Without the camera, through fmpy's FMU2Slave: the 1 Hz, 10 mm sine response against the
  state-space mode of the same FMU (< 5 % normalised RMS on the strokes and the node
  displacement), the servo dynamics against scipy (zpk2ss -> cont2discrete zoh: the strokes the
  rods are driven to; the bay's strokes fall short of them by the frame's give), the FMU state
  (get/set, serialize into a fresh instance) continuing bit for bit.
- With the camera (needs a GPU or Mesa's lavapipe / llvmpipe): frame counter and camera outputs
  through fmpy, and a short closed loop through `marths run` (structure + controller + virtual
  plant + camera, 4 s of El Centro x0.8 from the start of the shaking, the improved controller,
  feedback = camera): the tracker block of indices.json (normalised RMSE <= 0.2 % on
  displacement and rotation, delay <= 1 sample against the true node motion) and J2 <= 5 %.
  The whole record (41 s, about 25 s of wall time) is a documented command, not a CI test:
      XDG_RUNTIME_DIR=/tmp target/release/marths run --plant virtual --feedback camera \
          --set controller.mode=improved [--trials 1] [--set plant.camera_width=640 ...]
  (figures in README.md "Results").
"""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import BENCH, ROOT, SUITE, fmu_path, marths_bin
from fmpy_slave import assert_state_continues_identically, state_runs
from test_plant import H, Plant, scipy_response

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")


def sine(n, amplitude=10.0, f=1.0):
    u = amplitude * np.sin(2 * np.pi * f * H * np.arange(n))
    return np.column_stack([u, u])


def nrms(a, b):
    return np.sqrt(np.sum((a - b) ** 2) / np.sum(b ** 2))


OUTS = ("stroke1", "stroke2", "stroke1_meas", "stroke2_meas", "x_node", "theta_node")


def test_virtual_sine_follows_the_state_space_mode(tmp_path):
    u = sine(3 * 1024)
    virtual = Plant(tmp_path / "v", mode="virtual", camera=False, noise=False).run(u, OUTS)
    state_space = Plant(tmp_path / "s", mode="state-space", noise=False).run(u, OUTS)
    skip = 1024
    e = [nrms(virtual[skip:, j], state_space[skip:, j]) for j in range(5)]
    print("fmpy, 1 Hz 10 mm sine, virtual vs state-space NRMS over 1-3 s: "
          + ", ".join(f"{n} {100 * v:.3f} %" for n, v in zip(OUTS, e)))
    assert max(e) < 0.05, e
    assert e[0] > 1e-4, "the bay's compliance must show"


def test_servo_dynamics_are_the_identified_plant_and_the_bay_gives(tmp_path):
    """Held commands: the rods are driven to scipy's response of the identified plant; at rest
    the true strokes fall short of it by the servo springs' give, load / k (k = 2e8 N/m, the
    bay's servo stiffness, virtual_bay/params.rs)."""
    n = 2048
    u = np.tile([4.0, 2.5], (n, 1))
    p = Plant(tmp_path / "v", mode="virtual", camera=False, noise=False)
    out = p.run(u, ("stroke1", "stroke2", "load1", "load2"))
    drive = scipy_response(np.vstack([u, u[-1:]]))[1:]  # at the end of each step
    give = drive[-1] - out[-1, :2]
    load_over_k = out[-1, 2:] / 2e8 * 1e3
    print(f"held u {u[0]} mm: scipy drive {drive[-1]} mm, bay strokes {out[-1, :2]} mm, "
          f"give {give} mm, load / k {load_over_k} mm")
    assert np.all(np.abs(give) > 1e-3), "the frame gives"
    np.testing.assert_allclose(give, load_over_k, rtol=0.02)


@pytest.mark.parametrize("camera", [False, True], ids=["camera off", "camera on"])
def test_virtual_fmu_state_roundtrip(tmp_path, camera):
    u = sine(600, amplitude=5.0, f=2.0)
    outs = OUTS + (("x_camera", "theta_camera") if camera else ())
    made = []

    def make():
        made.append(Plant(tmp_path / f"p{len(made)}", mode="virtual", camera=camera))
        return made[-1]

    def drive(p, k):
        p.fmu.setReal([p.vr["u1"], p.vr["u2"]], list(u[k]))
        p.step()
        return p.get(*outs) + ([float(p.fmu.getInteger([p.vr["frame"]])[0])] if camera else [])

    if not camera:
        assert_state_continues_identically(make, drive, 300, 300)
    else:
        # everything continues bit for bit, the camera's outputs included (the state carries
        # the camera's memory); the two camera instances live side by side
        first, again, fresh = state_runs(make, drive, 300, 300)
        assert np.ptp(first[:, outs.index("x_camera")]) > 1e-4, "the camera sees the motion"
        for other, what in ((again, "after fmi2SetFMUstate"), (fresh, "in a fresh instance")):
            np.testing.assert_array_equal(first, other, err_msg=what)
    for p in made:
        p.close()


def test_camera_outputs_through_fmpy(tmp_path):
    # a sway and a turn of the coupler about as large as the El Centro x0.8 loop's (x +/-5 mm,
    # theta +/-0.015 rad: the normalised RMSE is relative to the range), the drive of
    # fmus/plant/tests/integration/virtual_camera_loop.rs
    n = 768
    t = H * np.arange(n)
    ramp = np.minimum(t / 0.25, 1.0)
    sway, turn = 6 * ramp * np.sin(2 * np.pi * 2 * t), 3 * ramp * np.sin(2 * np.pi * 3 * t)
    u = np.column_stack([sway + turn, sway - turn])
    p = Plant(tmp_path / "c", mode="virtual")
    out = p.run(u, ("x_node", "theta_node", "x_camera", "theta_camera"))
    frames = p.fmu.getInteger([p.vr["frame"]])[0]
    assert frames == n
    x, th, xc, thc = out.T
    ex = np.sqrt(np.mean((xc - x) ** 2)) / np.ptp(x) * 100
    et = np.sqrt(np.mean((thc - th) ** 2)) / np.ptp(th) * 100
    print(f"fmpy, camera on: {frames} frames, x range {np.ptp(x) * 1e3:.2f} mm NRMSE {ex:.4f} %, "
          f"theta range {np.ptp(th):.4f} rad NRMSE {et:.4f} %")
    assert ex < 0.2 and et < 0.2


def test_short_closed_loop_with_the_camera_meets_the_tracker_and_j2_targets(tmp_path):
    for name in SUITE:
        fmu_path(name)
    # El Centro from 0.5 s before the shaking starts (the record has 5 s of zeros) to 4 s in
    src = BENCH / "ground_motions" / "ElCentroAccelNoScaling.csv"
    rec = np.loadtxt(src, delimiter=",", comments="#")
    keep = (rec[:, 0] >= 4.5) & (rec[:, 0] <= 9.0)
    cut = tmp_path / "elcentro_cut.csv"
    np.savetxt(cut, np.column_stack([rec[keep, 0] - 4.5, rec[keep, 1]]), delimiter=",",
               header="time_s,accel_m_per_s2", comments="")
    out = tmp_path / "run"
    r = subprocess.run([marths_bin(), "run", "--plant", "virtual", "--feedback", "camera",
                        "--record", str(cut), "--scale", "0.8", "--duration", "4", "--trials", "1",
                        "--set", "controller.mode=improved", "--out", str(out), "--quiet",
                        "--no-plots"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr + r.stdout
    d = json.load(open(out / "indices.json"))
    t, j2 = d["tracker"], d["trials"][0]["J2"]
    print(f"closed loop, 4 s of El Centro x0.8, camera feedback: tracker {t}, J2 {j2}, "
          f"real-time factor {d['realtime_factor']:.2f} (test build machine)")
    assert t["disp_nrmse_pct"] <= 0.2 and t["rot_nrmse_pct"] <= 0.2, t
    assert t["delay_samples"] is not None and abs(t["delay_samples"]) <= 1, t
    assert max(j2) <= 5.0, j2


@pytest.mark.parametrize("rate", [100.0, 240.0, 300.0])
def test_camera_rates_that_do_not_divide_1024_through_the_master(tmp_path, rate):
    """The virtual plant's camera at a rate that does not divide the 1024 Hz step, in the
    closed loop through `marths run` (2 s of El Centro x0.8 from the start of the shaking):
    after the step ending at t the frame counter is floor(rate t) (frame j is taken at
    j / rate), frames are floor or ceil(1024 / rate) steps apart, the reading is held bit for
    bit between them and fresh at each, and the reading held on each row is the true node
    motion at its frame's instant (the rows' truth, interpolated there), not at the end of the
    step it falls in."""
    for name in SUITE:
        fmu_path(name)
    src = BENCH / "ground_motions" / "ElCentroAccelNoScaling.csv"
    rec = np.loadtxt(src, delimiter=",", comments="#")
    keep = (rec[:, 0] >= 4.5) & (rec[:, 0] <= 7.0)
    cut = tmp_path / "elcentro_cut.csv"
    np.savetxt(cut, np.column_stack([rec[keep, 0] - 4.5, rec[keep, 1]]), delimiter=",",
               header="time_s,accel_m_per_s2", comments="")
    out = tmp_path / "run"
    r = subprocess.run([marths_bin(), "run", "--plant", "virtual", "--record", str(cut), "--scale", "0.8",
                        "--duration", "2", "--trials", "1", "--set", "controller.mode=improved",
                        "--set", f"plant.camera_rate={rate:g}", "--out", str(out), "--quiet", "--no-plots"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr + r.stdout
    d = np.genfromtxt(out / "results.csv", delimiter=",", names=True)
    t, frame = d["time"], d["plantframe"]
    assert np.array_equal(frame, np.floor(rate * t + 1e-9)), np.flatnonzero(frame != np.floor(rate * t + 1e-9))[:5]
    # the holds the rate implies: 1024 / rate steps per frame, so a row without a new frame
    # repeats the row before bit for bit (zero-order hold of the last reading) and a row with
    # one carries a fresh reading
    new = np.diff(frame) == 1
    assert np.all(new | (np.diff(frame) == 0)), "at most one frame per 1/1024 s step"
    held = (np.diff(d["plantx_camera"]) == 0) & (np.diff(d["planttheta_camera"]) == 0)
    assert np.all(held[~new]), np.flatnonzero(~held & ~new)[:5]
    assert not np.any(held[new & (frame[1:] > 1)]), np.flatnonzero(held & new)[:5]
    runs = np.diff(np.flatnonzero(np.diff(frame)))  # steps between consecutive frames
    assert set(runs) <= {int(np.floor(1024 / rate)), int(np.ceil(1024 / rate))}, sorted(set(runs))
    taken = frame / rate
    x = np.interp(taken, t, d["plantx_node"])
    th = np.interp(taken, t, d["planttheta_node"])
    ex, et = np.abs(d["plantx_camera"] - x), np.abs(d["planttheta_camera"] - th)
    moved = frame > 0
    print(f"camera {rate:g} Hz: {int(frame[-1])} frames, x range {np.ptp(d['plantx_node']) * 1e3:.2f} mm, "
          f"worst |x_camera - x| {ex.max():.2e} m, worst |theta_camera - theta| {et.max():.2e} rad")
    assert np.ptp(d["plantx_camera"][moved]) > 1e-3, "the camera sees the motion"
    # the tracker's accuracy per frame (fmus/plant/tests/integration/virtual_camera_loop.rs: 2e-5 m, 0.05 px
    # of 0.406 mm), and for the turn that over the ROI's 64 px half width: 0.05 / 64 rad
    assert ex.max() < 2e-5 and et.max() < 0.05 / 64, (ex.max(), et.max())
    # and drawn at its instant, not at the end of the step it falls in (under 1 ms later, so
    # the tolerance above barely sees it): the reading's error projected on the motion between
    # the two instants is about 0 when drawn at the frame's instant and about 1 when drawn at
    # the step's end; 0.5 splits them
    end = np.ceil(taken * 1024 - 1e-9) / 1024
    dx = np.interp(end, t, d["plantx_node"]) - x
    c = np.sum((d["plantx_camera"] - x)[moved] * dx[moved]) / np.sum(dx[moved] ** 2)
    print(f"error on the motion to the step's end: {c:.3f}")
    assert abs(c) < 0.5, c


TWO_CAMERAS = """
import sys
sys.path.insert(0, sys.argv[1])
from pathlib import Path
from test_plant import Plant
tmp = Path(sys.argv[2])
a = Plant(tmp / "a", mode="virtual", camera=True)
b = Plant(tmp / "b", mode="virtual", camera=True)
for p in (a, b):
    p.fmu.setReal([p.vr["u1"], p.vr["u2"]], [1.0, -1.0])
    p.step()
first, last = (b, a) if sys.argv[3] == "second" else (a, b)
first.close()
last.step()
last.close()
print("freed both")
"""


@pytest.mark.parametrize("first", ["second", "first"])
def test_two_live_camera_plants_are_freed_in_either_order(tmp_path, first):
    """Two camera-on plant instances in one host, the `first`-made one freed first, the other
    stepping on and freed after it. Each instance is extracted apart (two copies of the
    library, as fmpy loads them), and freeing one terminated the EGL display the other's camera
    used: its next step failed and freeing it aborted the host in wgpu-hal, hence the child
    process."""
    fmu_path("plant")
    r = subprocess.run([sys.executable, "-c", TWO_CAMERAS, str(ROOT / "tests" / "python"), str(tmp_path), first],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.strip() == "freed both", (r.returncode, r.stderr[-2000:])
