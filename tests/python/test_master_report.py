"""report.html of `marths run` and summary.html of `marths batch`, opened in headless Chromium
(tests/python/browser.py): the page renders with its title, its table rows and every plot
decoded with a non-zero size, it needs nothing outside itself, and the sweep's table sorts
on a click. Skipped until scripts/build-fmus has built the suite's FMUs into target/fmu/."""

import json
import os
import re
import struct
import subprocess

import pytest

import browser
from conftest import SUITE

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FMUS = SUITE
# the module on one xdist worker (scripts/test: --dist loadgroup): its module fixtures run once
pytestmark = [pytest.mark.skipif(
    not all(os.path.isfile(os.path.join(ROOT, "target", "fmu", f"{n}.fmu")) for n in FMUS),
    reason="the suite's FMUs are not built (scripts/build-fmus)"), pytest.mark.xdist_group(__name__)]

# tracking x2, error x4 (2 actuators, 2 node DOFs), frequency x2, node response x2
PLOTS = 10
INDEX_ROWS = 2 * 8 + 4 * 2  # J1..J7 and J9 have 2 entries; J8 and J10 have 4


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", path
    return struct.unpack(">II", head[16:24])


@pytest.fixture(scope="module")
def run_dir(marths, tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "run"
    r = subprocess.run([marths, "run", "--duration", "8", "--trials", "2", "--out", str(out), "--quiet"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    return out


def test_report_renders_with_every_table_row_and_plot(run_dir, tmp_path):
    page = run_dir / "report.html"
    html = page.read_text(encoding="utf-8")
    # self-contained: no reference to anything outside the file
    assert not re.search(r'(src|href)="(?!data:)', html), "the page links to another file"
    assert "@import" not in html and "url(" not in html
    got = browser.inspect(page, "{title: document.title, tables: Array.prototype.map.call("
                          "document.querySelectorAll('table'), function (t) { return t.tBodies[0].rows.length; }),"
                          " headings: Array.prototype.map.call(document.querySelectorAll('h2'), function (h) {"
                          " return h.textContent; }), images: " + browser.IMAGES + ","
                          " beside: (document.getElementById('delay-beside-j1') || {}).textContent}", tmp_path)
    assert got["title"] == "marths run report"
    rep = json.load(open(run_dir / "indices.json"))
    # the settings first: one row per resolved setting the run has
    assert got["headings"][0] == "Settings"
    assert got["tables"][0] == sum(v is not None for v in rep["settings"].values()), rep["settings"]
    assert got["tables"][1] == INDEX_ROWS
    assert got["tables"][2] == 2 * 2  # frequency table: 2 trials x 2 actuators
    for h in ("Actuator tracking", "Tracking and node errors", "Frequency response (measured / target stroke)",
              "Node response"):
        assert h in got["headings"], got["headings"]
    assert len(got["images"]) == PLOTS, got["images"]
    for complete, w, h, src in got["images"]:
        assert complete and w > 0 and h > 0 and src == "data:image/png;base64,"
    # the embedded plots are the PNGs the run wrote, at their size
    sizes = sorted(png_size(p) for p in (run_dir / "plots").glob("*.png"))
    assert sorted((w, h) for _, w, h, _ in got["images"]) == sizes
    rep = json.load(open(run_dir / "indices.json"))
    j1 = rep["trials"][0]["J1"][0]
    d = rep["trials"][0]["frequency"][0]["delay_ms"]
    assert f"actuator 1: J1 = {j1:.2f} ms" in got["beside"] and f"= {d:.2f} ms" in got["beside"], got["beside"]
    shot = browser.screenshot(page, str(tmp_path / "report.png"), tmp_path, size=(1280, 1600))
    assert png_size(shot) == (1280, 1600)


def test_report_without_plots_says_so(marths, tmp_path):
    out = tmp_path / "np"
    r = subprocess.run([marths, "run", "--duration", "2", "--trials", "1", "--no-plots", "--out", str(out), "--quiet"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    got = browser.inspect(out / "report.html", "{images: document.images.length, text: document.body.textContent}",
                          tmp_path)
    assert got["images"] == 0 and "No plots: skipped (--no-plots)" in got["text"]


def test_sweep_summary_renders_and_sorts(marths, tmp_path):
    out = tmp_path / "sweep"
    sweep = tmp_path / "s.toml"
    sweep.write_text(f'out = "{out}"\nworkers = 2\n[base]\nduration = 3\ntrials = 1\nno_plots = true\n'
                     '[grid]\nrecord = ["elcentro", "kobe"]\n"controller.kp1" = [1.95, 1.5]\n')
    r = subprocess.run([marths, "batch", str(sweep)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    page = out / "summary.html"
    check = ("(function () { var t = document.querySelector('table.sortable'); var col = Array.prototype.map.call("
             "t.tHead.rows[0].cells, function (c) { return c.textContent; }).indexOf('controller.kp1');"
             " var order = function () { return Array.prototype.map.call(t.tBodies[0].rows, function (r) {"
             " return r.cells[0].textContent; }); }; var before = order(); t.tHead.rows[0].cells[col].click();"
             " var up = order(); t.tHead.rows[0].cells[col].click(); var down = order();"
             " return {title: document.title, rows: t.tBodies[0].rows.length, before: before, up: up, down: down,"
             " images: " + browser.IMAGES + "}; })()")
    got = browser.inspect(page, check, tmp_path)
    assert got["title"] == "marths sweep summary"
    assert got["rows"] == 4
    assert got["before"] == ["run_000", "run_001", "run_002", "run_003"]
    # kp1 values: run_000 1.95, run_001 1.5, run_002 1.95, run_003 1.5 (stable sort)
    assert got["up"] == ["run_001", "run_003", "run_000", "run_002"]
    assert got["down"] == ["run_000", "run_002", "run_001", "run_003"]
    assert len(got["images"]) == 2  # one figure per swept key
    for complete, w, h, src in got["images"]:
        assert complete and w > 0 and h > 0 and src == "data:image/png;base64,"
    assert sorted(p.name for p in (out / "summary_plots").iterdir()) == ["controller.kp1.png", "record.png"]
