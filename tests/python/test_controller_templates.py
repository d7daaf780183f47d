"""The controller templates of examples/controllers/ (docs/CONTROLLER_INTERFACE.md), each built
here by its build.sh into a temporary directory (the checkout stays clean):

- python_pi (PythonFMU 0.7.0, FMI 2.0): the seed study's MIMO PI with its Kalman estimator in
  numpy/scipy. Driven through fmpy's FMU2Slave with the same inputs as the built-in
  controller.fmu (mode seed-pi, feedback actuators), step by step: the targets and measured
  strokes of a recorded El Centro run, with the defaults and with other parameters (the command
  then saturates and the anti-windup acts), and with communication steps of irregular length
  (the 1024 Hz sample clock). Every output must equal the built-in's to 1e-9 of its peak.
  Through scripts/fmpy_master.py --controller and `marths run --controller` over the first
  LOOP_S seconds of El Centro x0.8 (its strong motion), every trial, J1..J10 must equal the
  built-in's run to 1e-6 relative.
- python_p_fmi3 (pythonfmu3 0.3.4, FMI 3.0) and c_p_ff (C, FMI 2.0): fmpy validates them; their
  law `u = kff r + kp (r - y)` (r: the exact coupler transform of the target, y: the measured
  strokes; kff = 1 for the FMI 3.0 one) is checked against numpy at and between sample
  instants; in the loop (fmpy_master --controller) the two give the same results.csv rows with
  kff = 1, and the indices fall back as the interface says (no estimates: J4 on the measured
  strokes, J5..J9 on their transform).
- fmpy_master's --map aliases (flags and a .toml file) and its refusals of FMUs that do not
  implement the interface.
"""
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from conftest import BENCH, ROOT, fmu_path

sys.path.insert(0, str(ROOT / "scripts"))
import fmpy_master  # noqa: E402

# the module on one xdist worker (scripts/test: --dist loadgroup): its module fixtures run once
pytestmark = pytest.mark.xdist_group(__name__)

H = 1.0 / 1024
EXAMPLES = ROOT / "examples" / "controllers"
OUTS = ["u1", "u2", "stroke1_target", "stroke2_target", "stroke1_est", "stroke2_est", "x_est", "theta_est"]
INS = ["x_target", "theta_target", "stroke1_meas", "stroke2_meas"]
JS = [f"J{i}" for i in range(1, 11)]
# the closed-loop comparisons run the first 20 s of El Centro x0.8: its strong motion (the peak
# ground acceleration at 2.1 s), where the command is largest. Equality with the built-in is a
# property of every step, checked sample by sample above; the loops show it carries through
# the coupled loop and the four trials into the indices
LOOP_S = 20
# the benchmark's coupler (docs/transform.md), vectorised here for the checks
XV, YV = 0.2667, np.array([-0.127, 0.127])
DV, ALPHA = np.hypot(XV, YV[1]), np.arctan2(YV, XV)


def strokes_mm(x, theta):
    """Exact frame -> actuator transform [mm] of node motion (x [m], theta [rad])."""
    return [1e3 * (np.asarray(x) + DV * (np.cos(np.asarray(theta) + a) - np.cos(a))) for a in ALPHA]


def node_of_strokes(s1, s2):
    """Exact actuator -> frame transform of strokes [mm]."""
    a1, a2 = np.asarray(s1) * 1e-3, np.asarray(s2) * 1e-3
    theta = np.arcsin((a1 - a2) / (2 * DV * np.sin(ALPHA[1])))
    return a1 - DV * (np.cos(ALPHA[0] + theta) - np.cos(ALPHA[0])), theta


# ---------------------------------------------------------------- building
def build(template, out):
    """examples/controllers/<template>/build.sh OUT PYTHON -> the FMU's path."""
    r = subprocess.run([str(EXAMPLES / template / "build.sh"), str(out), sys.executable], capture_output=True,
                       text=True, env={**os.environ, "MARTHS_BENCHMARK_DIR": str(BENCH)})
    assert r.returncode == 0, r.stderr
    path = r.stdout.strip().splitlines()[-1]
    assert os.path.isfile(path), r.stdout
    return path


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """Each template built by its build.sh, by template name."""
    return {t: build(t, tmp_path_factory.mktemp(t)) for t in ("python_pi", "python_p_fmi3", "c_p_ff")}


def master(args, out, trials=1):
    """scripts/fmpy_master.py with `args` -> (indices.json, results.csv as a structured array)."""
    assert fmpy_master.main([*args, "--trials", str(trials), "--out", str(out), "--quiet"]) == 0, \
        open(out / "error.txt").read() if (out / "error.txt").exists() else ""
    return json.load(open(out / "indices.json")), np.genfromtxt(out / "results.csv", delimiter=",", names=True,
                                                                 deletechars="")


@pytest.fixture(scope="module")
def builtin_elcentro(tmp_path_factory):
    """The default loop (the built-in controller, seed-pi) over the first LOOP_S seconds of El
    Centro x0.8, every trial (1 nominal + 3 uncertain)."""
    return master(["--duration", str(LOOP_S)], tmp_path_factory.mktemp("builtin"), trials=4)


# ---------------------------------------------------------------- FMU drivers
class Slave:
    """One FMU through fmpy (FMU2Slave or FMU3Slave), parameters set before initialization."""

    def __init__(self, path, tmp, start=0.0, **params):
        self.md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmi3 = self.md.fmiVersion.startswith("3")
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        self.fmu = cls(guid=self.md.guid, unzipDirectory=extract(path, unzipdir=str(tmp)),
                       modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=os.path.basename(str(tmp)))
        self.fmu.instantiate()
        self.set_real = self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal
        self.get_real = self.fmu.getFloat64 if self.fmi3 else self.fmu.getReal
        for k, v in params.items():
            (self.fmu.setString if isinstance(v, str) else self.set_real)([self.vr[k]], [v])
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=start)
        else:
            self.fmu.setupExperiment(startTime=start)
            self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def step(self, t, h, inputs, outputs):
        """Set `inputs` (name -> value), doStep(t, h), return `outputs`."""
        self.set_real([self.vr[n] for n in inputs], list(inputs.values()))
        self.fmu.doStep(t, h)
        return self.get_real([self.vr[n] for n in outputs])

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


@pytest.fixture
def slaves(tmp_path):
    made = []

    def make(path, **params):
        made.append(Slave(path, tmp_path / f"i{len(made)}", **params))
        return made[-1]
    yield make
    for s in made:
        s.close()


def peak_deviation(got, want):
    """max |got - want| / max |want|, per column."""
    return np.abs(got - want).max(axis=0) / np.abs(want).max(axis=0)


# ---------------------------------------------------------------- python_pi == the built-in
@pytest.mark.parametrize("params", [{}, {"kp1": 2.5, "ki1": 3.0, "ki2": 1.0, "u_max": 3.0, "q": 1e-3,
                                         "sensor_std": 0.02}], ids=["defaults", "saturating"])
def test_python_pi_equals_the_builtin_controller_step_by_step(fmus, builtin_elcentro, slaves, params):
    # the recorded targets (structure) and measured strokes (plant) of 10 s of El Centro, replayed
    # open loop into both: step k gets the target of row k + 1 and the strokes of row k
    rows = builtin_elcentro[1][: 10 * 1024 + 1]
    x, th = rows["structure.x27"], rows["structure.theta21"]
    m1, m2 = rows["plant.stroke1_meas"], rows["plant.stroke2_meas"]
    builtin = slaves(fmu_path("controller"), mode="seed-pi", feedback="actuators", **params)
    python = slaves(fmus["python_pi"], **params)
    n = len(rows) - 1
    want, got = np.empty((n, len(OUTS))), np.empty((n, len(OUTS)))
    for k in range(n):
        inputs = dict(zip(INS, (x[k + 1], th[k + 1], m1[k], m2[k])))
        want[k] = builtin.step(k * H, H, inputs, OUTS)
        got[k] = python.step(k * H, H, inputs, OUTS)
    dev = peak_deviation(got, want)
    print(f"\npython_pi vs controller.fmu over {n} steps ({params or 'defaults'}):")
    for name, d, p in zip(OUTS, dev, np.abs(want).max(axis=0)):
        print(f"  {name}: peak {p:.4g}, max |python - builtin| / peak = {d:.2e}")
    u_max = params.get("u_max", 50.0)
    saturated = np.isclose(np.abs(want[:, :2]), u_max, rtol=0, atol=1e-12).sum()
    print(f"  samples at the command limit: {saturated}")
    if "u_max" in params:
        assert saturated > 100, "the saturating case does not reach the limit: the anti-windup is not exercised"
    assert dev.max() <= 1e-9, dict(zip(OUTS, dev))


def test_python_pi_keeps_the_sample_clock_of_the_builtin_at_any_step(fmus, slaves):
    # steps of 0.3, 1, 2.5 and 4 samples in a fixed pseudo-random order, from a start time of
    # 0.5 s, inputs changing every step: the instants in each step, the held inputs and the
    # held outputs must be the built-in's
    rng = np.random.default_rng(7)
    builtin = slaves(fmu_path("controller"), start=0.5, mode="seed-pi", feedback="actuators")
    python = slaves(fmus["python_pi"], start=0.5)
    t, want, got = 0.5, [], []
    for k in range(1500):
        h = H * rng.choice([0.3, 1.0, 2.5, 4.0])
        inputs = dict(zip(INS, (3e-3 * math.sin(7 * t), 4e-3 * math.sin(11 * t), 2.0 * math.sin(7 * t - 0.3),
                                1.5 * math.cos(9 * t))))
        want.append(builtin.step(t, h, inputs, OUTS))
        got.append(python.step(t, h, inputs, OUTS))
        t += h
    want, got = np.array(want), np.array(got)
    held = np.all(np.diff(want, axis=0) == 0, axis=1).sum()
    dev = peak_deviation(got, want)
    print(f"\nirregular steps: {held} of {len(want) - 1} steps held the outputs; max deviation / peak "
          f"{dev.max():.2e} ({OUTS[int(dev.argmax())]})")
    assert held > 100, "no step fell between two instants: the hold is not exercised"
    assert dev.max() <= 1e-9, dict(zip(OUTS, dev))


def test_python_pi_through_fmpy_master_gives_the_builtin_indices(fmus, builtin_elcentro, tmp_path):
    want, _ = builtin_elcentro
    got, rows = master(["--controller", fmus["python_pi"], "--duration", str(LOOP_S)], tmp_path / "pi", trials=4)
    assert len(rows) == len(builtin_elcentro[1]) == LOOP_S * 1024 + 1, "not the first LOOP_S seconds"
    assert len(got["trials"]) == len(want["trials"]) == 4
    worst = 0.0
    print(f"\nEl Centro x0.8, {LOOP_S} s, fmpy_master, 4 trials: built-in seed-pi vs python_pi")
    for a, b in zip(want["trials"], got["trials"]):
        for j in JS:
            x, y = np.array(a[j], float), np.array(b[j], float)
            rel = np.abs(y - x) / np.abs(x)
            worst = max(worst, rel.max())
            if a["trial"] == 0:
                print(f"  {j}: {a[j]} vs {b[j]} (max rel. {rel.max():.1e})")
            np.testing.assert_allclose(y, x, rtol=1e-6, atol=0, err_msg=f"trial {a['trial']} {j}")
    print(f"  worst relative difference {worst:.2e}")
    assert got["index_sources"] == want["index_sources"]


# ---------------------------------------------------------------- the P templates
@pytest.mark.parametrize("template", ["python_p_fmi3", "c_p_ff", "python_pi"])
def test_templates_pass_fmpy_validation_and_the_interface_check(fmus, template, capsys):
    assert validate_fmu(fmus[template]) == []
    comp = fmpy_master.Comp("controller", fmus[template], {})
    names = fmpy_master.controller_interface(comp, {})
    assert {"u1", "u2", "x_target", "theta_target", "stroke1_meas", "stroke2_meas"} <= set(names)
    assert "warning" not in capsys.readouterr().err, "a variable of the interface declares no unit"


@pytest.mark.parametrize("template,params,kff", [("python_p_fmi3", {"kp": 0.7}, 1.0),
                                                 ("c_p_ff", {"kp": 0.7, "kff": 0.4}, 0.4)])
def test_p_templates_follow_their_law_at_the_sample_instants(fmus, slaves, template, params, kff):
    # steps of 1 and 0.4 samples: the command is the law's at the last instant in the step, held
    # in a step that holds none (instants at k/1024 after the start, 1 ns + 1 ppm tolerance)
    s = slaves(fmus[template], **params)
    t, k_done, last = 0.0, 0, [0.0, 0.0]
    rng = np.random.default_rng(3)
    changes = 0
    for _ in range(400):
        h = H * rng.choice([1.0, 0.4])
        x, th, y1, y2 = 0.02 * rng.standard_normal(), 0.01 * rng.standard_normal(), *rng.standard_normal(2)
        u = s.step(t, h, dict(zip(INS, (x, th, y1, y2))), ["u1", "u2"])
        end = t + h
        due = math.floor((end + min(1e-9 + 1e-6 * end, 0.125 / 1024)) * 1024)  # the last instant in the step
        if due > k_done:
            r = strokes_mm(x, th)
            want = [float(np.clip(kff * r[i] + params["kp"] * (r[i] - (y1, y2)[i]), -50, 50)) for i in (0, 1)]
            np.testing.assert_allclose(u, want, rtol=1e-12, atol=1e-12)
            k_done, changes = due, changes + 1
        else:
            assert u == last, "a step without a sample instant changed the output"
        last, t = u, t + h
    assert 100 < changes < 400


def test_p_templates_in_the_loop_agree_and_the_indices_fall_back(fmus, tmp_path):
    # the C template with kff = 1 (its default) has the FMI 3.0 template's law: the same rows;
    # neither has estimates: J4 is J1 (measured strokes), J5 the transform of the measured strokes
    runs = {t: master(["--controller", fmus[t], "--duration", "10"], tmp_path / t) for t in ("python_p_fmi3", "c_p_ff")}
    (j3, r3), (jc, rc) = runs["python_p_fmi3"], runs["c_p_ff"]
    assert r3.dtype.names == rc.dtype.names
    for name in r3.dtype.names:
        np.testing.assert_array_equal(r3[name], rc[name], err_msg=name)
    t = jc["trials"][0]
    print(f"\nCPFF (kff = kp = 1), El Centro x0.8, 10 s: " + ", ".join(f"{j}={t[j]}" for j in JS))
    assert t["J4"] == t["J1"]
    x, th = node_of_strokes(rc["plant.stroke1_meas"], rc["plant.stroke2_meas"])
    np.testing.assert_allclose(t["J5"][0], np.std(x - rc["structure.x27"]) / np.std(rc["structure.x27"]) * 100,
                               rtol=1e-9)
    np.testing.assert_allclose(t["J5"][1], np.std(th - rc["structure.theta21"]) / np.std(rc["structure.theta21"])
                               * 100, rtol=1e-9)
    assert "none declared" in jc["index_sources"][1] and "none declared" in jc["index_sources"][2]
    # the targets of J1..J4 are the master's transform of x27, theta21 (no controller output)
    r = strokes_mm(rc["structure.x27"], rc["structure.theta21"])
    np.testing.assert_allclose(t["J2"][0], np.std(rc["plant.stroke1_meas"] - r[0]) / np.std(r[0]) * 100, rtol=1e-9)


# ---------------------------------------------------------------- --map and refusals
def renamed_cpff(tmp_path, names, unit_of_u1="mm"):
    """CPFF built from a copy whose modelDescription names its variables `names` (the C code
    knows value references only), u1 declared in `unit_of_u1`."""
    src = tmp_path / "c_p_ff"
    shutil.copytree(EXAMPLES / "c_p_ff", src, ignore=shutil.ignore_patterns("build"))
    md = (src / "modelDescription.xml").read_text()
    for old, new in names.items():
        md = md.replace(f'name="{old}"', f'name="{new}"')
    md = md.replace('description="command of actuator 1"><Real unit="mm"/>',
                    f'description="command of actuator 1"><Real unit="{unit_of_u1}"/>')
    (src / "modelDescription.xml").write_text(md)
    r = subprocess.run([str(src / "build.sh"), str(tmp_path / "out"), sys.executable], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout.strip().splitlines()[-1]


ALIASES = {"u1": "u[1]", "u2": "u[2]", "x_target": "ref[1]", "theta_target": "ref[2]"}


# 2 s: the reference frame has not moved yet, so J7..J10 are undefined (NaN, null in indices.json)
@pytest.mark.filterwarnings("ignore:divide by zero:RuntimeWarning")
def test_map_aliases_by_flag_and_by_file_run_the_same_loop(fmus, tmp_path):
    renamed = renamed_cpff(tmp_path, ALIASES)
    _, plain = master(["--controller", fmus["c_p_ff"], "--duration", "2"], tmp_path / "plain")
    flags = [a for k, v in ALIASES.items() for a in ("--map", f"controller.{k}={v}")]
    jf, by_flag = master(["--controller", renamed, *flags, "--duration", "2"], tmp_path / "flags")
    toml = tmp_path / "map.toml"
    toml.write_text("[controller]\n" + "".join(f'{k} = "{v}"\n' for k, v in ALIASES.items()))
    _, by_file = master(["--controller", renamed, "--map", str(toml), "--duration", "2"], tmp_path / "file")
    assert "controller.u[1]" in by_flag.dtype.names and "controller.u1" not in by_flag.dtype.names
    for name in plain.dtype.names:
        other = name.replace("controller.u1", "controller.u[1]").replace("controller.u2", "controller.u[2]")
        np.testing.assert_array_equal(by_flag[other], plain[name], err_msg=name)
        np.testing.assert_array_equal(by_file[other], plain[name], err_msg=name)
    assert jf["index_sources"][0] == "J1-J4 targets: exact transform of structure.x27 / structure.theta21 (same row)"
    # without the aliases the renamed FMU is refused, naming what is missing
    with pytest.raises(fmpy_master.MasterError, match="u1 is missing") as e:
        fmpy_master.run(fmpy_master.parser().parse_args(["--controller", renamed, "--trials", "1", "--duration", "1",
                                                         "--out", str(tmp_path / "x"), "--quiet"]))
    assert "x_target is missing" in str(e.value) and "--map controller.u1=VAR" in str(e.value)


@pytest.mark.parametrize("case,match", [
    ("oscillator", "u1 is missing: a required output"),
    ("unit", "u1 has unit 'm'; the interface wants 'mm'"),
    ("half pair", "stroke1_est without stroke2_est"),
    ("same variable", "u1 and u2 are both the FMU's 'u2'"),
    ("unknown alias", "'u3' is not a controller interface variable"),
    ("map without controller", "--map names the variables of a --controller FMU"),
    ("feedback", "--feedback sets the built-in controller's parameter `feedback`"),
])
def test_fmpy_master_refuses_what_the_interface_does_not_allow(fmus, tmp_path, case, match):
    ctl = {"oscillator": lambda: fmu_path("oscillator"),
           "unit": lambda: renamed_cpff(tmp_path, {}, unit_of_u1="m"),
           # an output named stroke1_est (the C FMU's u2 renamed) without stroke2_est
           "half pair": lambda: renamed_cpff(tmp_path, {"u2": "stroke1_est"})}.get(case, lambda: None)()
    extra = {"same variable": ["--map", "controller.u1=u2"], "unknown alias": ["--map", "controller.u3=u1"],
             "map without controller": ["--map", "controller.u1=u1"], "feedback": ["--feedback", "camera"]}.get(case, [])
    if ctl is None and case not in ("map without controller",):
        ctl = fmus["c_p_ff"]
    args = (["--controller", ctl] if ctl else []) + extra
    with pytest.raises(fmpy_master.MasterError, match=match):
        fmpy_master.run(fmpy_master.parser().parse_args([*args, "--trials", "1", "--duration", "0.1",
                                                         "--out", str(tmp_path / "x"), "--quiet"]))


# ---------------------------------------------------------------- the templates in marths
def marths_run(marths, args, out, env=None):
    """`marths run` with `args` -> (indices.json, results.csv as a structured array)."""
    r = subprocess.run([marths, "run", *args, "--no-plots", "--out", str(out)], capture_output=True, text=True,
                       env={**os.environ, "MARTHS_PYTHON": sys.executable, **(env or {})})
    assert r.returncode == 0, r.stderr
    return r, json.load(open(out / "indices.json")), np.genfromtxt(out / "results.csv", delimiter=",", names=True,
                                                                   deletechars="")


def test_python_pi_through_marths_run_reproduces_builtin_seed_pi(marths, fmus, tmp_path):
    # the Rust host loads the PythonFMU binary (it links no libpython) with the interpreter
    # MARTHS_PYTHON names, and says so; the first LOOP_S seconds of El Centro x0.8, every trial
    _, want, _ = marths_run(marths, ["--quiet", "--duration", str(LOOP_S)], tmp_path / "builtin")
    r, got, rows = marths_run(marths, ["--controller", fmus["python_pi"], "--duration", str(LOOP_S)], tmp_path / "pi")
    assert f"runs on Python {sys.version.split()[0]} ({sys.executable}" in r.stderr, r.stderr
    assert "set MARTHS_PYTHON to choose another interpreter" in r.stderr
    assert len(rows) == LOOP_S * 1024 + 1 and len(got["trials"]) == len(want["trials"]) == 4
    worst = 0.0
    for a, b in zip(want["trials"], got["trials"]):
        for j in JS:
            x, y = np.array(a[j], float), np.array(b[j], float)
            np.testing.assert_allclose(y, x, rtol=1e-6, atol=0, err_msg=f"trial {a['trial']} {j}")
            worst = max(worst, float(np.max(np.abs(y - x) / np.abs(x))))
    print(f"\nEl Centro x0.8, {LOOP_S} s, marths run, 4 trials: python_pi vs built-in seed-pi, worst relative J difference "
          f"{worst:.2e}")
    comp = {c["name"]: c for c in got["components"]}["controller"]
    assert comp["model"] == "PythonPi" and "Python" in comp["runtime"]


def test_the_p_templates_in_marths_run_equal_each_other_and_fit_the_interface(marths, fmus, tmp_path):
    runs = {}
    for t in ("python_p_fmi3", "c_p_ff"):
        r = subprocess.run([marths, "check", "--as", "controller", fmus[t]], capture_output=True, text=True)
        assert r.returncode == 0 and "fits the controller interface" in r.stdout, r.stdout
        runs[t] = marths_run(marths, ["--controller", fmus[t], "--trials", "1", "--duration", "10", "--quiet"],
                             tmp_path / t)
    (_, j3, r3), (_, jc, rc) = runs["python_p_fmi3"], runs["c_p_ff"]
    assert j3["components"][1]["fmi_version"].startswith("3") and jc["components"][1]["fmi_version"] == "2.0"
    for name in rc.dtype.names:
        np.testing.assert_array_equal(r3[name], rc[name], err_msg=name)
    assert j3["trials"][0]["J2"] == jc["trials"][0]["J2"]


@pytest.mark.parametrize("python,want", [
    ("/nonexistent/python3", "cannot run the Python interpreter /nonexistent/python3 (chosen by MARTHS_PYTHON)"),
    ("/usr/bin/python3", "needs the package pythonfmu in the interpreter it runs on"),
])
def test_a_python_fmu_without_its_interpreter_says_which_and_how_to_choose(marths, fmus, tmp_path, python, want):
    if python == "/usr/bin/python3" and subprocess.run([python, "-c", "import pythonfmu"],
                                                       capture_output=True).returncode == 0:
        pytest.fail("/usr/bin/python3 has pythonfmu: pick an interpreter without it for this test")
    r = subprocess.run([marths, "run", "--controller", fmus["python_pi"], "--duration", "1", "--quiet", "--out",
                        str(tmp_path / "o")], capture_output=True, text=True, env={**os.environ, "MARTHS_PYTHON": python})
    assert r.returncode == 1 and want in r.stderr and "MARTHS_PYTHON" in r.stderr, r.stderr
