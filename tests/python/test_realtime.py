"""Paced runs: one short real `marths run --realtime` writes a deadline report that
is internally consistent (counts add up, percentiles ordered, misses where the report says),
the paced results are those of the unpaced run, the stop policy ends the run at the first miss
keeping the rows, and bad pacing options are clear errors. No timing threshold: the figures
themselves go to scripts/bench."""
import json
import os
import pathlib
import subprocess

import numpy as np

from conftest import ROOT, fmu_path

MARTHS = os.environ.get("MARTHS_BIN", str(ROOT / "target" / "release" / "marths"))
BASE = ["run", "--trials", "1", "--duration", "1"]


def run(*args, out, check=True):
    r = subprocess.run([MARTHS, *BASE, *args, "--out", str(out)], capture_output=True, text=True, timeout=300)
    if check:
        assert r.returncode == 0, r.stderr
    return r


def consistent(p, steps):
    assert p["steps"] == steps
    assert p["period_us"] == 1e6 / 1024 / p["realtime_factor_target"]
    assert 0 <= p["missed"] <= p["steps"]
    assert p["miss_fraction"] == p["missed"] / p["steps"]
    assert len(p["first_misses"]) == min(p["missed"], 10)
    assert (p["longest_miss_run"] > 0) == (p["missed"] > 0) and p["longest_miss_run"] <= p["missed"]
    for q in ("compute_us", "lateness_us"):
        v = p[q]
        assert 0 <= v["p50"] <= v["p99"] <= v["p99_9"] <= v["max"], (q, v)
    prev = -1
    for m in p["first_misses"]:
        assert m["step"] > prev and m["late_us"] > 0
        assert m["time_s"] == (m["step"] + 1) / 1024
        # a miss's lateness is a release lateness of the report
        assert m["late_us"] <= p["lateness_us"]["max"] + 1e-9
        prev = m["step"]
    assert p["realtime_factor"] > 0 and p["wall_s"] > 0
    r = p["rights"]
    assert r["memory_locked"] or any("memory" in n for n in r["notes"]), r


def test_a_paced_run_reports_consistent_deadlines_and_unchanged_results(tmp_path):
    fmu_path("plant")
    paced = tmp_path / "paced"
    r = run("--realtime", out=paced)
    rep = json.loads((paced / "indices.json").read_text())
    assert len(rep["deadlines"]) == 1
    p = rep["deadlines"][0]
    assert p["trial"] == 0 and p["on_overrun"] == "continue" and p["realtime_factor_target"] == 1
    consistent(p, 1024)
    # by default the loop spins the whole wait (never sleeps) at normal priority
    assert p["spin_us"] == p["period_us"] and p["rights"]["fifo_priority"] is None
    assert (paced / "plots" / "step_times.png").stat().st_size > 0
    html = (paced / "report.html").read_text()
    assert "Step times against the period" in html and "missed deadlines / steps" in html
    assert "real-time pacing, trial 0: 1024 steps" in r.stdout, r.stdout
    # the pacing changes when the steps run, not what they compute
    plain = tmp_path / "plain"
    run("--no-plots", out=plain)
    assert (paced / "results.csv").read_bytes() == (plain / "results.csv").read_bytes()
    assert "deadlines" not in json.loads((plain / "indices.json").read_text())


def test_rights_that_are_asked_for_are_granted_or_noted(tmp_path):
    fmu_path("plant")
    r = run("--realtime", "--rtf", "2", "--rt-priority", "10", "--cpu", "0", "--spin-us", "0", "--no-plots",
            out=tmp_path)
    p = json.loads((tmp_path / "indices.json").read_text())["deadlines"][0]
    consistent(p, 1024)
    assert p["period_us"] == 1e6 / 2048 and p["spin_us"] == 0
    g = p["rights"]
    assert (g["fifo_priority"] == 10) != any("SCHED_FIFO" in n for n in g["notes"]), g
    assert (g["cpu"] == 0) != any("pinned" in n for n in g["notes"]), g
    for n in g["notes"]:
        assert "\n" not in n and n in r.stderr  # one line each, printed


def test_a_fifo_loop_under_rt_throttling_sleeps_and_says_so(tmp_path):
    fmu_path("plant")
    r = run("--realtime", "--rt-priority", "10", "--no-plots", out=tmp_path)
    p = json.loads((tmp_path / "indices.json").read_text())["deadlines"][0]
    runtime = int(pathlib.Path("/proc/sys/kernel/sched_rt_runtime_us").read_text())
    period = int(pathlib.Path("/proc/sys/kernel/sched_rt_period_us").read_text())
    throttled = p["rights"]["fifo_priority"] == 10 and 0 <= runtime < period
    notes = [n for n in p["rights"]["notes"] if "RT throttling" in n]
    # spinning the whole wait at SCHED_FIFO would be stopped by the kernel's RT limit
    assert (p["spin_us"] == 50) == throttled == bool(notes), (p, runtime, period)
    assert throttled or p["spin_us"] == p["period_us"]
    for n in notes:
        assert f"kernel.sched_rt_runtime_us = {runtime}" in n and n in r.stderr


def test_stop_ends_the_run_at_the_first_missed_deadline_keeping_the_rows(tmp_path):
    fmu_path("plant")
    # a period of 10 ns: no step of four FMUs fits, so step 0 misses its deadline
    r = run("--realtime", "--rtf", "100000", "--on-overrun", "stop", "--no-plots", out=tmp_path, check=False)
    assert r.returncode != 0
    err = (tmp_path / "error.txt").read_text()
    assert "deadline missed at step 0 (t = 0.0009765625 s)" in err and "us after its deadline" in err, err
    assert "--on-overrun stop" in err and "rows up to t = 0.0009765625 s are kept" in err, err
    data = np.genfromtxt(tmp_path / "results.csv", delimiter=",", names=True)
    assert list(data["time"]) == [0.0, 1 / 1024]


def test_bad_pacing_options_are_clear_errors(tmp_path):
    fmu_path("plant")
    cases = [
        (["--realtime", "--rtf", "0"], "--rtf 0: the real-time factor target must be a positive number"),
        (["--realtime", "--rtf", "-1"], "--rtf -1: the real-time factor target must be a positive number"),
        (["--realtime", "--cpu", "4096"], "--cpu 4096: this process may run on CPUs"),
        (["--realtime", "--rt-priority", "0"], "--rt-priority 0: SCHED_FIFO priorities are"),
        (["--realtime", "--spin-us", "-3"], "--spin-us -3"),
        (["--rtf", "0.5"], "--rtf applies to paced runs: add --realtime"),
        (["--on-overrun", "stop"], "--on-overrun applies to paced runs: add --realtime"),
    ]
    for args, msg in cases:
        r = run(*args, "--no-plots", out=tmp_path / "x", check=False)
        assert r.returncode != 0 and msg in r.stderr, (args, r.stderr)
        assert "panicked" not in r.stderr
