"""Determinism: the same seeds give bit-identical results.csv across runs, across
`marths run` and `marths batch`, and (test_master_closed_loop.py) across the Rust and the fmpy
master; another seed gives other noise."""
import os
import subprocess

from conftest import ROOT, fmu_path

MARTHS = os.environ.get("MARTHS_BIN", str(ROOT / "target" / "release" / "marths"))
ARGS = ["--duration", "3", "--trials", "2", "--quiet", "--no-plots"]


def run(out, *extra):
    fmu_path("plant")
    r = subprocess.run([MARTHS, "run", *ARGS, *extra, "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return (out / "results.csv").read_bytes()


def test_same_seed_same_bytes_across_runs_and_batch(tmp_path):
    a = run(tmp_path / "a", "--seed", "7")
    b = run(tmp_path / "b", "--seed", "7")
    assert a == b, "two runs with the same seed differ"
    c = run(tmp_path / "c", "--seed", "8")
    assert c != a, "another seed must give other sensor noise"
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(f'out = "{tmp_path / "batch"}"\nworkers = 2\n[base]\nduration = 3\ntrials = 2\nno_plots = true\n'
                     f'[grid]\nseed = [7, 8]\n')
    r = subprocess.run([MARTHS, "batch", str(sweep)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (tmp_path / "batch" / "run_000" / "results.csv").read_bytes() == a
    assert (tmp_path / "batch" / "run_001" / "results.csv").read_bytes() == c
