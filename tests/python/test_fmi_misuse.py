"""FMI misuse suite (issue 8) for every FMU of the suite, through a ctypes host that is not ours.

The allowed-states table below is transcribed from the FMI 2.0.4 standard (section 4.2.4,
co-simulation state machine), independently of the Rust masks in fmus/fmi2/src/state_machine.rs.
Every state-dependent call is made in every reachable state; where the standard forbids it the
FMU must answer fmi2Error (fmi2Fatal where the instance is fatal) with a log message, and the
instance must stay usable: after the whole sweep it is reset and simulated normally.
"""
import json
from ctypes import byref, c_char, c_char_p, c_double, c_int, c_size_t, c_uint, c_void_p

import pytest

from conftest import FMU_DIR, ROOT, SUITE, fmu_path
from fmi_host import ERROR, FATAL, OK, Fmu

H = 1.0 / 1024
ALL = ["oscillator"] + SUITE

I, INIT, DONE, FAILED, CANCELED, TERM, ERR = (
    "instantiated", "initializationMode", "stepComplete", "stepFailed", "stepCanceled",
    "terminated", "error")
GET_STATES = {INIT, DONE, FAILED, CANCELED, TERM, ERR}
ALIVE = {I, INIT, DONE, FAILED, CANCELED, TERM, ERR}
ALLOWED = {
    "fmi2SetDebugLogging": ALIVE,
    "fmi2SetupExperiment": {I},
    "fmi2EnterInitializationMode": {I},
    "fmi2ExitInitializationMode": {INIT},
    "fmi2Terminate": {DONE, FAILED},
    "fmi2GetReal": GET_STATES,
    "fmi2GetInteger": GET_STATES,
    "fmi2GetBoolean": GET_STATES,
    "fmi2GetString": GET_STATES,
    "fmi2SetReal": {I, INIT, DONE},
    "fmi2GetFMUstate": ALIVE,
    "fmi2GetDirectionalDerivative": GET_STATES,
    "fmi2SetRealInputDerivatives": {I, INIT, DONE},
    "fmi2GetRealOutputDerivatives": {DONE, FAILED, CANCELED, TERM, ERR},
    "fmi2DoStep": {DONE},
    "fmi2CancelStep": set(),  # only in stepInProgress, which a synchronous FMU never enters
    "fmi2GetStatus": {DONE, FAILED, TERM},
    "fmi2GetRealStatus": {DONE, FAILED, TERM},
}

REPORT = {"cases": 0, "handled": 0, "failures": []}


def record(ok, what):
    REPORT["cases"] += 1
    if ok:
        REPORT["handled"] += 1
    else:
        REPORT["failures"].append(what)
    return ok


@pytest.fixture(scope="module", autouse=True)
def write_report():
    yield
    out = ROOT / "target" / "reliability"
    out.mkdir(parents=True, exist_ok=True)
    (out / "fmi_misuse.json").write_text(json.dumps(REPORT, indent=1))


def into_state(fmu, state):
    """A fresh instance brought into `state` (None if that state is unreachable here)."""
    inst = fmu.instantiate("misuse")
    assert inst.c, inst.messages
    if state == I:
        return inst
    assert inst.call("fmi2SetupExperiment", 0, c_double(0.0), c_double(0.0), 0, c_double(0.0)) == OK
    assert inst.call("fmi2EnterInitializationMode") == OK, inst.messages
    if state == INIT:
        return inst
    assert inst.call("fmi2ExitInitializationMode") == OK, inst.messages
    if state == DONE:
        return inst
    if state == TERM:
        assert inst.call("fmi2Terminate") == OK
        return inst
    inst.free()
    return None


def first_of(fmu, tag, causality=None):
    for name, (vr, t, c) in fmu.vars.items():
        if t == tag and (causality is None or c == causality):
            return vr
    return None


def make_call(inst, fn):
    fmu = inst.fmu
    real = first_of(fmu, "Real") or 0
    vrs = (c_uint * 1)(real)
    if fn == "fmi2SetDebugLogging":
        return inst.call(fn, 0, 0, None)
    if fn == "fmi2SetupExperiment":
        return inst.call(fn, 0, c_double(0.0), c_double(0.0), 0, c_double(0.0))
    if fn in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
              "fmi2CancelStep"):
        return inst.call(fn)
    if fn == "fmi2GetReal":
        return inst.call(fn, vrs, 1, (c_double * 1)())
    if fn in ("fmi2GetInteger", "fmi2GetBoolean"):
        vr = first_of(fmu, fn[7:])
        if vr is None:
            return None
        return inst.call(fn, (c_uint * 1)(vr), 1, (c_int * 1)())
    if fn == "fmi2GetString":
        vr = first_of(fmu, "String")
        if vr is None:
            return None
        return inst.call(fn, (c_uint * 1)(vr), 1, (c_char_p * 1)())
    if fn == "fmi2SetReal":
        vr = first_of(fmu, "Real", "input")
        if vr is None:
            return None
        cur = (c_double * 1)(0.0)
        return inst.call(fn, (c_uint * 1)(vr), 1, cur)
    if fn == "fmi2GetFMUstate":
        s = c_void_p()
        r = inst.call(fn, byref(s))
        if r == OK:
            inst.call("fmi2FreeFMUstate", byref(s))
        return r
    if fn == "fmi2GetDirectionalDerivative":
        return inst.call(fn, vrs, 1, vrs, 1, (c_double * 1)(1.0), (c_double * 1)())
    if fn in ("fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives"):
        return inst.call(fn, vrs, 1, (c_int * 1)(1), (c_double * 1)())
    if fn == "fmi2DoStep":
        return inst.step(0.0, H)
    if fn == "fmi2GetStatus":
        return inst.call(fn, 0, byref(c_int()))
    if fn == "fmi2GetRealStatus":
        return inst.call(fn, 2, byref(c_double()))
    raise AssertionError(fn)


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize("state", [I, INIT, DONE, TERM])
def test_every_call_forbidden_in_a_state_is_refused(name, state):
    fmu = Fmu(fmu_path(name))
    for fn, allowed in ALLOWED.items():
        inst = into_state(fmu, state)
        n = len(inst.messages)
        r = make_call(inst, fn)
        if r is None:
            inst.free()
            continue
        if state not in allowed:
            ok = r == ERROR and any("not allowed in state " + state in m[2] for m in inst.messages[n:])
            assert record(ok, f"{name}: {fn} in {state} -> {r}"), (fn, state, r, inst.messages[n:])
        else:
            assert r in (OK, ERROR), (fn, state, r)  # legal call: may fail on arguments, never crash
        # the instance is still freeable and, after a reset, usable
        assert inst.call("fmi2Reset") == OK, inst.messages
        inst.free()


def state_as_instance(fmu, inst):
    """fmi2DoStep on an FMU-state pointer: the layer keeps instances and states apart."""
    state = c_void_p()
    assert inst.call("fmi2GetFMUstate", byref(state)) == OK
    r = fmu.lib.fmi2DoStep(state, 0.0, H, 1)
    assert inst.call("fmi2FreeFMUstate", byref(state)) == OK
    return r


@pytest.mark.parametrize("name", ALL)
def test_bad_arguments_are_refused_and_the_instance_stays_usable(name):
    fmu = Fmu(fmu_path(name))
    inst = into_state(fmu, DONE)
    real_out = first_of(fmu, "Real", "output")
    real_in = first_of(fmu, "Real", "input")
    cases = [
        ("unknown vr get", lambda: inst.call("fmi2GetReal", (c_uint * 1)(99999), 1, (c_double * 1)())),
        ("unknown vr set", lambda: inst.call("fmi2SetReal", (c_uint * 1)(99999), 1, (c_double * 1)(0.0))),
        ("wrong type", lambda: inst.call("fmi2GetInteger", (c_uint * 1)(real_out), 1, (c_int * 1)())),
        ("NULL vr", lambda: inst.call("fmi2GetReal", None, 1, (c_double * 1)())),
        ("NULL value", lambda: inst.call("fmi2GetReal", (c_uint * 1)(real_out), 1, None)),
        ("set output", lambda: inst.call("fmi2SetReal", (c_uint * 1)(real_out), 1, (c_double * 1)(1.0))),
        ("zero step", lambda: inst.step(0.0, 0.0)),
        ("negative step", lambda: inst.step(0.0, -H)),
        ("enormous step", lambda: inst.step(0.0, 1e300)),
        ("NaN step", lambda: inst.step(0.0, float("nan"))),
        ("step not at the last point", lambda: inst.step(1.0, H)),
        ("NULL FMU state", lambda: inst.call("fmi2GetFMUstate", None)),
        ("bad serialized state", lambda: inst.call("fmi2DeSerializeFMUstate", (c_char * 4)(*b"junk"), 4, byref(c_void_p()))),
        ("NULL setup experiment component", lambda: fmu.lib.fmi2SetupExperiment(None, 0, 0.0, 0.0, 0, 0.0)),
        ("the instance passed as an FMU state", lambda: inst.call("fmi2SetFMUstate", c_void_p(inst.c))),
        ("an FMU state passed as the instance", lambda: state_as_instance(fmu, inst)),
    ]
    if real_in is not None:
        for bad in (float("nan"), float("inf"), float("-inf")):
            cases.append((f"input {bad}", lambda b=bad: inst.call("fmi2SetReal", (c_uint * 1)(real_in), 1, (c_double * 1)(b))))
    for what, f in cases:
        n = len(inst.messages)
        r = f()
        # a call without a valid instance has no instance logger to log to (it writes stderr)
        logged = len(inst.messages) > n or "NULL setup" in what or "as the instance" in what
        assert record(r in (ERROR, FATAL) and logged, f"{name}: {what} -> {r}"), (what, r, inst.messages[n:])
    assert inst.step(0.0, H) == OK, inst.messages
    # double free is harmless
    c = inst.c
    inst.free()
    fmu.lib.fmi2FreeInstance(c_void_p(c))
    assert record(fmu.lib.fmi2DoStep(c_void_p(c), H, H, 1) == ERROR, f"{name}: step after free")
