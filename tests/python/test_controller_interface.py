"""A controller of one's own (docs/CONTROLLER_INTERFACE.md): `marths check --as controller`
names each flaw of an FMU's interface, `marths run --controller` swaps it in (aliases with
--map), the indices of a controller with only u1/u2 come from the plant's strokes against the
master's own transform of the targets, and a foreign controller that fails (fmi2Error, NaN, a
hang, a crash) is reported with the FMU, the call and the time, the rows so far kept.

The foreign controller is tests/faulty_controller (C, compiled here against fmpy's headers):
u_i = the small-angle actuator target of the node target, failing on purpose at fault_time
when asked."""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from conftest import ROOT, fmu_path
from coupler_oracle import frame_of_strokes as inverse, strokes_of_frame as transform

# the module on one xdist worker (scripts/test: --dist loadgroup): its module fixtures run once
pytestmark = pytest.mark.xdist_group(__name__)

DURATION = "8"  # s: El Centro is still until about 5 s; 8 s gives the indices 3 s of motion


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def read_csv(path):
    return np.genfromtxt(path, delimiter=",", names=True, deletechars="")


@pytest.fixture(scope="module")
def faulty(tmp_path_factory):
    d = tmp_path_factory.mktemp("faulty")
    subprocess.run([os.path.join(ROOT, "tests", "faulty_controller", "build.sh"), str(d), sys.executable],
                   check=True, stdout=subprocess.DEVNULL)
    return d / "faulty.fmu"


def variant(src, dst, edit):
    """A copy of the FMU `src` whose modelDescription.xml is edit(text)."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = edit(data.decode()).encode()
            zout.writestr(item, data)
    return dst


def check(marths, fmu, *extra):
    return run([marths, "check", "--as", "controller", str(fmu), *extra])


def test_the_builtin_and_the_minimal_controller_fit(marths, faulty):
    r = check(marths, fmu_path("controller"))
    assert r.returncode == 0, r.stdout + r.stderr
    for name in ["u1", "u2", "x_target", "theta_target", "stroke1_est", "x_est"]:
        assert re.search(rf"^ok +{name}: ", r.stdout, re.M), (name, r.stdout)
    assert "fits the controller interface" in r.stdout
    r = check(marths, faulty)
    assert r.returncode == 0, r.stdout + r.stderr
    assert re.search(r"^absent +stroke1_est: not declared \(optional", r.stdout, re.M), r.stdout


# (how the description is spoiled, what the check must say about it)
FLAWS = {
    "missing output": (lambda t: re.sub(r'<ScalarVariable name="u2".*?</ScalarVariable>', "", t, flags=re.S)
                       .replace('<Unknown index="4" dependencies=""/>', ""),
                       r"u2: missing: the FMU has no output \"u2\""),
    "wrong causality": (lambda t: t.replace('name="u1" valueReference="2" causality="output"',
                                            'name="u1" valueReference="2" causality="local"'),
                        r"u1: causality is local, the interface needs output"),
    "wrong type": (lambda t: t.replace('<Real unit="mm" start="0"/></ScalarVariable>\n    <ScalarVariable name="u2"',
                                       '<Integer start="0"/></ScalarVariable>\n    <ScalarVariable name="u2"'),
                   r"u1: type is Integer, the interface needs Real"),
    "wrong unit": (lambda t: t.replace('name="u1" valueReference="2" causality="output" variability="discrete" '
                                       'initial="exact"><Real unit="mm"',
                                       'name="u1" valueReference="2" causality="output" variability="discrete" '
                                       'initial="exact"><Real unit="m"'),
                   r"u1: unit is \"m\", the interface needs \"mm\""),
    "name typo": (lambda t: t.replace('name="x_target"', 'name="x_traget"'),
                  r"x_target: missing: .* it has \"x_traget\": a typo\? rename it"),
    "model exchange only": (lambda t: t.replace('<CoSimulation modelIdentifier="faulty" '
                                                'canHandleVariableCommunicationStepSize="true"/>',
                                                '<ModelExchange modelIdentifier="faulty"/>'),
                            r"no <CoSimulation> element \(it is a model-exchange FMU only\)"),
}


def test_six_wrong_fmus_get_six_specific_messages(marths, faulty, tmp_path):
    seen = set()
    for i, (what, (spoil, want)) in enumerate(FLAWS.items()):
        fmu = variant(faulty, tmp_path / f"flaw{i}.fmu", spoil)
        r = check(marths, fmu)
        assert r.returncode == 1, (what, r.stdout, r.stderr)
        errors = [l for l in r.stdout.splitlines() if l.startswith("ERROR")]
        assert len(errors) == 1, (what, r.stdout)
        assert re.search(want, errors[0]), (what, want, errors[0])
        seen.add(errors[0])
        # the run refuses it with the same message, naming the FMU
        out = tmp_path / f"run{i}"
        r = run([marths, "run", "--controller", str(fmu), "--trials", "1", "--duration", "1", "--quiet",
                 "--out", str(out)])
        assert r.returncode == 1, (what, r.stderr)
        assert f"controller FMU {fmu}" in r.stderr and re.search(want, r.stderr), (what, r.stderr)
    assert len(seen) == 6


def test_aliases_map_other_names(marths, faulty, tmp_path):
    fmu = variant(faulty, tmp_path / "aliased.fmu",
                  lambda t: t.replace('name="u1"', 'name="u[1]"').replace('name="u2"', 'name="u[2]"'))
    assert check(marths, fmu).returncode == 1
    r = check(marths, fmu, "--map", "u1=u[1]", "--map", "controller.u2=u[2]")
    assert r.returncode == 0, r.stdout
    assert "u1 (as u[1])" in r.stdout
    mapping = tmp_path / "map.toml"
    mapping.write_text('[controller]\nu1 = "u[1]"\nu2 = "u[2]"\n')
    out = tmp_path / "out"
    r = run([marths, "run", "--controller", str(fmu), "--map", str(mapping), "--trials", "1",
             "--duration", DURATION, "--no-plots", "--quiet", "--out", str(out)])
    assert r.returncode == 0, r.stderr
    cols = read_csv(out / "results.csv").dtype.names
    assert "controller.u[1]" in cols and "controller.u1" not in cols


def nstd(a, b):
    return np.std(b - a) / np.std(a) * 100


def test_the_indices_target_is_the_masters_transform_equal_to_the_builtins(marths, tmp_path):
    out = tmp_path / "builtin"
    r = run([marths, "run", "--trials", "1", "--duration", DURATION, "--no-plots", "--quiet", "--out", str(out)])
    assert r.returncode == 0, r.stderr
    rec = read_csv(out / "results.csv")
    ours = transform(rec["structure.x27"], rec["structure.theta21"])
    for k in range(2):
        theirs = rec[f"controller.stroke{k + 1}_target"]
        assert np.max(np.abs(ours[k] - theirs)) <= 1e-12 * np.max(np.abs(theirs))
    rep = json.loads((out / "indices.json").read_text())
    assert "J4 estimates: controller.stroke1_est / controller.stroke2_est" in rep["index_sources"]
    ids = {c["name"]: c for c in rep["components"]}
    assert re.fullmatch(r"[0-9a-f]{64}", ids["controller"]["sha256"])
    assert ids["controller"]["guid"].startswith("{") and ids["controller"]["fmi_version"] == "2.0"
    # the same results without the controller's estimates and targets: J1..J3, J8, J10 are
    # unchanged, J4 becomes J1 (measured strokes), J5 the transform of the measured strokes
    names = [n for n in rec.dtype.names if not re.match(r"controller\.(stroke._(est|target)|x_est|theta_est)$", n)]
    trimmed = tmp_path / "trimmed.csv"
    np.savetxt(trimmed, np.column_stack([rec[n] for n in names]), delimiter=",", header=",".join(names),
               comments="", fmt="%.17g")
    r = run([marths, "indices", str(trimmed)])
    assert r.returncode == 0, r.stderr
    trimmed_j = json.loads(r.stdout)["indices"]
    full_j = rep["trials"][0]
    for j in ["J1", "J2", "J3", "J8", "J10"]:
        np.testing.assert_allclose(trimmed_j[j], full_j[j], rtol=1e-12, err_msg=j)
    assert trimmed_j["J4"] == trimmed_j["J1"]
    x, th = inverse(rec["plant.stroke1_meas"], rec["plant.stroke2_meas"])
    np.testing.assert_allclose(trimmed_j["J5"], [nstd(rec["structure.x27"], x), nstd(rec["structure.theta21"], th)],
                               rtol=1e-9)


def test_a_controller_with_only_the_commands_runs_and_is_measured_on_the_plant(marths, faulty, tmp_path):
    out = tmp_path / "minimal"
    r = run([marths, "run", "--controller", str(faulty), "--trials", "2", "--duration", DURATION, "--no-plots",
             "--out", str(out)])
    assert r.returncode == 0, r.stderr
    # the built-in's bindings are left out, and the run says so
    assert "the system's binding mode_id = 1 is left out" in r.stderr, r.stderr
    assert "connection plant.stroke1_meas -> controller.stroke1_meas left out" in r.stderr, r.stderr
    rep = json.loads((out / "indices.json").read_text())
    assert any("none declared; the measured strokes" in s for s in rep["index_sources"]), rep["index_sources"]
    assert {c["name"]: c for c in rep["components"]}["controller"]["source"] == str(faulty)
    rec = read_csv(out / "results.csv")
    t1, t2 = transform(rec["structure.x27"], rec["structure.theta21"])
    for trial in rep["trials"]:
        assert trial["J4"] == trial["J1"]
    j = rep["trials"][0]
    np.testing.assert_allclose(j["J2"], [nstd(t1, rec["plant.stroke1_meas"]), nstd(t2, rec["plant.stroke2_meas"])],
                               rtol=1e-9)
    # the plain small-angle law without feedback tracks worse than the seed's PI but not wildly
    assert all(np.isfinite(j["J2"])) and min(j["J2"]) > 1.0
    html = (out / "report.html").read_text()
    assert str(faulty) in html and rep["components"][1]["sha256"] in html
    assert "none declared; the measured strokes" in html


@pytest.mark.parametrize("fault,status,want", [
    (4, 1, r"FMU controller \(.*faulty\.fmu\) at t = 0\.5\d* s .*fmi2DoStep.*fmi2Error"),
    (3, 1, r"FMU controller \(.*faulty\.fmu\) at t = 0\.5\d* s .*u1.*NaN"),
    (2, 124, r"FMU controller \(.*faulty\.fmu\) at t = 0\.5\d* s: doStep did not return within the step timeout of 1 s"),
])
def test_a_failing_controller_is_reported_with_its_call_and_time_and_the_rows_kept(marths, faulty, tmp_path, fault,
                                                                                  status, want):
    out = tmp_path / f"fault{fault}"
    r = run([marths, "run", "--controller", str(faulty), "--set", f"controller.fault={fault}", "--trials", "1",
             "--duration", "2", "--step-timeout", "1", "--no-plots", "--quiet", "--out", str(out)], timeout=120)
    assert r.returncode == status, (r.returncode, r.stderr)
    assert re.search(want, r.stderr, re.S), r.stderr
    assert re.search(want, (out / "error.txt").read_text(), re.S)
    rows = read_csv(out / "results.csv")
    # the rows up to the failing step at 0.5 s (512 steps) are kept, none after it
    assert 500 <= len(rows) <= 514 and rows["time"][-1] <= 0.5 + 1e-9, len(rows)


def test_a_crashing_controller_ends_the_run_with_the_signal(marths, faulty, tmp_path):
    r = run([marths, "run", "--controller", str(faulty), "--set", "controller.fault=1", "--trials", "1",
             "--duration", "2", "--no-plots", "--quiet", "--out", str(tmp_path / "crash")], timeout=120)
    assert r.returncode == -signal.SIGSEGV, (r.returncode, r.stderr)


def test_bad_swaps_are_refused_with_the_remedy(marths, faulty, tmp_path):
    for args, want in [
        (["--controller", str(tmp_path / "none.fmu")], "no such file; give the path of an .fmu"),
        (["--use", "nosuch=" + str(faulty)], "has no instance \"nosuch\""),
        (["--use", "controller"], "expected INSTANCE=FILE.fmu"),
        (["--controller", str(faulty), "--use", f"controller={faulty}"], "controller is swapped twice"),
        (["--controller", str(faulty), "--feedback", "camera", "--plant", "virtual"],
         "which the controller FMU does not have"),
        (["--controller", str(faulty), "--step-timeout", "-1"], "--step-timeout -1: must be a positive number"),
        (["--map", "controller.u9=x"], "u9 is not an interface variable"),
    ]:
        r = run([marths, "run", *args, "--trials", "1", "--duration", "1", "--quiet", "--out", str(tmp_path / "o")])
        assert r.returncode == 1 and want in r.stderr, (args, r.stderr)


def test_a_sweep_swaps_the_controller_too(marths, faulty, tmp_path):
    sweep = tmp_path / "s.toml"
    sweep.write_text(f'workers = 2\n[base]\ncontroller = "{faulty}"\ntrials = 1\nduration = {DURATION}\n'
                     'no_plots = true\n[grid]\n"controller.fault_time" = [0.5, 1.0]\n')
    r = run([marths, "batch", str(sweep), "--out", str(tmp_path / "out")])
    assert r.returncode == 0, r.stderr
    for k in range(2):
        rep = json.loads((tmp_path / "out" / f"run_{k:03d}" / "indices.json").read_text())
        assert {c["name"]: c for c in rep["components"]}["controller"]["model"] == "faulty"


def test_use_swaps_any_component_here_the_tracker_of_the_camera_system(marths, tmp_path):
    # the same tracker FMU swapped in through --use gives the same rows as the system's own
    ssd = os.path.join(ROOT, "systems", "vmarths_virtual_camera_fmi3.ssd")
    tracker = os.path.join(ROOT, "target", "fmu3", "tracker.fmu")
    outs = []
    for extra in ([], ["--use", f"tracker={tracker}"]):
        out = tmp_path / f"run{len(outs)}"
        r = run([marths, "run", "--system", ssd, *extra, "--trials", "1", "--duration", "0.3", "--no-plots",
                 "--quiet", "--out", str(out)])
        assert r.returncode == 0, r.stderr
        outs.append(out)
    assert (outs[0] / "results.csv").read_bytes() == (outs[1] / "results.csv").read_bytes()
    rep = json.loads((outs[1] / "indices.json").read_text())
    assert {c["name"]: c for c in rep["components"]}["tracker"]["source"] == tracker
