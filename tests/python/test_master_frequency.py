"""The frequency-domain tracking indicator that `marths indices` prints (master/src/
frequency_response.rs) against an independent computation with scipy: the lag of the
cross-correlation peak (scipy.signal.correlate), the aligned records' H1 = csd / welch
(scipy.signal), the delay put back as a phase, band, dominant frequency and FEI as
docs/frequency_domain.md defines them; on a synthetic record through a first-order lag with
a delay (actuator 1) and through a gain of 0.9 with a 3-sample delay (actuator 2, known:
amplitude 0.9, delay 3 / 1024 s = 2.93 ms)."""

import json
import subprocess

import numpy as np
import pytest
import scipy.signal as ss
from conftest import marths_bin
from coupler_oracle import frame_of_strokes

FS = 1024.0
N = 40 * 1024


def burst(f, n=N, amp=1.0):
    t = np.arange(n)
    return amp * np.exp(-(((t - n / 2) / (n / 8)) ** 2)) * np.sin(2 * np.pi * f * t / FS)


def oracle(x, y, fs):
    c = ss.correlate(y, x, mode="full", method="direct")
    lags = ss.correlation_lags(len(y), len(x), mode="full")
    keep = np.abs(lags) <= round(fs)
    r = int(lags[keep][np.argmax(c[keep])])
    xa, ya = (x[: len(x) - r], y[r:]) if r >= 0 else (x[-r:], y[: len(y) + r])
    nper = min(round(4 * fs), len(xa))
    kw = dict(fs=fs, window="hann", nperseg=nper, noverlap=nper // 2, detrend="constant")
    f, pxy = ss.csd(xa, ya, **kw)
    _, pxx = ss.welch(xa, **kw)
    turn = -2 * np.pi * f * r / fs
    k = 2 + int(np.argmax(pxx[2:]))
    inband = np.where(pxx[2:] >= 0.01 * pxx[k])[0] + 2
    lo, hi = inband[0], inband[-1]
    phase = np.angle(pxy[k] / pxx[k]) + turn[k]
    band = slice(lo, hi + 1)
    fei = np.sum(pxy[band] * np.exp(1j * turn[band])) / np.sum(pxx[band])
    feq = np.sum(pxx[band] * f[band]) / np.sum(pxx[band])
    return {
        "dominant_hz": f[k], "amplitude": abs(pxy[k] / pxx[k]), "phase_deg": np.degrees(phase),
        "delay_ms": -phase / (2 * np.pi * f[k]) * 1000, "band_hz": [f[lo], f[hi]],
        "fei_amplitude": abs(fei), "fei_phase_deg": np.degrees(np.angle(fei)),
        "fei_delay_ms": -np.angle(fei) / (2 * np.pi * feq) * 1000, "equivalent_hz": feq,
        "segment_samples": nper, "segments": (len(xa) - nper // 2) // (nper - nper // 2),
    }


def write_csv(path, cols):
    names = list(cols)
    data = np.column_stack([cols[c] for c in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")


def test_frequency_indicator_matches_scipy_and_the_known_plant(tmp_path):
    rng = np.random.default_rng(3)
    b, a = ss.butter(2, 8 / (FS / 2))
    taper = np.sin(np.pi * np.arange(N) / (N - 1))
    x1 = ss.lfilter(b, a, rng.standard_normal(N)) * taper
    x2 = ss.lfilter(b, a, rng.standard_normal(N)) * taper
    # actuator 1: first-order lag (time constant 5 ms, discretised) then 6 samples of delay, and noise
    alpha = 1 - np.exp(-1 / (FS * 0.005))
    lagged = ss.lfilter([alpha], [1, alpha - 1], x1)
    y1 = np.r_[np.zeros(6), lagged[:-6]] + 1e-4 * np.std(x1) * rng.standard_normal(N)
    y2 = 0.9 * np.r_[np.zeros(3), x2[:-3]]
    cols = {"time": np.arange(N) / FS, "controller.stroke1_target": x1, "controller.stroke2_target": x2,
            "plant.stroke1_meas": y1, "plant.stroke2_meas": y2, "controller.stroke1_est": x1,
            "controller.stroke2_est": x2}
    for k, name in enumerate(("controller.x_est", "controller.theta_est", "structure.x27", "structure.theta21",
                              "reference.x27", "reference.theta21", "structure.x26", "structure.theta22",
                              "structure.x13", "structure.theta3", "reference.x26", "reference.theta22",
                              "reference.x13", "reference.theta3")):
        cols[name] = burst(1 + 0.2 * k)
    # the targets are the master's transform of the node target (docs/CONTROLLER_INTERFACE.md)
    cols["structure.x27"], cols["structure.theta21"] = frame_of_strokes(x1, x2)
    path = tmp_path / "results.csv"
    write_csv(path, cols)
    r = subprocess.run([marths_bin(), "indices", str(path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout)["frequency"]
    assert len(got) == 2
    for g, (x, y) in zip(got, ((x1, y1), (x2, y2))):
        want = oracle(x, y, FS)
        for key, v in want.items():
            np.testing.assert_allclose(g[key], v, rtol=1e-7, atol=1e-9, err_msg=key)
    # the known plant of actuator 2, to 1 %
    assert got[1]["amplitude"] == pytest.approx(0.9, rel=0.01)
    assert got[1]["fei_amplitude"] == pytest.approx(0.9, rel=0.01)
    assert got[1]["delay_ms"] == pytest.approx(3000 / 1024, rel=0.01)
    assert got[1]["band_delay_ms"] == pytest.approx([3000 / 1024] * 2, rel=0.01)
    # the lag adds phase: at the dominant frequency actuator 1 lags by more than its 6 samples
    # and less than 6 samples plus the time constant
    assert 6000 / 1024 < got[0]["delay_ms"] < 6000 / 1024 + 5.0
