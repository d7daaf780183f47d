"""The controller FMU through fmpy, against independent numpy/scipy implementations.

docs/transform.md, docs/MODEL.md "Control plant (state space)" and "Controllers":
the oracle below builds the plant from the benchmark's own 8-state realisation
(control_plant/plantFRAME_SS_*.csv, not the zpk file the FMU reads), discretises it with scipy
(zoh), balances it (square-root method on scipy's Lyapunov solutions), designs the Kalman
filter and the LQ gains with scipy.linalg.solve_discrete_are, and runs the seed's PI
(backward Euler) or the improved law (fmus/controller/src/improved.rs) sample by sample. The
balanced realisation is unique up to state signs, to which every design here is invariant, so
the FMU's outputs must agree with the oracle's to rounding.
"""
import numpy as np
import pytest
import scipy.linalg as sl
from fmpy import read_model_description
from scipy import signal

from conftest import BENCH, fmu_path
from fmi_host import ERROR, OK, Fmu
from fmpy_slave import H, FmpySlave, assert_state_continues_identically, instances

SENSOR_STD = np.sqrt(1.5e-7 * 1024)
XV, YV = 0.2667, np.array([-0.127, 0.127])
DV, ALPHA = np.hypot(XV, YV[1]), np.arctan2(YV, XV)


# ---------------------------------------------------------------- oracle
def balanced_plant():
    a, b, c = (np.loadtxt(BENCH / "control_plant" / f"plantFRAME_SS_{m}.csv", delimiter=",") for m in "ABC")
    ad, bd, cd, _, _ = signal.cont2discrete((a, b, c, np.zeros((2, 2))), H, method="zoh")
    wc = sl.solve_discrete_lyapunov(ad, bd @ bd.T, method="bilinear")
    wo = sl.solve_discrete_lyapunov(ad.T, cd.T @ cd, method="bilinear")
    lc, lo = np.linalg.cholesky((wc + wc.T) / 2), np.linalg.cholesky((wo + wo.T) / 2)
    u, s, vt = np.linalg.svd(lo.T @ lc)
    t = lc @ vt.T @ np.diag(s ** -0.5)
    ti = np.diag(s ** -0.5) @ u.T @ lo.T
    return ti @ ad @ t, ti @ bd, cd @ t


def dlqr(a, b, q, r):
    x = sl.solve_discrete_are(a, b, q, r)
    return np.linalg.solve(r + b.T @ x @ b, b.T @ x @ a)


def to_strokes(x, th):
    return 1e3 * np.array([x + DV * (np.cos(th + al) - np.cos(al)) for al in ALPHA])


def to_frame(s_mm):
    s = np.asarray(s_mm) * 1e-3
    th = np.arcsin((s[0] - s[1]) / (2 * DV * np.sin(ALPHA[1])))
    return s[0] - DV * (np.cos(ALPHA[0] + th) - np.cos(ALPHA[0])), th


class Oracle:
    def __init__(self, mode, q=1e-2, kp=(1.95, 3.0), ki=(0.71, 0.2), rho_ff=1e-6, rho_fb=1e-2, q_int=0.01, u_max=50.0):
        a, b, c = self.a, self.b, self.c = balanced_plant()
        n = a.shape[0]
        r = SENSOR_STD ** 2 * np.eye(2)
        p = sl.solve_discrete_are(a.T, c.T, q * np.eye(n), r)
        self.l = p @ c.T @ np.linalg.inv(c @ p @ c.T + r)
        self.xp = np.zeros(n)
        self.mode, self.u_max = mode, u_max
        self.kp, self.ki, self.integ = np.array(kp), np.array(ki), np.zeros(2)
        if mode == "improved":
            self.km = dlqr(a, b, c.T @ c, rho_ff * np.eye(2))
            acl = a - b @ self.km
            self.nr = np.linalg.inv(c @ np.linalg.solve(np.eye(n) - acl, b))
            wh = 2 * np.pi * 0.01 * H
            tz = c @ np.linalg.solve(np.exp(1j * wh) * np.eye(n) - acl, b @ self.nr)
            tau = -np.angle(np.diag(tz)) / wh
            # least-squares quadratic through 5 samples, evaluated tau - 1 samples ahead
            tt = np.arange(-4.0, 1.0)
            v = np.vander(tt, 3, increasing=True)
            self.w = np.array([np.vander([h], 3, increasing=True)[0] @ np.linalg.pinv(v) for h in tau - 1])
            self.hist = None
            aa = np.block([[a, np.zeros((n, 2))], [c, np.eye(2)]])
            ba = np.vstack([b, np.zeros((2, 2))])
            qa = sl.block_diag(c.T @ c, q_int * np.eye(2))
            self.kfb = dlqr(aa, ba, qa, rho_fb * np.eye(2))
            self.xm, self.z = np.zeros(n), np.zeros(2)

    def step(self, x, th, meas):
        target = to_strokes(x, th)
        xf = self.xp + self.l @ (np.asarray(meas) - self.c @ self.xp)
        if self.mode == "seed-pi":
            e = target - self.c @ xf
            integ = self.integ + self.ki * H * e
            unsat = self.kp * e + integ
            keep = (np.abs(unsat) > self.u_max) & (unsat * e > 0)  # clamping anti-windup
            self.integ = np.where(keep, self.integ, integ)
            u = np.clip(self.kp * e + self.integ, -self.u_max, self.u_max)
        else:
            if self.hist is None:
                self.hist = np.tile(target, (5, 1))
            self.hist = np.vstack([self.hist[1:], target])
            r_hat = np.array([self.w[i] @ self.hist[:, i] for i in range(2)])
            uff = np.clip(self.nr @ r_hat - self.km @ self.xm, -self.u_max, self.u_max)
            e = xf - self.xm
            unsat = uff - self.kfb @ np.concatenate([e, self.z])
            u = np.clip(unsat, -self.u_max, self.u_max)
            if np.all(np.abs(unsat) <= self.u_max):  # the integrator holds while clamped
                self.z = self.z + self.c @ e
            self.xm = self.a @ self.xm + self.b @ uff
        self.xp = self.a @ xf + self.b @ u
        return u, target, self.c @ self.xp


# ---------------------------------------------------------------- FMU driver
class Controller(FmpySlave):
    def __init__(self, tmp, **params):
        super().__init__("controller", tmp, **params)

    def step(self, inputs, outputs):
        self.fmu.setReal([self.vr[n] for n in inputs], list(inputs.values()))
        super().step()
        return np.array(self.get(*outputs))


@pytest.fixture
def make(tmp_path):
    yield from instances(Controller, tmp_path, close_errors_ok=True)


OUTS = ["u1", "u2", "stroke1_target", "stroke2_target", "stroke1_est", "stroke2_est", "x_est", "theta_est", "V1", "V2"]


def synthetic_targets(n, fade_in=True):
    """Node targets at the first mode's frequency (2.3 Hz) and above, faded in over 0.5 s from
    rest like a structure's response (or starting with a jump: the commands saturate)."""
    t = np.arange(1, n + 1) * H
    env = np.where(t < 0.5, 0.5 - 0.5 * np.cos(np.pi * t / 0.5), 1.0) if fade_in else 1.0
    x = env * (4e-3 * np.sin(2 * np.pi * 2.3 * t) + 1e-3 * np.sin(2 * np.pi * 7.1 * t))
    th = env * 0.01 * np.sin(2 * np.pi * 2.3 * t + 0.4)
    return x, th


class MismatchedPlant:
    """A plant unlike the controller's model (by default 10 % less gain and a slower actuator
    pole; optionally any gain and a delay of whole samples on the commands), noisy."""

    def __init__(self, seed=3, gain=0.9, pole=0.9, delay=0):
        a, b, c = (np.loadtxt(BENCH / "control_plant" / f"plantFRAME_SS_{m}.csv", delimiter=",") for m in "ABC")
        a = a.copy()
        a[1, 1] *= pole
        self.a, self.b, self.c, _, _ = signal.cont2discrete((a, gain * b, c, np.zeros((2, 2))), H, method="zoh")
        self.x = np.zeros(a.shape[0])
        self.rng = np.random.default_rng(seed)
        self.queue = [np.zeros(2)] * delay

    def meas(self):
        return self.c @ self.x + SENSOR_STD * self.rng.standard_normal(2)

    def true(self):
        return self.c @ self.x

    def step(self, u):
        self.queue.append(np.asarray(u))
        self.x = self.a @ self.x + self.b @ self.queue.pop(0)


def test_model_description_has_the_interface():
    md = read_model_description(fmu_path("controller"), validate=True)
    by = {v.name: v for v in md.modelVariables}
    for name in ["mode", "feedback", "q", "kp1", "ki1", "kp2", "ki2"]:
        assert by[name].causality == "parameter", name
    for name in ["x_target", "theta_target", "stroke1_meas", "stroke2_meas", "x_camera", "theta_camera"]:
        assert by[name].causality == "input", name
    for name in OUTS + ["V_exceeded"]:
        assert by[name].causality == "output", name
    assert by["mode"].start == "seed-pi" and by["feedback"].start == "actuators"


@pytest.mark.parametrize("mode,fade_in", [("seed-pi", True), ("improved", True), ("improved", False)])
def test_outputs_match_the_scipy_oracle(make, mode, fade_in):
    # closed loop: the FMU's commands drive the test plant; FMU and oracle see the same strokes
    n = 3000
    x, th = synthetic_targets(n, fade_in)
    plant = MismatchedPlant()
    c = make(mode=mode)
    o = Oracle(mode)
    got = np.empty((n, len(OUTS)))
    want = np.empty_like(got)
    for k in range(n):
        meas = plant.meas()
        got[k] = c.step({"x_target": x[k], "theta_target": th[k], "stroke1_meas": meas[0],
                         "stroke2_meas": meas[1]}, OUTS)
        plant.step(got[k, :2])
        u, target, est = o.step(x[k], th[k], meas)
        xe, te = to_frame(est)
        v = [u[0] / (1.053 * 7.4921) - 0.0092 / 7.4921, u[1] / (1.055 * 7.3907) + 0.0059 / 7.3907]
        want[k] = [*u, *target, *est, xe, te, *v]
    scale = np.abs(want).max(axis=0)
    err = (np.abs(got - want).max(axis=0) / scale)
    print(f"{mode}, {'faded in' if fade_in else 'jump at t = 0'}: peak |u| {np.abs(got[:, :2]).max(axis=0)} mm")
    for name, e in zip(OUTS, err):
        print(f"  {name}: max |fmu - oracle| / peak = {e:.2e}")
    assert err.max() < 1e-8, dict(zip(OUTS, err))


def test_camera_feedback_passes_the_camera_pose(make):
    c = make(feedback="camera")
    out = c.step({"x_target": 1e-3, "theta_target": 0.0, "stroke1_meas": 0.0, "stroke2_meas": 0.0,
                  "x_camera": 2.5e-3, "theta_camera": -0.004}, ["x_est", "theta_est"])
    assert out[0] == 2.5e-3 and out[1] == -0.004


@pytest.mark.parametrize("params,says", [
    ({"mode": "pid"}, "seed-pi or improved"),
    ({"feedback": "laser"}, "actuators or camera"),
    ({"q": -1.0}, "q"),
    ({"sensor_std": 0.0}, "std"),
    ({"kp1": float("nan")}, "kp1"),
    ({"rho_ff": 0.0}, "rho_ff"),
    ({"u_max": -5.0}, "u_max"),
])
def test_bad_parameters_give_fmi2_error_with_the_cause(params, says):
    fmu = Fmu(fmu_path("controller"))
    c = fmu.instantiate("controller")
    statuses = [c.set(k, v) for k, v in params.items()]
    if all(s == OK for s in statuses):  # the layer accepted the value: the model must refuse it
        assert c.call("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == OK
        assert c.call("fmi2EnterInitializationMode") == OK
        assert c.call("fmi2ExitInitializationMode") == ERROR
    else:
        assert ERROR in statuses
    print(params, "->", c.last_message())
    assert says in c.last_message()
    c.free()


def test_nan_inputs_and_a_bad_step_give_fmi2_error_and_any_other_step_runs():
    fmu = Fmu(fmu_path("controller"))
    c = fmu.instantiate("controller")
    c.init()
    assert c.step(0.0, H) == OK
    # the layer refuses a NaN at fmi2SetReal; the model's own check in fmi2DoStep backs it up
    if c.set("stroke2_meas", float("nan")) == OK:
        assert c.step(H, H) == ERROR
    assert "stroke2_meas" in c.last_message(), c.messages
    print("NaN input ->", c.last_message())
    c.free()
    c = fmu.instantiate("controller2")
    c.init()
    # a 1 ms step runs (the controller keeps its own 1024 Hz clock); a step that is not a
    # positive finite length is refused by name
    assert c.step(0.0, 1e-3) == OK
    assert c.step(1e-3, float("nan")) == ERROR
    assert "communicationStepSize NaN must be positive" in c.last_message(), c.messages
    c.free()


@pytest.mark.parametrize("gain,delay", [(1.0, 5), (0.3, 0), (3.0, 0)])
def test_improved_mode_keeps_its_margins(make, gain, delay):
    """The design rule of improved.rs: stable with 5 samples of unmodelled delay and with plant
    gains from 0.3x to 3x (here on the FMU, in closed loop, 4 s)."""
    n = 4096
    x, th = synthetic_targets(n)
    plant = MismatchedPlant(gain=gain, pole=1.0, delay=delay)
    c = make(mode="improved")
    err, tgt, peak = [], [], 0.0
    for k in range(n):
        meas = plant.meas()
        out = c.step({"x_target": x[k], "theta_target": th[k], "stroke1_meas": meas[0],
                      "stroke2_meas": meas[1]}, ["u1", "u2", "stroke1_target", "stroke2_target"])
        plant.step(out[:2])
        peak = max(peak, np.abs(out[:2]).max())
        if k >= 2048:
            err.append(plant.true() - out[2:])
            tgt.append(out[2:])
    j2 = np.std(err, axis=0) / np.std(tgt, axis=0) * 100
    print(f"gain {gain}, delay {delay}: J2 of the true strokes {j2.round(2)} %, peak |u| {peak:.1f} mm")
    assert peak < 50.0 and np.all(j2 < 20.0)


@pytest.mark.parametrize("mode", ["seed-pi", "improved"])
def test_fmu_state_through_the_fmi_calls_continues_identically(make, mode):
    """Get, set, serialize, and restore in a fresh instance, in closed loop with the test plant
    (the plant's own state is replayed: it is driven by the same commands again)."""
    n0, n = 600, 400
    x, th = synthetic_targets(n0 + n)
    # one closed-loop run's measurements, recorded, then replayed to every run
    plant, ref = MismatchedPlant(), make(mode=mode)
    meas = []

    def drive(c, k):
        return c.step({"x_target": x[k], "theta_target": th[k], "stroke1_meas": meas[k][0],
                       "stroke2_meas": meas[k][1]}, OUTS)

    for k in range(n0 + n):
        meas.append(plant.meas())
        plant.step(drive(ref, k)[:2])
    assert_state_continues_identically(lambda: make(mode=mode), drive, n0, n)
