"""The event tracker FMU beside the plant under fmpy's FMI 3.0 slave (issue 30; docs/MODEL.md
"Event tracker FMU"): the plant with `tracker = events` and event_tracker.fmu, both archives of
target/fmu3, stepped plant then tracker at h = 1/2048 s (half the camera interval, so every
other step holds a camera instant and the tracker holds in between): the plant's
`event_reference` (taken after its initialization) goes to the tracker in its initialization
mode, and each step the plant's `events` and `frame` go to the tracker. With the defaults the
tracker's x_camera, theta_camera are the plant's own reading, bit for bit, at every step (the
same events through the same code); a tracker that assumes another threshold reads otherwise
(the control). Without `tracker = events` the plant's event_reference is the 16-byte header
alone; a reference of the wrong size and a malformed packet are fmi3Errors with the message
naming the cause and the remedy. The tracker's FMU state (get/set, serialized into another
instance) tracks on as the saved tracker, and its size does not grow with the instants tracked.
And the closed loop of systems/vmarths_virtual_events_fmi3.ssd
(the event tracker FMU in the SSP system's `tracker` slot) is the built-in event loop's, column
for column.

Needs a graphics adapter for the plant's camera (Mesa's llvmpipe is enough), as the other
camera tests.
"""
import csv
import json
import os
import shutil
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave

from conftest import BENCH, ROOT, fmu3_path, marths_bin

H = 1.0 / 2048.0  # the communication step: half the plant's default camera interval
STEPS = 512  # a quarter second, 256 camera instants
NO_REFERENCE = b"MER1" + bytes(12)


class Slave:
    """One FMI 3.0 archive, instantiated, its log messages kept in `messages`; `start` sets
    parameters and inputs in initialization mode."""

    def __init__(self, name, tmp):
        path = fmu3_path(name)
        self.md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.dir = extract(path, unzipdir=str(tmp / name))
        self.s = FMU3Slave(guid=self.md.guid, unzipDirectory=self.dir,
                           modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.messages = []
        self.s.instantiate(loggingOn=True, logMessage=lambda env, status, category, message:
                           self.messages.append(message.decode()))

    def start(self, strings=(), reals=(), binaries=()):
        self.s.enterInitializationMode(startTime=0.0)
        for k, v in dict(strings).items():
            self.s.setString([self.vr[k]], [v])
        for k, v in dict(reals).items():
            self.s.setFloat64([self.vr[k]], [v])
        for k, v in dict(binaries).items():
            self.s.setBinary([self.vr[k]], [v])
        self.s.exitInitializationMode()

    def binary(self, name):
        return self.s.getBinary([self.vr[name]])[0]

    def reals(self, *names):
        return self.s.getFloat64([self.vr[n] for n in names])

    def close(self):
        self.s.terminate()
        self.s.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def drive(t):
    """Sway at 2 Hz growing to 6 mm with a 3 mm turn at 3 Hz (the camera tests' motion)."""
    ramp = min(t / 0.25, 1.0)
    sway = 6.0 * ramp * np.sin(2 * np.pi * 2.0 * t)
    turn = 3.0 * ramp * np.sin(2 * np.pi * 3.0 * t)
    return sway + turn, sway - turn


def side_by_side(tmp_path, threshold=None):
    """Per step: the plant's (x_camera, theta_camera), the tracker's, the events, events_used."""
    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")
    plant, tracker = Slave("plant", tmp_path), Slave("event_tracker", tmp_path)
    rows = []
    plant.start(strings={"mode": "virtual", "tracker": "events"})
    reference = plant.binary("event_reference")
    tracker.start(reals={} if threshold is None else {"event_threshold": threshold},
                  binaries={"event_reference": reference})
    pv, tv = plant.vr, tracker.vr
    for k in range(STEPS):
        plant.s.setFloat64([pv["u1"], pv["u2"]], list(drive(k * H)))
        plant.s.doStep(k * H, H)
        events = plant.binary("events")
        frame = plant.s.getInt32([pv["frame"]])[0]
        tracker.s.setBinary([tv["events"], tv["event_reference"]], [events, plant.binary("event_reference")])
        tracker.s.setInt32([tv["frame"]], [frame])
        tracker.s.doStep(k * H, H)
        rows.append((plant.reals("x_camera", "theta_camera"), tracker.reals("x_camera", "theta_camera"),
                     (len(events) - 4) // 13, tracker.s.getInt32([tv["events_used"]])[0], frame))
    plant.close()
    tracker.close()
    return reference, rows


def test_the_event_tracker_fmu_reads_what_the_plant_reads_at_half_the_camera_interval(tmp_path):
    reference, rows = side_by_side(tmp_path)
    assert reference[:4] == b"MER1" and len(reference) == 16 + 4 * 168 * 72, len(reference)
    used = 0
    for k, (plant, fmu, n, events_used, frame) in enumerate(rows):
        assert frame == (k + 1) // 2, (k, frame)
        if k % 2 == 0:
            assert n == 0, f"step {k} holds no camera instant and no events"
        used += n
        assert events_used == used, k
        assert fmu == plant, f"step {k}: tracker {fmu} != plant {plant}"
    x = np.array([r[0][0] for r in rows])
    print(f"{STEPS} steps of 1/2048 s, {used} events, |x_camera| up to {np.abs(x).max() * 1e3:.3f} mm, "
          f"tracker = plant at every step")
    assert used > 1000 and np.count_nonzero(x) > STEPS // 2, "the comparison is not vacuous"


def test_a_tracker_assuming_another_threshold_reads_otherwise(tmp_path):
    _, rows = side_by_side(tmp_path, threshold=0.25)
    differ = sum(1 for plant, fmu, *_ in rows if plant != fmu)
    assert differ > STEPS // 2, differ


def test_a_restored_fmu_state_tracks_on_as_the_saved_tracker_and_its_size_does_not_grow(tmp_path):
    """The tracker's FMU state (the plant's own, tracker = events: fmus/plant/tests): get it
    after 128 steps, step on 128 steps recording the outputs, set it and take the same 128 steps'
    inputs again: the same outputs, bit for bit; so does a second instance given the serialized
    state. The serialized state's size, less the input packet it holds (the variables' values are
    part of it), does not grow with the instants tracked (the tracker's memory, not every packet:
    13 bytes per event), but for a few bytes of varint counters."""
    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")
    plant = Slave("plant", tmp_path)
    plant.start(strings={"mode": "virtual", "tracker": "events"})
    reference = plant.binary("event_reference")
    inputs = []
    for k in range(256):
        plant.s.setFloat64([plant.vr["u1"], plant.vr["u2"]], list(drive(k * H)))
        plant.s.doStep(k * H, H)
        inputs.append((plant.binary("events"), plant.s.getInt32([plant.vr["frame"]])[0]))
    plant.close()

    def step(t, k):
        tv = t.vr
        events, frame = inputs[k]
        t.s.setBinary([tv["events"], tv["event_reference"]], [events, reference])
        t.s.setInt32([tv["frame"]], [frame])
        t.s.doStep(k * H, H)
        return t.reals("x_camera", "theta_camera"), t.s.getInt32([tv["events_used"]])[0]

    def serialized(t):
        state = t.s.getFMUState()
        b = t.s.serializeFMUState(state)
        t.s.freeFMUState(state)
        return b

    tracker = Slave("event_tracker", tmp_path)
    tracker.start(binaries={"event_reference": reference})
    early_used = [step(tracker, k) for k in range(16)][-1][1]
    early = len(serialized(tracker)) - len(inputs[15][0])
    for k in range(16, 128):
        step(tracker, k)
    saved, saved_bytes = tracker.s.getFMUState(), serialized(tracker)
    on = [step(tracker, k) for k in range(128, 256)]
    late = len(serialized(tracker)) - len(inputs[255][0])
    tracker.s.setFMUState(saved)
    again = [step(tracker, k) for k in range(128, 256)]
    tracker.s.freeFMUState(saved)
    tracker.close()

    other = Slave("event_tracker", tmp_path / "other")
    other.start(binaries={"event_reference": reference})
    state = other.s.deserializeFMUState(saved_bytes)
    other.s.setFMUState(state)
    other.s.freeFMUState(state)
    restored = [step(other, k) for k in range(128, 256)]
    other.close()

    between = on[-1][1] - early_used
    print(f"serialized state less the input packet: {early} bytes after 16 steps, {late} after 256 "
          f"({between} events between)")
    assert again == on
    assert restored == on
    assert on[-1][1] - on[0][1] > 1000 and any(x != 0.0 for (x, _), _ in on), "the check is not vacuous"
    assert late <= early + 64, (early, late, between)


def reference_bytes(width=168, height=72, x0=76, y0=84):
    """An event_reference (MER1, docs/MODEL.md "Events between FMUs") of the default 320 x 240
    sensor: the plant's default event window, a smooth pattern in it."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    intensities = (0.5 + 0.4 * np.sin(0.7 * x) * np.cos(0.9 * y)).astype("<f4")
    header = b"MER1" + np.array([320, 240, x0, y0, width, height], "<u2").tobytes()
    return header + intensities.tobytes()


def test_without_tracker_events_the_reference_is_the_header_alone_and_bad_input_is_an_error(tmp_path):
    plant = Slave("plant", tmp_path)
    plant.start()
    assert plant.binary("event_reference") == NO_REFERENCE
    plant.close()

    short = Slave("event_tracker", tmp_path / "short")
    with pytest.raises(FMICallException) as e:
        short.start(binaries={"event_reference": reference_bytes()[:-4]})
    assert e.value.status == 3  # fmi3Error
    assert ("input event_reference: 48396 bytes for a 168 x 72 px window, which takes 16 + 4 x 12096 = "
            "48400 bytes: wire the plant's output event_reference (tracker = events)") in short.messages[-1]
    short.s.freeInstance()

    tracker = Slave("event_tracker", tmp_path)
    tracker.start(binaries={"event_reference": reference_bytes()})
    tv = tracker.vr
    tracker.s.setBinary([tv["events"]], [bytes([1, 0, 0, 0]) + bytes(9)])
    tracker.s.setInt32([tv["frame"]], [1])
    with pytest.raises(FMICallException) as e:
        tracker.s.doStep(0.0, H)
    assert e.value.status == 3  # fmi3Error
    assert ("input events: 13 bytes is not 4 + 13 n (a u32 count n, then 13 bytes per event: u16 x, "
            "u16 y, i64 t [us], u8 polarity; docs/MODEL.md \"Event camera\"): wire the plant's output "
            "events") in tracker.messages[-1], tracker.messages
    tracker.s.freeInstance()


def test_the_event_system_runs_the_loop_of_the_built_in_event_tracker(tmp_path):
    """systems/vmarths_virtual_events_fmi3.ssd (event_tracker.fmu in the instance `tracker`,
    fed the plant's events, event_reference and frame) against the FMI 2.0 camera system with
    `plant.tracker=events`, over 3 s of El Centro x0.8 from 0.5 s before the shaking: every
    recorded column the two share is equal, the tracker's x_camera, theta_camera are the
    plant's, and so are J1..J10 and the tracker indices (which name the tracker FMU)."""
    rec = np.loadtxt(BENCH / "ground_motions" / "ElCentroAccelNoScaling.csv", delimiter=",", comments="#")
    keep = (rec[:, 0] >= 4.5) & (rec[:, 0] <= 8.0)
    cut = tmp_path / "elcentro_cut.csv"
    np.savetxt(cut, np.column_stack([rec[keep, 0] - 4.5, rec[keep, 1]]), delimiter=",",
               header="time_s,accel_m_per_s2", comments="")

    def run(name, *args):
        out = tmp_path / name
        r = subprocess.run([marths_bin(), "run", *args, "--record", str(cut), "--scale", "0.8",
                            "--duration", "3", "--trials", "1", "--out", str(out), "--quiet", "--no-plots"],
                           capture_output=True, text=True, cwd=ROOT)
        assert r.returncode == 0, r.stderr + r.stdout
        with open(out / "results.csv") as f:
            rows = list(csv.DictReader(f))
        return json.load(open(out / "indices.json")), rows

    fmu, fmu_rows = run("fmu", "--system", str(ROOT / "systems" / "vmarths_virtual_events_fmi3.ssd"))
    built_in, rows = run("built_in", "--system", str(ROOT / "systems" / "vmarths_virtual_camera.ssd"),
                         "--set", "plant.tracker=events")
    assert len(fmu_rows) == len(rows) == 3 * 1024 + 1
    shared = [k for k in rows[0] if k in fmu_rows[0]]
    assert len(shared) > 20
    for k in shared:
        assert [r[k] for r in fmu_rows] == [r[k] for r in rows], k
    for ours, theirs in (("tracker.x_camera", "plant.x_camera"), ("tracker.theta_camera", "plant.theta_camera")):
        assert [r[ours] for r in fmu_rows] == [r[theirs] for r in rows], ours
    x = np.array([float(r["tracker.x_camera"]) for r in fmu_rows])
    assert np.count_nonzero(x) > 1024 and np.abs(x).max() > 1e-3, "the node moved and was tracked"
    assert fmu["trials"] == built_in["trials"]
    print(f"event_tracker.fmu: {fmu['tracker']}\nbuilt in:          {built_in['tracker']}")
    assert fmu["tracker"]["source"].startswith("tracker (event_tracker, FMI 3.0")
    assert {k: v for k, v in fmu["tracker"].items() if k not in ("source", "calibration")} == built_in["tracker"]
