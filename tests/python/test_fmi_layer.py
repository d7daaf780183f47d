"""The FMI 2.0 layer seen from hosts that are not ours: fmpy (validate, simulate) and a ctypes
host (fmi_host.py) that sees raw status codes and log messages."""
import csv
import ctypes
import math
import os
import subprocess
import sys
import threading
from ctypes import POINTER, byref, c_char, c_char_p, c_double, c_int, c_size_t, c_uint, c_void_p

import numpy as np
import pytest

from conftest import ALL_FMUS, ROOT, fmu_path
from fmi_host import ERROR, FMI2_FUNCTIONS, OK, Fmu

MARTHS = os.environ.get("MARTHS_BIN", str(ROOT / "target" / "release" / "marths"))
FMPY = [sys.executable, "-m", "fmpy.command_line"]
ALL = ALL_FMUS
H = 1.0 / 1024


def fmpy_cli(*args):
    return subprocess.run([str(ROOT / ".venv" / "bin" / "fmpy"), *args], capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize("name", ALL)
def test_fmpy_validate_finds_no_problems(name):
    r = fmpy_cli("validate", fmu_path(name))
    assert r.returncode == 0 and "No problems found" in r.stdout, r.stdout + r.stderr


@pytest.mark.parametrize("name", ALL)
def test_fmpy_simulate_runs(name, tmp_path):
    out = tmp_path / "out.csv"
    r = fmpy_cli("simulate", fmu_path(name), "--stop-time", "0.25",
                 "--output-interval", "0.0009765625", "--output-file", str(out))
    assert r.returncode == 0, r.stdout + r.stderr
    rows = list(csv.reader(open(out)))
    assert rows[0][0] == "time"
    assert len(rows) - 1 == 257  # t = 0 .. 0.25 s at 1/1024
    assert abs(float(rows[-1][0]) - 0.25) < 1e-12
    # the values are the FMU's: the same as the marths master's run of it (another host)
    ours = tmp_path / "ours.csv"
    r = subprocess.run([MARTHS, "simulate", fmu_path(name), "--stop", "0.25", "--out", str(ours)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    theirs = np.genfromtxt(out, delimiter=",", names=True, dtype=None, encoding=None)
    mine = np.genfromtxt(ours, delimiter=",", names=True, dtype=None, encoding=None)
    shared = [c for c in theirs.dtype.names if c in mine.dtype.names and theirs[c].dtype.kind == "f"]
    assert len(shared) > 1, (theirs.dtype.names, mine.dtype.names)
    for c in shared:
        # fmpy's CSV prints 17 significant digits
        np.testing.assert_allclose(theirs[c], mine[c], rtol=1e-15, atol=0, err_msg=c)


@pytest.mark.parametrize("name", ALL)
def test_binary_exports_every_fmi2_function(name):
    fmu = Fmu(fmu_path(name))
    r = subprocess.run(["nm", "-D", "--defined-only", fmu.so_path], capture_output=True, text=True, check=True)
    exported = {line.split()[-1] for line in r.stdout.splitlines() if line.strip()}
    missing = [f for f in FMI2_FUNCTIONS if f not in exported]
    assert not missing, f"{name}.so does not export {missing}"


def analytic(t, omega, zeta, x0, v0):
    wd = omega * math.sqrt(1 - zeta * zeta)
    s = zeta * omega
    return np.exp(-s * t) * (x0 * np.cos(wd * t) + (v0 + s * x0) / wd * np.sin(wd * t))


def test_oscillator_through_fmpy_matches_the_analytic_solution():
    from fmpy import simulate_fmu
    p = dict(omega=7.5, zeta=0.08, x0=0.3, v0=-1.2)
    r = simulate_fmu(fmu_path("oscillator"), stop_time=3.0, output_interval=H, start_values=p)
    ref = analytic(r["time"], **p)
    err = np.max(np.abs(r["x"] - ref)) / np.max(np.abs(ref))
    # each step is exact up to rounding: a few ulp per step over the 3072 steps, no more
    n = 3 * 1024
    assert err < n * 4 * np.finfo(float).eps, err
    assert len(r["time"]) == 3 * 1024 + 1


@pytest.fixture
def osc():
    fmu = Fmu(fmu_path("oscillator"))
    inst = fmu.instantiate("osc")
    assert inst.c
    yield inst
    inst.free()


def test_illegal_calls_return_error_with_a_message(osc):
    lib = osc.fmu.lib
    # DoStep before initialization
    assert osc.step(0.0, H) == ERROR
    assert "fmi2DoStep is not allowed in state instantiated" in osc.last_message()
    # Get before initialization
    with pytest.raises(RuntimeError, match="not allowed in state instantiated"):
        osc.get("x")
    assert osc.call("fmi2EnterInitializationMode") == OK
    assert osc.call("fmi2EnterInitializationMode") == ERROR
    assert "fmi2EnterInitializationMode is not allowed in state initializationMode" in osc.last_message()
    assert osc.call("fmi2ExitInitializationMode") == OK
    # Set of an output
    assert osc.set("x", 1.0) == ERROR
    assert "cannot set \"x\"" in osc.last_message() and "output" in osc.last_message()
    # Set of a fixed parameter after initialization
    assert osc.set("omega", 1.0) == ERROR
    assert "fixed parameter" in osc.last_message()
    # a tunable parameter may be set
    assert osc.set("gain", 2.0) == OK
    # unknown value references, Get and Set
    vrs = (c_uint * 1)(999)
    assert osc.call("fmi2GetReal", vrs, 1, (c_double * 1)()) == ERROR
    assert "unknown value reference 999" in osc.last_message()
    assert osc.call("fmi2SetReal", vrs, 1, (c_double * 1)(0.0)) == ERROR
    # wrong type: x is Real, asked as Integer
    assert osc.call("fmi2GetInteger", (c_uint * 1)(osc.fmu.vr("x")), 1, (c_int * 1)()) == ERROR
    assert "not Integer" in osc.last_message()
    # NULL pointer arguments
    assert osc.call("fmi2GetReal", None, 1, (c_double * 1)()) == ERROR
    assert "NULL" in osc.last_message()
    assert osc.call("fmi2GetReal", (c_uint * 1)(osc.fmu.vr("x")), 1, None) == ERROR
    # NaN input
    assert osc.set("u", float("nan")) == ERROR and "finite" in osc.last_message()
    # zero, negative, enormous, non-finite steps; a step not at the last communication point
    for h in (0.0, -H, 1e300, float("inf"), float("nan")):
        assert osc.step(0.0, h) == ERROR, h
        assert "communicationStepSize" in osc.last_message()
    assert osc.step(0.5, H) == ERROR and "not the last communication point" in osc.last_message()
    # the instance is still usable after all that
    assert osc.step(0.0, H) == OK
    assert osc.get("steps") == 1
    # unsupported functions return an error with a reason
    assert lib.fmi2CancelStep(c_void_p(osc.c)) == ERROR  # only legal while a step is pending
    assert "fmi2CancelStep is not allowed in state stepComplete" in osc.last_message()
    assert osc.call("fmi2GetDirectionalDerivative", None, 0, None, 0, None, None) == ERROR
    assert "not supported" in osc.last_message()
    assert osc.call("fmi2Terminate") == OK
    assert osc.step(H, H) == ERROR and "state terminated" in osc.last_message()
    # reset returns to instantiated with start values
    assert osc.call("fmi2Reset") == OK
    osc.init()
    assert osc.get("x") == 1.0 and osc.get("steps") == 0


def test_instantiate_refuses_a_wrong_guid_and_model_exchange():
    fmu = Fmu(fmu_path("oscillator"))
    bad = fmu.instantiate("bad", guid="{00000000-0000-0000-0000-000000000000}")
    assert not bad.c
    assert "does not match" in bad.last_message()
    me = fmu.instantiate("me", fmu_type=0)
    assert not me.c and "co-simulation only" in me.last_message()
    # NULL callbacks: NULL, no crash
    assert not fmu.lib.fmi2Instantiate(b"x", 1, fmu.guid.encode(), b"", None, 0, 0)


def test_freed_and_foreign_pointers_are_refused(osc):
    lib = osc.fmu.lib
    c = osc.c
    lib.fmi2FreeInstance(c)
    osc.c = None
    lib.fmi2FreeInstance(c)  # double free: ignored, no crash
    assert lib.fmi2DoStep(c, 0.0, H, 1) == ERROR
    assert lib.fmi2EnterInitializationMode(c_void_p(12345)) == ERROR
    assert lib.fmi2Terminate(None) == ERROR


def test_percent_signs_in_messages_reach_the_host_verbatim(osc):
    osc.set("label", "100% %s %d")
    osc.init()
    assert osc.get("label_out") == "100% %s %d#0"
    # an error message carrying % (here the unknown category's name) is passed as a printf
    # format with every % doubled: this host sees the format, a printf-style host (vsnprintf,
    # as the marths master's logger.c) prints the text once
    cats = (c_char_p * 1)(b"100%s%d%")
    assert osc.call("fmi2SetDebugLogging", 1, 1, cats) == ERROR
    raw = osc.last_message()
    assert 'unknown log category "100%%s%%d%%"' in raw, raw
    libc = ctypes.CDLL(None)
    out = ctypes.create_string_buffer(4096)
    libc.snprintf(out, len(out), raw.encode())
    assert 'unknown log category "100%s%d%"' in out.value.decode(), out.value


def test_a_panic_in_do_step_becomes_fmi2error_and_the_host_survives(osc):
    osc.init(params={"panic_at": 10 * H})
    t = 0.0
    for k in range(10):
        assert osc.step(t, H) == OK
        t = (k + 1) * H
    assert osc.step(t, H) == ERROR
    assert "panic" in osc.last_message() and "panic_at" in osc.last_message()
    assert osc.step(t, H) == ERROR and "state error" in osc.last_message()
    assert osc.get("steps") == 10  # Get is allowed in the error state
    assert osc.call("fmi2Reset") == OK
    osc.init()
    assert osc.step(0.0, H) == OK


def test_a_model_error_is_reported_with_its_time(osc):
    osc.init(params={"fail_at": 2 * H})
    assert osc.step(0.0, H) == OK and osc.step(H, H) == OK
    assert osc.step(2 * H, H) == ERROR
    assert "fail_at" in osc.last_message() and "t = 0.001953125" in osc.last_message()


def run_steps(inst, t0, n):
    out = []
    t = t0
    for k in range(n):
        assert inst.step(t, H) == OK, inst.messages
        t = t0 + (k + 1) * H
        out.append(inst.get_reals(["x", "v"]))
    return out, t


def test_fmu_state_save_restore_and_serialize_are_bit_identical():
    fmu = Fmu(fmu_path("oscillator"))
    a = fmu.instantiate("a")
    a.init(params={"zeta": 0.2, "x0": 0.7})
    a.set("u", 0.1)
    _, t1 = run_steps(a, 0.0, 100)
    state = c_void_p()
    assert a.call("fmi2GetFMUstate", byref(state)) == OK
    first, _ = run_steps(a, t1, 200)
    assert a.call("fmi2SetFMUstate", state) == OK
    again, _ = run_steps(a, t1, 200)
    assert first == again  # bit-identical floats
    size = c_size_t()
    assert a.call("fmi2SerializedFMUstateSize", state, byref(size)) == OK
    buf = (c_char * size.value)()
    assert a.call("fmi2SerializeFMUstate", state, buf, size) == OK
    assert a.call("fmi2FreeFMUstate", byref(state)) == OK and not state.value
    b = fmu.instantiate("b")
    b.init()
    s2 = c_void_p()
    assert b.call("fmi2DeSerializeFMUstate", buf, size, byref(s2)) == OK
    assert b.call("fmi2SetFMUstate", s2) == OK
    other, _ = run_steps(b, t1, 200)
    assert other == first
    # corrupt bytes are refused with a reason
    bad = (c_char * 16)(*b"garbage-garbage!")
    s3 = c_void_p()
    assert b.call("fmi2DeSerializeFMUstate", bad, 16, byref(s3)) == ERROR
    assert "not a serialized marths FMU state" in b.last_message()
    b.call("fmi2FreeFMUstate", byref(s2))
    a.free()
    b.free()


def test_two_instances_stepped_from_two_threads_match_each_alone():
    fmu = Fmu(fmu_path("oscillator"))
    params = [{"zeta": 0.05, "x0": 1.0}, {"zeta": 0.3, "omega": 3.0, "x0": -0.4}]
    alone = []
    for p in params:
        i = fmu.instantiate("alone")
        i.init(params=p)
        alone.append(run_steps(i, 0.0, 3000)[0])
        i.free()
    insts = [fmu.instantiate(f"t{k}") for k in range(2)]
    results = [None, None]
    for i, p in zip(insts, params):
        i.init(params=p)

    def work(k):
        results[k] = run_steps(insts[k], 0.0, 3000)[0]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    [t.start() for t in threads]
    [t.join() for t in threads]
    assert results == alone
    for i in insts:
        i.free()


def test_debug_logging_categories(osc):
    from ctypes import c_char_p
    cats = (c_char_p * 1)(b"logCalls")
    assert osc.call("fmi2SetDebugLogging", 1, 1, cats) == OK
    n = len(osc.messages)
    osc.call("fmi2EnterInitializationMode")
    assert any(m[2] == "fmi2EnterInitializationMode" for m in osc.messages[n:])
    bad = (c_char_p * 1)(b"noSuchCategory")
    assert osc.call("fmi2SetDebugLogging", 1, 1, bad) == ERROR
    assert "unknown log category" in osc.last_message()
    assert osc.call("fmi2SetDebugLogging", 0, 0, None) == OK
    n = len(osc.messages)
    osc.call("fmi2ExitInitializationMode")
    assert len(osc.messages) == n  # logging off: no call messages
