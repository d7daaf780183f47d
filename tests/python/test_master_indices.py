"""J1..J10 and the tracker of `marths indices` (master/src/indices.rs) against numpy computations
of the formulas of docs/MODEL.md "Evaluation indices" on synthetic signals, some hand-checkable (a delayed burst gives
J1 = the delay; a 10 % scaled copy gives J2 = J3 = 10 %)."""

import json
import os
import subprocess

import numpy as np
import pytest
from conftest import marths_bin
from coupler_oracle import frame_of_strokes

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FS = 1024.0
N = 6000


def burst(f, delay=0, amp=1.0, n=N):
    t = np.arange(n) - delay
    return amp * np.exp(-(((t - n / 2) / (n / 10)) ** 2)) * np.sin(2 * np.pi * f * t / FS)


def np_delay(a, b, max_lag=1024):
    """numpy oracle: full cross-correlation sum_k a[k] b[k+r], argmax over |r| <= max_lag."""
    c = np.correlate(b, a, mode="full")  # c[j] = sum_k b[k + j - (n-1)] a[k]
    lags = np.arange(-(len(a) - 1), len(b))
    keep = np.abs(lags) <= max_lag
    return int(lags[keep][np.argmax(c[keep])])


def nerr(a, b):
    return np.std(b - a) / np.std(a) * 100


def perr(a, b):
    return np.max(np.abs(b - a)) / np.max(np.abs(a)) * 100


def test_indices_match_numpy_and_hand_values(tmp_path):
    rng = np.random.default_rng(7)
    cols = {"time": np.arange(N) / FS}
    tgt = [burst(2.0), burst(3.1, amp=0.6)]
    cols["controller.stroke1_target"], cols["controller.stroke2_target"] = tgt
    cols["plant.stroke1_meas"] = burst(2.0, delay=15)  # pure delay: J1 = 15 samples
    cols["plant.stroke2_meas"] = 1.1 * tgt[1]  # 10 % scaled: J2 = J3 = 10 %, J1 = 0
    cols["controller.stroke1_est"] = burst(2.0, delay=4) + 0.01 * rng.standard_normal(N)
    cols["controller.stroke2_est"] = burst(3.1, delay=-2, amp=0.6) + 0.01 * rng.standard_normal(N)
    for inst in ("structure", "reference"):
        for k, name in enumerate(("x27", "theta21", "x26", "theta22", "x13", "theta3")):
            cols[f"{inst}.{name}"] = burst(1.0 + 0.3 * k, amp=1e-3 * (k + 1)) * (1.0 if inst == "reference" else 0.93) \
                + 1e-6 * rng.standard_normal(N)
    # the targets of J1..J4 are the master's exact transform of the node target the controller
    # got (docs/CONTROLLER_INTERFACE.md): the node motion whose transform is `tgt`
    cols["structure.x27"], cols["structure.theta21"] = frame_of_strokes(*tgt)
    cols["controller.x_est"] = cols["structure.x27"] * 1.05 + 1e-5 * rng.standard_normal(N)
    cols["controller.theta_est"] = cols["structure.theta21"] * 0.97 + 1e-5 * rng.standard_normal(N)
    cols["plant.x_node"] = burst(1.0, amp=2e-3)
    cols["plant.theta_node"] = burst(1.3, amp=5e-3)
    cols["plant.x_camera"] = burst(1.0, delay=9, amp=2e-3) + 2e-5 * rng.standard_normal(N)
    cols["plant.theta_camera"] = cols["plant.theta_node"] + 4e-5 * rng.standard_normal(N)
    names = list(cols)
    path = tmp_path / "results.csv"
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for r in range(N):
            f.write(",".join(repr(float(cols[c][r])) for c in names) + "\n")
    r = subprocess.run([marths_bin(), "indices", str(path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout)
    J, tr = got["indices"], got["tracker"]
    c = cols
    T = ["controller.stroke1_target", "controller.stroke2_target"]
    M = ["plant.stroke1_meas", "plant.stroke2_meas"]
    E = ["controller.stroke1_est", "controller.stroke2_est"]
    NE, NN, NR = ["controller.x_est", "controller.theta_est"], ["structure.x27", "structure.theta21"], \
        ["reference.x27", "reference.theta21"]
    UN = ["structure.x26", "structure.theta22", "structure.x13", "structure.theta3"]
    UR = [u.replace("structure", "reference") for u in UN]
    ms = 1000.0 / FS
    want = {
        "J1": [np_delay(c[a], c[b]) * ms for a, b in zip(T, M)],
        "J2": [nerr(c[a], c[b]) for a, b in zip(T, M)],
        "J3": [perr(c[a], c[b]) for a, b in zip(T, M)],
        "J4": [np_delay(c[a], c[b]) * ms for a, b in zip(T, E)],
        "J5": [nerr(c[a], c[b]) for a, b in zip(NN, NE)],
        "J6": [perr(c[a], c[b]) for a, b in zip(NN, NE)],
        "J7": [nerr(c[a], c[b]) for a, b in zip(NR, NE)],
        "J8": [nerr(c[a], c[b]) for a, b in zip(UR, UN)],
        "J9": [perr(c[a], c[b]) for a, b in zip(NR, NE)],
        "J10": [perr(c[a], c[b]) for a, b in zip(UR, UN)],
    }
    for k, v in want.items():
        np.testing.assert_allclose(J[k], v, rtol=1e-9, err_msg=k)
    # hand values
    assert J["J1"] == [15 * ms, 0.0]
    assert np_delay(c[T[0]], c[M[0]]) == 15
    assert J["J4"] == [4 * ms, -2 * ms]
    assert J["J2"][1] == pytest.approx(10.0, rel=1e-9) and J["J3"][1] == pytest.approx(10.0, rel=1e-9)
    x, xc = c["plant.x_node"], c["plant.x_camera"]
    th, thc = c["plant.theta_node"], c["plant.theta_camera"]
    rmse = lambda a, b: np.sqrt(np.mean((b - a) ** 2))
    assert tr["delay_samples"] == np_delay(x, xc) == 9
    assert tr["disp_rmse_mm"] == pytest.approx(rmse(x, xc) * 1000, rel=1e-9)
    assert tr["disp_nrmse_pct"] == pytest.approx(rmse(x, xc) / (x.max() - x.min()) * 100, rel=1e-9)
    assert tr["rot_nrmse_pct"] == pytest.approx(rmse(th, thc) / (th.max() - th.min()) * 100, rel=1e-9)


def test_missing_columns_are_named(tmp_path):
    p = tmp_path / "r.csv"
    p.write_text("time,plant.stroke1_meas\n0,1\n")
    r = subprocess.run([marths_bin(), "indices", str(p)], capture_output=True, text=True)
    assert r.returncode == 1 and "no column structure.x27" in r.stderr
    p.write_text("time,a\n0,x\n")
    r = subprocess.run([marths_bin(), "indices", str(p)], capture_output=True, text=True)
    assert r.returncode == 1 and 'line 2: "x" is not a number' in r.stderr
