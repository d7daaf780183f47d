"""The plant's event file read back by an independent decoder (issue 30): the virtual plant FMU
with `tracker = events` and `events_file = *.aedat4` is driven by fmpy (a sway of the bay), and
the file is decoded by the PyPI package `aedat` (iniVation AEDAT4, a Rust decoder of its own:
scripts/requirements.txt). The decoded stream must be the plant's own: as many ON and OFF events
as its counters `events_on`, `events_off` (local variables, read by fmpy each step), at every
step as many events up to that step's time as the counters then, times non-decreasing, and
every event inside the sensor (camera_width x camera_height) and inside the event camera's
window (the ROI and 20 px on each side, docs/MODEL.md "Event camera").

Needs a graphics adapter for the plant's camera (Mesa's llvmpipe is enough), as the other
camera tests.
"""
import os

import aedat  # the independent decoder, scripts/requirements.txt
import numpy as np
from fmpy import simulate_fmu

from conftest import fmu_path


H = 1.0 / 1024.0
STEPS = 256  # a quarter second
WIDTH, HEIGHT = 320, 240  # the plant's default sensor
ROI = (128, 32)  # the default ROI, centred on the principal point
MARGIN = 20  # EVENT_WINDOW_MARGIN_PX


def drive():
    """Sway at 2 Hz growing to 6 mm with a 3 mm turn at 3 Hz (tests/common: the loop's motion)."""
    t = np.arange(STEPS + 1) * H
    ramp = np.minimum(t / 0.25, 1.0)
    sway = 6.0 * ramp * np.sin(2 * np.pi * 2.0 * t)
    turn = 3.0 * ramp * np.sin(2 * np.pi * 3.0 * t)
    u = np.zeros(len(t), dtype=[("time", float), ("u1", float), ("u2", float)])
    u["time"], u["u1"], u["u2"] = t, sway + turn, sway - turn
    return u


def test_the_aedat4_file_decodes_to_the_plants_counted_events(tmp_path):
    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")
    path = tmp_path / "events.aedat4"
    r = simulate_fmu(
        fmu_path("plant"),
        stop_time=STEPS * H,
        step_size=H,
        output_interval=H,
        start_values={"mode": "virtual", "tracker": "events", "events_file": str(path)},
        input=drive(),
        output=["events_on", "events_off", "frame", "x_node", "x_camera"],
    )
    on, off = np.asarray(r["events_on"], int), np.asarray(r["events_off"], int)
    assert r["frame"][-1] == STEPS
    assert on[-1] > 1000 and off[-1] > 1000, "the moving speckle fires both polarities"

    decoder = aedat.Decoder(str(path))
    streams = decoder.id_to_stream()
    assert streams == {0: {"type": "events", "width": WIDTH, "height": HEIGHT}}, streams
    packets = [p["events"] for p in decoder if "events" in p]
    ev = np.concatenate(packets)
    t, x, y, pol = ev["t"].astype(np.int64), ev["x"], ev["y"], ev["on"]
    print(
        f"{len(ev)} events in {len(packets)} packets: {pol.sum()} ON / {(~pol).sum()} OFF, "
        f"plant counters {on[-1]} / {off[-1]}; t {t[0]}..{t[-1]} us, x {x.min()}..{x.max()}, "
        f"y {y.min()}..{y.max()}"
    )
    assert (int(pol.sum()), int((~pol).sum())) == (on[-1], off[-1])
    assert np.all(np.diff(t) >= 0), "time order"
    assert t[0] > 0 and t[-1] <= round(STEPS * H * 1e6)
    # at each step k, the events the plant had counted then are those up to its time t_k and
    # the rest after it, to the microsecond the timestamps are rounded to (an event just after
    # t_k may round to it)
    times = np.rint(np.asarray(r["time"], float) * 1e6).astype(np.int64)
    counted = on + off
    assert np.all(np.searchsorted(t, times, side="left") <= counted)
    assert np.all(counted <= np.searchsorted(t, times, side="right"))
    # inside the sensor and the event window around the centred ROI
    x0, y0 = (WIDTH - ROI[0]) // 2 - MARGIN, (HEIGHT - ROI[1]) // 2 - MARGIN
    assert x.min() >= max(x0, 0) and x.max() < min(x0 + ROI[0] + 2 * MARGIN, WIDTH)
    assert y.min() >= max(y0, 0) and y.max() < min(y0 + ROI[1] + 2 * MARGIN, HEIGHT)
