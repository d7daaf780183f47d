"""FMI 3.0 misuse suite for every FMI 3.0 FMU of the suite, through a ctypes host that is not
ours (fmi3_host.py, after the FMI 3.0 headers).

The allowed-states table below is transcribed from the FMI 3.0 standard (section 2.3, the
"Allowed Function Calls" of the common states Instantiated, Initialization Mode, Terminated and
the super states FMU State Setable and Initialized; section 4.2, Step Mode), for a
Co-Simulation FMU without Event Mode (hasEventMode = false): independently of the Rust masks in
fmus/fmi/src/fmi3/state_machine.rs. Every state-dependent call is made in every reachable
state; where the standard forbids it the FMU must answer fmi3Error (fmi3Fatal where the
instance is fatal) with a log message, and the instance must stay usable: after each call it is
reset and, at the end, simulated normally. After fmi3Error from a model the standard puts the
FMU in Terminated, so the error state allows what Terminated allows.
"""
import ctypes
import os
import re
import xml.etree.ElementTree as ET
from ctypes import byref, c_bool, c_char_p, c_double, c_int32, c_size_t, c_uint8, c_uint32, c_void_p

import pytest

from conftest import ALL_FMUS3, fmu3_path
from fatal_state import answered_fatal
from fmi3_host import DISCARD, ERROR, FATAL, FMI3_FUNCTIONS, OK, Fmu3

H = 1.0 / 1024

I, INIT, STEP, TERM, ERR, FATAL_STATE = (
    "Instantiated", "Initialization Mode", "Step Mode", "Terminated", "error", "fatal")
SETABLE = {I, INIT, STEP, TERM, ERR}
GET_STATES = {INIT, STEP, TERM, ERR}
SET_STATES = {I, INIT, STEP}
ALLOWED = {
    "fmi3SetDebugLogging": SETABLE,
    "fmi3EnterInitializationMode": {I},
    "fmi3ExitInitializationMode": {INIT},
    # super state Initialized: after fmi3ExitInitializationMode, until fmi3Terminate
    "fmi3Terminate": {STEP},
    "fmi3GetFloat64": GET_STATES,
    "fmi3GetInt32": GET_STATES,
    "fmi3GetBoolean": GET_STATES,
    "fmi3GetString": GET_STATES,
    "fmi3GetBinary": GET_STATES,
    "fmi3SetFloat64": SET_STATES,
    "fmi3GetFMUState": SETABLE,
    "fmi3DoStep": {STEP},
    # fmi3EnterStepMode leaves Event Mode, which an FMU without Event Mode never enters
    "fmi3EnterStepMode": set(),
}
# what the error state is called in messages: Terminated (after the error)
NAME_IN_MESSAGES = {ERR: TERM}

# the functions a capability flag of <CoSimulation> (or the absence of <ModelExchange>,
# <ScheduledExecution>, Clocks, structural parameters) declares unsupported, with the flag
UNSUPPORTED = {
    "fmi3EnterEventMode": "hasEventMode",
    "fmi3GetDirectionalDerivative": "providesDirectionalDerivatives",
    "fmi3GetAdjointDerivative": "providesAdjointDerivatives",
    "fmi3GetOutputDerivatives": "maxOutputDerivativeOrder",
    "fmi3EvaluateDiscreteStates": "providesEvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates": "hasEventMode",
    "fmi3GetNumberOfVariableDependencies": "providesPerElementDependencies",
    "fmi3GetVariableDependencies": "providesPerElementDependencies",
    "fmi3EnterConfigurationMode": "structural parameters",
    "fmi3ExitConfigurationMode": "structural parameters",
    "fmi3SetTime": "Model Exchange",
    "fmi3GetContinuousStates": "Model Exchange",
    "fmi3GetNumberOfContinuousStates": "Model Exchange",
    "fmi3EnterContinuousTimeMode": "Model Exchange",
    "fmi3ActivateModelPartition": "Scheduled Execution",
    "fmi3GetIntervalDecimal": "Clocks",
    "fmi3SetShiftDecimal": "Clocks",
}


def flags(fmu):
    cs = fmu.cosim
    return {k: cs.get(k, "false") == "true" for k in (
        "hasEventMode", "providesDirectionalDerivatives", "providesAdjointDerivatives",
        "providesEvaluateDiscreteStates", "providesPerElementDependencies",
        "providesIntermediateUpdate", "canGetAndSetFMUState", "canSerializeFMUState")}


def into_state(fmu, state):
    """A fresh instance brought into `state`."""
    inst = fmu.instantiate("misuse")
    assert inst.c, inst.messages
    if state == I:
        return inst
    # the oscillator's test faults at t = 0: a model error (error) and fmi3Fatal (fatal)
    fault = {ERR: "fail_at", FATAL_STATE: "fatal_at"}.get(state)
    if fault:
        assert inst.set(fault, 0.0) == OK, inst.messages
    assert inst.enter_init(0.0) == OK, inst.messages
    if state == INIT:
        return inst
    assert inst.call("fmi3ExitInitializationMode") == OK, inst.messages
    if state == STEP:
        return inst
    if state == TERM:
        assert inst.call("fmi3Terminate") == OK, inst.messages
        return inst
    want = {ERR: ERROR, FATAL_STATE: FATAL}[state]
    s = inst.step(0.0, H)[0]
    assert s == want and fault in inst.last_message(), inst.messages
    return inst


def make_call(inst, fn):
    """`fn` with good arguments for this FMU (None where it has no variable for it)."""
    fmu = inst.fmu
    one = lambda vr: (c_uint32 * 1)(vr)  # noqa: E731
    if fn == "fmi3SetDebugLogging":
        return inst.call(fn, c_bool(False), c_size_t(0), None)
    if fn == "fmi3EnterInitializationMode":
        return inst.enter_init(0.0)
    if fn in ("fmi3ExitInitializationMode", "fmi3Terminate", "fmi3EnterStepMode",
              "fmi3EnterEventMode", "fmi3EnterConfigurationMode", "fmi3ExitConfigurationMode",
              "fmi3EvaluateDiscreteStates", "fmi3EnterContinuousTimeMode"):
        return inst.call(fn)
    types = {"fmi3GetFloat64": ("Float64", c_double), "fmi3GetInt32": ("Int32", c_int32),
             "fmi3GetBoolean": ("Boolean", c_bool), "fmi3GetString": ("String", c_char_p)}
    if fn in types:
        tag, ctype = types[fn]
        vr = fmu.first(tag)
        if vr is None:
            return None
        return inst.call(fn, one(vr), c_size_t(1), (ctype * 1)(), c_size_t(1))
    if fn == "fmi3GetBinary":
        vr = fmu.first("Binary")
        if vr is None:
            return None
        return inst.call(fn, one(vr), c_size_t(1), (c_size_t * 1)(), (c_void_p * 1)(), c_size_t(1))
    if fn == "fmi3SetFloat64":
        vr = fmu.first("Float64", "input")
        if vr is None:
            return None
        return inst.call(fn, one(vr), c_size_t(1), (c_double * 1)(0.0), c_size_t(1))
    if fn == "fmi3GetFMUState":
        s = c_void_p()
        r = inst.call(fn, byref(s))
        if r == OK:
            assert inst.call("fmi3FreeFMUState", byref(s)) == OK
        return r
    if fn == "fmi3DoStep":
        return inst.step(0.0, H)[0]
    vr = one(fmu.first("Float64") or 0)
    if fn in ("fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative"):
        return inst.call(fn, vr, c_size_t(1), vr, c_size_t(1), (c_double * 1)(1.0), c_size_t(1),
                         (c_double * 1)(), c_size_t(1))
    if fn == "fmi3GetOutputDerivatives":
        return inst.call(fn, vr, c_size_t(1), (c_int32 * 1)(1), (c_double * 1)(), c_size_t(1))
    if fn == "fmi3UpdateDiscreteStates":
        b = [c_bool() for _ in range(5)]
        return inst.call(fn, *[byref(x) for x in b], byref(c_double()))
    if fn == "fmi3GetNumberOfVariableDependencies":
        return inst.call(fn, c_uint32(0), byref(c_size_t()))
    if fn == "fmi3GetVariableDependencies":
        return inst.call(fn, c_uint32(0), (c_size_t * 1)(), (c_uint32 * 1)(), (c_size_t * 1)(),
                         (ctypes.c_int * 1)(), c_size_t(1))
    if fn == "fmi3SetTime":
        return inst.call(fn, c_double(0.0))
    if fn in ("fmi3GetContinuousStates",):
        return inst.call(fn, (c_double * 1)(), c_size_t(1))
    if fn == "fmi3GetNumberOfContinuousStates":
        return inst.call(fn, byref(c_size_t()))
    if fn == "fmi3ActivateModelPartition":
        return inst.call(fn, c_uint32(0), c_double(0.0))
    if fn == "fmi3GetIntervalDecimal":
        return inst.call(fn, vr, c_size_t(1), (c_double * 1)(), (ctypes.c_int * 1)())
    if fn == "fmi3SetShiftDecimal":
        return inst.call(fn, vr, c_size_t(1), (c_double * 1)(0.0))
    raise AssertionError(fn)


def test_the_library_exports_every_fmi3_function():
    for name in ALL_FMUS3:
        fmu = Fmu3(fmu3_path(name))
        missing = [f for f in FMI3_FUNCTIONS if not hasattr(fmu.lib, f)]
        assert not missing, (name, missing)
        assert fmu.lib.fmi3GetVersion() == b"3.0"
        # and the FMI 2.0 ones beside them: one binary serves both descriptions
        assert hasattr(fmu.lib, "fmi2Instantiate") and hasattr(fmu.lib, "fmi2DoStep")


def no_variable_for(fmu):
    """The calls of ALLOWED that make_call cannot make on this FMU, from the variables its
    modelDescription.xml declares: a getter of a type it has no variable of, fmi3SetFloat64
    where it has no Float64 input. Such a call x state pair has no result: there is no value
    reference to pass it, so it is skipped in every state (today the structure has no Int32,
    Boolean or Binary, the controller no Int32 or Binary, the tracker and the event tracker no
    Boolean and no Float64 input: 3 x 4 + 2 x 4 + 2 x 4 + 2 x 4 = 36 pairs of the sweep)."""
    declared = [(v.tag, v.get("causality", "local")) for v in fmu.root.find("ModelVariables")]
    tags = {t for t, _ in declared}
    out = {f"fmi3Get{t}" for t in ("Float64", "Int32", "Boolean", "String", "Binary") if t not in tags}
    if ("Float64", "input") not in declared:
        out.add("fmi3SetFloat64")
    return out


SWEEP = [(n, s) for n in ALL_FMUS3 for s in (I, INIT, STEP, TERM)] + [
    ("oscillator", s) for s in (ERR, FATAL_STATE)]


@pytest.mark.parametrize("name,state", SWEEP)
def test_every_call_forbidden_in_a_state_is_refused(name, state):
    fmu = Fmu3(fmu3_path(name))
    f = flags(fmu)
    assert not f["hasEventMode"] and not f["providesIntermediateUpdate"]
    assert f["canGetAndSetFMUState"] and f["canSerializeFMUState"]
    calls = list(ALLOWED) + list(UNSUPPORTED)
    skipped = []
    for fn in calls:
        inst = into_state(fmu, state)
        n = len(inst.messages)
        r = make_call(inst, fn)
        if r is None:
            skipped.append(fn)
            inst.free()
            continue
        new = [m[2] for m in inst.messages[n:]]
        if state == FATAL_STATE:
            # after fmi3Fatal only fmi3FreeInstance may be called; each call answers fmi3Fatal
            assert r == FATAL and any("the instance is in the fatal state" in m for m in new), (fn, r, new)
            assert inst.call("fmi3Reset") == FATAL, inst.messages
            inst.free()
            continue
        if fn in UNSUPPORTED:
            # never provided: fmi3Error in every state, naming the capability
            assert r == ERROR and any("is not supported" in m and UNSUPPORTED[fn] in m for m in new), (fn, state, r, new)
        elif state not in ALLOWED[fn]:
            where = NAME_IN_MESSAGES.get(state, state)
            if fn == "fmi3EnterStepMode":
                assert r == ERROR and any("hasEventMode" in m for m in new), (fn, state, r, new)
            else:
                assert r == ERROR and any(f"not allowed in state {where}" in m for m in new), (fn, state, r, new)
        else:
            # legal, with good arguments: it must succeed
            assert r == OK, (fn, state, r, new)
        # the instance is still usable: reset (allowed in every state) and simulate
        assert inst.call("fmi3Reset") == OK, inst.messages
        inst.free()
    # only the calls this FMU has no variable for went unmade (see no_variable_for)
    want = sorted(no_variable_for(fmu) & set(calls))
    assert sorted(skipped) == want, f"{len(skipped)} calls skipped, {len(want)} expected"
    inst = fmu.instantiate("after the sweep")
    inst.init()
    for k in range(3):
        assert inst.step(k * H, H) == (OK, False, False, False, (k + 1) * H), inst.messages
    inst.free()


def binary_call(inst, fn, vr, sizes, ptrs, n_values=1):
    return inst.call(fn, (c_uint32 * 1)(vr), c_size_t(1), sizes, ptrs, c_size_t(n_values))


def state_as_instance(fmu, inst):
    """fmi3DoStep on an FMU-state pointer: the layer keeps instances and states apart."""
    state = c_void_p()
    assert inst.call("fmi3GetFMUState", byref(state)) == OK
    e, t, er, last = c_bool(), c_bool(), c_bool(), c_double()
    r = fmu.lib.fmi3DoStep(state, 0.0, H, True, byref(e), byref(t), byref(er), byref(last))
    assert inst.call("fmi3FreeFMUState", byref(state)) == OK
    return r


def state_of(inst):
    """The instance's state as its state machine has it, without changing it:
    fmi3EnterInitializationMode is allowed in Instantiated only, and refused in every other
    state with a message that names the state (a refusal leaves the state as it is)."""
    n = len(inst.messages)
    r = inst.enter_init(0.0)
    if r == OK:
        return I
    if r == FATAL:
        return FATAL_STATE
    said = re.findall(r"fmi3EnterInitializationMode is not allowed in state ([A-Za-z ]+?) \(",
                      " ".join(m[2] for m in inst.messages[n:] if m[0] == ERROR))
    return said[0] if r == ERROR and len(said) == 1 else None


# what a host that passes a pointer that is no instance of this FMU reads on stderr (there is no
# instance, so no logger to log to)
NO_INSTANCE = "the component pointer is NULL, freed or not an instance of this FMU"


@pytest.mark.parametrize("name", ALL_FMUS3)
def test_bad_arguments_are_refused_and_the_instance_stays_usable(name, capfd):
    fmu = Fmu3(fmu3_path(name))
    # instantiation: a wrong token, eventModeUsed, intermediate variables; NULL, not a crash
    bad = fmu.instantiate("bad token", token="{00000000-0000-0000-0000-000000000000}")
    assert not bad.c and "instantiationToken" in bad.last_message(), bad.messages
    bad = fmu.instantiate("event mode", event_mode_used=True)
    assert not bad.c and "eventModeUsed" in bad.last_message(), bad.messages
    bad = fmu.instantiate("intermediate", required=(0,))
    assert not bad.c and "providesIntermediateUpdate" in bad.last_message(), bad.messages
    for other in ("fmi3InstantiateModelExchange",):
        msgs = []
        log = fmu.lib.fmi3InstantiateModelExchange.argtypes[-1](lambda e, s, c, m: msgs.append(m.decode()))
        p = fmu.lib.fmi3InstantiateModelExchange(b"me", fmu.token.encode(), None, False, True, None, log)
        assert not p and any("Co-Simulation only" in m for m in msgs), msgs

    inst = into_state(fmu, STEP)
    out = fmu.first("Float64", "output")
    inp = fmu.first("Float64", "input")
    name_of = {vr: k for k, (vr, *_) in fmu.vars.items()}
    one = lambda vr: (c_uint32 * 1)(vr)  # noqa: E731
    step_size = "must be positive, finite, at most 3600 s"
    scalar = "every variable of this FMU is a scalar, so they must be equal"
    # (what, the function that refuses, what its error message says, the call); the message
    # starts with the function's name
    cases = [
        ("unknown vr get", "fmi3GetFloat64", "unknown value reference 99999",
         lambda: inst.call("fmi3GetFloat64", one(99999), c_size_t(1), (c_double * 1)(), c_size_t(1))),
        ("unknown vr set", "fmi3SetFloat64", "unknown value reference 99999",
         lambda: inst.call("fmi3SetFloat64", one(99999), c_size_t(1), (c_double * 1)(0.0), c_size_t(1))),
        ("wrong type", "fmi3GetInt32", f'value reference {out} ("{name_of[out]}") is Real, not Integer',
         lambda: inst.call("fmi3GetInt32", one(out), c_size_t(1), (c_int32 * 1)(), c_size_t(1))),
        ("a type the FMU has none of", "fmi3GetInt64", "this FMU has no Int64 variables",
         lambda: inst.call("fmi3GetInt64", one(out), c_size_t(1), (ctypes.c_int64 * 1)(), c_size_t(1))),
        ("nValues differs from nValueReferences", "fmi3GetFloat64", f"nValues = 2 but nValueReferences = 1; {scalar}",
         lambda: inst.call("fmi3GetFloat64", one(out), c_size_t(1), (c_double * 2)(), c_size_t(2))),
        ("NULL vr", "fmi3GetFloat64", "vr or value is NULL",
         lambda: inst.call("fmi3GetFloat64", None, c_size_t(1), (c_double * 1)(), c_size_t(1))),
        ("NULL value", "fmi3GetFloat64", "vr or value is NULL",
         lambda: inst.call("fmi3GetFloat64", one(out), c_size_t(1), None, c_size_t(1))),
        # this one names the state too
        ("set output", "fmi3SetFloat64", f'cannot set "{name_of[out]}" (value reference {out}) in state {STEP}: it is an output',
         lambda: inst.call("fmi3SetFloat64", one(out), c_size_t(1), (c_double * 1)(1.0), c_size_t(1))),
        ("zero step", "fmi3DoStep", f"communicationStepSize 0 {step_size}", lambda: inst.step(0.0, 0.0)[0]),
        ("negative step", "fmi3DoStep", f"communicationStepSize {-H} {step_size}", lambda: inst.step(0.0, -H)[0]),
        ("enormous step", "fmi3DoStep", step_size, lambda: inst.step(0.0, 1e300)[0]),
        ("NaN step", "fmi3DoStep", f"communicationStepSize NaN {step_size}", lambda: inst.step(0.0, float("nan"))[0]),
        ("step not at the last point", "fmi3DoStep", "currentCommunicationPoint 1 is not the last communication point 0",
         lambda: inst.step(1.0, H)[0]),
        ("NULL lastSuccessfulTime", "fmi3DoStep", "lastSuccessfulTime must not be NULL",
         lambda: fmu.lib.fmi3DoStep(inst.c, 0.0, H, True, byref(c_bool()), byref(c_bool()), byref(c_bool()), None)),
        ("NULL FMU state", "fmi3GetFMUState", "FMUstate is NULL", lambda: inst.call("fmi3GetFMUState", None)),
        ("bad serialized state", "fmi3DeserializeFMUState", "the bytes are not a serialized marths FMU state",
         lambda: inst.call("fmi3DeserializeFMUState", (c_uint8 * 4)(*b"junk"), c_size_t(4), byref(c_void_p()))),
        ("the instance passed as an FMU state", "fmi3SetFMUState", "the FMU state is NULL, freed or not made by this FMU",
         lambda: inst.call("fmi3SetFMUState", c_void_p(inst.c))),
        ("an FMU state passed as the instance", "fmi3DoStep", NO_INSTANCE, lambda: state_as_instance(fmu, inst)),
        ("NULL instance", "fmi3EnterInitializationMode", NO_INSTANCE,
         lambda: fmu.lib.fmi3EnterInitializationMode(None, False, 0.0, 0.0, False, 0.0)),
        ("an FMI 3.0 instance to an FMI 2.0 function", "fmi2Terminate",
         "this instance was made by fmi3Instantiate*; drive it with the FMI 3.0 functions",
         lambda: fmu.lib.fmi2Terminate(c_void_p(inst.c))),
    ]
    if inp is not None:
        for v, text in ((float("nan"), "NaN"), (float("inf"), "inf")):
            cases.append((f"input {v}", "fmi3SetFloat64", f'{text} for "{name_of[inp]}" rejected: values must be finite',
                          lambda v=v: inst.call("fmi3SetFloat64", one(inp), c_size_t(1), (c_double * 1)(v), c_size_t(1))))
    blob = fmu.first("Binary", "input")
    if blob is not None:
        declared = next(v for v in fmu.root.find("ModelVariables")
                        if v.get("name") and int(v.get("valueReference")) == blob).get("maxSize")
        # a Binary without maxSize (the tracker's frame: its size follows the camera) has no
        # length to exceed
        max_size = int(declared) if declared is not None else None
        big = (c_uint8 * ((max_size or 16) + 1))()
        if max_size is not None:
            cases.append(("Binary longer than maxSize", "fmi3SetBinary",
                          f'{max_size + 1} bytes for "{name_of[blob]}" (value reference {blob}) exceed its maxSize of {max_size}',
                          lambda: binary_call(inst, "fmi3SetBinary", blob, (c_size_t * 1)(max_size + 1), (c_void_p * 1)(ctypes.addressof(big)))))
        cases += [
            ("Binary NULL bytes with a size", "fmi3SetBinary", "value 0 is NULL",
             lambda: binary_call(inst, "fmi3SetBinary", blob, (c_size_t * 1)(3), (c_void_p * 1)(None))),
            ("Binary NULL sizes", "fmi3SetBinary", "valueSizes is NULL",
             lambda: binary_call(inst, "fmi3SetBinary", blob, None, (c_void_p * 1)(ctypes.addressof(big)))),
            ("Binary to a Float64", "fmi3SetBinary", f'value reference {out} ("{name_of[out]}") is Real, not Binary',
             lambda: binary_call(inst, "fmi3SetBinary", out, (c_size_t * 1)(1), (c_void_p * 1)(ctypes.addressof(big)))),
            ("Binary get with nValues 2", "fmi3GetBinary", f"nValues = 2 but nValueReferences = 1; {scalar}",
             lambda: binary_call(inst, "fmi3GetBinary", blob, (c_size_t * 2)(), (c_void_p * 2)(), 2)),
            ("Float64 get of a Binary", "fmi3GetFloat64", f'value reference {blob} ("{name_of[blob]}") is Binary, not Real',
             lambda: inst.call("fmi3GetFloat64", one(blob), c_size_t(1), (c_double * 1)(), c_size_t(1))),
        ]
    for what, fn, says, f in cases:
        n = len(inst.messages)
        capfd.readouterr()
        r = f()
        if says == NO_INSTANCE:
            # without a valid instance there is no instance logger: the layer writes stderr
            told = [line for line in capfd.readouterr().err.splitlines() if line.startswith(fn + ": ")]
        else:
            told = [m[2] for m in inst.messages[n:] if m[0] == ERROR and m[2].startswith(fn + ": ")]
        # a refused argument changes nothing: still Step Mode (FMI 3.0 allows reset or free
        # after fmi3Error; this layer keeps the instance usable)
        state = state_of(inst)
        assert r == ERROR and any(says in m for m in told) and state == STEP, (what, r, state, told, inst.messages[n:])
    assert inst.step(0.0, H)[0] == OK, inst.messages
    c = inst.c
    inst.free()
    # double free is harmless, a freed instance refused
    fmu.lib.fmi3FreeInstance(c_void_p(c))
    e, t, er, last = c_bool(), c_bool(), c_bool(), c_double()
    assert fmu.lib.fmi3DoStep(c_void_p(c), H, H, True, byref(e), byref(t), byref(er), byref(last)) == ERROR


def test_binary_values_round_trip_and_an_empty_one_is_allowed():
    fmu = Fmu3(fmu3_path("oscillator"))
    inst = fmu.instantiate("binary")
    root = fmu.root.find("ModelVariables")
    blob = next(v for v in root if v.get("name") == "blob")
    assert blob.tag == "Binary" and blob.find("Start").get("value") == "cafe"
    inst.init()
    assert inst.get("blob") == bytes.fromhex("cafe") and inst.get("blob_out") == bytes.fromhex("cafe")
    data = bytes(range(16))
    assert inst.set("blob", data) == OK, inst.messages
    assert inst.step(0.0, H)[0] == OK
    assert inst.get("blob_out") == data
    # a size of zero with a NULL pointer is an empty value
    vr = fmu.vr("blob")
    assert binary_call(inst, "fmi3SetBinary", vr, (c_size_t * 1)(0), (c_void_p * 1)(None)) == OK, inst.messages
    assert inst.step(H, H)[0] == OK and inst.get("blob_out") == b""
    inst.free()


def test_a_discarded_step_leaves_the_fmu_in_step_mode_at_the_last_good_time():
    """fmi3Discard from fmi3DoStep (FMI 3.0 section 4.2: the FMU is in the same state as
    before the call and the computation may continue): lastSuccessfulTime is the start of the
    step, the outputs are those before it, and the FMU is still in Step Mode (fmi3DoStep is
    accepted again, fmi3Terminate too)."""
    fmu = Fmu3(fmu3_path("oscillator"))
    inst = fmu.instantiate("discard")
    assert inst.set("discard_at", 2 * H) == OK
    inst.init()
    assert inst.step(0.0, H)[0] == OK and inst.step(H, H)[0] == OK
    x = inst.get("x")
    s, event, term, early, last = inst.step(2 * H, H)
    assert (s, event, term, early, last) == (DISCARD, False, False, False, 2 * H), inst.messages
    assert "discard_at" in inst.last_message()
    assert inst.get("x") == x
    # still Step Mode: the same step is asked again (and discarded again), then terminated
    assert inst.step(2 * H, H)[0] == DISCARD
    assert inst.call("fmi3Terminate") == OK
    inst.free()


def test_a_state_of_the_fmi2_side_is_refused_by_the_fmi3_side():
    """Serialized FMU states carry the description's identity: the FMI 2.0 GUID or the FMI 3.0
    instantiationToken, so bytes of one version do not restore into the other."""
    from conftest import fmu_path
    from fmi_host import Fmu

    a = Fmu(fmu_path("oscillator")).instantiate("two")
    a.init()
    state, size = c_void_p(), c_size_t()
    assert a.call("fmi2GetFMUstate", byref(state)) == OK
    assert a.call("fmi2SerializedFMUstateSize", state, byref(size)) == OK
    buf = (ctypes.c_char * size.value)()
    assert a.call("fmi2SerializeFMUstate", state, buf, size) == OK
    b = into_state(Fmu3(fmu3_path("oscillator")), STEP)
    other = c_void_p()
    assert b.call("fmi3DeserializeFMUState", buf, size, byref(other)) == ERROR
    assert "instantiationToken differs" in b.last_message(), b.messages
    # its own states round trip through bytes
    s3 = c_void_p()
    assert b.call("fmi3GetFMUState", byref(s3)) == OK
    assert b.call("fmi3SerializedFMUStateSize", s3, byref(size)) == OK
    buf3 = (c_uint8 * size.value)()
    assert b.call("fmi3SerializeFMUState", s3, buf3, size) == OK
    assert b.call("fmi3DeserializeFMUState", buf3, size, byref(other)) == OK
    assert b.call("fmi3SetFMUState", other) == OK
    for p in (s3, other):
        assert b.call("fmi3FreeFMUState", byref(p)) == OK
    a.call("fmi2FreeFMUstate", byref(state))
    a.free()
    b.free()


# the element types of fmi3Get<T> / fmi3Set<T> with their C types
TYPED3 = {"Float32": ctypes.c_float, "Float64": c_double, "Int8": ctypes.c_int8, "UInt8": c_uint8,
          "Int16": ctypes.c_int16, "UInt16": ctypes.c_uint16, "Int32": c_int32, "UInt32": c_uint32,
          "Int64": ctypes.c_int64, "UInt64": ctypes.c_uint64, "Boolean": c_bool}
NOT_ON_AN_INSTANCE3 = {"fmi3GetVersion", "fmi3InstantiateModelExchange", "fmi3InstantiateCoSimulation",
                       "fmi3InstantiateScheduledExecution", "fmi3FreeInstance"}


def every_call3(inst, state, blob):
    """Every FMI 3.0 function that takes an instance (all of fmi3_host.FMI3_FUNCTIONS but
    NOT_ON_AN_INSTANCE3), each with arguments of its signature (the FMI 3.0 headers): `state` a
    valid FMU-state pointer and `blob` its serialized bytes, both of a healthy instance of the
    same FMU. Yields (function, status, untouched): whether the outputs that the check watches
    (sentinels) were left as they were."""
    vrs = (c_uint32 * 1)(inst.fmu.first("Float64") or 0)
    ins = (c_uint32 * 1)(inst.fmu.first("Float64", "input") or 0)  # a settable variable
    n1 = c_size_t(1)
    zeros = lambda ct=ctypes.c_uint64, n=4: (ct * n)()  # noqa: E731
    for t, ct in TYPED3.items():
        out = (ct * 1)(7)
        yield f"fmi3Get{t}", inst.call(f"fmi3Get{t}", vrs, n1, out, n1), out[0] == ct(7).value
        yield f"fmi3Set{t}", inst.call(f"fmi3Set{t}", ins, n1, (ct * 1)(0), n1), True
    out_s = (c_char_p * 1)(b"sentinel")
    yield "fmi3GetString", inst.call("fmi3GetString", vrs, n1, out_s, n1), out_s[0] == b"sentinel"
    yield "fmi3SetString", inst.call("fmi3SetString", ins, n1, (c_char_p * 1)(b"x"), n1), True
    sizes, ptrs = (c_size_t * 1)(12345), (c_void_p * 1)()
    yield "fmi3GetBinary", inst.call("fmi3GetBinary", vrs, n1, sizes, ptrs, n1), sizes[0] == 12345 and not ptrs[0]
    data = (c_uint8 * 1)(0)
    yield "fmi3SetBinary", inst.call("fmi3SetBinary", ins, n1, (c_size_t * 1)(1),
                                     (c_void_p * 1)(ctypes.addressof(data)), n1), True
    yield "fmi3GetClock", inst.call("fmi3GetClock", vrs, n1, zeros(c_bool, 1)), True
    yield "fmi3SetClock", inst.call("fmi3SetClock", vrs, n1, zeros(c_bool, 1)), True
    yield "fmi3SetDebugLogging", inst.call("fmi3SetDebugLogging", c_bool(False), c_size_t(0), None), True
    yield "fmi3EnterInitializationMode", inst.enter_init(0.0), True
    for fn in ("fmi3ExitInitializationMode", "fmi3EnterEventMode", "fmi3Terminate", "fmi3EnterConfigurationMode",
               "fmi3ExitConfigurationMode", "fmi3EvaluateDiscreteStates", "fmi3EnterContinuousTimeMode",
               "fmi3EnterStepMode"):
        yield fn, inst.call(fn), True
    got = c_void_p(None)
    yield "fmi3GetFMUState", inst.call("fmi3GetFMUState", byref(got)), got.value is None
    yield "fmi3SetFMUState", inst.call("fmi3SetFMUState", state), True
    keep = c_void_p(state.value)
    yield "fmi3FreeFMUState", inst.call("fmi3FreeFMUState", byref(keep)), keep.value == state.value
    size = c_size_t(12345)
    yield "fmi3SerializedFMUStateSize", inst.call("fmi3SerializedFMUStateSize", state, byref(size)), size.value == 12345
    buf = (c_uint8 * len(blob))()
    yield "fmi3SerializeFMUState", inst.call("fmi3SerializeFMUState", state, buf, c_size_t(len(blob))), bytes(buf) == bytes(len(blob))
    made = c_void_p(None)
    yield "fmi3DeserializeFMUState", inst.call("fmi3DeserializeFMUState", (c_uint8 * len(blob)).from_buffer_copy(blob),
                                               c_size_t(len(blob)), byref(made)), made.value is None
    for fn in ("fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative"):
        out = (c_double * 1)(-12345.0)
        yield fn, inst.call(fn, vrs, n1, vrs, n1, (c_double * 1)(1.0), n1, out, n1), out[0] == -12345.0
    out = (c_double * 1)(-12345.0)
    yield "fmi3GetOutputDerivatives", inst.call("fmi3GetOutputDerivatives", vrs, n1, (c_int32 * 1)(1), out, n1), \
        out[0] == -12345.0
    flags5 = [c_bool() for _ in range(5)]
    yield "fmi3UpdateDiscreteStates", inst.call("fmi3UpdateDiscreteStates", *[byref(x) for x in flags5],
                                                byref(c_double())), True
    yield "fmi3GetNumberOfVariableDependencies", inst.call("fmi3GetNumberOfVariableDependencies", c_uint32(0),
                                                           byref(c_size_t())), True
    yield "fmi3GetVariableDependencies", inst.call("fmi3GetVariableDependencies", c_uint32(0), zeros(c_size_t, 1),
                                                   zeros(c_uint32, 1), zeros(c_size_t, 1), zeros(ctypes.c_int, 1), n1), True
    yield "fmi3GetIntervalDecimal", inst.call("fmi3GetIntervalDecimal", vrs, n1, zeros(c_double, 1),
                                              zeros(ctypes.c_int, 1)), True
    yield "fmi3GetIntervalFraction", inst.call("fmi3GetIntervalFraction", vrs, n1, zeros(), zeros(),
                                               zeros(ctypes.c_int, 1)), True
    yield "fmi3GetShiftDecimal", inst.call("fmi3GetShiftDecimal", vrs, n1, zeros(c_double, 1)), True
    yield "fmi3GetShiftFraction", inst.call("fmi3GetShiftFraction", vrs, n1, zeros(), zeros()), True
    yield "fmi3SetIntervalDecimal", inst.call("fmi3SetIntervalDecimal", vrs, n1, zeros(c_double, 1)), True
    yield "fmi3SetIntervalFraction", inst.call("fmi3SetIntervalFraction", vrs, n1, zeros(), zeros()), True
    yield "fmi3SetShiftDecimal", inst.call("fmi3SetShiftDecimal", vrs, n1, zeros(c_double, 1)), True
    yield "fmi3SetShiftFraction", inst.call("fmi3SetShiftFraction", vrs, n1, zeros(), zeros()), True
    yield "fmi3ActivateModelPartition", inst.call("fmi3ActivateModelPartition", c_uint32(0), c_double(0.0)), True
    yield "fmi3CompletedIntegratorStep", inst.call("fmi3CompletedIntegratorStep", c_bool(True), byref(c_bool()),
                                                   byref(c_bool())), True
    yield "fmi3SetTime", inst.call("fmi3SetTime", c_double(0.0)), True
    yield "fmi3SetContinuousStates", inst.call("fmi3SetContinuousStates", zeros(c_double, 1), c_size_t(0)), True
    for fn in ("fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetContinuousStates",
               "fmi3GetNominalsOfContinuousStates"):
        yield fn, inst.call(fn, zeros(c_double, 1), c_size_t(0)), True
    for fn in ("fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates"):
        count = c_size_t(12345)
        yield fn, inst.call(fn, byref(count)), count.value == 12345
    yield "fmi3DoStep", inst.step(0.0, H)[0], True
    yield "fmi3Reset", inst.call("fmi3Reset"), True


def test_every_call_in_the_fatal_state_answers_fatal_and_the_instance_stays_fatal():
    """FMI 3.0 (2.2.3, fmi3Fatal): after it only fmi3FreeInstance may be called. Every function
    that takes an instance (70, the typed getters and setters of every element type, the state,
    clock and model-exchange functions that the table sweep above does not make among them),
    twice over on one fatal instance: each call answers fmi3Fatal, logs "<function>: the
    instance is in the fatal state" as an fmi3Fatal message, writes none of its watched outputs
    (nor frees or makes a state), and so does a call with bad arguments (the time variable,
    NULL, nValues unlike nValueReferences); after the sweep the instance is still fatal and is
    freed, and a fresh instance of the FMU runs."""
    fmu = Fmu3(fmu3_path("oscillator"))
    healthy = into_state(fmu, STEP)
    state, size = c_void_p(), c_size_t()
    assert healthy.call("fmi3GetFMUState", byref(state)) == OK, healthy.messages
    assert healthy.call("fmi3SerializedFMUStateSize", state, byref(size)) == OK
    buf = (c_uint8 * size.value)()
    assert healthy.call("fmi3SerializeFMUState", state, buf, size) == OK
    blob = bytes(buf)
    inst = into_state(fmu, FATAL_STATE)
    made = []
    for sweep in range(2):
        calls = every_call3(inst, state, blob)
        while True:
            n = len(inst.messages)
            try:
                fn, r, untouched = next(calls)  # makes the call
            except StopIteration:
                break
            new = inst.messages[n:]
            ok = untouched and answered_fatal(fn, r, new, FATAL)
            assert ok, (sweep, fn, r, untouched, new)
            made.append(fn)
    want = set(FMI3_FUNCTIONS) - NOT_ON_AN_INSTANCE3
    assert set(made) == want and len(made) == 2 * len(want) == 2 * 70, sorted(want - set(made))
    # bad arguments too: fatal before any argument is read (the time variable, which only
    # fmi3DoStep sets, answered fmi3Error here, and so did NULL arrays)
    one = lambda vr: (c_uint32 * 1)(vr)  # noqa: E731
    time = fmu.first("Float64", "independent")
    for what, fn, call in (
            ("set time", "fmi3SetFloat64", lambda: inst.call("fmi3SetFloat64", one(time), c_size_t(1),
                                                             (c_double * 1)(0.0), c_size_t(1))),
            ("NULL vr", "fmi3GetFloat64", lambda: inst.call("fmi3GetFloat64", None, c_size_t(1), (c_double * 1)(),
                                                            c_size_t(1))),
            ("nValues differs", "fmi3GetInt32", lambda: inst.call("fmi3GetInt32", one(time), c_size_t(1),
                                                                  (c_int32 * 2)(), c_size_t(2)))):
        n = len(inst.messages)
        r = call()
        new = inst.messages[n:]
        ok = answered_fatal(fn, r, new, FATAL)
        assert ok, (what, r, new)
    assert state_of(inst) == FATAL_STATE
    inst.free()
    # the healthy instance's state was neither freed nor changed by the fatal one's calls
    assert healthy.call("fmi3SetFMUState", state) == OK and healthy.call("fmi3FreeFMUState", byref(state)) == OK
    assert healthy.step(0.0, H)[0] == OK, healthy.messages
    healthy.free()
    fresh = fmu.instantiate("after fatal")
    fresh.init()
    assert fresh.step(0.0, H)[0] == OK, fresh.messages
    fresh.free()


def test_the_error_state_answers_the_table_through_a_whole_sweep_on_one_instance():
    """The table sweep above makes each call on a fresh instance; here every call of it in turn
    on one instance in the error state (FMI 3.0: after fmi3Error from fmi3DoStep, which puts
    the FMU in Terminated), twice over: each gives the table's answer (the legal ones fmi3OK,
    the unsupported ones fmi3Error naming their capability, the others fmi3Error "not allowed
    in state Terminated"), so no call moves the instance out of it, which the end confirms."""
    fmu = Fmu3(fmu3_path("oscillator"))
    inst = into_state(fmu, ERR)
    made = 0
    for sweep in range(2):
        for fn in list(ALLOWED) + list(UNSUPPORTED):
            n = len(inst.messages)
            r = make_call(inst, fn)
            assert r is not None, fn
            new = [m[2] for m in inst.messages[n:] if m[0] == ERROR]
            if fn in UNSUPPORTED:
                ok = r == ERROR and any("is not supported" in m and UNSUPPORTED[fn] in m for m in new)
            elif ERR not in ALLOWED[fn]:
                want = "hasEventMode" if fn == "fmi3EnterStepMode" else f"not allowed in state {TERM}"
                ok = r == ERROR and any(want in m for m in new)
            else:
                ok = r == OK
            assert ok, (sweep, fn, r, new)
            made += 1
            assert state_of(inst) == TERM, (sweep, fn, "left the error state")
    assert made == 2 * (len(ALLOWED) + len(UNSUPPORTED))
    assert inst.call("fmi3Reset") == OK and state_of(inst) == I
    inst.free()


def test_the_plants_event_binaries_answer_every_state_and_bad_argument():
    """The event camera's Binary outputs (`events`, the step's packet; `event_reference`, the
    event tracker's reference; docs/MODEL.md "Events between FMUs") with `tracker = events`,
    through this ctypes host: fmi3GetBinary is refused in Instantiated and answers in
    Initialization Mode, Step Mode and Terminated with the documented sizes (the packet 4 + 13 n
    bytes, its count n; the reference 16 + 4 w h bytes, MER1); a bad nValues, NULL sizes and a
    Binary read as Float64 are errors that name the cause, and the instance steps on after each."""
    fmu = Fmu3(fmu3_path("plant"))
    params = {"mode": "virtual", "tracker": "events"}
    names = ("events", "event_reference")

    def sizes_of(inst):
        return {n: len(inst.get(n)) for n in names}

    inst = fmu.instantiate("events in Instantiated")
    for k, v in params.items():
        assert inst.set(k, v) == OK, inst.messages
    for n in names:
        r = binary_call(inst, "fmi3GetBinary", fmu.vr(n), (c_size_t * 1)(), (c_void_p * 1)())
        assert r == ERROR and "not allowed in state Instantiated" in inst.last_message(), inst.messages
    assert inst.enter_init(0.0) == OK, inst.messages
    init = sizes_of(inst)
    assert inst.call("fmi3ExitInitializationMode") == OK, inst.messages
    ref = inst.get("event_reference")
    w, h = int.from_bytes(ref[12:14], "little"), int.from_bytes(ref[14:16], "little")
    assert ref[:4] == b"MER1" and len(ref) == 16 + 4 * w * h and w * h > 0, (ref[:16], len(ref))
    assert init == {"events": 4, "event_reference": len(ref)}, init
    vr_u1, vr_u2 = fmu.vr("u1"), fmu.vr("u2")
    total = 0
    for k in range(64):
        u = 3.0 * min(k / 16, 1.0)
        inst.call("fmi3SetFloat64", (c_uint32 * 2)(vr_u1, vr_u2), c_size_t(2), (c_double * 2)(u, -u), c_size_t(2))
        assert inst.step(k * H, H)[0] == OK, inst.messages
        packet = inst.get("events")
        n = int.from_bytes(packet[:4], "little")
        assert len(packet) == 4 + 13 * n, (k, n, len(packet))
        total += n
    assert total > 0, "the moving bay fires the event camera"
    for case, fn, args, want in (
            ("nValues 2", "fmi3GetBinary", ((c_size_t * 2)(), (c_void_p * 2)(), 2), "nValues = 2 but nValueReferences = 1"),
            ("NULL sizes", "fmi3GetBinary", (None, (c_void_p * 1)()), "valueSizes is NULL"),
    ):
        for n in names:
            r = binary_call(inst, fn, fmu.vr(n), *args)
            assert r == ERROR and want in inst.last_message(), (case, n, inst.messages[-1:])
            # an argument error leaves a model that the standard puts in Terminated: reset it
            assert inst.call("fmi3Reset") == OK, inst.messages
            inst.init(params=params)
    for n in names:
        out = (c_double * 1)()
        r = inst.call("fmi3GetFloat64", (c_uint32 * 1)(fmu.vr(n)), c_size_t(1), out, c_size_t(1))
        assert r == ERROR and f'("{n}") is Binary, not Real' in inst.last_message(), inst.messages[-1:]
        assert inst.call("fmi3Reset") == OK, inst.messages
        inst.init(params=params)
    assert inst.step(0.0, H)[0] == OK, inst.messages
    assert inst.call("fmi3Terminate") == OK, inst.messages
    assert sizes_of(inst)["event_reference"] == len(ref)
    assert len(inst.get("events")) >= 4
    inst.free()
