"""The plant FMU (mode = state-space) through fmpy, against scipy as the oracle.

docs/MODEL.md "Control plant (state space)": the discrete plant is scipy's zpk2ss -> cont2discrete(zoh) of
each entry of control_plant/identified_plant_zpk.json at 1/1024 s; a co-simulation step from
t to t + h with the command held reports the stroke at t + h, i.e. sample k + 1 of dlsim.
"""
import json
import re

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from scipy import signal

from conftest import BENCH
from fmpy_slave import H, FmpySlave, instances

NAMES = [["H11", "H12"], ["H21", "H22"]]
NOISE_STD = np.sqrt(1.5e-7 * 1024)
# dfreqresp goes through a polynomial form of the zpk model; its conditioning warning is expected
pytestmark = pytest.mark.filterwarnings("ignore::scipy.signal.BadCoefficients")


def zpk_entries():
    data = json.load(open(BENCH / "control_plant" / "identified_plant_zpk.json"))
    out = {}
    for name, e in data["zpk"].items():
        zeros = np.array([complex(z) for z in e["zeros_rad_s"]])
        poles = np.array([complex(re, im) for re, im in e["poles_rad_s"]])
        out[name] = (zeros, poles, e["gain"])
    return out


def scipy_discrete(name):
    z, p, k = zpk_entries()[name]
    a, b, c, d = signal.zpk2ss(z, p, k)
    ad, bd, cd, dd, _ = signal.cont2discrete((a, b, c, d), H, method="zoh")
    return ad, bd, cd, dd


def scipy_response(u):
    """Strokes (n x 2) of dlsim for commands u (n x 2), superposed over the entries."""
    y = np.zeros_like(u)
    for i in range(2):
        for j in range(2):
            _, yij, _ = signal.dlsim(scipy_discrete(NAMES[i][j]) + (H,), u[:, j])
            y[:, i] += yij[:, 0]
    return y


class Plant(FmpySlave):
    """A plant instance driven step by step through fmpy's FMU2Slave."""

    def __init__(self, tmp, **params):
        super().__init__("plant", tmp, **params)

    def run(self, u, outputs=("stroke1", "stroke2")):
        """Apply commands u (n x 2), return the outputs after each step (n x len(outputs))."""
        out = np.empty((len(u), len(outputs)))
        vrs_in = [self.vr["u1"], self.vr["u2"]]
        for k, uk in enumerate(u):
            self.fmu.setReal(vrs_in, list(uk))
            self.step()
            out[k] = self.get(*outputs)
        return out


@pytest.fixture
def make(tmp_path):
    yield from instances(Plant, tmp_path)


def test_step_response_matches_scipy_zoh(make):
    n = 2048
    for j in range(2):
        u = np.zeros((n, 2))
        u[:, j] = 1.0
        got = make(noise=False).run(u, ("stroke1", "stroke2", "stroke1_meas", "stroke2_meas"))
        want = scipy_response(np.vstack([u, u[-1:]]))[1:]  # output at the end of each step
        err = np.max(np.abs(got[:, :2] - want)) / np.max(np.abs(want))
        print(f"step on u{j + 1}: max |fmu - scipy| / peak = {err:.3e}")
        assert err < 1e-9
        assert np.array_equal(got[:, :2], got[:, 2:]), "noise = false: measured = true"


def test_frequency_response_matches_scipy_dfreqresp(make):
    # Sines on exact DFT bins of a 1 s window after a 2 s transient (slowest pole 16.65 rad/s:
    # its transient has decayed by e^-33); the step reports y[k+1], hence the e^{-jwh}.
    n, m = 1024, 3 * 1024
    t = np.arange(m) * H
    worst = 0.0
    for f in [1.0, 4.0, 16.0, 50.0, 120.0, 300.0]:
        w = 2 * np.pi * f
        for j in range(2):
            u = np.zeros((m, 2))
            u[:, j] = 10.0 * np.sin(w * t)
            y = make(noise=False).run(u)
            for i in range(2):
                uf = np.fft.rfft(u[-n:, j])[int(f)]
                yf = np.fft.rfft(y[-n:, i])[int(f)]
                got = yf / uf * np.exp(-1j * w * H)
                _, want = signal.dfreqresp(scipy_discrete(NAMES[i][j]) + (H,), w=[w * H])
                err = abs(got - want[0]) / abs(want[0])
                worst = max(worst, err)
                assert err < 1e-9, f"{NAMES[i][j]} at {f} Hz: {err:e}"
    print(f"frequency response: max relative error {worst:.3e}")


def test_noise_std_and_bit_reproducibility(make):
    n = 100_000
    p = make(seed=7)
    y = p.run(np.zeros((n, 2)), ("stroke1_meas", "stroke2_meas", "stroke1", "stroke2"))
    assert np.all(y[:, 2:] == 0.0), "no command, no motion"
    std = y[:, :2].std(axis=0)
    print(f"noise std over {n} samples: {std} mm (spec {NOISE_STD:.6f})")
    assert np.all(np.abs(std / NOISE_STD - 1) < 0.02)
    assert abs(np.corrcoef(y[:, 0], y[:, 1])[0, 1]) < 0.02, "channels independent"
    rng = np.random.default_rng(1)
    u = rng.uniform(-20, 20, (3000, 2))
    outs = ("stroke1_meas", "stroke2_meas", "F27", "M21", "M29", "load1", "load2")
    a = make(seed=3, trial=2).run(u, outs)
    b = make(seed=3, trial=2).run(u, outs)
    c = make(seed=4, trial=2).run(u, outs)
    assert a.tobytes() == b.tobytes()
    assert a.tobytes() != c.tobytes()


def test_trials_reproducible_keep_dc_gain_and_differ_from_nominal(make):
    n = 4096  # 4 s: steady state
    u = np.tile([10.0, -5.0], (n, 1))
    nominal = make(noise=False).run(u)
    t1 = make(noise=False, trial=1, seed=11).run(u)
    t1_again = make(noise=False, trial=1, seed=11).run(u)
    t2 = make(noise=False, trial=2, seed=11).run(u)
    assert t1.tobytes() == t1_again.tobytes()
    dc = scipy_response(np.tile([10.0, -5.0], (2 * n, 1)))[-1]
    for y in (nominal, t1, t2):
        assert np.max(np.abs(y[-1] - dc)) < 1e-9 * np.max(np.abs(dc)), (y[-1], dc)
    for y in (t1, t2):
        assert np.max(np.abs(y[:200] - nominal[:200])) > 1e-3, "trials perturb the dynamics"
    assert np.max(np.abs(t1[:200] - t2[:200])) > 1e-3


def test_node_motion_and_forces_are_consistent(make):
    p = make(noise=False)
    u = np.tile([12.0, 8.0], (3000, 1))
    y = p.run(u, ("stroke1", "stroke2", "x_node", "theta_node", "F27", "M21", "M29", "load1", "load2"))
    s1, s2, x, th, f27, m21, m29, l1, l2 = y[-1]
    # the exact actuator -> frame transform (docs/transform.md)
    dv, a2 = np.hypot(0.2667, 0.127), np.arctan2(0.127, 0.2667)
    th_want = np.arcsin((s1 - s2) * 1e-3 / (2 * dv * np.sin(a2)))
    x_want = s1 * 1e-3 - dv * (np.cos(-a2 + th_want) - np.cos(-a2))
    assert abs(th - th_want) < 1e-12 and abs(x - x_want) < 1e-12
    assert f27 > 0 and abs(l1 + l2 - f27) < 1e-9 * f27
    assert abs(m29) < 1e-6 * abs(m21), "static M29 vanishes"


def test_bad_commands_are_rejected_and_the_plant_keeps_its_state(make, capsys):
    p = make(noise=False)
    u = np.tile([5.0, 5.0], (10, 1))
    p.run(u)
    u1 = next(v for v in p.md.modelVariables if v.name == "u1")
    lo, hi = float(u1.min), float(u1.max)  # the declared stroke command range [mm]
    outside = lambda v: f'fmi2SetReal: {v:g} for "u1" is outside [{lo:g}, {hi:g}]'  # noqa: E731
    for bad, why in ((60.0, outside(60.0)), (-50.5, outside(-50.5)),
                     (float("nan"), 'fmi2SetReal: NaN for "u1" rejected: values must be finite numbers')):
        assert not lo <= bad <= hi
        capsys.readouterr()
        # fmi2Error from fmi2SetReal (fmpy raises it), with a message naming u1 and the reason
        # (fmpy's logger prints the FMU's messages)
        with pytest.raises(FMICallException, match=re.escape("fmi2SetReal failed with status 3 (error).")):
            p.fmu.setReal([p.vr["u1"]], [bad])
        assert f"[ERROR] {why}" in capsys.readouterr().out.splitlines(), why
    # the plant goes on from where it was, with the last accepted command
    rest = p.run(u)
    ref = make(noise=False).run(np.vstack([u, u]))
    assert rest.tobytes() == ref[10:].tobytes()


def test_fmu_state_restores_bit_identically(make):
    p = make(seed=5)
    rng = np.random.default_rng(2)
    p.run(rng.uniform(-10, 10, (100, 2)))
    state = p.fmu.serializeFMUstate(p.fmu.getFMUstate())
    u = rng.uniform(-10, 10, (200, 2))
    outs = ("stroke1_meas", "stroke2_meas", "F27")
    first = p.run(u, outs)
    q = make(seed=5)
    q.fmu.setFMUstate(q.fmu.deSerializeFMUstate(state))
    q.k = 100
    assert q.run(u, outs).tobytes() == first.tobytes()
