"""The v-maRTHS closed loop (structure -> controller -> plant, reference alongside) run by the
Rust master and by scripts/fmpy_master.py through fmpy: the same results.csv byte for byte and
the same indices.json; the default `marths run` (El Centro x0.8, 1 nominal + 3 uncertain
trials) finishes and prints the J table (its speed is measured by scripts/bench, not tested).
A missing FMU (scripts/build-fmus builds them into target/fmu/) is a failure."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import fmpy_master  # noqa: E402
from conftest import marths_bin

# the module on one xdist worker (scripts/test: --dist loadgroup): its module fixtures run once
pytestmark = [pytest.mark.usefixtures("suite_fmus"), pytest.mark.xdist_group(__name__)]


def both(marths, tmp_path, args):
    a, b = tmp_path / "rust", tmp_path / "fmpy"
    r = subprocess.run([marths, "run", *args, "--out", str(a), "--quiet", "--no-plots"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert fmpy_master.main([*args, "--out", str(b), "--quiet"]) == 0
    return a, b


def nan(v):
    """JSON null (NaN written by either master) back to NaN."""
    return [np.nan if x is None else x for x in v]


def assert_same_indices(a, b):
    ja, jb = (json.load(open(p / "indices.json")) for p in (a, b))
    assert len(ja["trials"]) == len(jb["trials"])
    for ta, tb in zip(ja["trials"] + [ja["mean"]], jb["trials"] + [jb["mean"]]):
        for k in [f"J{i}" for i in range(1, 11)]:
            np.testing.assert_allclose(nan(ta[k]), nan(tb[k]), rtol=1e-9, atol=1e-12, err_msg=k)
    assert (ja["tracker"] is None) == (jb["tracker"] is None)
    if ja["tracker"]:
        for k, v in ja["tracker"].items():
            np.testing.assert_allclose(nan([v]), nan([jb["tracker"][k]]), rtol=1e-9, err_msg=k)
    return ja


def test_rust_and_fmpy_masters_write_the_same_results_state_space(marths, tmp_path):
    args = ["--duration", "8", "--trials", "2", "--save-trials"]
    a, b = both(marths, tmp_path, args)
    for f in ("results.csv", "results_trial1.csv"):
        assert open(a / f).read() == open(b / f).read(), f
    ja = assert_same_indices(a, b)
    assert [t["trial"] for t in ja["trials"]] == [0, 1]
    assert len(ja["trials"][0]["J1"]) == 2 and len(ja["trials"][0]["J8"]) == 4
    head = open(a / "results.csv").readline().strip().split(",")
    for c in ("time", "structure.x27", "reference.x27", "controller.stroke1_target", "plant.stroke1_meas"):
        assert c in head
    # the uncertain trial differs from the nominal one (trial reached the plant)
    assert open(a / "results.csv").read() != open(a / "results_trial1.csv").read()


def test_set_and_options_reach_the_fmus(marths, tmp_path):
    runs = {}
    for name, extra in (("base", []), ("improved", ["--set", "controller.mode=improved"]),
                        ("kobe", ["--record", "kobe", "--scale", "0.4"])):
        out = tmp_path / name
        r = subprocess.run([marths, "run", "--duration", "8", "--trials", "1", "--out", str(out), "--quiet",
                            "--no-plots", *extra], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        runs[name] = np.genfromtxt(out / "results.csv", delimiter=",", names=True)
    assert not np.array_equal(runs["base"]["controlleru1"], runs["improved"]["controlleru1"])
    # record and scale go to both structures: same ground acceleration in both
    np.testing.assert_array_equal(runs["kobe"]["structureag"], runs["kobe"]["referenceag"])
    assert not np.array_equal(runs["kobe"]["structureag"], runs["base"]["structureag"])


@pytest.fixture(scope="module")
def default_run(marths, tmp_path_factory):
    cwd = tmp_path_factory.mktemp("default")
    r = subprocess.run([marths, "run", "--no-plots"], capture_output=True, text=True, cwd=cwd, timeout=900)
    return r, cwd / "results"


def test_default_run_finishes_and_prints_the_table(default_run):
    r, out = default_run
    assert r.returncode == 0, r.stderr
    for row in ("J1 act1 [ms]", "J2 act2 [%]", "J8 th3 [%]", "J10 x13 [%]", "mean"):
        assert row in r.stdout
    rep = json.load(open(out / "indices.json"))
    assert [t["trial"] for t in rep["trials"]] == [0, 1, 2, 3]
    data = np.genfromtxt(out / "results.csv", delimiter=",", names=True)
    assert data["time"][-1] == 42168 / 1024 and len(data) == 42168 + 1  # the whole 41.18 s record
    # mean over the uncertain trials 1..3
    for k in ("J2", "J8"):
        np.testing.assert_allclose(rep["mean"][k], np.mean([t[k] for t in rep["trials"][1:]], axis=0), rtol=1e-12)
    assert rep["tracker"] is None
    assert all(np.isfinite(t[f"J{i}"]).all() for t in rep["trials"] for i in range(1, 11))
    # the frequency-domain indicator of both actuators in every trial
    assert all(len(t["frequency"]) == 2 and all(np.isfinite(f["delay_ms"]) and f["amplitude"] > 0
                                                for f in t["frequency"]) for t in rep["trials"])


def test_virtual_plant_with_camera_both_masters(marths, tmp_path):
    args = ["--plant", "virtual", "--duration", "0.25", "--trials", "1"]
    a, b = both(marths, tmp_path, args)
    assert open(a / "results.csv").read() == open(b / "results.csv").read()
    ja = assert_same_indices(a, b)
    assert ja["tracker"] is not None and set(ja["tracker"]) == {"disp_rmse_mm", "disp_nrmse_pct", "rot_nrmse_pct",
                                                                 "delay_samples"}


def test_camera_feedback_needs_the_virtual_plant(marths, tmp_path):
    r = subprocess.run([marths, "run", "--feedback", "camera", "--out", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 1 and "--plant virtual" in r.stderr


def test_jacobi_coupling_is_the_same_in_both_masters_and_differs_from_gauss_seidel(marths, tmp_path):
    a, b = both(marths, tmp_path, ["--duration", "7", "--trials", "1", "--jacobi"])
    assert open(a / "results.csv").read() == open(b / "results.csv").read()
    gs = tmp_path / "gs"
    r = subprocess.run([marths, "run", "--duration", "7", "--trials", "1", "--out", str(gs), "--quiet", "--no-plots"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert open(a / "results.csv").read() != open(gs / "results.csv").read()
