"""The event camera in `marths run`'s outputs (issue 30): a run with `--set plant.tracker=events`
writes the nominal trial's events to events.raw (Prophesee EVT 3.0) and report.html shows the
event rate, the accumulated events at the peak of motion and the tracker's error, with
`--compare-tracker improved` beside the frame tracker's (its indices in the tracker table and in
indices.json `compared_tracker`). events.raw is decoded here by a decoder of its own (the EVT 3.0
words the plant writes: TIME_HIGH, TIME_LOW, ADDR_Y, ADDR_X), whose ON and OFF counts must be
indices.json `events`. A run with the frame tracker has none of it.

6 s of El Centro: its motion starts at 4.98 s. Needs a graphics adapter for the plant's camera
(Mesa's llvmpipe is enough), as the other camera tests.
"""
import base64
import json
import os
import re
import subprocess

import pytest

pytestmark = pytest.mark.xdist_group(__name__)

CAMERA = ["--plant", "virtual", "--feedback", "camera"]
EVENT_FIGURES = ["event_rate.png", "event_image.png", "tracker_displacement_error.png",
                 "tracker_rotation_error.png"]


def run(marths, out, *args, loop=CAMERA):
    env = {**os.environ, "XDG_RUNTIME_DIR": os.environ.get("XDG_RUNTIME_DIR", "/tmp")}
    return subprocess.run([marths, "run", *loop, "--trials", "1", "--quiet", "--out", str(out), *args],
                          capture_output=True, text=True, env=env)


def decode_evt3(data):
    """ON and OFF counts, last time [us] and sensor size of an EVT 3.0 stream of CD events."""
    end = data.index(b"% end\n") + len(b"% end\n")
    header = data[:end].decode()
    w, h = (int(v) for v in re.search(r"geometry (\d+)x(\d+)", header).groups())
    on = off = 0
    high = low = 0
    for k in range(end, len(data) - 1, 2):
        word = data[k] | data[k + 1] << 8
        kind = word >> 12
        if kind == 0x8:
            high = word & 0xFFF
        elif kind == 0x6:
            low = word & 0xFFF
        elif kind == 0x2:
            if word & 0x800:
                on += 1
            else:
                off += 1
        else:
            assert kind == 0x0, f"word {word:#06x}: the plant writes TIME_HIGH, TIME_LOW, ADDR_Y, ADDR_X only"
    return on, off, high << 12 | low, (w, h)


def embedded_pngs(page):
    """caption -> PNG bytes of every figure of report.html."""
    figs = re.findall(r'<img alt="([^"]*)" src="data:image/png;base64,([^"]+)">', page)
    return {alt: base64.b64decode(b) for alt, b in figs}


@pytest.fixture(scope="module")
def events_run(marths, tmp_path_factory):
    out = tmp_path_factory.mktemp("events")
    r = run(marths, out, "--duration", "6", "--set", "plant.tracker=events", "--compare-tracker", "improved")
    assert r.returncode == 0, r.stderr
    return out


def test_an_event_run_reports_its_events_beside_the_frame_tracker(events_run):
    out = events_run
    rep = json.loads((out / "indices.json").read_text())
    on, off, last_us, size = decode_evt3((out / "events.raw").read_bytes())
    ev = rep["events"]
    assert (ev["on"], ev["off"]) == (on, off), "indices.json counts the file's events"
    assert on > 1000 and off > 1000, "El Centro's motion after 4.98 s fires both polarities"
    assert (ev["width"], ev["height"]) == size == (320, 240)
    assert 4.98e6 < last_us <= 6e6
    assert ev["per_s"] == pytest.approx((on + off) / 6.0)
    assert ev["file"] == str(out / "events.raw")
    cmp = rep["compared_tracker"]
    assert cmp["tracker"] == "improved" and cmp["disp_nrmse_pct"] > 0
    assert cmp["disp_nrmse_pct"] != rep["tracker"]["disp_nrmse_pct"], "a second, other tracker"

    page = (out / "report.html").read_text()
    assert "<h2>Event camera (plant.tracker = events)</h2>" in page
    assert '<table id="event-stream">' in page
    assert "<th>--compare-tracker improved (trial 0 again)</th>" in page
    figs = embedded_pngs(page)
    for prefix in ("Event rate in 10 ms bins", "Events of ", "Tracker error, node displacement x27",
                   "Tracker error, node rotation theta21"):
        hits = [png for alt, png in figs.items() if alt.startswith(prefix)]
        assert len(hits) == 1, f"one figure {prefix!r}: {list(figs)}"
        assert hits[0][:8] == b"\x89PNG\r\n\x1a\n"
    both = [alt for alt in figs if alt.startswith("Tracker error")]
    assert all("events NRMSE" in a and "improved NRMSE" in a for a in both), both
    image = next(alt for alt in figs if alt.startswith("Events of "))
    counts = re.search(r"(\d+) ON \(red\), (\d+) OFF", image)
    assert counts and int(counts[1]) + int(counts[2]) > 0, image
    for f in EVENT_FIGURES:
        assert (out / "plots" / f).is_file(), f
    # the page stands alone: every figure inline, nothing fetched
    assert "http://" not in page and "https://" not in page and 'src="plots/' not in page


def test_a_frame_tracker_run_has_no_event_outputs(marths, tmp_path):
    r = run(marths, tmp_path, "--duration", "1")
    assert r.returncode == 0, r.stderr
    rep = json.loads((tmp_path / "indices.json").read_text())
    assert "events" not in rep and "compared_tracker" not in rep
    assert not (tmp_path / "events.raw").exists()
    page = (tmp_path / "report.html").read_text()
    for text in ("Event camera", "Event stream", "Event rate", "Tracker error", "--compare-tracker"):
        assert text not in page, text
    for f in EVENT_FIGURES:
        assert not (tmp_path / "plots" / f).exists(), f


@pytest.mark.parametrize("loop,args,cause", [
    ([], ["--compare-tracker", "improved"], "needs --plant virtual"),
    (CAMERA, ["--set", "plant.tracker=events", "--compare-tracker", "events"], "is events already"),
    (CAMERA, ["--compare-tracker", "sharp-eye"], "the plant's trackers are improved, seed-lk, external, events"),
])
def test_a_bad_compare_tracker_says_why_before_the_trials(marths, tmp_path, loop, args, cause):
    r = run(marths, tmp_path, "--duration", "1", *args, loop=loop)
    assert r.returncode != 0
    assert cause in r.stderr, r.stderr
    assert not (tmp_path / "results.csv").exists(), "it fails before any trial"


def test_an_events_file_of_your_own_is_kept_and_read_when_it_is_evt3(marths, tmp_path):
    raw = tmp_path / "mine.raw"
    r = run(marths, tmp_path / "a", "--duration", "0.5", "--set", "plant.tracker=events",
            "--set", f"plant.events_file={raw}")
    assert r.returncode == 0, r.stderr
    rep = json.loads((tmp_path / "a" / "indices.json").read_text())
    assert rep["events"]["file"] == str(raw) and not (tmp_path / "a" / "events.raw").exists()
    aedat = tmp_path / "mine.aedat4"
    r = run(marths, tmp_path / "b", "--duration", "0.5", "--set", "plant.tracker=events",
            "--set", f"plant.events_file={aedat}")
    assert r.returncode == 0, r.stderr
    assert aedat.stat().st_size > 0 and "events" not in json.loads((tmp_path / "b" / "indices.json").read_text())
    page = (tmp_path / "b" / "report.html").read_text()
    assert f"No event figures: plant.events_file = {aedat} is not an EVT 3.0 file (*.raw)" in page
    assert "Event rate" not in page
