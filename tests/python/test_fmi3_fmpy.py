"""The FMI 3.0 archives under fmpy, a host that is not ours: every one validates (schema,
variable names, ModelStructure, start values, units), simulates, and gives exactly the outputs
its FMI 2.0 twin gives under fmpy (same model, same binary); the oscillator follows its
analytic solution, computed here from the formula.
"""
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import ALL_FMUS, ALL_FMUS3, SUITE3, fmu3_path, fmu_path

FS = 1024.0


@pytest.mark.parametrize("name", ALL_FMUS3)
def test_every_fmi3_fmu_validates_under_fmpy(name):
    problems = validate_fmu(fmu3_path(name))
    assert problems == [], problems
    md = read_model_description(fmu3_path(name))
    assert md.fmiVersion == "3.0" and md.coSimulation is not None
    assert md.modelExchange is None and md.scheduledExecution is None
    independent = [v for v in md.modelVariables if v.causality == "independent"]
    assert [(v.name, v.type) for v in independent] == [("time", "Float64")]


# FMI 2.0 platform folder -> FMI 3.0 platform tuple (FMI 3.0 section 2.5.1)
FMI3_FOLDER = {"linux64": "x86_64-linux", "win64": "x86_64-windows", "darwin64": "x86_64-darwin",
               "aarch64-linux": "aarch64-linux", "aarch64-darwin": "aarch64-darwin"}


@pytest.mark.parametrize("name", [n for n in ALL_FMUS3 if n in ALL_FMUS])
def test_the_fmi3_archive_holds_the_fmi2_binaries_in_fmi3_folders(name):
    """One build fills both archives: the same library bytes, under FMI 3.0's tuples, and the
    same resources."""
    with zipfile.ZipFile(fmu_path(name)) as z2, zipfile.ZipFile(fmu3_path(name)) as z3:
        files2 = {n: z2.read(n) for n in z2.namelist() if n != "modelDescription.xml"}
        files3 = {n: z3.read(n) for n in z3.namelist() if n != "modelDescription.xml"}
    want = {}
    for n, data in files2.items():
        parts = n.split("/")
        if parts[0] == "binaries":
            parts[1] = FMI3_FOLDER[parts[1]]
        want["/".join(parts)] = data
    assert sorted(files3) == sorted(want)
    assert all(files3[n] == want[n] for n in want)


def oscillator_analytic(t, omega, zeta, x0, v0):
    """x(t) of x'' + 2 zeta omega x' + omega^2 x = 0 from (x0, v0), 0 <= zeta < 1."""
    wd = omega * np.sqrt(1.0 - zeta**2)
    s = zeta * omega
    return np.exp(-s * t) * (x0 * np.cos(wd * t) + (v0 + s * x0) / wd * np.sin(wd * t))


def test_the_fmi3_oscillator_follows_its_analytic_solution_under_fmpy():
    params = {"omega": 3.0, "zeta": 0.1, "x0": 1.0, "v0": 0.5}
    r = simulate_fmu(fmu3_path("oscillator"), stop_time=2.0, output_interval=0.01,
                     start_values=params, output=["x", "v", "steps"])
    t = np.asarray(r["time"])
    assert len(t) == 201 and abs(t[-1] - 2.0) < 1e-12
    x = oscillator_analytic(t, **params)
    assert np.max(np.abs(r["x"] - x)) < 1e-9
    assert int(r["steps"][-1]) == 200


def outputs(md):
    """The outputs fmpy records (numbers and Booleans; it records no String or Binary)."""
    return [v.name for v in md.modelVariables
            if v.causality == "output" and v.type not in ("String", "Binary")]


@pytest.mark.parametrize("name", [n for n in ALL_FMUS3 if n in ALL_FMUS])
def test_the_fmi3_fmu_gives_the_outputs_of_its_fmi2_twin_under_fmpy(name):
    """Same model, same table, same binary: every output of the FMI 3.0 archive equals the FMI
    2.0 one's, bit for bit (the plant in its default state-space mode), over a short run at
    the suite's 1/1024 s step with every Real input driven by a sine."""
    md2 = read_model_description(fmu_path(name))
    md3 = read_model_description(fmu3_path(name))
    names = outputs(md2)
    assert names == outputs(md3)
    stop = 0.25 if name in SUITE3 else 2.0
    # every Real input driven by a small sine, the same signal for both
    inputs = [v.name for v in md2.modelVariables if v.causality == "input" and v.type == "Real"]
    t = np.arange(0.0, stop + 0.5 / FS, 1.0 / FS)
    signal = None
    if inputs:
        signal = np.zeros(len(t), dtype=[("time", float)] + [(n, float) for n in inputs])
        signal["time"] = t
        for k, n in enumerate(inputs):
            signal[n] = 1e-3 * np.sin(2 * np.pi * (2.0 + k) * t)
    run = dict(stop_time=stop, output_interval=1.0 / FS, output=names, input=signal)
    r2 = simulate_fmu(fmu_path(name), **run)
    r3 = simulate_fmu(fmu3_path(name), **run)
    assert len(r2) == len(r3) == int(round(stop * FS)) + 1
    np.testing.assert_array_equal(r2["time"], r3["time"])
    for n in names:
        a, b = np.asarray(r2[n], dtype=float), np.asarray(r3[n], dtype=float)
        assert np.all(np.isfinite(a)), n
        np.testing.assert_array_equal(a, b, err_msg=n)
    # the run did something: some output moved
    assert any(np.ptp(np.asarray(r3[n], dtype=float)) > 0 for n in names)
