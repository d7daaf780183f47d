"""Failures that used to pass silently now show (issue "first contact"): each asserts the new
message and exit status."""
import os
import shutil
import subprocess

import pytest

from conftest import ROOT, fmu_path


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def test_a_sweep_whose_runs_fail_exits_non_zero_and_says_how_many(marths, tmp_path):
    sweep = tmp_path / "s.toml"
    sweep.write_text('workers = 2\n[base]\nduration = 1.0\ntrials = 1\nno_plots = true\n'
                     '[grid]\n"controller.nosuch" = [1, 2]\n')
    r = run([marths, "batch", str(sweep), "--out", str(tmp_path / "out")])
    assert r.returncode == 1, r.stdout + r.stderr
    assert "2 of 2 runs failed" in r.stderr and "nosuch" in r.stderr, r.stderr
    # a sweep whose runs pass still exits 0
    sweep.write_text('workers = 2\n[base]\nduration = 1.0\ntrials = 1\nno_plots = true\n')
    r = run([marths, "batch", str(sweep), "--out", str(tmp_path / "ok")])
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize("args,want", [
    (["--trials", "0"], "--trials 0: a run has at least one trial"),
    (["--duration", "-5"], "--duration -5 must be a positive number of seconds"),
    (["--step", "-0.001"], "--step -0.001 s must be a number in (0, 0.01]"),
])
def test_bad_numbers_reach_the_validation(marths, tmp_path, args, want):
    r = run([marths, "run", *args, "--quiet", "--out", str(tmp_path / "o")])
    assert r.returncode == 1 and want in r.stderr, r.stderr


def test_simulate_plots_plots_or_refuses(marths, tmp_path):
    d = tmp_path / "plots"
    r = run([marths, "simulate", fmu_path("oscillator"), "--stop", "1", "--out", str(tmp_path / "o.csv"),
             "--plots", str(d)])
    assert r.returncode == 0, r.stderr
    pngs = sorted(p.name for p in d.glob("*.png"))
    assert pngs and all((d / p).stat().st_size > 1000 for p in pngs), pngs
    assert f"{len(pngs)} plots written" in r.stderr


def test_a_copied_binary_does_not_fall_back_to_the_build_tree(marths, tmp_path):
    exe = tmp_path / "bin" / "marths"
    exe.parent.mkdir()
    shutil.copy(marths, exe)
    env = {k: v for k, v in os.environ.items() if k != "MARTHS_SYSTEMS_DIR"}
    r = run([str(exe), "run", "--duration", "1", "--quiet", "--out", str(tmp_path / "o")], cwd=tmp_path, env=env)
    assert r.returncode == 1, r.stderr
    assert "the shipped systems (vmarths_state_space.ssd) are not in systems" in r.stderr, r.stderr
    assert "MARTHS_SYSTEMS_DIR" in r.stderr and str(ROOT) not in r.stderr
    # pointed at the checkout's systems, the same binary runs
    env["MARTHS_SYSTEMS_DIR"] = os.path.join(ROOT, "systems")
    r = run([str(exe), "run", "--duration", "1", "--trials", "1", "--no-plots", "--quiet", "--out",
             str(tmp_path / "o")], cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stderr


def test_a_window_without_motion_flags_its_indices(marths, tmp_path):
    import json
    out = tmp_path / "short"
    r = run([marths, "run", "--trials", "1", "--duration", "4", "--out", str(out)])
    assert r.returncode == 0, r.stderr
    want = "the run ends at 4 s, before elcentro's motion starts"
    assert f"warning: J1, J2, J3, J4, J5, J6, J7, J8, J9, J10: {want}" in r.stdout, r.stdout
    flags = json.loads((out / "indices.json").read_text())["flags"]
    assert sorted(flags) == sorted(f"J{i}" for i in range(1, 11)) and want in flags["J2"]
    import html
    page = (out / "report.html").read_text()
    assert 'id="flags"' in page and want in html.unescape(page)
    # 12 s hold 6.6 s of motion: nothing is flagged
    r = run([marths, "run", "--trials", "1", "--duration", "12", "--no-plots", "--out", str(tmp_path / "long")])
    assert r.returncode == 0 and "warning" not in r.stdout, r.stdout
    assert json.loads((tmp_path / "long" / "indices.json").read_text())["flags"] == {}


def test_bench_without_the_venv_runs_setup_and_says_so(tmp_path):
    # a checkout where scripts/setup has not run: bench runs it (here a stand-in that fails) and
    # says what happened, with no Python traceback
    (tmp_path / "scripts").mkdir()
    shutil.copy(os.path.join(ROOT, "scripts", "bench"), tmp_path / "scripts" / "bench")
    setup = tmp_path / "scripts" / "setup"
    setup.write_text("#!/bin/sh\necho 'setup ran' >&2\nexit 3\n")
    setup.chmod(0o755)
    r = run(["/usr/bin/python3", str(tmp_path / "scripts" / "bench"), "--quick"], cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    assert "the project venv .venv is missing; running scripts/setup first" in r.stderr
    assert "setup ran" in r.stderr and "scripts/setup failed (exit status 3)" in r.stderr
    assert "Traceback" not in r.stderr, r.stderr


def test_setup_refuses_an_unknown_argument_and_names_the_two_forms():
    r = run([str(ROOT / "scripts" / "setup"), "--runn"])
    assert r.returncode == 2, r.stdout + r.stderr
    assert "setup: unknown argument --runn" in r.stderr and "--run" in r.stderr, r.stderr
    # scripts/run installs only what the run needs (scripts/setup --run), not the test tools
    assert "scripts/setup --run" in (ROOT / "scripts" / "run").read_text()


@pytest.mark.parametrize("secs", ["abc", "0", "-5", "1.5"])
def test_fuzz_refuses_seconds_that_are_not_a_whole_number(secs):
    # checked before the build: a wrong argument costs nothing and says what it wants
    r = run([str(ROOT / "scripts" / "fuzz"), secs])
    assert r.returncode == 2, r.stderr
    assert f"SECONDS must be a whole number of seconds above 0, not '{secs}'" in r.stderr
    assert "usage: scripts/fuzz [SECONDS] | --build" in r.stderr
