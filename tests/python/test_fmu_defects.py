"""Issue 27, defects found last round and left open, each pinned through fmpy (FMU2Slave and
FMU3Slave) on the packaged FMUs of target/fmu and target/fmu3.

1. Camera-on plants in one process: two and eight instances of the virtual plant with its
   camera, created each on its own thread, stepped from other threads, freed in either order
   from yet another thread while the others step on, half of them with camera_pipeline, on
   the GL and the Vulkan backend (WGPU_BACKEND), each instance extracted apart (fmpy: one copy
   of the library each) and all from one copy (these did not abort before either: this
   build's own copies keep the display alive, renderer/adapter.rs; the tests hold them to
   it). And the case that aborted: another EGL user of the process (an FMU of another build,
   the host's own GL) terminates the process's EGL display under live cameras; their next
   step failed in wgpu-hal (BadDisplay) and freeing them aborted the process (a panic in a
   destructor during cleanup, gles/egl.rs). Now the cameras carry on, bit for bit, and free
   cleanly. Each runs in a child process, so an abort fails the test instead of ending the
   run.
2. FMU state: after fmi2SetFMUstate / fmi3SetFMUState (the same instance, and a fresh one
   through the serialized bytes) a run goes on bit for bit as the run that was never saved,
   camera off and on (inline and pipelined, the improved and the seed-lk tracker, a camera rate
   that does not divide 1024 Hz), at the 1/1024 s step and at a 1 ms host step, the
   state-space mode too, FMI 2.0 and 3.0; and the loop of the plant's frames through the
   tracker FMU (FMI 3.0, tracker = external) restored on both. The servo's discretisation of
   a hold shorter than the sample was taken from a cache filled by the first length in each
   picosecond: a restored plant (empty cache) discretised the lengths of its own history and
   strayed from the unsaved run by up to 4e-13 mm in the strokes and 2e-6 N in the load cells
   (the camera readings of these runs still agreed: the poses moved by 1e-15 m, which reaches
   a reading only where it changes the drawn picture).
3. A state saved before initialization (fmi2GetFMUstate in Instantiated, which FMI 2.0's
   state table allows, as the Reference FMUs' masks do; fmi3GetFMUState likewise), after
   fmi2SetupExperiment and in Initialization Mode, restored into the same instance and into a
   fresh one, gives the run of the instance that was never saved: the snapshot carries the
   experiment's start (and stop) time, which a fresh instance took as 0.
"""
import os
import subprocess
import sys
import threading

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from conftest import ROOT, fmu3_path, fmu_path

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")
H = 1.0 / 1024
HERE = str(ROOT / "tests" / "python")


_DESCRIPTIONS = {}
_READING = threading.Lock()


def description(path):
    """fmpy's read_model_description of `path`, read once (its schema check is not
    thread-safe)."""
    with _READING:
        if path not in _DESCRIPTIONS:
            _DESCRIPTIONS[path] = read_model_description(path)
        return _DESCRIPTIONS[path]


class Slave:
    """One instance of an FMU through fmpy's FMU2Slave or FMU3Slave, with the calls of both
    versions under one name, values set and read by variable name."""

    def __init__(self, path, unzipdir, fmi=2, name="x"):
        self.md = description(path)
        self.fmi = fmi
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.dir = extract(path, unzipdir=str(unzipdir))
        cls = FMU3Slave if fmi == 3 else FMU2Slave
        self.fmu = cls(guid=self.md.guid, unzipDirectory=self.dir,
                       modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()

    def vr(self, name):
        return self.vars[name].valueReference

    def set(self, **values):
        for k, v in values.items():
            t = self.vars[k].type
            if t in ("Real", "Float64"):
                (self.fmu.setFloat64 if self.fmi == 3 else self.fmu.setReal)([self.vr(k)], [float(v)])
            elif t in ("Integer", "Int32"):
                (self.fmu.setInt32 if self.fmi == 3 else self.fmu.setInteger)([self.vr(k)], [int(v)])
            elif t == "Boolean":
                self.fmu.setBoolean([self.vr(k)], [bool(v)])
            elif t == "Binary":
                self.fmu.setBinary([self.vr(k)], [v])
            else:
                self.fmu.setString([self.vr(k)], [str(v)])

    def reals(self, names):
        vrs = [self.vr(n) for n in names]
        return list((self.fmu.getFloat64 if self.fmi == 3 else self.fmu.getReal)(vrs))

    def ints(self, names):
        vrs = [self.vr(n) for n in names]
        return list((self.fmu.getInt32 if self.fmi == 3 else self.fmu.getInteger)(vrs))

    def binary(self, name):
        return self.fmu.getBinary([self.vr(name)])[0]

    def setup(self, start=0.0, stop=None):
        """fmi2SetupExperiment (FMI 2.0: the state stays Instantiated); FMI 3.0 has the times in
        enter()."""
        if self.fmi == 2:
            self.fmu.setupExperiment(startTime=start, stopTime=stop)

    def enter(self, start=0.0, stop=None):
        if self.fmi == 3:
            self.fmu.enterInitializationMode(startTime=start, stopTime=stop)
        else:
            self.fmu.enterInitializationMode()

    def exit(self):
        self.fmu.exitInitializationMode()

    def init(self, start=0.0, **params):
        self.setup(start)
        self.enter(start)
        self.set(**params)
        self.exit()

    def step(self, t, h):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def get_state(self):
        return self.fmu.getFMUState() if self.fmi == 3 else self.fmu.getFMUstate()

    def set_state(self, s):
        (self.fmu.setFMUState if self.fmi == 3 else self.fmu.setFMUstate)(s)

    def serialize(self, s):
        return (self.fmu.serializeFMUState if self.fmi == 3 else self.fmu.serializeFMUstate)(s)

    def deserialize(self, blob):
        return (self.fmu.deserializeFMUState if self.fmi == 3 else self.fmu.deSerializeFMUstate)(blob)

    def free(self):
        self.fmu.freeInstance()


def path_of(name, fmi):
    return fmu3_path(name) if fmi == 3 else fmu_path(name)


# ---------------------------------------------------------------------------------------------
# 1. camera-on plants in one process

CAMERAS = r"""
import ctypes, os, sys, threading
sys.path.insert(0, sys.argv[1])
import numpy as np
from test_fmu_defects import Slave, H
from fmi_host import Fmu, OK

tmp, plant, n, host, order, terminate = sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5], sys.argv[6], sys.argv[7] == "1"
OUTS = ["x_camera", "theta_camera", "x_node", "stroke1_meas"]


class CtypesPlant:
    # all instances from one copy of the library (one dlopen), through the ctypes host
    lib = None
    lock = threading.Lock()

    def __init__(self, k):
        with CtypesPlant.lock:
            if CtypesPlant.lib is None:
                CtypesPlant.lib = Fmu(plant)
        self.i = CtypesPlant.lib.instantiate(f"p{k}")
        assert self.i.c, self.i.messages

    def init(self, **params):
        self.i.init(params=params)

    def set(self, **values):
        for k, v in values.items():
            assert self.i.set(k, v) == OK, self.i.messages[-2:]

    def step(self, t, h):
        assert self.i.step(t, h) == OK, self.i.messages[-2:]

    def reals(self, names):
        return self.i.get_reals(names)

    def adapters(self):
        return [m for _, _, m in self.i.messages if "virtual camera on" in m]

    def free(self):
        self.i.free()


class FmpyPlant:
    # each instance extracted apart: one copy of the library each (as fmpy loads FMUs)
    def __init__(self, k):
        self.s = Slave(plant, os.path.join(tmp, f"p{k}"), name=f"p{k}")

    def init(self, **params):
        self.s.init(**params)

    def set(self, **values):
        self.s.set(**values)

    def step(self, t, h):
        self.s.step(t, h)

    def reals(self, names):
        return self.s.reals(names)

    def adapters(self):
        return []

    def free(self):
        try:
            self.s.fmu.terminate()
        finally:  # an instance in the error state cannot terminate: it is freed all the same
            self.s.free()


make = CtypesPlant if host == "ctypes" else FmpyPlant
plants, steps, rows = [None] * n, [0] * n, [[] for _ in range(n)]


def create(k):
    p = make(k)
    # every other one draws on a render thread of its own
    p.init(mode="virtual", camera=True, camera_pipeline=bool(k % 2))
    plants[k] = p


def step(k, m=6):
    p = plants[k]
    if p is None:  # failed before
        return
    for _ in range(m):
        s = steps[k]
        p.set(u1=2.0 * np.sin(0.3 * s + k), u2=-1.5 * np.sin(0.2 * s + k))
        p.step(s * H, H)
        rows[k].append(p.reals(OUTS))
        steps[k] += 1


errors = []


def guarded(fn, *args):
    try:
        fn(*args)
    except BaseException as e:
        errors.append(f"{fn.__name__}{args}: {e!r}")


def on_threads(fn, ks):
    ts = [threading.Thread(target=guarded, args=(fn, k)) for k in ks]
    [t.start() for t in ts]
    [t.join() for t in ts]


ks = list(range(n))
on_threads(create, ks)                      # each made on a thread of its own
assert not errors, errors
print("adapters", sorted({a for p in plants for a in p.adapters()}), flush=True)
on_threads(step, ks[::-1])                  # stepped from other threads
if terminate:
    # another EGL user of the process (an FMU of another build, the host's own GL) terminates
    # the process's display under the live cameras
    egl = ctypes.CDLL("libEGL.so.1")
    egl.eglGetPlatformDisplay.restype = ctypes.c_void_p
    egl.eglGetPlatformDisplay.argtypes = [ctypes.c_uint, ctypes.c_void_p, ctypes.c_void_p]
    egl.eglTerminate.argtypes = [ctypes.c_void_p]
    none = (ctypes.c_ssize_t * 1)(0x3038)  # EGL_NONE
    display = egl.eglGetPlatformDisplay(0x31DD, None, none)  # EGL_PLATFORM_SURFACELESS_MESA
    assert display and egl.eglTerminate(display) == 1
    print("display terminated", flush=True)
on_threads(step, ks)
freed = ks if order == "first" else ks[::-1]


def free_all():
    # from a thread that made none of them; the others step on after each free
    for j, k in enumerate(freed):
        p, plants[k] = plants[k], None
        p.free()
        print(f"freed plant {k}", flush=True)
        for other in freed[j + 1:]:
            guarded(step, other, 2)


t = threading.Thread(target=guarded, args=(free_all,))
t.start()
t.join()
np.save(os.path.join(tmp, "rows.npy"), np.array([np.array(r) for r in rows], dtype=object), allow_pickle=True)
print("errors", errors, flush=True)
print("freed all", flush=True)
sys.exit(1 if errors else 0)
"""


def run_cameras(tmp_path, n, host, order, backend=None, terminate=False):
    """The child process of CAMERAS: `n` camera-on plants on `host` (fmpy: each extracted apart;
    ctypes: one copy of the library), freed `order` (the first made first, or the last), with
    WGPU_BACKEND = `backend`; `terminate`: the EGL display terminated between two rounds of
    steps. Returns the process and each plant's rows of outputs."""
    tmp_path.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env.pop("WGPU_BACKEND", None)
    if backend:
        env["WGPU_BACKEND"] = backend
    r = subprocess.run([sys.executable, "-c", CAMERAS, HERE, str(tmp_path), fmu_path("plant"), str(n),
                        host, order, "1" if terminate else "0"],
                       capture_output=True, text=True, timeout=600, env=env, cwd=ROOT)
    tail = f"exit status {r.returncode}\nstdout: {r.stdout[-1500:]}\nstderr: {r.stderr[-3000:]}"
    assert r.returncode == 0 and r.stdout.strip().endswith("freed all"), tail
    return r, [np.array(x) for x in np.load(tmp_path / "rows.npy", allow_pickle=True)]


CASES = [(2, "fmpy", "first"), (2, "fmpy", "last"), (2, "ctypes", "last"), (8, "fmpy", "last"),
         (8, "ctypes", "first")]


@pytest.mark.parametrize("backend", ["gl", "vulkan"])
@pytest.mark.parametrize("n,host,order", CASES)
def test_camera_plants_made_stepped_and_freed_on_several_threads(tmp_path, backend, n, host, order):
    r, rows = run_cameras(tmp_path, n, host, order, backend)
    if host == "ctypes":
        want = "(Vulkan, Cpu)" if backend == "vulkan" else "(Gl, Cpu)"
        assert want in r.stdout, r.stdout
    # every instance stepped on while the others were freed, and its camera saw the motion
    assert [len(x) for x in rows] == [12 + 2 * freed for freed in
                                      (range(n) if order == "first" else range(n - 1, -1, -1))]
    assert all(np.ptp(x[:, 0]) > 0 for x in rows), "the camera reads the motion"


@pytest.mark.parametrize("n,host,order", [(2, "fmpy", "first"), (2, "ctypes", "last"),
                                          (8, "fmpy", "last")])
def test_a_display_terminated_under_live_cameras_neither_fails_them_nor_aborts_the_host(
        tmp_path, n, host, order):
    """The process's EGL display terminated by another EGL user between two rounds of steps:
    the cameras open it again and go on, their readings bit for bit those of the same run
    undisturbed, and every instance is freed without aborting the process (before: the next
    step was an fmi2Error, 'BadDisplay' in wgpu-hal, and the free aborted the host)."""
    _, undisturbed = run_cameras(tmp_path / "a", n, host, order, "gl")
    r, disturbed = run_cameras(tmp_path / "b", n, host, order, "gl", terminate=True)
    assert "display terminated" in r.stdout
    for k in range(n):
        np.testing.assert_array_equal(undisturbed[k], disturbed[k], err_msg=f"plant {k}")


# ---------------------------------------------------------------------------------------------
# 2. an FMU state restores bit for bit

PLANT_OUTS = ["stroke1", "stroke2", "stroke1_meas", "stroke2_meas", "x_node", "theta_node", "F27",
              "M21", "M29", "load1", "load2", "x_camera", "theta_camera"]


def commands(n, h):
    """A sway growing to 6 mm with a 3 mm differential (the coupler turns), as the El Centro
    x0.8 loop moves the node."""
    t = h * np.arange(n)
    ramp = np.minimum(t / 0.2, 1.0)
    sway, turn = 6 * ramp * np.sin(2 * np.pi * 2 * t), 3 * ramp * np.sin(2 * np.pi * 3 * t)
    return np.column_stack([sway + turn, sway - turn])


def plant_runs(tmp_path, fmi, h, n0, n, **params):
    """The plant run n0 + n steps of `h` never saved, and from a state taken after n0 steps:
    continued (`saved`), restored into the same instance (`again`) and, through the serialized
    bytes, into a fresh one (`fresh`); each the rows of the n steps after n0 (outputs, frame)."""
    u = commands(n0 + n, h)
    made = []

    def make():
        s = Slave(path_of("plant", fmi), tmp_path / f"p{len(made)}", fmi)
        s.init(**params)
        made.append(s)
        return s

    def drive(s, k):
        s.set(u1=u[k, 0], u2=u[k, 1])
        s.step(k * h, h)
        return s.reals(PLANT_OUTS) + s.ints(["frame"])

    unsaved = make()
    never = np.array([drive(unsaved, k) for k in range(n0 + n)])[n0:]
    a = make()
    for k in range(n0):
        drive(a, k)
    state = a.get_state()
    blob = a.serialize(state)
    saved = np.array([drive(a, k) for k in range(n0, n0 + n)])
    a.set_state(state)
    again = np.array([drive(a, k) for k in range(n0, n0 + n)])
    b = make()
    b.set_state(b.deserialize(blob))
    fresh = np.array([drive(b, k) for k in range(n0, n0 + n)])
    for s in made:
        s.fmu.terminate()
        s.free()
    return never, saved, again, fresh


RESTORES = {
    "state-space, 1 ms steps": (1e-3, dict(mode="state-space")),
    "virtual, no camera, 1 ms steps": (1e-3, dict(mode="virtual", camera=False)),
    "camera": (H, dict(mode="virtual")),
    "camera at 240 Hz": (H, dict(mode="virtual", camera_rate=240.0)),
    "camera, 1 ms steps": (1e-3, dict(mode="virtual")),
    "camera, seed-lk, 1 ms steps": (1e-3, dict(mode="virtual", tracker="seed-lk")),
    "pipelined camera at 240 Hz, 1 ms steps": (1e-3, dict(mode="virtual", camera_rate=240.0,
                                                           camera_pipeline=True)),
}


@pytest.mark.parametrize("fmi", [2, 3], ids=["fmi2", "fmi3"])
@pytest.mark.parametrize("case", list(RESTORES))
def test_a_restored_plant_goes_on_as_the_run_never_saved(tmp_path, fmi, case):
    h, params = RESTORES[case]
    never, saved, again, fresh = plant_runs(tmp_path, fmi, h, 150, 250, **params)
    if params.get("camera", True) and params["mode"] == "virtual":
        assert np.ptp(never[:, PLANT_OUTS.index("x_camera")]) > 1e-4, "the camera sees the motion"
    for run, what in ((saved, "saved and continued"), (again, "restored in the same instance"),
                      (fresh, "restored in a fresh instance")):
        diff = np.abs(run - never).max(axis=0)
        worst = {o: d for o, d in zip(PLANT_OUTS + ["frame"], diff) if d}
        assert not worst, f"{what}: differs from the run never saved by {worst}"


def test_the_tracker_fmu_loop_restores_bit_for_bit(tmp_path):
    """FMI 3.0: the plant with tracker = external outputs each frame as the Binary image, the
    tracker FMU tracks it and gives the next frame's window back; both saved after n0 steps
    and restored (the same instances, and fresh ones through the bytes) go on as the loop never
    saved."""
    n0, n = 120, 200
    u = commands(n0 + n, H)
    aoi = ["aoi_x", "aoi_y", "aoi_width", "aoi_height"]
    made = []

    def make():
        p = Slave(fmu3_path("plant"), tmp_path / f"p{len(made)}", 3, "plant")
        t = Slave(fmu3_path("tracker"), tmp_path / f"t{len(made)}", 3, "tracker")
        p.enter(0.0)
        p.set(mode="virtual", tracker="external", camera_rate=240.0)
        t.enter(0.0)
        t.set(image=p.binary("image"))
        p.set(**dict(zip(aoi, t.ints(aoi))))
        p.exit()
        t.exit()
        made.append((p, t))
        return p, t

    def drive(pt, k):
        p, t = pt
        p.set(u1=u[k, 0], u2=u[k, 1])
        p.step(k * H, H)
        t.set(image=p.binary("image"))
        t.step(k * H, H)
        p.set(**dict(zip(aoi, t.ints(aoi))))
        return t.reals(["x_camera", "theta_camera"]) + t.ints(["frame"] + aoi) + p.reals(["x_node"])

    unsaved = make()
    never = np.array([drive(unsaved, k) for k in range(n0 + n)])[n0:]
    a = make()
    for k in range(n0):
        drive(a, k)
    states = [s.get_state() for s in a]
    blobs = [s.serialize(st) for s, st in zip(a, states)]
    saved = np.array([drive(a, k) for k in range(n0, n0 + n)])
    for s, st in zip(a, states):
        s.set_state(st)
    again = np.array([drive(a, k) for k in range(n0, n0 + n)])
    b = make()
    for s, blob in zip(b, blobs):
        s.set_state(s.deserialize(blob))
    fresh = np.array([drive(b, k) for k in range(n0, n0 + n)])
    for pt in made:
        for s in pt:
            s.fmu.terminate()
            s.free()
    assert np.ptp(never[:, 0]) > 1e-4, "the tracker sees the motion"
    for run, what in ((saved, "saved and continued"), (again, "restored"), (fresh, "fresh")):
        np.testing.assert_array_equal(run, never, err_msg=what)


# ---------------------------------------------------------------------------------------------
# 3. a state saved before initialization

T0 = 2.0 + 0.3e-3  # off the 1024 Hz grid: the plant's sample clocks count from the start time
EARLY = {
    "structure": {},
    "plant": dict(noise=True, seed=11),
    "plant, virtual": dict(mode="virtual", camera=False),
    "plant, virtual with camera": dict(mode="virtual"),
}


# FMI 3.0 has no setup call: its times come with fmi3EnterInitializationMode
WHEN = [(2, "instantiated"), (2, "instantiated, after the setup"), (2, "initialization mode"),
        (3, "instantiated"), (3, "initialization mode")]


@pytest.mark.parametrize("fmi,when", WHEN, ids=[f"fmi{f}, {w}" for f, w in WHEN])
@pytest.mark.parametrize("case", list(EARLY))
def test_a_state_saved_before_initialization_restores_the_same_run(tmp_path, fmi, when, case):
    """fmi2GetFMUstate in Instantiated (FMI 2.0's state table allows it: the Reference FMUs'
    MASK_fmi2GetFMUstate is MASK_fmi2FreeInstance, every state but stepInProgress and fatal),
    after fmi2SetupExperiment (still Instantiated) with the parameters set, and in
    Initialization Mode (fmi3GetFMUState the same, the times coming with
    fmi3EnterInitializationMode): restored into the instance after it ran (no reset), and into
    a fresh one through the bytes, the run from there equals the original's."""
    name = "structure" if case == "structure" else "plant"
    params = EARLY[case]
    md = description(path_of(name, fmi))
    outs = [v.name for v in md.modelVariables if v.causality == "output"
            and v.type in ("Real", "Float64")]
    ins = [v.name for v in md.modelVariables if v.causality == "input"
           and v.type in ("Real", "Float64")]
    made = []

    def new():
        made.append(Slave(path_of(name, fmi), tmp_path / f"i{len(made)}", fmi))
        return made[-1]

    def prepare(s):
        """From instantiation to the point of the save; the rest of the initialization is
        finish()."""
        if when == "instantiated":
            return
        s.set(**params)
        s.setup(T0)
        if when == "initialization mode":
            s.enter(T0)

    def finish(s):
        """The rest of the initialization after the save (or after the restore)."""
        if when == "instantiated":
            s.set(**params)
            s.setup(T0)
        if when != "initialization mode":
            s.enter(T0)
        s.exit()

    def run(s):
        rows = []
        for k in range(300):
            s.set(**{i: 0.8 * np.sin(0.05 * k + j) for j, i in enumerate(ins)})
            s.step(T0 + k * H, H)
            rows.append(s.reals(outs))
        return np.array(rows)

    never = new()
    prepare(never)
    finish(never)
    want = run(never)
    a = new()
    prepare(a)
    state = a.get_state()
    blob = a.serialize(state)
    finish(a)
    first = run(a)
    a.set_state(state)  # back to before initialization, from stepComplete
    finish(a)
    again = run(a)
    b = new()
    b.set_state(b.deserialize(blob))
    finish(b)
    fresh = run(b)
    for s in made:
        s.fmu.terminate()
        s.free()
    assert np.ptp(want, axis=0).max() > 0, "the outputs move"
    for got, what in ((first, "saved"), (again, "restored into the same instance"),
                      (fresh, "restored into a fresh instance")):
        np.testing.assert_array_equal(got, want, err_msg=what)
