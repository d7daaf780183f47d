"""The plant's event file read back by an independent decoder (issue 30): the virtual plant FMU
with `tracker = events` and `events_file = *.aedat4` is driven by fmpy (a sway of the bay), and
the file is decoded by the PyPI package `aedat` (iniVation AEDAT4, a Rust decoder of its own:
scripts/requirements.txt). The decoded stream must be the plant's own: as many ON and OFF events
as its counters `events_on`, `events_off` (local variables, read by fmpy each step), at every
step as many events up to that step's time as the counters then, times non-decreasing, and
every event inside the sensor (camera_width x camera_height) and inside the event camera's
window (the ROI and 20 px on each side, docs/MODEL.md "Event camera").

FMI 3.0: the Binary output `events` holds each step's events (u32 count, then per event u16 x,
u16 y, i64 t [us], u8 polarity: docs/MODEL.md "Event camera"); decoded step by step, they are
the file's events, in the same order, and each step's lie in that step's time interval.

Needs a graphics adapter for the plant's camera (Mesa's llvmpipe is enough), as the other
camera tests.
"""
import os

import aedat  # the independent decoder, scripts/requirements.txt
import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave

from conftest import fmu3_path, fmu_path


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


PACKET = np.dtype([("x", "<u2"), ("y", "<u2"), ("t", "<i8"), ("on", "u1")])  # 13 bytes


def _plant3(**strings):
    path = fmu3_path("plant")
    md = read_model_description(path)
    s = FMU3Slave(guid=md.guid, unzipDirectory=extract(path),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant")
    s.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    for k, v in strings.items():
        s.setString([vr[k]], [v])
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    return s, vr


def _packet(b):
    n = int.from_bytes(b[:4], "little")
    assert len(b) == 4 + PACKET.itemsize * n, (len(b), n)
    return np.frombuffer(b[4:], dtype=PACKET)


def test_the_fmi3_events_binary_holds_each_steps_events_as_the_file(tmp_path):
    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")
    path = tmp_path / "events.aedat4"
    s, vr = _plant3(mode="virtual", tracker="events", events_file=str(path))
    packets = []
    try:
        assert s.getBinary([vr["events"]]) == [bytes(4)], "no events before the first step"
        u = drive()
        for k in range(STEPS):
            s.setFloat64([vr["u1"], vr["u2"]], [u["u1"][k], u["u2"][k]])
            s.doStep(k * H, H)
            p = _packet(s.getBinary([vr["events"]])[0])
            lo, hi = round(k * H * 1e6), round((k + 1) * H * 1e6)
            assert np.all((p["t"] >= lo) & (p["t"] <= hi)), k
            packets.append(p)
            on, off = s.getInt32([vr["events_on"], vr["events_off"]])
            assert on + off == sum(len(q) for q in packets), k
        s.terminate()
    finally:
        s.freeInstance()
    binary = np.concatenate(packets)
    assert (int(binary["on"].sum()), int(len(binary) - binary["on"].sum())) == (on, off)
    assert on > 1000 and off > 1000
    file = np.concatenate([p["events"] for p in aedat.Decoder(str(path)) if "events" in p])
    print(f"{len(binary)} events in {STEPS} Binary packets, {len(file)} in the file")
    np.testing.assert_array_equal(binary["t"], file["t"].astype(np.int64))
    np.testing.assert_array_equal(binary["x"], file["x"])
    np.testing.assert_array_equal(binary["y"], file["y"])
    np.testing.assert_array_equal(binary["on"].astype(bool), file["on"])


def test_without_the_event_tracker_the_events_binary_is_the_count_0():
    s, vr = _plant3()
    try:
        for k in range(4):
            s.doStep(k * H, H)
            assert s.getBinary([vr["events"]]) == [bytes(4)]
            assert s.getInt32([vr["events_on"], vr["events_off"]]) == [0, 0]
        s.terminate()
    finally:
        s.freeInstance()


def _plant3_logged(**strings):
    """_plant3 with the FMU's messages kept (the list returned beside it)."""
    path = fmu3_path("plant")
    md = read_model_description(path)
    s = FMU3Slave(guid=md.guid, unzipDirectory=extract(path),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant")
    messages = []
    s.instantiate(loggingOn=True, logMessage=lambda env, status, category, message:
                  messages.append(message.decode()))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    for k, v in strings.items():
        s.setString([vr[k]], [v])
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    return s, vr, messages


def test_an_fmu_state_with_tracker_events_restores_bit_for_bit_and_is_refused_with_events_file(tmp_path):
    """FMI 3.0 under fmpy: the plant with `tracker = events` (no events_file) saved after 96
    steps of the sway, stepped 48 more recording the camera outputs, the counters and the
    `events` Binary, set back and stepped again: the same, bit for bit; so does a second
    instance given the serialized state. With events_file the state is refused by that name."""
    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")
    u = drive()

    def step(s, vr, k):
        s.setFloat64([vr["u1"], vr["u2"]], [u["u1"][k], u["u2"][k]])
        s.doStep(k * H, H)
        return (s.getFloat64([vr["x_camera"], vr["theta_camera"]]),
                s.getInt32([vr["events_on"], vr["events_off"], vr["frame"]]),
                s.getBinary([vr["events"]])[0])

    s, vr = _plant3(mode="virtual", tracker="events")
    other, _ = _plant3(mode="virtual", tracker="events")
    try:
        for k in range(96):
            step(s, vr, k)
        state = s.getFMUState()
        serialized = s.serializeFMUState(state)
        print(f"serialized FMU state with tracker = events: {len(serialized)} bytes")
        on = [step(s, vr, k) for k in range(96, 144)]
        assert on[-1][1][0] > on[0][1][0] and on[-1][0][0] != 0.0, on[-1]
        s.setFMUState(state)
        s.freeFMUState(state)
        assert [step(s, vr, k) for k in range(96, 144)] == on
        st = other.deserializeFMUState(serialized)
        other.setFMUState(st)
        other.freeFMUState(st)
        assert [step(other, vr, k) for k in range(96, 144)] == on
    finally:
        s.freeInstance()
        other.freeInstance()
    path = tmp_path / "events.raw"
    s, vr, messages = _plant3_logged(mode="virtual", tracker="events", events_file=str(path))
    try:
        step(s, vr, 0)
        with pytest.raises(Exception):  # fmpy raises on fmi3Error
            s.getFMUState()
        assert any(f"events_file = {path} is not supported" in m
                   and "leave events_file empty" in m for m in messages), messages
    finally:
        s.freeInstance()
