"""`marths batch` (parallel runs on this machine, summary CSV) and scripts/dask_sweep.py (the
same sweep on a Dask LocalCluster, the same summary). Runs the C test FMU's loop system
(tests/c_fmu) always, and the v-maRTHS state-space system when the suite's FMUs are built."""

import csv
import json
import math
import os
import shutil
import subprocess
import sys

import pytest
from conftest import SUITE, marths_bin

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FMUS = SUITE



def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def sweep_file(path, out, system, grid, duration, runs=""):
    path.write_text(f'out = "{out}"\nworkers = 2\n[base]\nsystem = "{system}"\ntrials = 1\nduration = {duration}\n'
                    f"[grid]\n{grid}\n{runs}")
    return path


def test_batch_of_8_runs_one_row_each_and_a_failure_reported(marths, lag, tmp_path):
    out = tmp_path / "out"
    s = sweep_file(tmp_path / "s.toml", out, lag / "lag_loop.ssd", '"a.tau" = [0.1, 0.2]\n"c.k" = [1.0, 2.0, 3.0, 4.0]',
                   2.0, '[[runs]]\n"a.fail_time" = 0.5\n')
    r = subprocess.run([marths, "batch", str(s)], capture_output=True, text=True)
    # a batch with a failed run says so and exits 1, after writing the whole summary
    assert r.returncode == 1 and "1 of 9 runs failed" in r.stderr and "run_008: trial 0: FMU a" in r.stderr, r.stderr
    table = rows(out / "summary.csv")
    assert [t["run"] for t in table] == [f"run_{i:03d}" for i in range(9)]
    assert [(t["a.tau"], t["c.k"]) for t in table[:3]] == [("0.1", "1"), ("0.1", "2"), ("0.1", "3")]
    assert all(t["status"] == "ok" for t in table[:8])
    assert table[8]["status"] == "failed" and "fmi2DoStep" in table[8]["error"] and table[8]["a.fail_time"] == "0.5"
    for t in table[:8]:
        assert (out / t["run"] / "results.csv").is_file() and (out / t["run"] / "indices.json").is_file()
    # each run used its parameters: c.k = 4 gives 4x the forward lag of c.k = 1 (c.y is linear in k)
    import numpy as np
    y1 = np.genfromtxt(out / "run_000" / "results.csv", delimiter=",", names=True)["cy"]
    y4 = np.genfromtxt(out / "run_003" / "results.csv", delimiter=",", names=True)["cy"]
    np.testing.assert_allclose(y4, 4 * y1, rtol=1e-12, atol=1e-15)


def comparable(table):
    return [{k: v for k, v in t.items() if k not in ("wall_s", "realtime_factor")} for t in table]


def dask_vs_batch(marths, sweep, tmp_path, engine="marths"):
    a, b = tmp_path / "batch", tmp_path / "dask"
    r = subprocess.run([marths, "batch", str(sweep), "--out", str(a)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    env = dict(os.environ, MARTHS_BIN=marths)
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "dask_sweep.py"), str(sweep), "--out", str(b),
                        "--workers", "2", "--engine", engine], capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    ta, tb = rows(a / "summary.csv"), rows(b / "summary.csv")
    assert len(ta) == len(tb) == 4
    assert comparable(ta) == comparable(tb)
    for d in (a, b):
        assert "<table class=\"sortable\">" in (d / "summary.html").read_text(encoding="utf-8")
    return ta


def test_dask_4_run_sweep_equals_the_batch_summary(marths, lag, tmp_path):
    s = sweep_file(tmp_path / "s.toml", tmp_path / "unused", lag / "lag_loop.ssd", '"c.k" = [1, 2]\n"a.y0" = [1, -1]', 1.0)
    table = dask_vs_batch(marths, s, tmp_path)
    assert all(t["status"] == "ok" for t in table)


# the entries of each index, as the summary names its columns (J2_act1, J5_x27, J8_theta22, ...)
ENTRIES = {**{k: ["act1", "act2"] for k in (1, 2, 3, 4)}, **{k: ["x27", "theta21"] for k in (5, 6, 7, 9)},
           **{k: ["x26", "theta22", "x13", "theta3"] for k in (8, 10)}}


def j_columns(indices_json):
    """The summary's J columns (J<k>_<entry>) of one run's indices.json: its trial mean."""
    mean = json.load(open(indices_json))["mean"]
    return {f"J{k}_{ENTRIES[k][j]}": math.nan if v is None else v for k in range(1, 11)
            for j, v in enumerate(mean[f"J{k}"])}


@pytest.mark.usefixtures("suite_fmus")
def test_dask_sweep_of_the_benchmark_with_fmpy_tasks_equals_the_batch(marths, tmp_path):
    """4 closed-loop runs (two gains x two records, 7 s each): J columns equal whether each
    task is a marths run or an fmpy-driven run on Dask, and equal the in-process batch; the
    first run's row equals a plain `marths run` and a plain scripts/fmpy_master.py run of the
    same arguments, made without batch or Dask."""
    system = os.path.join(ROOT, "systems", "vmarths_state_space.ssd")
    s = sweep_file(tmp_path / "s.toml", tmp_path / "unused", system, 'record = ["elcentro", "kobe"]\n"controller.kp1" = [1.95, 2.5]', 7.0)
    table = dask_vs_batch(marths, s, tmp_path, engine="marths")
    assert all(t["status"] == "ok" for t in table), table
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "dask_sweep.py"), str(s), "--out",
                        str(tmp_path / "fmpy"), "--workers", "2", "--engine", "fmpy"], capture_output=True, text=True,
                       env=dict(os.environ, MARTHS_BIN=marths), timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    tf = rows(tmp_path / "fmpy" / "summary.csv")
    # one row per run, the same runs in the same order (zip would stop at the shorter table)
    assert [y["run"] for y in tf] == [x["run"] for x in table] and len(tf) == 4, tf
    assert all(y["status"] == "ok" for y in tf), tf
    for x, y in zip(table, tf, strict=True):
        assert [k for k in x if k.startswith("J")] == [k for k in y if k.startswith("J")], (x.keys(), y.keys())
        for k in x:
            if k.startswith("J"):
                assert float(x[k]) == pytest.approx(float(y[k]), rel=1e-9, abs=1e-12), (x["run"], k)
    # run_000 again, by hand: one marths run and one fmpy run outside batch and Dask
    plan = json.loads(subprocess.run([marths, "batch", str(s), "--plan"], check=True, capture_output=True,
                                     text=True).stdout)
    args = plan["runs"][0]["args"]
    alone = tmp_path / "alone"
    r = subprocess.run([marths, "run", *args, "--out", str(alone), "--quiet", "--no-plots"], capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import fmpy_master
    assert fmpy_master.main([*args, "--out", str(tmp_path / "alone_fmpy"), "--quiet"]) == 0
    for row, indices in ((table[0], alone), (tf[0], tmp_path / "alone_fmpy")):
        want = j_columns(indices / "indices.json")
        got = {k: float(v) for k, v in row.items() if k.startswith("J")}
        assert got.keys() == want.keys() and len(want) > 10
        for k in want:
            assert got[k] == want[k] or (math.isnan(got[k]) and math.isnan(want[k])), (k, got[k], want[k])
    # and the parameters reached the runs: another gain, another J2
    assert table[0]["J2_act1"] != table[1]["J2_act1"], (table[0], table[1])
