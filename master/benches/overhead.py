#!/usr/bin/env python3
"""Benchmarks of the marths master (run by hand or from scripts/bench; prints, asserts nothing):

1. overhead per step: the same system stepped by `marths run` and by scripts/fmpy_master.py
   (the fmpy-driven loop of the same FMUs), for two durations; the per-step cost is the
   difference of wall times over the difference of steps, so unpacking and loading cancel.
   Systems: the C test FMU loop (tests/c_fmu, three FMUs that compute almost nothing: the
   ratio is the masters' own overhead) and, when built, the v-maRTHS state-space system.
2. batch throughput: 8 runs with 1 worker and with 2 workers (`marths batch --workers`).

Usage: master/benches/overhead.py [--marths BIN] [--short S] [--long S]
"""

import argparse
import importlib.machinery
import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def loop_fmus():
    """The FMUs of the state-space system: the suite's FMI 2.0 FMUs of the one list (scripts/fmu-list)."""
    path = os.path.join(ROOT, "scripts", "fmu-list")
    spec = importlib.util.spec_from_loader("fmu_list", importlib.machinery.SourceFileLoader("fmu_list", path))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return [e["id"] for e in module.fmus(suite_only=True, fmi="2.0")]
PY = sys.executable


def timed(cmd):
    t = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{r.stderr}")
    return time.perf_counter() - t


def per_step(cmd, short, long):
    a = min(timed(cmd(short)) for _ in range(2))
    b = min(timed(cmd(long)) for _ in range(2))
    return (b - a) / ((long - short) * 1024) * 1e6  # microseconds per step


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--marths", default=os.environ.get("MARTHS_BIN", os.path.join(ROOT, "target", "release", "marths")))
    p.add_argument("--short", type=float, default=2.0)
    p.add_argument("--long", type=float, default=12.0)
    a = p.parse_args()
    if not os.path.isfile(a.marths):
        raise SystemExit(f"{a.marths} not found: cargo build --release -p marths (or --marths BIN)")
    work = tempfile.mkdtemp(prefix="marths-bench-")
    try:
        subprocess.run([os.path.join(ROOT, "tests", "c_fmu", "build.sh"), work, PY], check=True, stdout=subprocess.DEVNULL)
        shutil.copy(os.path.join(ROOT, "tests", "c_fmu", "lag_loop.ssd"), work)
        systems = [("C lag loop (3 FMUs)", os.path.join(work, "lag_loop.ssd"))]
        ss = os.path.join(ROOT, "systems", "vmarths_state_space.ssd")
        if all(os.path.isfile(os.path.join(ROOT, "target", "fmu", f"{n}.fmu")) for n in loop_fmus()):
            systems.append(("v-maRTHS state-space (4 FMUs)", ss))
        print(f"{'system':34} {'marths us/step':>15} {'fmpy us/step':>13} {'fmpy/marths':>12}")
        for name, system in systems:
            common = ["--system", system, "--trials", "1", "--quiet", "--no-plots"]
            rust = per_step(lambda d: [a.marths, "run", *common, "--duration", str(d), "--out", os.path.join(work, "r")], a.short, a.long)
            fmpy = per_step(lambda d: [PY, os.path.join(ROOT, "scripts", "fmpy_master.py"), *common, "--duration", str(d),
                                       "--out", os.path.join(work, "f")], a.short, a.long)
            print(f"{name:34} {rust:15.2f} {fmpy:13.2f} {fmpy / rust:12.1f}")
        sweep = os.path.join(work, "sweep.toml")
        system = systems[-1][1]
        if system == ss:  # 8 closed-loop runs differing in the plant's seed
            duration, grid = a.long, "seed = [1, 2, 3, 4, 5, 6, 7, 8]"
        else:  # the C loop is cheap: run longer so that the runs dominate the start-up
            duration, grid = a.long * 10, '"c.k" = [1, 2, 3, 4, 5, 6, 7, 8]'
        with open(sweep, "w") as f:
            f.write(f'out = "{os.path.join(work, "batch")}"\n[base]\nsystem = "{system}"\ntrials = 1\n'
                    f"duration = {duration}\nno_plots = true\n[grid]\n{grid}\n")
        t1 = timed([a.marths, "batch", sweep, "--workers", "1"])
        t2 = timed([a.marths, "batch", sweep, "--workers", "2"])
        print(f"batch of 8 runs ({systems[-1][0]}): 1 worker {t1:.2f} s, 2 workers {t2:.2f} s, throughput x{t1 / t2:.2f}"
              f" (cores: {os.cpu_count()}, load average {os.getloadavg()[0]:.1f})")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
