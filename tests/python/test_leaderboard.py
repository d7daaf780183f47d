"""`marths leaderboard BOARD.toml`: every entry on every record as a child `marths run`, the
indices of all their trials aggregated and ranked into leaderboard.csv, .json and .html. A
board of the built-in controllers (seed-pi, improved) on two records: the files agree with the
runs' own indices.json, and the page renders in headless Chromium (tests/python/browser.py)
with its tables and figure. Failed runs (an unknown variable in `set`, a controller file that
is not an FMU, a timeout) are reported with their reasons while the other entries are ranked;
a board where every run fails, or an invalid board, exits non-zero."""

import csv
import json
import math
import os
import re
import subprocess

import pytest

import browser

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
# the module on one xdist worker (scripts/test: --dist loadgroup): its module fixtures run once
pytestmark = [pytest.mark.usefixtures("suite_fmus"), pytest.mark.xdist_group(__name__)]

BUILT_IN = """
[[entry]]
name = "seed-pi"
set = ["controller.mode=seed-pi"]
[[entry]]
name = "improved"
set = ["controller.mode=improved"]
"""


def leaderboard(marths, board, *args):
    return subprocess.run([marths, "leaderboard", str(board), *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=600)


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def number(text):
    return math.nan if text == "" else float(text)


@pytest.fixture(scope="module")
def small_board(marths, tmp_path_factory):
    d = tmp_path_factory.mktemp("leaderboard")
    board = d / "board.toml"
    board.write_text('workers = 2\nrecords = ["elcentro", "kobe"]\ntrials = 2\nduration = 12.0\ntimeout = 300\n'
                     + BUILT_IN)
    r = leaderboard(marths, board)
    return d / "board_out", r


def test_two_built_in_controllers_are_ranked_from_their_runs(small_board):
    out, r = small_board
    assert r.returncode == 0, r.stderr
    assert "0 of 4 runs failed" in r.stdout, r.stdout
    table = rows(out / "leaderboard.csv")
    assert [t["name"] for t in table] == ["improved", "seed-pi"], table
    assert [t["rank"] for t in table] == ["1", "2"]
    assert all((t["source"], t["runs_ok"], t["runs_failed"]) == ("built-in", "2", "0") for t in table)
    columns = [f"J{k}_{e}" for k in (1, 2, 3, 4) for e in ("act1", "act2")]
    columns += [f"J{k}_{e}" for k in (5, 6, 7) for e in ("x27", "theta21")]
    columns += [f"J8_{e}" for e in ("x26", "theta22", "x13", "theta3")]
    columns += [f"J9_{e}" for e in ("x27", "theta21")] + [f"J10_{e}" for e in ("x26", "theta22", "x13", "theta3")]
    assert list(table[0])[:6] == ["rank", "name", "source", "runs_ok", "runs_failed", "J2_mean"]
    assert list(table[0])[6:] == [f"{c}_{w}" for c in columns for w in ("mean", "worst", "rank")]
    # the numbers are those of the runs' own indices.json: every trial of both records
    for t in table:
        trials = []
        for record in ("elcentro", "kobe"):
            rep = json.load(open(out / t["name"] / record / "indices.json"))
            assert len(rep["trials"]) == 2
            trials += rep["trials"]
        for c in columns:
            k = int(c.split("_")[0][1:])
            j = [x for x in columns if x.startswith(f"J{k}_")].index(c)
            v = [math.nan if tr[f"J{k}"][j] is None else tr[f"J{k}"][j] for tr in trials]
            v = [x for x in v if not math.isnan(x)]
            mean, worst = number(t[f"{c}_mean"]), number(t[f"{c}_worst"])
            if not v:
                assert math.isnan(mean) and math.isnan(worst), (t["name"], c)
                continue
            assert mean == pytest.approx(sum(v) / len(v), rel=1e-12, abs=1e-12), (t["name"], c)
            want = max(v, key=abs) if k in (1, 4) else max(v)
            assert worst == pytest.approx(want, rel=1e-12, abs=1e-12), (t["name"], c)
        j2 = (number(t["J2_act1_mean"]) + number(t["J2_act2_mean"])) / 2
        assert number(t["J2_mean"]) == pytest.approx(j2, rel=1e-12)
    assert float(table[0]["J2_mean"]) < float(table[1]["J2_mean"])
    # the json: the same, per-record results, no failures
    doc = json.load(open(out / "leaderboard.json"))
    assert (doc["runs"], doc["failed"], doc["failures"]) == (4, 0, [])
    assert [c["name"] for c in doc["columns"]] == columns
    for e, t in zip(doc["entries"], table):
        assert e["name"] == t["name"] and str(e["rank"]) == t["rank"] and e["marked"] is False
        assert [x["record"] for x in e["records"]] == ["elcentro", "kobe"]
        assert all(x["status"] == "ok" and x["trials"] == 2 for x in e["records"])
        for c in columns:
            m = e["indices"][c]["mean"]
            assert (math.nan if m is None else m) == pytest.approx(number(t[f"{c}_mean"]), nan_ok=True)
            assert str(e["indices"][c]["rank"]) == t[f"{c}_rank"]
        # a record's J2 is the mean over its trials
        rep = json.load(open(out / e["name"] / "kobe" / "indices.json"))
        want = sum(tr["J2"][0] for tr in rep["trials"]) / 2
        assert e["records"][1]["indices"]["J2_act1"]["mean"] == pytest.approx(want, rel=1e-12)
    assert (out / "leaderboard_plots" / "j2_per_record.png").is_file()


def test_the_page_renders_the_ranking_and_its_figure(small_board, tmp_path):
    out, r = small_board
    assert r.returncode == 0, r.stderr
    page = out / "leaderboard.html"
    html = page.read_text(encoding="utf-8")
    assert not re.search(r'(src|href)="(?!data:)', html), "the page links to another file"
    assert "@import" not in html and "url(" not in html and "http" not in html
    check = ("{title: document.title, tables: Array.prototype.map.call(document.querySelectorAll('table'),"
             " function (t) { return Array.prototype.map.call(t.tBodies[0].rows, function (r) {"
             " return Array.prototype.map.call(r.cells, function (c) { return c.textContent; }); }); }),"
             " headings: Array.prototype.map.call(document.querySelectorAll('h2'), function (h) {"
             " return h.textContent; }), images: " + browser.IMAGES + ","
             " ok: !!document.getElementById('no-failures')}")
    got = browser.inspect(page, check, tmp_path)
    assert got["title"] == "marths leaderboard"
    assert got["headings"] == ["Ranking", "Failed runs", "J2 per record", "Every index"]
    ranking, every = got["tables"]
    assert [row[:3] for row in ranking] == [["1", "improved", "built-in"], ["2", "seed-pi", "built-in"]]
    assert len(every) == 24 and every[0][0] == "J1_act1 [ms]" and every[-1][0] == "J10_theta3 [%]"
    assert got["ok"]
    assert len(got["images"]) == 1
    for complete, w, h, src in got["images"]:
        assert complete and w > 0 and h > 0 and src == "data:image/png;base64,"
    shot = browser.screenshot(page, str(tmp_path / "leaderboard.png"), tmp_path, size=(1280, 1600))
    assert os.path.getsize(shot) > 0


def test_failed_runs_are_reported_with_their_reasons_and_the_rest_ranked(marths, tmp_path):
    (tmp_path / "not_an.fmu").write_text("this is not a zip archive\n")
    board = tmp_path / "b.toml"
    board.write_text('out = "res"\nworkers = 2\nrecords = ["elcentro"]\ntrials = 1\nduration = 4\n' + BUILT_IN
                     + '[[entry]]\nname = "typo"\nset = ["controller.nope=1"]\n'
                     + '[[entry]]\nname = "bogus-fmu"\ncontroller = "not_an.fmu"\n')
    r = leaderboard(marths, board)
    assert r.returncode == 0, r.stderr
    assert "2 of 4 runs failed" in r.stdout, r.stdout
    assert "typo / elcentro:" in r.stdout and "bogus-fmu / elcentro:" in r.stdout, r.stdout
    out = tmp_path / "res"
    table = rows(out / "leaderboard.csv")
    assert [t["name"] for t in table[:2]] == ["improved", "seed-pi"]
    assert {t["name"] for t in table[2:]} == {"typo", "bogus-fmu"}
    for t in table[2:]:
        assert (t["runs_ok"], t["runs_failed"], t["J2_mean"]) == ("0", "1", ""), t
        assert t["rank"] == "3"
    assert next(t for t in table if t["name"] == "bogus-fmu")["source"] == str(tmp_path / "not_an.fmu")
    doc = json.load(open(out / "leaderboard.json"))
    assert doc["failed"] == 2
    reasons = {f["entry"]: f["reason"] for f in doc["failures"]}
    assert "nope" in reasons["typo"], reasons
    assert reasons["bogus-fmu"].strip(), reasons
    typo = next(e for e in doc["entries"] if e["name"] == "typo")
    assert typo["marked"] and typo["records"][0]["status"] == "failed"
    assert "nope" in typo["records"][0]["error_txt"]
    page = (out / "leaderboard.html").read_text(encoding="utf-8")
    assert "2 of 4 runs failed" in page and "<td>typo</td><td>elcentro</td>" in page
    assert "<td>3*</td><td>typo</td>" in page


def test_a_controller_fmu_entry_runs_swapped_in_and_ties_with_the_built_in(marths, suite_fmus, tmp_path):
    """The suite's own controller.fmu as a user's controller (`controller` -> --controller, and
    step_timeout -> --step-timeout): the same indices as the built-in one, so the same rank."""
    board = tmp_path / "b.toml"
    board.write_text('records = ["kobe"]\ntrials = 2\nduration = 6\nstep_timeout = 10\n'
                     '[[entry]]\nname = "improved"\nset = ["controller.mode=improved"]\n'
                     f'[[entry]]\nname = "swapped"\ncontroller = "{suite_fmus["controller"]}"\n'
                     'set = ["controller.mode=improved"]\n')
    r = leaderboard(marths, board)
    assert r.returncode == 0, r.stderr
    table = {t["name"]: t for t in rows(tmp_path / "b_out" / "leaderboard.csv")}
    assert table["swapped"]["source"] == suite_fmus["controller"]
    assert table["improved"]["source"] == "built-in"
    for k, v in table["improved"].items():
        if k not in ("name", "source"):
            assert table["swapped"][k] == v, k


def test_a_board_whose_every_run_fails_exits_non_zero(marths, tmp_path):
    board = tmp_path / "b.toml"
    board.write_text('records = ["elcentro", "kobe"]\ntrials = 1\ntimeout = 0.001\n' + BUILT_IN)
    r = leaderboard(marths, board)
    assert r.returncode != 0
    assert "every one of the 4 runs failed" in r.stderr, r.stderr
    assert "timed out after 0.001 s" in r.stderr, r.stderr
    doc = json.load(open(tmp_path / "b_out" / "leaderboard.json"))
    assert doc["failed"] == 4 and all("timed out" in f["reason"] for f in doc["failures"])


@pytest.mark.parametrize("text, message", [
    ('records = ["kobe"]\ncolour = "red"\n' + BUILT_IN, 'key "colour" is not a board key'),
    ('records = ["kobe"]\ntrials = 0\n' + BUILT_IN, 'key "trials" must be an integer of at least 1'),
    ('records = []\n' + BUILT_IN, 'key "records" is missing or empty'),
    ('records = ["kobe"]\n' + BUILT_IN + BUILT_IN, 'has the name "seed-pi" twice'),
    ('records = ["kobe"]\n[[entry]]\nname = "x"\ncontroller = "missing.fmu"\n', "missing.fmu, which does not exist"),
])
def test_an_invalid_board_is_refused_naming_the_key(marths, tmp_path, text, message):
    board = tmp_path / "b.toml"
    board.write_text(text)
    r = leaderboard(marths, board)
    assert r.returncode != 0 and message in r.stderr, r.stderr
    assert not (tmp_path / "b_out").exists()
