"""The participant's leaderboard in one command: the two built-in controllers and the three
templates of examples/controllers (Python FMI 2.0, Python FMI 3.0, C) on El Centro, Kobe and
Morgan Hill, 2 trials each (the nominal plant and an uncertain one), beside a controller that crashes the process and one that hangs
(tests/faulty_controller): the two are reported as failed with their reasons, the five others
complete and are ranked, and the page renders in headless Chromium."""

import csv
import json
import os
import subprocess
import sys

import pytest

import browser
from conftest import BENCH, ROOT

# the module on one xdist worker (scripts/test: --dist loadgroup): its module fixtures run once
pytestmark = pytest.mark.xdist_group(__name__)

TEMPLATES = {"python-pi": ("python_pi", "PythonPi.fmu"), "python-p-fmi3": ("python_p_fmi3", None),
             "c-p-ff": ("c_p_ff", None)}


def build(script, out):
    r = subprocess.run([str(script), str(out), sys.executable], capture_output=True, text=True,
                       env={**os.environ, "MARTHS_BENCHMARK_DIR": str(BENCH)})
    assert r.returncode == 0, r.stderr
    return r.stdout.strip().splitlines()[-1]


@pytest.fixture(scope="module")
def board(marths, tmp_path_factory):
    d = tmp_path_factory.mktemp("kit")
    fmus = {name: build(ROOT / "examples" / "controllers" / t / "build.sh", d / t) for name, (t, _) in TEMPLATES.items()}
    faulty = build(ROOT / "tests" / "faulty_controller" / "build.sh", d / "faulty")
    entries = ['[[entry]]\nname = "seed-pi"\nset = ["controller.mode=seed-pi"]',
               '[[entry]]\nname = "improved"\nset = ["controller.mode=improved"]']
    entries += [f'[[entry]]\nname = "{n}"\ncontroller = "{p}"' for n, p in fmus.items()]
    entries += [f'[[entry]]\nname = "crashes"\ncontroller = "{faulty}"\nset = ["controller.fault=1"]',
                f'[[entry]]\nname = "hangs"\ncontroller = "{faulty}"\nset = ["controller.fault=2"]']
    path = d / "board.toml"
    # 12 s of each record: every record's motion starts by 7 s, so each window holds more than
    # the 3 s of motion that meaningful indices need (they are not flagged)
    path.write_text('workers = 2\nrecords = ["elcentro", "kobe", "morgan"]\ntrials = 2\nduration = 12.0\n'
                    'timeout = 600\nstep_timeout = 5\n\n' + "\n".join(entries) + "\n")
    r = subprocess.run([marths, "leaderboard", str(path)], capture_output=True, text=True, cwd=ROOT, timeout=1200,
                       env={**os.environ, "MARTHS_PYTHON": sys.executable})
    return d / "board_out", r


def test_five_controllers_complete_and_the_failing_two_are_reported(board):
    out, r = board
    assert r.returncode == 0, r.stdout + r.stderr
    assert "6 of 21 runs failed" in r.stdout, r.stdout
    with open(out / "leaderboard.csv") as f:
        rows = {row["name"]: row for row in csv.DictReader(f)}
    complete = ["seed-pi", "improved", "python-pi", "python-p-fmi3", "c-p-ff"]
    for name in complete:
        assert rows[name]["runs_ok"] == "3" and rows[name]["runs_failed"] == "0", rows[name]
    for name in ("crashes", "hangs"):
        assert rows[name]["runs_ok"] == "0" and rows[name]["runs_failed"] == "3", rows[name]
        assert int(rows[name]["rank"]) > max(int(rows[n]["rank"]) for n in complete)
    assert rows["improved"]["rank"] == "1"
    # the Python PI is the seed's PI: the same mean J2 over 3 records x 2 trials
    for col in ("J2_act1_mean", "J2_act2_mean", "J1_act1_mean", "J8_x26_mean"):
        assert float(rows["python-pi"][col]) == pytest.approx(float(rows["seed-pi"][col]), rel=1e-6), col
    # the two P templates share their law
    assert rows["python-p-fmi3"]["J2_act1_mean"] == rows["c-p-ff"]["J2_act1_mean"]
    doc = json.loads((out / "leaderboard.json").read_text())
    reasons = {f["entry"]: f["reason"] for f in doc["failures"]}
    assert "SIGSEGV" in reasons["crashes"], reasons
    assert "did not return within the step timeout of 5 s" in reasons["hangs"], reasons
    print("\nleaderboard (mean J2 act1 / act2 over 3 records x 2 trials, 12 s each):")
    for name in complete:
        print(f"  {rows[name]['rank']} {name}: {float(rows[name]['J2_act1_mean']):.3f} / "
              f"{float(rows[name]['J2_act2_mean']):.3f} %")


def test_the_page_shows_the_ranking_and_the_failures_in_chromium(board, tmp_path):
    out, _ = board
    check = ("{text: document.body.innerText, failed: Array.prototype.map.call(document.querySelectorAll('table'),"
             " function (t) { return t.tBodies[0].rows.length; }), images: " + browser.IMAGES + "}")
    got = browser.inspect(out / "leaderboard.html", check, tmp_path)
    for text in ("python-pi", "python-p-fmi3", "c-p-ff", "crashes", "hangs", "SIGSEGV", "step timeout"):
        assert text in got["text"], text
    assert got["failed"][0] == 7, got["failed"]  # the ranking lists every entry
    assert len(got["images"]) == 1 and all(c and w > 0 and h > 0 for c, w, h, _ in got["images"])
