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
