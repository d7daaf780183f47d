"""The structure FMU through hosts that are not ours:
- fmpy: the reference structure's El Centro response matches the independent scipy solution
  of the same discrete system (oracles/structure_oracle.py) to 1e-8 relative RMS;
- the ctypes host: bad parameters are fmi2Error at initialization with a message naming the
  cause; FMU state get/set and serialization reproduce the continuation bit for bit;
  a changed communication step is accepted.
"""
import os
import pathlib
import sys
from ctypes import POINTER, byref, c_char, c_size_t, c_void_p

import numpy as np
import pytest

from conftest import fmu_path
from fmi_host import ERROR, OK, Fmu

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent / "oracles"))
import structure_oracle  # noqa: E402

H = 1.0 / 1024
CHECKED = ["x27", "theta21", "theta29", "x26", "theta22", "x13", "theta3"]


def rel_rms(y, ref):
    return float(np.sqrt(np.sum((y - ref) ** 2) / np.sum(ref ** 2)))


def test_reference_elcentro_matches_the_scipy_oracle():
    from fmpy import simulate_fmu
    t, y, ag = structure_oracle.solve("elcentro", 0.8)
    stop = (len(t) - 1) * H
    r = simulate_fmu(fmu_path("structure"), start_time=0.0, stop_time=stop, step_size=H,
                     output_interval=H, start_values={"mode": "reference", "record": "elcentro",
                                                      "scale": 0.8},
                     output=CHECKED + ["ag"])
    assert len(r["time"]) == len(t)
    assert np.max(np.abs(r["time"] - t)) < 1e-9
    for i, name in enumerate(CHECKED):
        e = rel_rms(r[name], y[:, i])
        print(f"{name}: relative RMS vs scipy oracle {e:.3e}")
        assert e < 1e-8, (name, e)
    # the packaged FMU reads the .mat originals, the oracle the CSV (which rounds them to
    # about 5e-10 m/s2)
    assert rel_rms(r["ag"], ag) < 1e-9
    assert np.max(np.abs(r["x27"])) > 1e-3  # the record did excite the frame


@pytest.fixture
def structure():
    fmu = Fmu(fmu_path("structure"))
    insts = []

    def make(name="structure"):
        inst = fmu.instantiate(name)
        assert inst.c, "fmi2Instantiate failed"
        insts.append(inst)
        return inst
    yield make
    for i in insts:
        i.free()


@pytest.mark.parametrize("name,value,expected", [
    ("record", "northridge", "unknown record"),
    ("record", "/no/such/record.AT2", "/no/such/record.AT2"),
    ("mode", "hybrid", "unknown mode"),
    ("density", -5.0, None),  # refused on set (min 0) or at initialization
])
def test_bad_parameters_are_errors_naming_the_cause(structure, name, value, expected):
    inst = structure()
    s = inst.set(name, value)
    if s == OK:
        assert inst.call("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == OK
        assert inst.call("fmi2EnterInitializationMode") == OK
        s = inst.call("fmi2ExitInitializationMode")
    assert s == ERROR
    text = " ".join(m[2] for m in inst.messages)
    assert (expected or name) in text, inst.messages


def test_bad_record_file_is_an_initialization_error(structure, tmp_path):
    bad = tmp_path / "broken.csv"
    bad.write_text("time_s,accel_m_per_s2\n0,0\n0.01,abc\n")
    inst = structure()
    assert inst.set("record", str(bad)) == OK
    assert inst.call("fmi2EnterInitializationMode") == OK
    assert inst.call("fmi2ExitInitializationMode") == ERROR
    text = " ".join(m[2] for m in inst.messages)
    assert "broken.csv" in text and "line 3" in text, inst.messages


def run_steps(inst, t0, n, h=H):
    out = []
    for k in range(n):
        assert inst.step(t0 + k * h, h) == OK, inst.messages
        out.append(inst.get_reals(CHECKED))
    return np.array(out)


def test_state_get_set_and_serialization_continue_identically(structure):
    lib_inst = structure("a")
    lib_inst.init(params={"mode": "reference"})
    n0 = 6 * 1024
    run_steps(lib_inst, 0.0, n0)
    lib = lib_inst.fmu.lib
    state = c_void_p()
    assert lib_inst.call("fmi2GetFMUstate", byref(state)) == OK, lib_inst.messages
    first = run_steps(lib_inst, n0 * H, 300)
    assert np.max(np.abs(first[:, 0])) > 1e-4
    assert lib_inst.call("fmi2SetFMUstate", state) == OK, lib_inst.messages
    again = run_steps(lib_inst, n0 * H, 300)
    assert np.array_equal(first, again)
    # serialize, restore into a fresh instance
    size = c_size_t()
    assert lib_inst.call("fmi2SerializedFMUstateSize", state, byref(size)) == OK
    buf = (c_char * size.value)()
    assert lib_inst.call("fmi2SerializeFMUstate", state, buf, size) == OK
    other = structure("b")
    other.init(params={"mode": "reference"})
    st2 = c_void_p()
    assert other.call("fmi2DeSerializeFMUstate", buf, size, byref(st2)) == OK, other.messages
    assert other.call("fmi2SetFMUstate", st2) == OK, other.messages
    # the fresh instance's communication point must match the restored state's time
    third = run_steps(other, n0 * H, 300)
    assert np.array_equal(first, third)


def test_numerical_mode_responds_to_interface_inputs(structure):
    # a constant F27 with no ground motion (scale 0) pushes floor 1 towards -F27 (the force is
    # the bay's restoring force on the structure)
    inst = structure()
    inst.init(params={"mode": "numerical", "scale": 0.0})
    assert inst.set("F27", 1000.0) == OK
    y = run_steps(inst, 0.0, 2048)
    assert y[-1, 0] < 0 and abs(y[-1, 0]) > 1e-7
    # a different communication step is accepted (the integrator refactorises)
    assert inst.step(2048 * H, H / 2) == OK, inst.messages
