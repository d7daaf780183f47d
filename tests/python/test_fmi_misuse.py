"""FMI misuse suite for every FMU of the suite, through a ctypes host that is not ours.

The allowed-states table below is transcribed from the FMI 2.0.4 standard (section 4.2.4,
co-simulation state machine), independently of the Rust masks in fmus/fmi/src/state_machine.rs.
Every state-dependent call is made in every reachable state; where the standard forbids it the
FMU must answer fmi2Error (fmi2Fatal where the instance is fatal) with a log message, and the
instance must stay usable: after the whole sweep it is reset and simulated normally.
"""
import json
import os
import re
import uuid
import xml.etree.ElementTree as ET
from ctypes import byref, c_char, c_char_p, c_double, c_int, c_size_t, c_uint, c_void_p

import pytest

from conftest import ALL_FMUS, FMU_DIR, ROOT, SUITE, fmu_path
from fatal_state import answered_fatal
from fmi_host import DISCARD, ERROR, FATAL, FMI2_FUNCTIONS, OK, Fmu

H = 1.0 / 1024
ALL = ALL_FMUS

I, INIT, DONE, FAILED, CANCELED, TERM, ERR, FATAL_STATE = (
    "instantiated", "initializationMode", "stepComplete", "stepFailed", "stepCanceled",
    "terminated", "error", "fatal")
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

# this process's figures; under pytest-xdist every worker has its own (its part of the cases) in
# its own file, which scripts/reliability-report adds up over the workers of the latest run
REPORT = {"run": os.environ.get("PYTEST_XDIST_TESTRUNUID") or uuid.uuid4().hex,
          "cases": 0, "handled": 0, "failures": []}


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
    worker = os.environ.get("PYTEST_XDIST_WORKER", "main")
    (out / f"fmi_misuse.{worker}.json").write_text(json.dumps(REPORT, indent=1))


def into_state(fmu, state):
    """A fresh instance brought into `state` (None if that state is unreachable here)."""
    inst = fmu.instantiate("misuse")
    assert inst.c, inst.messages
    if state == I:
        return inst
    # the oscillator's test faults at t = 0: a model error (error), fmi2Fatal (fatal) and
    # fmi2Discard (stepFailed) from fmi2DoStep
    fault = {ERR: "fail_at", FATAL_STATE: "fatal_at", FAILED: "discard_at"}.get(state)
    if fault:
        assert inst.set(fault, 0.0) == OK, inst.messages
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
    if fault:
        want = {ERR: ERROR, FATAL_STATE: FATAL, FAILED: DISCARD}[state]
        assert inst.step(0.0, H) == want and fault in inst.last_message(), inst.messages
        return inst
    inst.free()
    return None


# Legal calls that an FMU refuses today, with the message it gives: defects, not rules. Each
# entry is checked to still fail exactly so, and is recorded as a failure in the reliability
# report. None today (fmi2GetFMUstate before initialization, refused by the structure and the
# plant in earlier versions, now saves the state of a model not built yet).
KNOWN_REFUSALS = {}


def declared_unsupported(fmu):
    """The calls whose capability flags (<CoSimulation> in modelDescription.xml) say the FMU
    does not provide them: there fmi2Error with a reason is the right answer to a legal call."""
    cs = ET.parse(os.path.join(fmu.dir, "modelDescription.xml")).getroot().find("CoSimulation")
    flag = lambda k: cs.get(k, "false") == "true"  # noqa: E731
    out = set()
    if not flag("providesDirectionalDerivative"):
        out.add("fmi2GetDirectionalDerivative")
    if not flag("canInterpolateInputs"):
        out.add("fmi2SetRealInputDerivatives")
    if int(cs.get("maxOutputDerivativeOrder", "0")) < 1:
        out.add("fmi2GetRealOutputDerivatives")
    if not flag("canGetAndSetFMUstate"):
        out.add("fmi2GetFMUstate")
    return out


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


def no_variable_for(fmu):
    """The calls of ALLOWED that make_call cannot make on this FMU, from its modelDescription.xml:
    a getter of a type the FMU declares no variable of, fmi2SetReal where it has no Real input.
    Such a call x state pair has no result: there is no value reference to pass it, so it is
    skipped in every state (the structure has no Integer and no Boolean variable, the controller
    no Integer one: 2 x 4 + 1 x 4 = 12 pairs of the sweep today)."""
    tags = {t for (_, t, _) in fmu.vars.values()}
    out = {f"fmi2Get{t}" for t in ("Integer", "Boolean", "String") if t not in tags}
    if not any(t == "Real" and c == "input" for (_, t, c) in fmu.vars.values()):
        out.add("fmi2SetReal")
    return out


# the error, fatal and stepFailed states are reached through the oscillator's test faults in
# fmi2DoStep (fail_at, fatal_at, discard_at); the layer that answers is the same in every FMU.
# stepCanceled is unreachable: no FMU returns fmi2Pending (the fmi2 crate's state-machine test
# covers that column of the table).
SWEEP = [(n, s) for n in ALL for s in (I, INIT, DONE, TERM)] + [("oscillator", s) for s in (ERR, FAILED, FATAL_STATE)]


@pytest.mark.parametrize("name,state", SWEEP)
def test_every_call_forbidden_in_a_state_is_refused(name, state):
    fmu = Fmu(fmu_path(name))
    skipped = []
    for fn, allowed in ALLOWED.items():
        inst = into_state(fmu, state)
        n = len(inst.messages)
        r = make_call(inst, fn)
        if r is None:
            skipped.append(fn)
            inst.free()
            continue
        if state == FATAL_STATE:
            # FMI 2.0: after fmi2Fatal no function may be called; each answers fmi2Fatal
            ok = r == FATAL and any("the instance is in the fatal state" in m[2] for m in inst.messages[n:])
            assert record(ok, f"{name}: {fn} in {state} -> {r}"), (fn, state, r, inst.messages[n:])
            assert inst.call("fmi2Reset") == FATAL, inst.messages
            inst.free()
            continue
        if state not in allowed:
            ok = r == ERROR and any("not allowed in state " + state in m[2] for m in inst.messages[n:])
            assert record(ok, f"{name}: {fn} in {state} -> {r}"), (fn, state, r, inst.messages[n:])
        elif fn in declared_unsupported(fmu):
            # legal, but the capability flags say the FMU does not provide it
            ok = r == ERROR and "is not supported" in inst.last_message()
            assert record(ok, f"{name}: {fn} in {state} -> {r}"), (fn, state, r, inst.messages[n:])
        elif (name, fn, state) in KNOWN_REFUSALS:
            # a defect on record (see KNOWN_REFUSALS): fails as soon as the answer changes
            ok = r == ERROR and KNOWN_REFUSALS[name, fn, state] in inst.last_message()
            record(False, f"{name}: {fn} in {state} -> {r} (known defect)")
            assert ok, (fn, state, r, inst.messages[n:], "fixed? remove it from KNOWN_REFUSALS")
        else:
            # legal, with good arguments: it must succeed
            assert record(r == OK, f"{name}: {fn} in {state} -> {r}"), (fn, state, r, inst.messages[n:])
        # the instance is still freeable and, after a reset, usable
        assert inst.call("fmi2Reset") == OK, inst.messages
        inst.free()
    # only the calls this FMU has no variable for went unmade (see no_variable_for)
    want = sorted(no_variable_for(fmu) & set(ALLOWED))
    assert sorted(skipped) == want, f"{len(skipped)} calls skipped, {len(want)} expected"


def state_as_instance(fmu, inst):
    """fmi2DoStep on an FMU-state pointer: the layer keeps instances and states apart."""
    state = c_void_p()
    assert inst.call("fmi2GetFMUstate", byref(state)) == OK
    r = fmu.lib.fmi2DoStep(state, 0.0, H, 1)
    assert inst.call("fmi2FreeFMUstate", byref(state)) == OK
    return r


def state_of(inst):
    """The instance's state as its state machine has it, without changing it:
    fmi2EnterInitializationMode is allowed in instantiated only, and refused in every other
    state with a message that names the state (a refusal leaves the state as it is)."""
    n = len(inst.messages)
    r = inst.call("fmi2EnterInitializationMode")
    if r == OK:
        return I
    if r == FATAL:
        return FATAL_STATE
    said = re.findall(r"fmi2EnterInitializationMode is not allowed in state (\w+)",
                      " ".join(m[2] for m in inst.messages[n:] if m[0] == ERROR))
    return said[0] if r == ERROR and len(said) == 1 else None


def last_time(inst):
    """fmi2GetRealStatus(fmi2LastSuccessfulTime)."""
    when = c_double()
    assert inst.call("fmi2GetRealStatus", 2, byref(when)) == OK, inst.messages
    return when.value


# what a host that passes a pointer that is no instance of this FMU reads on stderr (there is no
# instance, so no logger to log to)
NO_INSTANCE = "the component pointer is NULL, freed or not an instance of this FMU"


@pytest.mark.parametrize("name", ALL)
def test_bad_arguments_are_refused_and_the_instance_stays_usable(name, capfd):
    fmu = Fmu(fmu_path(name))
    inst = into_state(fmu, DONE)
    real_out = first_of(fmu, "Real", "output")
    real_in = first_of(fmu, "Real", "input")
    name_of = {vr: k for k, (vr, t, c) in fmu.vars.items() if t == "Real"}
    out_name = name_of[real_out]
    step_size = "must be positive, finite, at most 3600 s"
    # (what, the function that refuses, what its error message says, the call); the message
    # starts with the function's name
    cases = [
        ("unknown vr get", "fmi2GetReal", "unknown value reference 99999",
         lambda: inst.call("fmi2GetReal", (c_uint * 1)(99999), 1, (c_double * 1)())),
        ("unknown vr set", "fmi2SetReal", "unknown value reference 99999",
         lambda: inst.call("fmi2SetReal", (c_uint * 1)(99999), 1, (c_double * 1)(0.0))),
        ("wrong type", "fmi2GetInteger", f'value reference {real_out} ("{out_name}") is Real, not Integer',
         lambda: inst.call("fmi2GetInteger", (c_uint * 1)(real_out), 1, (c_int * 1)())),
        ("NULL vr", "fmi2GetReal", "vr or value is NULL",
         lambda: inst.call("fmi2GetReal", None, 1, (c_double * 1)())),
        ("NULL value", "fmi2GetReal", "vr or value is NULL",
         lambda: inst.call("fmi2GetReal", (c_uint * 1)(real_out), 1, None)),
        # this one names the state too
        ("set output", "fmi2SetReal", f'cannot set "{out_name}" (value reference {real_out}) in state {DONE}: it is an output',
         lambda: inst.call("fmi2SetReal", (c_uint * 1)(real_out), 1, (c_double * 1)(1.0))),
        ("zero step", "fmi2DoStep", f"communicationStepSize 0 {step_size}", lambda: inst.step(0.0, 0.0)),
        ("negative step", "fmi2DoStep", f"communicationStepSize {-H} {step_size}", lambda: inst.step(0.0, -H)),
        ("enormous step", "fmi2DoStep", step_size, lambda: inst.step(0.0, 1e300)),
        ("NaN step", "fmi2DoStep", f"communicationStepSize NaN {step_size}", lambda: inst.step(0.0, float("nan"))),
        ("step not at the last point", "fmi2DoStep", "currentCommunicationPoint 1 is not the last communication point 0",
         lambda: inst.step(1.0, H)),
        ("NULL FMU state", "fmi2GetFMUstate", "FMUstate is NULL", lambda: inst.call("fmi2GetFMUstate", None)),
        ("bad serialized state", "fmi2DeSerializeFMUstate", "the bytes are not a serialized marths FMU state",
         lambda: inst.call("fmi2DeSerializeFMUstate", (c_char * 4)(*b"junk"), 4, byref(c_void_p()))),
        ("NULL setup experiment component", "fmi2SetupExperiment", NO_INSTANCE,
         lambda: fmu.lib.fmi2SetupExperiment(None, 0, 0.0, 0.0, 0, 0.0)),
        ("the instance passed as an FMU state", "fmi2SetFMUstate", "the FMU state is NULL, freed or not made by this FMU",
         lambda: inst.call("fmi2SetFMUstate", c_void_p(inst.c))),
        ("an FMU state passed as the instance", "fmi2DoStep", NO_INSTANCE, lambda: state_as_instance(fmu, inst)),
    ]
    if real_in is not None:
        for bad, text in ((float("nan"), "NaN"), (float("inf"), "inf"), (float("-inf"), "-inf")):
            cases.append((f"input {bad}", "fmi2SetReal", f'{text} for "{name_of[real_in]}" rejected: values must be finite',
                          lambda b=bad: inst.call("fmi2SetReal", (c_uint * 1)(real_in), 1, (c_double * 1)(b))))
    for what, fn, says, f in cases:
        n = len(inst.messages)
        capfd.readouterr()
        r = f()
        if says == NO_INSTANCE:
            # without a valid instance there is no instance logger: the layer writes stderr
            told = [line for line in capfd.readouterr().err.splitlines() if line.startswith(fn + ": ")]
        else:
            told = [m[2] for m in inst.messages[n:] if m[0] == ERROR and m[2].startswith(fn + ": ")]
        # a refused argument changes nothing: still stepComplete at the same time (FMI 2.0
        # allows reset or free after fmi2Error; this layer keeps the instance usable)
        state = state_of(inst)
        ok = r == ERROR and any(says in m for m in told) and state == DONE and last_time(inst) == 0.0
        assert record(ok, f"{name}: {what} -> {r}"), (what, r, state, told, inst.messages[n:])
    assert inst.step(0.0, H) == OK, inst.messages
    # double free is harmless
    c = inst.c
    inst.free()
    fmu.lib.fmi2FreeInstance(c_void_p(c))
    capfd.readouterr()
    refused = fmu.lib.fmi2DoStep(c_void_p(c), H, H, 1) == ERROR
    told = capfd.readouterr().err
    assert record(refused and f"fmi2DoStep: {NO_INSTANCE}" in told, f"{name}: step after free"), told


def test_a_state_of_one_fmu_is_refused_by_another():
    """An FMU state is only good for the FMU that made it: its pointer (not in the other
    library's registry) and its serialized bytes (another GUID) are both refused."""
    a = into_state(Fmu(fmu_path("controller")), DONE)
    b = into_state(Fmu(fmu_path("oscillator")), DONE)
    state = c_void_p()
    assert a.call("fmi2GetFMUstate", byref(state)) == OK, a.messages
    assert b.call("fmi2SetFMUstate", state) == ERROR
    assert "the FMU state is NULL, freed or not made by this FMU" in b.last_message(), b.messages
    size = c_size_t()
    assert a.call("fmi2SerializedFMUstateSize", state, byref(size)) == OK
    buf = (c_char * size.value)()
    assert a.call("fmi2SerializeFMUstate", state, buf, size) == OK
    other = c_void_p()
    assert b.call("fmi2DeSerializeFMUstate", buf, size, byref(other)) == ERROR
    assert "the state belongs to another FMU (GUID differs)" in b.last_message(), b.messages
    assert not other.value
    # both instances go on
    assert a.call("fmi2FreeFMUstate", byref(state)) == OK
    assert a.step(0.0, H) == OK and b.step(0.0, H) == OK
    a.free()
    b.free()


# the loop's FMUs of the one list whose model is built at initialization from the start time
# (the sample clocks of the structure and the plant; the controller's too)
@pytest.mark.parametrize("name", SUITE)
def test_a_state_got_before_initialization_takes_an_instance_back_to_instantiated(name):
    """FMI 2.0 allows fmi2GetFMUstate in the instantiated state; set into an instance that has
    run, that state is the instantiated one again: fmi2DoStep refused, initialization and a
    step work."""
    fmu = Fmu(fmu_path(name))
    inst = into_state(fmu, I)
    state = c_void_p()
    assert inst.call("fmi2GetFMUstate", byref(state)) == OK, inst.messages
    assert inst.call("fmi2SetupExperiment", 0, c_double(0.0), c_double(0.0), 0, c_double(0.0)) == OK
    assert inst.call("fmi2EnterInitializationMode") == OK and inst.call("fmi2ExitInitializationMode") == OK
    assert inst.step(0.0, H) == OK, inst.messages
    assert inst.call("fmi2SetFMUstate", state) == OK, inst.messages
    assert inst.step(H, H) == ERROR and "not allowed in state instantiated" in inst.last_message()
    assert inst.call("fmi2SetupExperiment", 0, c_double(0.0), c_double(0.0), 0, c_double(0.0)) == OK
    assert inst.call("fmi2EnterInitializationMode") == OK and inst.call("fmi2ExitInitializationMode") == OK
    assert inst.step(0.0, H) == OK, inst.messages
    assert inst.call("fmi2FreeFMUstate", byref(state)) == OK
    inst.free()


def test_a_discarded_step_leaves_the_instance_in_step_failed_at_the_last_good_time():
    """fmi2Discard from fmi2DoStep (FMI 2.0): the step is not taken, the instance is in
    stepFailed, fmi2GetStatus(fmi2DoStepStatus) says fmi2Discard, fmi2LastSuccessfulTime is the
    end of the last step taken, the outputs are those of that step, fmi2Terminate is allowed."""
    fmu = Fmu(fmu_path("oscillator"))
    inst = fmu.instantiate("discard")
    assert inst.set("discard_at", 2 * H) == OK
    assert inst.call("fmi2SetupExperiment", 0, c_double(0.0), c_double(0.0), 0, c_double(0.0)) == OK
    assert inst.call("fmi2EnterInitializationMode") == OK and inst.call("fmi2ExitInitializationMode") == OK
    assert inst.step(0.0, H) == OK and inst.step(H, H) == OK
    x = inst.get("x")
    assert inst.step(2 * H, H) == DISCARD and "discard_at" in inst.last_message(), inst.messages
    status, when = c_int(), c_double()
    assert inst.call("fmi2GetStatus", 0, byref(status)) == OK and status.value == DISCARD
    assert inst.call("fmi2GetRealStatus", 2, byref(when)) == OK and when.value == 2 * H
    assert inst.get("x") == x
    assert inst.step(2 * H, H) == ERROR and "not allowed in state stepFailed" in inst.last_message()
    assert inst.call("fmi2Terminate") == OK
    inst.free()


def every_call(inst, state, blob):
    """Every FMI 2.0 function that takes an instance (all of fmi_host.FMI2_FUNCTIONS but
    fmi2Instantiate, fmi2FreeInstance, fmi2GetVersion and fmi2GetTypesPlatform), each with good
    arguments: `state` a valid FMU-state pointer and `blob` its serialized bytes, both of a
    healthy instance of the same FMU. Yields (function, status, untouched) where `untouched`
    says whether the output arguments were left as they were (sentinels)."""
    fmu = inst.fmu
    vr = lambda tag: (c_uint * 1)(first_of(fmu, tag) or 0)  # noqa: E731
    sentinel = -12345.0
    out_d = (c_double * 1)(sentinel)
    yield "fmi2GetReal", inst.call("fmi2GetReal", vr("Real"), 1, out_d), out_d[0] == sentinel
    for t in ("Integer", "Boolean"):
        out_i = (c_int * 1)(-12345)
        yield f"fmi2Get{t}", inst.call(f"fmi2Get{t}", vr(t), 1, out_i), out_i[0] == -12345
    out_s = (c_char_p * 1)(b"sentinel")
    yield "fmi2GetString", inst.call("fmi2GetString", vr("String"), 1, out_s), out_s[0] == b"sentinel"
    real_in = (c_uint * 1)(first_of(fmu, "Real", "input") or first_of(fmu, "Real") or 0)
    yield "fmi2SetReal", inst.call("fmi2SetReal", real_in, 1, (c_double * 1)(0.0)), True
    for t in ("Integer", "Boolean"):
        yield f"fmi2Set{t}", inst.call(f"fmi2Set{t}", vr(t), 1, (c_int * 1)(0)), True
    yield "fmi2SetString", inst.call("fmi2SetString", vr("String"), 1, (c_char_p * 1)(b"x")), True
    yield "fmi2SetDebugLogging", inst.call("fmi2SetDebugLogging", 0, 0, None), True
    yield "fmi2SetupExperiment", inst.call("fmi2SetupExperiment", 0, c_double(0.0), c_double(0.0), 0,
                                           c_double(0.0)), True
    for fn in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2CancelStep"):
        yield fn, inst.call(fn), True
    got = c_void_p(None)
    yield "fmi2GetFMUstate", inst.call("fmi2GetFMUstate", byref(got)), got.value is None
    yield "fmi2SetFMUstate", inst.call("fmi2SetFMUstate", state), True
    keep = c_void_p(state.value)
    yield "fmi2FreeFMUstate", inst.call("fmi2FreeFMUstate", byref(keep)), keep.value == state.value
    size = c_size_t(12345)
    yield "fmi2SerializedFMUstateSize", inst.call("fmi2SerializedFMUstateSize", state, byref(size)), size.value == 12345
    buf = (c_char * len(blob))()
    yield "fmi2SerializeFMUstate", inst.call("fmi2SerializeFMUstate", state, buf, c_size_t(len(blob))), buf.raw == bytes(len(blob))
    made = c_void_p(None)
    yield "fmi2DeSerializeFMUstate", inst.call("fmi2DeSerializeFMUstate", (c_char * len(blob)).from_buffer_copy(blob),
                                               c_size_t(len(blob)), byref(made)), made.value is None
    out_d = (c_double * 1)(sentinel)
    yield "fmi2GetDirectionalDerivative", inst.call("fmi2GetDirectionalDerivative", vr("Real"), 1, vr("Real"), 1,
                                                    (c_double * 1)(1.0), out_d), out_d[0] == sentinel
    yield "fmi2SetRealInputDerivatives", inst.call("fmi2SetRealInputDerivatives", real_in, 1, (c_int * 1)(1),
                                                   (c_double * 1)(0.0)), True
    out_d = (c_double * 1)(sentinel)
    yield "fmi2GetRealOutputDerivatives", inst.call("fmi2GetRealOutputDerivatives", vr("Real"), 1, (c_int * 1)(1),
                                                    out_d), out_d[0] == sentinel
    yield "fmi2DoStep", inst.step(0.0, H), True
    out_i, out_d, out_s = c_int(-12345), c_double(sentinel), c_char_p(b"sentinel")
    yield "fmi2GetStatus", inst.call("fmi2GetStatus", 0, byref(out_i)), out_i.value == -12345
    yield "fmi2GetRealStatus", inst.call("fmi2GetRealStatus", 2, byref(out_d)), out_d.value == sentinel
    out_i = c_int(-12345)
    yield "fmi2GetIntegerStatus", inst.call("fmi2GetIntegerStatus", 0, byref(out_i)), out_i.value == -12345
    out_b = c_int(-12345)
    yield "fmi2GetBooleanStatus", inst.call("fmi2GetBooleanStatus", 4, byref(out_b)), out_b.value == -12345
    yield "fmi2GetStringStatus", inst.call("fmi2GetStringStatus", 3, byref(out_s)), out_s.value == b"sentinel"
    yield "fmi2Reset", inst.call("fmi2Reset"), True


def test_every_call_in_the_fatal_state_answers_fatal_and_the_instance_stays_fatal():
    """FMI 2.0 (2.1.3, fmi2Fatal): once an instance is fatal no function but fmi2FreeInstance may
    be called. The whole sweep of every function that takes an instance (30, the state and
    status functions the table sweep above does not make among them), twice over on one fatal
    instance: each call answers fmi2Fatal, logs "<function>: the instance is in the fatal state"
    as an fmi2Fatal message, writes none of its outputs (nor frees or makes a state), and so
    does a call with bad arguments (NULL, an unknown value reference); after the sweep the
    instance is still fatal and is freed; a fresh instance of the FMU then runs."""
    fmu = Fmu(fmu_path("oscillator"))
    healthy = into_state(fmu, DONE)
    assert healthy.step(0.0, H) == OK, healthy.messages
    state, size = c_void_p(), c_size_t()
    assert healthy.call("fmi2GetFMUstate", byref(state)) == OK, healthy.messages
    assert healthy.call("fmi2SerializedFMUstateSize", state, byref(size)) == OK
    buf = (c_char * size.value)()
    assert healthy.call("fmi2SerializeFMUstate", state, buf, size) == OK
    blob = buf.raw
    inst = into_state(fmu, FATAL_STATE)
    made = []
    for sweep in range(2):
        calls = every_call(inst, state, blob)
        while True:
            n = len(inst.messages)
            try:
                fn, r, untouched = next(calls)  # makes the call
            except StopIteration:
                break
            new = inst.messages[n:]
            ok = untouched and answered_fatal(fn, r, new, FATAL)
            assert record(ok, f"oscillator: {fn} in fatal (sequence, sweep {sweep + 1}) -> {r}"), \
                (sweep, fn, r, untouched, inst.messages[-3:])
            made.append(fn)
    assert len(made) == 2 * 30 and len(set(made)) == 30, sorted(set(made))
    # bad arguments too: fatal before any argument is read
    real = (c_uint * 1)(first_of(fmu, "Real"))
    for what, fn, call in (
            ("NULL vr", "fmi2GetReal", lambda: inst.call("fmi2GetReal", None, 1, (c_double * 1)())),
            ("NULL value", "fmi2SetReal", lambda: inst.call("fmi2SetReal", real, 1, None)),
            ("unknown vr", "fmi2GetReal", lambda: inst.call("fmi2GetReal", (c_uint * 1)(99999), 1, (c_double * 1)()))):
        n = len(inst.messages)
        r = call()
        new = inst.messages[n:]
        ok = answered_fatal(fn, r, new, FATAL)
        assert record(ok, f"oscillator: {fn} ({what}) in fatal -> {r}"), (what, r, new)
    assert set(made) == set(FMI2_FUNCTIONS) - {"fmi2Instantiate", "fmi2FreeInstance", "fmi2GetVersion",
                                                "fmi2GetTypesPlatform"}
    assert state_of(inst) == FATAL_STATE
    inst.free()
    # the healthy instance's state was neither freed nor changed by the fatal one's calls
    assert healthy.call("fmi2SetFMUstate", state) == OK and healthy.call("fmi2FreeFMUstate", byref(state)) == OK
    assert healthy.step(H, H) == OK, healthy.messages
    healthy.free()
    fresh = fmu.instantiate("after fatal")
    fresh.init()
    assert fresh.step(0.0, H) == OK, fresh.messages
    fresh.free()


def test_the_error_state_answers_the_table_through_a_whole_sweep_on_one_instance():
    """The table sweep above makes each call on a fresh instance; here every call of it in turn
    on one instance in the error state (FMI 2.0: after fmi2Error from fmi2DoStep), twice over:
    each gives the table's answer (the legal ones fmi2OK or, where the capability flags say the
    FMU does not provide them, fmi2Error "is not supported"; the others fmi2Error "not allowed
    in state error"), so no call moves the instance out of error, which the end confirms."""
    fmu = Fmu(fmu_path("oscillator"))
    inst = into_state(fmu, ERR)
    unsupported = declared_unsupported(fmu)
    made = 0
    for sweep in range(2):
        for fn, allowed in ALLOWED.items():
            n = len(inst.messages)
            r = make_call(inst, fn)
            assert r is not None, fn
            said = [m[2] for m in inst.messages[n:] if m[0] == ERROR]
            if ERR not in allowed:
                ok = r == ERROR and any(f"not allowed in state {ERR}" in m for m in said)
            elif fn in unsupported:
                ok = r == ERROR and any("is not supported" in m for m in said)
            else:
                ok = r == OK
            assert record(ok, f"oscillator: {fn} in error (sequence, sweep {sweep + 1}) -> {r}"), (sweep, fn, r, said)
            made += 1
            assert state_of(inst) == ERR, (sweep, fn, "left the error state")
    assert made == 2 * len(ALLOWED)
    assert inst.call("fmi2Reset") == OK and state_of(inst) == I
    inst.free()
