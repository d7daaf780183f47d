"""Any host, any communication step: the FMUs under fmpy at a 1 ms step, at a stop time off the
1/1024 s grid and with an irregular sequence of steps; the state-space plant against scipy's
exact zero-order hold of the identified plant for each step; `marths run --step` and the fmpy
master at the same step; the camera at 240 Hz under a 1 ms host step; the pipelined camera
(`camera_pipeline`) through fmpy's FMU2Slave at a 1 ms step: the inline readings one step later.

Sampled-data rule under test (marths_core::sample_clock): a step (t, t + h] executes every
sample instant k / fs in it; outputs of discrete parts hold between instants; the continuous
plant advances exactly over h with its input held.
"""
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from scipy import signal

from conftest import BENCH, ROOT, SUITE, fmu_path

FS = 1024.0


def slave(name, tmp, **params):
    """An initialized FMU2Slave of the packaged `name` with String/Real/Integer/Boolean
    parameters set by their declared type; returns (fmu, value references, unzip dir)."""
    md = read_model_description(fmu_path(name))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    types = {v.name: v.type for v in md.modelVariables}
    d = extract(fmu_path(name), unzipdir=str(tmp / name))
    f = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    setters = {"Real": f.setReal, "Integer": f.setInteger, "Boolean": f.setBoolean, "String": f.setString}
    for k, v in params.items():
        setters[types[k]]([vr[k]], [v])
    f.exitInitializationMode()
    return f, vr, d


def close(f, d):
    f.terminate()
    f.freeInstance()
    shutil.rmtree(d, ignore_errors=True)


@pytest.mark.parametrize("name", SUITE)
def test_every_fmu_runs_at_a_1ms_step_and_to_a_stop_time_off_the_grid(name, tmp_path):
    r = simulate_fmu(fmu_path(name), stop_time=0.5, output_interval=0.001)
    t = np.asarray(r["time"], dtype=float)
    assert len(t) == 501 and abs(t[-1] - 0.5) < 1e-12
    for col in r.dtype.names:
        assert np.all(np.isfinite(np.asarray(r[col], dtype=float))), col
    # 0.1 s is 102.4 samples: fmpy's last step is 0.4 of a sample
    r = simulate_fmu(fmu_path(name), stop_time=0.1, output_interval=1.0 / FS)
    assert abs(float(r["time"][-1]) - 0.1) < 1e-12


def identified_plant():
    """The identified 2x2 plant as four continuous (A, B, C, D), H[i][j]: command j -> stroke i."""
    z = json.load(open(BENCH / "control_plant" / "identified_plant_zpk.json"))["zpk"]
    out = [[None, None], [None, None]]
    for i in range(2):
        for j in range(2):
            e = z[f"H{i + 1}{j + 1}"]
            poles = [complex(re, im) for re, im in e["poles_rad_s"]]
            out[i][j] = signal.zpk2ss(np.array(e["zeros_rad_s"], dtype=float), np.array(poles), e["gain"])
    return out


def scipy_strokes(steps, u):
    """Strokes at the end of each step of length steps[k] with the commands u[k] held: each
    entry discretised exactly (scipy cont2discrete, zoh) for that step's length."""
    sys_ = identified_plant()
    x = [[np.zeros(sys_[i][j][0].shape[0]) for j in range(2)] for i in range(2)]
    y = np.zeros((len(steps), 2))
    cache = {}
    for k, h in enumerate(steps):
        for i in range(2):
            for j in range(2):
                key = (i, j, h)
                if key not in cache:
                    cache[key] = signal.cont2discrete(sys_[i][j], h, method="zoh")
                ad, bd, c, d, _ = cache[key]
                x[i][j] = ad @ x[i][j] + (bd * u[k][j]).ravel()
                y[k, i] += (c @ x[i][j]).item() + d.item() * u[k][j]
    return y


def plant_strokes(tmp_path, steps, u):
    f, vr, d = slave("plant", tmp_path, noise=False)
    out = np.zeros((len(steps), 2))
    t = 0.0
    try:
        for k, h in enumerate(steps):
            f.setReal([vr["u1"], vr["u2"]], list(u[k]))
            f.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t += h
            out[k] = f.getReal([vr["stroke1"], vr["stroke2"]])
    finally:
        close(f, d)
    return out


def test_state_space_plant_at_1ms_is_the_zoh_of_the_identified_plant_at_1ms(tmp_path):
    rng = np.random.default_rng(7)
    n = 600
    u = np.repeat(rng.uniform(-10, 10, size=(n // 20, 2)), 20, axis=0)
    got = plant_strokes(tmp_path, [1e-3] * n, u)
    # the plant discretised once at dt = 1 ms (scipy cont2discrete, zoh), stepped sample by sample
    want = scipy_strokes([1e-3] * n, u)
    err = np.max(np.abs(got - want)) / np.max(np.abs(want))
    print(f"plant at 1 ms vs scipy zoh at 1 ms: max error {err:.2e} of the range")
    assert err <= 1e-9


def test_state_space_plant_over_irregular_steps_is_the_exact_hold_of_each(tmp_path):
    rng = np.random.default_rng(11)
    # from a tenth of a sample to ten samples, in no pattern
    steps = list(rng.uniform(0.1, 10.0, size=400) / FS)
    u = rng.uniform(-8, 8, size=(len(steps), 2))
    got = plant_strokes(tmp_path, steps, u)
    want = scipy_strokes(steps, u)
    err = np.max(np.abs(got - want)) / np.max(np.abs(want))
    print(f"plant over 400 irregular steps vs scipy zoh per step: max error {err:.2e} of the range")
    assert err <= 1e-9


def test_controller_runs_the_samples_of_irregular_steps(tmp_path):
    """The controller's outputs hold between its 1024 Hz instants: a step that holds no
    instant leaves them alone, a step that holds some changes them."""
    f, vr, d = slave("controller", tmp_path, mode="seed-pi")
    rng = np.random.default_rng(3)
    t, done = 0.0, 0
    changed = held = 0
    try:
        f.setReal([vr["x_target"]], [2e-3])
        last = f.getReal([vr["u1"]])[0]
        for h in rng.uniform(0.05, 3.0, size=300) / FS:
            f.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t += h
            # the rule: instant k is in the step ending at t when k / fs <= t + 1 ns + 1 ppm t
            due = int(np.floor((t + 1e-9 + 1e-6 * t) * FS)) - done
            done += due
            now = f.getReal([vr["u1"]])[0]
            assert np.isfinite(now)
            if due == 0:
                assert now == last, f"t = {t}: no instant in the step, yet u1 moved"
                held += 1
            else:
                assert now != last, f"t = {t}: {due} instants in the step, u1 held"
                changed += 1
            last = now
    finally:
        close(f, d)
    assert held > 20 and changed > 100


def run_marths(marths, out, *args):
    subprocess.run([marths, "run", "--trials", "1", "--no-plots", "--quiet", "--out", str(out), *args],
                   check=True, env={**os.environ, "XDG_RUNTIME_DIR": os.environ.get("XDG_RUNTIME_DIR", "/tmp")})
    return json.load(open(out / "indices.json"))


@pytest.mark.parametrize("h", ["0.001", "0.0005"])
def test_marths_run_at_other_steps_tracks_el_centro(marths, tmp_path, h):
    rep = run_marths(marths, tmp_path / "r", "--step", h, "--set", "controller.mode=improved")
    j2 = rep["trials"][0]["J2"]
    print(f"--step {h}: J2 = {j2}, J1 = {rep['trials'][0]['J1']}")
    assert max(j2) <= 2.5
    rows = np.genfromtxt(tmp_path / "r" / "results.csv", delimiter=",", names=True)
    assert abs(rows["time"][-1] - np.floor(41.18 / float(h) + 1e-9) * float(h)) < 1e-9


def test_fmpy_master_at_1ms_writes_the_results_of_marths(marths, tmp_path):
    common = ["--trials", "1", "--duration", "8", "--step", "0.001", "--set", "controller.mode=improved"]
    subprocess.run([marths, "run", *common, "--no-plots", "--quiet", "--out", str(tmp_path / "m")], check=True)
    subprocess.run([sys.executable, str(ROOT / "scripts" / "fmpy_master.py"), *common, "--quiet",
                    "--out", str(tmp_path / "f")], check=True)
    a = (tmp_path / "m" / "results.csv").read_bytes()
    b = (tmp_path / "f" / "results.csv").read_bytes()
    assert a.count(b"\n") == 8002, "a header and 8001 rows"
    assert a == b


def test_camera_at_240_hz_under_a_1ms_host_step(marths, tmp_path):
    out = tmp_path / "c"
    rep = run_marths(marths, out, "--plant", "virtual", "--feedback", "camera", "--step", "0.001",
                     "--duration", "9", "--set", "controller.mode=improved", "--set", "plant.camera_rate=240")
    rows = np.genfromtxt(out / "results.csv", delimiter=",", names=True)
    t, frame = rows["time"], rows["plantframe"]
    # frame j is taken at j / 240 s: after the step ending at t, floor(240 t) frames
    assert np.array_equal(frame, np.floor(240.0 * t + 1e-6)), "frames not at k/240 s"
    tr = rep["tracker"]
    print(f"camera 240 Hz, host step 1 ms: tracker {tr}, J2 {rep['trials'][0]['J2']}")
    # the 1024 Hz goals (NRMSE <= 0.2 %, delay <= 1 sample) scaled by the frame period: a held
    # frame lags by up to one period (1000 / 240 host samples) and its error grows with it
    scale = FS / 240.0
    assert tr["disp_nrmse_pct"] <= 0.2 * scale and tr["rot_nrmse_pct"] <= 0.2 * scale
    assert 0 <= tr["delay_samples"] <= 1000.0 / 240.0
    assert max(rep["trials"][0]["J2"]) <= 5.0


@pytest.mark.parametrize("rate", [1024.0, 240.0])
def test_the_pipelined_camera_at_1ms_is_the_inline_camera_one_step_later(tmp_path, rate):
    """fmpy's FMU2Slave steps two plants (virtual, camera on, a 2 Hz 10 mm sine command) at
    1 ms, so a step holds 0, 1 or 2 frames: the pipelined plant's readings after step k + 1 are
    the inline plant's after step k, bit for bit (fmus/plant/src/camera_pipeline.rs)."""
    h, n = 0.001, 500
    runs = {}
    for pipe in (False, True):
        (tmp_path / str(pipe)).mkdir()
        f, vr, d = slave("plant", tmp_path / str(pipe), mode="virtual", camera=True, noise=False,
                         camera_rate=rate, camera_pipeline=pipe)
        rows = []
        for k in range(n):
            u = 10.0 * np.sin(2 * np.pi * 2.0 * k * h)
            f.setReal([vr["u1"], vr["u2"]], [u, u])
            f.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            rows.append([*f.getReal([vr["x_camera"], vr["theta_camera"]]), f.getInteger([vr["frame"]])[0]])
        close(f, d)
        runs[pipe] = np.array(rows)
    inline, piped = runs[False], runs[True]
    assert inline[-1, 2] == np.floor(rate * n * h + 1e-6), "every frame due was taken"
    assert np.ptp(inline[:, 0]) > 1e-3, "the camera must see the motion"
    assert np.array_equal(piped[1:], inline[:-1])


def test_the_virtual_plant_is_quiet_on_a_headless_machine(marths, tmp_path):
    """No display server and no XDG_RUNTIME_DIR (a server, CI): nothing on stderr."""
    env = {k: v for k, v in os.environ.items() if k not in ("XDG_RUNTIME_DIR", "DISPLAY", "WAYLAND_DISPLAY")}
    r = subprocess.run([marths, "run", "--plant", "virtual", "--feedback", "camera", "--trials", "1",
                        "--duration", "0.05", "--no-plots", "--quiet", "--out", str(tmp_path / "q")],
                       env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stderr == "", r.stderr
