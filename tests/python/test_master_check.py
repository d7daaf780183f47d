"""`marths check`: the misuse sweep from the Rust host (master/src/fmu/misuse.rs), the twin of
test_fmi_misuse.py that runs wherever the master runs (test_platforms.py runs it under Wine on
the win64 binaries). It must pass every FMU of the suite and catch an FMU that ignores the
FMI 2.0 state machine."""
import re
import subprocess

import pytest

from conftest import ALL_FMUS, fmu_path

ALL = ALL_FMUS
# the oscillator's test fault makes the first fmi2DoStep fail: the error state is swept too
FAULT = {"oscillator": ["--fault", "fail_at=0"]}


def check(marths, fmu, *extra):
    r = subprocess.run([marths, "check", fmu, *extra], capture_output=True, text=True, timeout=600)
    m = re.search(r"(\d+) cases, (\d+) handled as FMI 2.0 says, (\d+) not", r.stdout)
    assert m, r.stdout + r.stderr
    return r, [int(g) for g in m.groups()]


@pytest.mark.parametrize("name", ALL)
def test_every_fmu_of_the_suite_handles_every_misuse_case(marths, name):
    r, (cases, handled, failed) = check(marths, fmu_path(name), *FAULT.get(name, []))
    assert r.returncode == 0 and failed == 0 and handled == cases, r.stdout
    # every state the table names is swept: the error state only with a fault
    assert ("not reached: error" in r.stdout) == (name not in FAULT), r.stdout
    assert cases > 60, r.stdout


def test_an_fmu_that_ignores_the_state_machine_fails_the_check(marths, lag):
    # the C test FMU answers fmi2OK whatever the state (it has no state machine), and later
    # dereferences the NULL arrays of the bad-argument cases: the check reports the state
    # failures as it goes, so they are on stdout even when the FMU then takes the process down
    r = subprocess.run([marths, "check", str(lag / "lag.fmu"), "--fault", "fail_time=0"], capture_output=True,
                       text=True, timeout=600)
    assert r.returncode != 0, r.stdout
    assert "fmi2DoStep in instantiated: FAILED: forbidden, so fmi2Error with a message is due; got fmi2OK" in r.stdout
    assert "fmi2SetupExperiment in instantiated: ok" in r.stdout


def test_bad_fault_settings_are_named(marths):
    r = subprocess.run([marths, "check", fmu_path("oscillator"), "--fault", "fail_at"], capture_output=True, text=True)
    assert r.returncode == 1 and "expected VARIABLE=VALUE" in r.stderr
    r = subprocess.run([marths, "check", fmu_path("oscillator"), "--fault", "nope=1"], capture_output=True, text=True)
    assert r.returncode == 1 and 'no variable "nope"' in r.stderr
    # a fault that does not make the step fail: the error state cannot be reached, and says so
    r, (_, _, failed) = check(marths, fmu_path("oscillator"), "--fault", "fail_at=1e9")
    assert r.returncode == 1 and "reaching error: fmi2DoStep with the fault" in r.stdout
