"""One FMU of the suite driven step by step through fmpy's FMU2Slave: the tests' single-FMU host
(the controller and plant tests against their scipy oracles use it).

Parameters are set before fmi2ExitInitializationMode with the setter of their declared type,
the communication points are t_k = k h (h = 1/1024 s), and `close` terminates, frees and removes
the unpacked copy.
"""
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import fmu_path

H = 1.0 / 1024


class FmpySlave:
    def __init__(self, name, tmp, **params):
        self.md = read_model_description(fmu_path(name))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        types = {v.name: v.type for v in self.md.modelVariables}
        self.dir = extract(fmu_path(name), unzipdir=str(tmp))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        setters = {"Real": (self.fmu.setReal, float), "Integer": (self.fmu.setInteger, int),
                   "Boolean": (self.fmu.setBoolean, bool), "String": (self.fmu.setString, str)}
        for k, v in params.items():
            setter, convert = setters[types[k]]
            setter([self.vr[k]], [convert(v)])
        self.fmu.exitInitializationMode()
        self.k = 0

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def step(self):
        """fmi2DoStep from t_k to t_k + h."""
        self.fmu.doStep(currentCommunicationPoint=self.k * H, communicationStepSize=H)
        self.k += 1

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def instances(cls, tmp_path, close_errors_ok=False):
    """A fixture body: yields `make(**params)`, a new `cls` instance per call, closed at teardown
    (close failures ignored if `close_errors_ok`, for tests that leave an instance in error)."""
    made = []

    def make(**params):
        made.append(cls(tmp_path / f"i{len(made)}", **params))
        return made[-1]
    yield make
    for m in made:
        try:
            m.close()
        except Exception:
            if not close_errors_ok:
                raise


def state_runs(make, drive, n0, n, close=None):
    """The FMU state through the FMI calls: after n0 steps, fmi2GetFMUstate and
    fmi2SerializeFMUstate; n steps (`first`); fmi2SetFMUstate and the same n steps again
    (`again`); a fresh instance given the state by fmi2DeSerializeFMUstate + fmi2SetFMUstate
    takes the same n steps too (`fresh`). `make()` is a new initialised instance,
    `drive(slave, k)` sets the inputs of step k, steps, and returns the outputs after it."""
    a = make()
    for k in range(n0):
        drive(a, k)
    state = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(state)
    first = np.array([drive(a, k) for k in range(n0, n0 + n)])
    a.fmu.setFMUstate(state)
    a.k = n0  # the restored instance is back at t = n0 h
    again = np.array([drive(a, k) for k in range(n0, n0 + n)])
    a.fmu.freeFMUstate(state)
    if close:
        close(a)
    b = make()
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    b.k = n0
    fresh = np.array([drive(b, k) for k in range(n0, n0 + n)])
    return first, again, fresh


def assert_state_continues_identically(make, drive, n0, n):
    """state_runs: the three runs must be bit for bit the same, and every output must move."""
    first, again, fresh = state_runs(make, drive, n0, n)
    np.testing.assert_array_equal(first, again, err_msg="after fmi2SetFMUstate")
    np.testing.assert_array_equal(first, fresh, err_msg="in a fresh instance")
    assert np.all(np.ptp(first, axis=0) > 0), "an output did not move"
