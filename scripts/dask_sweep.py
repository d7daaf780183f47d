#!/usr/bin/env python3
"""Run a `marths batch` sweep on a Dask cluster (dask.distributed) when one machine is not
enough, and write the same OUT/summary.csv and OUT/summary.html as `marths batch`.

The sweep file is expanded by `marths batch SWEEP.toml --plan` (one source of truth for the
grid/list rules); each Dask task is one `marths run ARGS --out OUT/run_NNN` (or, with
--engine fmpy, one scripts/fmpy_master.py run with the same arguments); the summary is
then written by `marths batch SWEEP.toml --summarize` from the run directories (summary.csv,
and summary.html: the sortable table and every index plotted against each swept key). The workers
must see the same file system as this script (a LocalCluster does; on a real cluster use a
shared directory for OUT, the FMUs and the systems).

Usage: scripts/dask_sweep.py SWEEP.toml [--out DIR] [--workers N] [--scheduler ADDRESS]
                             [--engine marths|fmpy] [--marths BIN]
"""

import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def find_marths(given):
    if given:
        return given
    if os.environ.get("MARTHS_BIN"):
        return os.environ["MARTHS_BIN"]
    for profile in ("release", "debug"):
        p = os.path.join(ROOT, "target", profile, "marths")
        if os.path.isfile(p):
            return p
    raise SystemExit("marths binary not found: build it (cargo build -p marths) or pass --marths BIN")


def run_one(engine, marths, args, out):
    """One task: a marths run or an fmpy-driven run into `out`; returns (name, ok, seconds)."""
    if engine == "fmpy":
        cmd = [sys.executable, os.path.join(HERE, "fmpy_master.py"), *args, "--out", out, "--quiet"]
    else:
        cmd = [marths, "run", *args, "--out", out, "--quiet"]
    t = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0 and not os.path.isfile(os.path.join(out, "error.txt")):
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "error.txt"), "w") as f:
            f.write((r.stderr.strip() or f"exit code {r.returncode}") + "\n")
    return os.path.basename(out), r.returncode == 0, time.perf_counter() - t


def main(argv=None):
    p = argparse.ArgumentParser(description="Run a marths sweep on a Dask cluster")
    p.add_argument("sweep")
    p.add_argument("--out", help="result root (default: the sweep file's out)")
    p.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: the sweep's workers)")
    p.add_argument("--scheduler", help="address of an existing Dask scheduler (default: start a LocalCluster)")
    p.add_argument("--engine", choices=["marths", "fmpy"], default="marths")
    p.add_argument("--marths", help="path of the marths binary")
    a = p.parse_args(argv)
    marths = find_marths(a.marths)
    cmd = [marths, "batch", a.sweep, "--plan"] + (["--out", a.out] if a.out else [])
    plan = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    out = os.path.abspath(plan["out"])
    os.makedirs(out, exist_ok=True)

    from dask.distributed import Client, LocalCluster

    if a.scheduler:
        client, cluster = Client(a.scheduler), None
    else:
        n = a.workers or plan["workers"]
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        begin = time.perf_counter()
        futures = [client.submit(run_one, a.engine, os.path.abspath(marths), r["args"], os.path.join(out, r["name"]),
                                 key=f"marths-{r['name']}-{os.getpid()}", pure=False) for r in plan["runs"]]
        results = client.gather(futures)
        wall = time.perf_counter() - begin
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    failed = [name for name, ok, _ in results if not ok]
    summary = [marths, "batch", a.sweep, "--summarize", "--out", out]
    subprocess.run(summary, check=True, stdout=subprocess.DEVNULL)
    print(f"{len(results)} runs on Dask in {wall:.2f} s ({len(failed)} failed); summary in {os.path.join(out, 'summary.csv')} and summary.html")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
