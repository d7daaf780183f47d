"""The seed study's MIMO PI controller with its Kalman stroke estimator, as a PythonFMU 0.7.0
(FMI 2.0 Co-Simulation) FMU that implements the marths controller interface
(docs/CONTROLLER_INTERFACE.md). It computes what the built-in `controller` FMU computes with
`mode = seed-pi`, `feedback = actuators` (docs/MODEL.md "Controllers"), in plain Python with
numpy and scipy; nothing of marths is imported.

Plant model (docs/MODEL.md "Control plant (state space)"): the identified 2 x 2 transfer matrix
`H_ij(s) = k_ij prod(s - z) / prod(s - p)` from command `u_j` [mm] to stroke `x_i` [mm], read
from `control_plant/identified_plant_zpk.json`, realised in the real modal form column by
column (a real pole `p`: one state `x' = p x + u` with output weight its residue `r`; a complex
pair `s +/- jw`: two states `[a'; b'] = [[s, -w], [w, s]] [a; b] + [u; 0]` with output weights
`[2 Re r, -2 Im r]`; entries of one column share the states of a common pole), discretised by
the exact zero-order hold at `h = 1/1024 s`, `[[Ad, Bd], [0, I]] = expm([[A, B], [0, 0]] h)`,
and balanced (square-root method on the Gramians `Wc = A Wc A' + B B'`, `Wo = A' Wo A + C' C`
from Smith's doubling: `Wc = Lc Lc'`, `Wo = Lo Lo'`, `Lo' Lc = U S V'`, `T = Lc V S^-1/2`,
`T^-1 = S^-1/2 U' Lo'`, model `(T^-1 A T, T^-1 B, C T)`).

Estimator: `x[k+1] = A x[k] + B u[k] + w[k]`, `y[k] = C x[k] + v[k]`, `cov w = q I`,
`cov v = sensor_std^2 I`. `P` solves the DARE `P = A P A' - A P C' (C P C' + R)^-1 C P A' + Q`
(scipy's solve_discrete_are on the dual pair `(A', C')`), `L = P C' (C P C' + R)^-1`. Each
sample: `x[k|k] = x[k|k-1] + L (y[k] - C x[k|k-1])`, then `x[k+1|k] = A x[k|k] + B u[k]`.

PI law, per actuator `i`, on `e_i = r_i - (C x[k|k])_i` with `r` the actuator targets
(exact frame -> actuator transform of `(x_target, theta_target)`, see `pi_coupler.py`):
`I_i[k] = I_i[k-1] + ki_i h e_i`, `u_i = kp_i e_i + I_i[k]`, clamped to `+/-u_max`; when the
unclamped command is beyond `u_max` and `e_i` drives it further out, `I_i` keeps its old value
(clamping anti-windup).

Sample clock (docs/MODEL.md "Sample clocks and communication steps"): a step from `t` to `t + h`
executes every instant `t0 + k/1024` with `k/1024 <= (t + h - t0) + tol`,
`tol = min(1e-9 + 1e-6 (t + h - t0), 1/(8 * 1024))`, not executed yet, all with the inputs held
at their values at `t`; the outputs hold the last instant's values (zero-order hold). A step
that holds several instants commits them all or, when one gives a non-finite value, none.

Outputs: `u1`, `u2` [mm]; `stroke1_target`, `stroke2_target` [mm]; `stroke1_est`,
`stroke2_est` = `C x[k+1|k]` [mm] (the estimate for the end of the step); `x_est` [m],
`theta_est` [rad] = exact actuator -> frame transform of the estimated strokes.

Benchmark data: `MARTHS_BENCHMARK_DIR` when set, else the FMU's resources/ (build.sh copies the
plant file there), else `../shared/benchmark` from the working directory: the order of the
built-in FMUs (README.md "Benchmark data").

PythonFMU runs this file twice when it instantiates the FMU (an import, then an exec of the
source to find the class): keep module-level code to definitions.
"""
import json
import math
import os

import numpy as np
import scipy.linalg as sl
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

from pi_coupler import actuators_mm_to_frame, frame_to_actuators_mm

SAMPLE_RATE = 1024.0
PLANT_FILE = os.path.join("control_plant", "identified_plant_zpk.json")
# the built-in controller's defaults (fmus/controller/src/{pi,tracking,kalman}.rs)
DEFAULTS = dict(kp1=1.95, ki1=0.71, kp2=3.00, ki2=0.2, u_max=50.0, q=1e-2,
                sensor_std=math.sqrt(1.5e-7 * 1024.0))
# interface units (docs/CONTROLLER_INTERFACE.md); PythonFMU 0.7.0 writes none, to_xml adds them
UNITS = {"u1": "mm", "u2": "mm", "x_target": "m", "theta_target": "rad", "stroke1_meas": "mm",
         "stroke2_meas": "mm", "stroke1_est": "mm", "stroke2_est": "mm", "x_est": "m",
         "theta_est": "rad", "stroke1_target": "mm", "stroke2_target": "mm", "u_max": "mm",
         "sensor_std": "mm", "q": "mm2", "ki1": "1/s", "ki2": "1/s"}
BASE_UNITS = {"m": {"m": "1"}, "mm": {"m": "1", "factor": "0.001"}, "mm2": {"m": "2", "factor": "1e-06"},
              "rad": {"rad": "1"}, "1/s": {"s": "-1"}}


# ---------------------------------------------------------------- benchmark data
def benchmark_file(resources, logical=PLANT_FILE):
    """Path of a benchmark data file: MARTHS_BENCHMARK_DIR, else resources/, else
    ../shared/benchmark (module doc)."""
    env = os.environ.get("MARTHS_BENCHMARK_DIR")
    if env:
        if not os.path.isdir(env):
            raise FileNotFoundError(f"MARTHS_BENCHMARK_DIR={env} is not a directory; point it at the "
                                    "benchmark data or unset it")
        roots = [env]
    else:
        roots = [r for r in (resources, os.path.join("..", "shared", "benchmark")) if r]
    for root in roots:
        p = os.path.join(root, logical)
        if os.path.isfile(p):
            return p
    raise FileNotFoundError(f"benchmark file {logical} not found under {roots}; set MARTHS_BENCHMARK_DIR")


def load_zpk(path):
    """The 2 x 2 zpk matrix `h[i][j]` = (zeros, poles, gain) of command j -> stroke i."""
    with open(path) as f:
        zpk = json.load(f)["zpk"]

    def root(r):
        return complex(r[0], r[1]) if isinstance(r, list) else complex(r, 0.0)

    def entry(name):
        e = zpk[name]
        return [root(z) for z in e["zeros_rad_s"]], [root(p) for p in e["poles_rad_s"]], float(e["gain"])
    return [[entry("H11"), entry("H12")], [entry("H21"), entry("H22")]]


# ---------------------------------------------------------------- plant model
def split_roots(roots):
    """Indices of the real roots and of the complex pairs (positive-imaginary member first)."""
    real, pairs, used = [], [], [False] * len(roots)
    for i, r in enumerate(roots):
        if used[i]:
            continue
        scale = max(abs(r), 1.0)
        if abs(r.imag) <= 1e-12 * scale:
            real.append(i)
            used[i] = True
            continue
        j = next(j for j in range(len(roots))
                 if not used[j] and j != i and abs(roots[j] - r.conjugate()) <= 1e-9 * scale)
        used[i] = used[j] = True
        pairs.append((i, j) if r.imag > 0 else (j, i))
    return real, pairs


def residue(zeros, poles, gain, i):
    """Residue of `k prod(s - z) / prod(s - p)` at the simple pole `poles[i]`."""
    p = poles[i]
    num = np.prod([p - z for z in zeros]) if zeros else 1.0
    den = np.prod([p - q for j, q in enumerate(poles) if j != i])
    return num / den * gain


def modal_realisation(h):
    """Continuous `(A, B, C)` of the transfer matrix `h` (module doc), states ordered per input
    column: its real poles, then its complex pairs, in the order they first appear."""
    blocks = []  # (input, pole, first state)
    n = 0
    for j in range(2):
        for i in range(2):
            _, poles, _ = h[i][j]
            real, pairs = split_roots(poles)
            for pole in [complex(poles[r].real, 0.0) for r in real] + [poles[a] for a, _ in pairs]:
                if not any(b[0] == j and b[1] == pole for b in blocks):
                    blocks.append((j, pole, n))
                    n += 1 if pole.imag == 0.0 else 2
    a, b, c = np.zeros((n, n)), np.zeros((n, 2)), np.zeros((2, n))
    for j, pole, s in blocks:
        a[s, s] = pole.real
        if pole.imag != 0.0:
            a[s, s + 1], a[s + 1, s], a[s + 1, s + 1] = -pole.imag, pole.imag, pole.real
        b[s, j] = 1.0
    for j in range(2):
        for i in range(2):
            zeros, poles, gain = h[i][j]
            real, pairs = split_roots(poles)
            start = {(bj, pole): s for bj, pole, s in blocks}
            for r in real:
                c[i, start[(j, complex(poles[r].real, 0.0))]] = residue(zeros, poles, gain, r).real
            for k, _ in pairs:
                s, res = start[(j, poles[k])], residue(zeros, poles, gain, k)
                c[i, s], c[i, s + 1] = 2.0 * res.real, -2.0 * res.imag
    return a, b, c


def zoh(a, b, h):
    """Exact zero-order hold: `[[Ad, Bd], [0, I]] = expm([[A, B], [0, 0]] h)`."""
    n, m = b.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n], aug[:n, n:] = a * h, b * h
    e = sl.expm(aug)
    return e[:n, :n], e[:n, n:]


def lyapunov(a, w):
    """`X = A X A' + W` for a stable `A` by Smith's doubling: `X <- X + A_k X A_k'`,
    `A_k <- A_k^2`."""
    x, ak = w.copy(), a.copy()
    for _ in range(64):
        add = ak @ x @ ak.T
        x = x + add
        ak = ak @ ak
        if np.linalg.norm(add) <= 1e-17 * np.linalg.norm(x) or not ak.any():
            return (x + x.T) / 2
    raise ArithmeticError("discrete Lyapunov equation: no convergence")


def balance(a, b, c):
    """Balanced realisation `(T^-1 A T, T^-1 B, C T)` (square-root method, module doc)."""
    lc = np.linalg.cholesky(lyapunov(a, b @ b.T))
    lo = np.linalg.cholesky(lyapunov(a.T, c.T @ c))
    u, s, vt = np.linalg.svd(lo.T @ lc)
    t = lc @ vt.T / np.sqrt(s)
    ti = (u / np.sqrt(s)).T @ lo.T
    return ti @ a @ t, ti @ b, c @ t


def kalman_gain(a, c, q, sensor_std):
    """Steady-state current-estimator gain `L = P C' (C P C' + R)^-1` (module doc)."""
    n = a.shape[0]
    r = sensor_std ** 2 * np.eye(c.shape[0])
    p = sl.solve_discrete_are(a.T, c.T, q * np.eye(n), r)
    return np.linalg.solve(c @ p @ c.T + r, c @ p).T


# ---------------------------------------------------------------- sample clock
class SampleClock:
    """Instants `k / rate` after the start, `k = 1, 2, ...` (module doc)."""

    def __init__(self, rate):
        self.rate, self.done = rate, 0

    def tolerance(self, end):
        return min(1e-9 + 1e-6 * max(end, 0.0), max(0.125 / self.rate, 1e-9))

    def take_until(self, end):
        """The number of instants due in a step ending at `end` [s after the start]."""
        n = 0
        while (self.done + n + 1) / self.rate <= end + self.tolerance(end):
            n += 1
        self.done += n
        return n


# ---------------------------------------------------------------- the FMU
class PythonPi(Fmi2Slave):
    author = "marths controller template"
    description = ("The seed study's MIMO PI on the Kalman stroke estimate (the built-in controller's "
                   "seed-pi, feedback = actuators), in Python (PythonFMU)")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name, value in DEFAULTS.items():
            setattr(self, name, value)
        self.x_target = self.theta_target = self.stroke1_meas = self.stroke2_meas = 0.0
        self.u1 = self.u2 = self.stroke1_est = self.stroke2_est = self.x_est = self.theta_est = 0.0
        self.stroke1_target = self.stroke2_target = 0.0
        self.start_time = 0.0
        for name in DEFAULTS:
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.fixed))
        for name in ("x_target", "theta_target", "stroke1_meas", "stroke2_meas"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in ("u1", "u2", "stroke1_target", "stroke2_target", "stroke1_est", "stroke2_est",
                     "x_est", "theta_est"):
            self.register_variable(Real(name, causality=Fmi2Causality.output,
                                        variability=Fmi2Variability.discrete))

    def to_xml(self, model_options=dict()):
        """PythonFMU's model description plus what 0.7.0 does not write: the interface units
        (and their UnitDefinitions), round-trip start values and the output dependencies (none:
        an output changes only in doStep)."""
        root = super().to_xml(model_options)
        ud = root.makeelement("UnitDefinitions", {})
        for u in sorted(set(UNITS.values())):
            unit = root.makeelement("Unit", {"name": u})
            unit.append(root.makeelement("BaseUnit", BASE_UNITS[u]))
            ud.append(unit)
        root.insert(list(root).index(root.find("CoSimulation")) + 1, ud)
        for sv in root.find("ModelVariables"):
            real = sv.find("Real")
            if sv.get("name") in UNITS:
                real.set("unit", UNITS[sv.get("name")])
            if real.get("start") is not None:
                real.set("start", repr(float(getattr(self, sv.get("name")))))
        structure = root.find("ModelStructure")
        index = {sv.get("name"): str(i + 1) for i, sv in enumerate(root.find("ModelVariables"))}
        initial = structure.makeelement("InitialUnknowns", {})
        for unknown in structure.find("Outputs"):
            unknown.set("dependencies", "")
            name = next(n for n, i in index.items() if i == unknown.get("index"))
            # at initialization the targets are those of the inputs; everything else is 0
            deps = " ".join(index[n] for n in ("x_target", "theta_target")) if name.endswith("_target") else ""
            initial.append(structure.makeelement("Unknown", {"index": unknown.get("index"), "dependencies": deps}))
        structure.append(initial)
        return root

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.start_time = start_time

    def exit_initialization_mode(self):
        for name in ("kp1", "ki1", "kp2", "ki2"):
            g = getattr(self, name)
            if not (math.isfinite(g) and g >= 0.0):
                raise ValueError(f"PI gain {name} = {g} is not valid; give a finite gain >= 0")
        if not (math.isfinite(self.u_max) and self.u_max > 0.0):
            raise ValueError(f"u_max = {self.u_max} mm must be finite and > 0")
        if not (math.isfinite(self.q) and self.q >= 0.0):
            raise ValueError(f"Kalman process noise q = {self.q} must be finite and >= 0")
        if not (math.isfinite(self.sensor_std) and self.sensor_std > 0.0):
            raise ValueError(f"sensor_std = {self.sensor_std} mm must be finite and > 0")
        h = 1.0 / SAMPLE_RATE
        ac, bc, cc = modal_realisation(load_zpk(benchmark_file(self.resources)))
        ad, bd = zoh(ac, bc, h)
        self.a, self.b, self.c = balance(ad, bd, cc)
        self.l = kalman_gain(self.a, self.c, self.q, self.sensor_std)
        self.kp = np.array([self.kp1, self.kp2])
        self.ki_h = np.array([self.ki1, self.ki2]) * h
        self.x_pred = np.zeros(self.a.shape[0])
        self.integral = np.zeros(2)
        self.clock = SampleClock(SAMPLE_RATE)
        self.stroke1_target, self.stroke2_target = frame_to_actuators_mm(self.x_target, self.theta_target)

    def sample(self, x_pred, integral, target, meas):
        """One instant (module doc): the new `x[k+1|k]`, integrator and command."""
        x_filt = x_pred + self.l @ (meas - self.c @ x_pred)
        e = target - self.c @ x_filt
        moved = integral + self.ki_h * e
        unclamped = self.kp * e + moved
        winding = (np.abs(unclamped) > self.u_max) & (unclamped * e > 0.0)
        integral = np.where(winding, integral, moved)
        u = np.clip(self.kp * e + integral, -self.u_max, self.u_max)
        return self.a @ x_filt + self.b @ u, integral, u

    def do_step(self, current_time, step_size):
        n = self.clock.take_until(current_time + step_size - self.start_time)
        if n == 0:
            return True
        inputs = dict(x_target=self.x_target, theta_target=self.theta_target,
                      stroke1_meas=self.stroke1_meas, stroke2_meas=self.stroke2_meas)
        for name, v in inputs.items():
            if not math.isfinite(v):
                self.clock.done -= n
                raise ValueError(f"input {name} = {v} is not finite at t = {current_time} s")
        target = np.array(frame_to_actuators_mm(self.x_target, self.theta_target))
        meas = np.array([self.stroke1_meas, self.stroke2_meas])
        x_pred, integral = self.x_pred, self.integral
        for _ in range(n):
            x_pred, integral, u = self.sample(x_pred, integral, target, meas)
            est = self.c @ x_pred
            if not np.all(np.isfinite(np.concatenate([u, est]))):
                self.clock.done -= n
                raise ArithmeticError(f"controller output is not finite at t = {current_time} s "
                                      f"(u = {u} mm); the loop diverged: check the gains")
        self.x_est, self.theta_est = actuators_mm_to_frame(est[0], est[1])
        self.x_pred, self.integral = x_pred, integral
        self.u1, self.u2 = float(u[0]), float(u[1])
        self.stroke1_target, self.stroke2_target = float(target[0]), float(target[1])
        self.stroke1_est, self.stroke2_est = float(est[0]), float(est[1])
        return True
