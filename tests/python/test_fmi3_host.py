"""The marths host runs FMI 3.0 co-simulation FMUs (target/fmu3, packaged by scripts/build-fmus)
with the same engine as FMI 2.0 ones, and a system may mix the two: the v-maRTHS state-space
loop of FMI 3.0 FMUs, and one of FMI 2.0 and 3.0 FMUs, give results.csv byte for byte equal to
the FMI 2.0 loop's (the same models behind both APIs); `marths simulate` of an FMI 3.0 FMU
gives fmpy's values (an independent FMI 3.0 host); the FMI 3.0 systems are standard SSP 1.0."""

import filecmp
import json
import os
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.ssp.ssd import validate_tree
from lxml import etree

from conftest import FMU_DIR, ROOT, SUITE, marths_bin

# the module on one xdist worker (scripts/test: --dist loadgroup): its module fixtures run once
pytestmark = pytest.mark.xdist_group(__name__)

FMU3_DIR = ROOT / "target" / "fmu3"
SYSTEMS = ROOT / "systems"
RUN = ["--duration", "5", "--trials", "1", "--quiet"]


def fmu3_path(name):
    p = FMU3_DIR / f"{name}.fmu"
    if not p.exists():
        pytest.fail(f"{p} is missing: run scripts/build-fmus first (scripts/test does)")
    return p


def run_system(ssd, out):
    r = subprocess.run([marths_bin(), "run", "--system", str(ssd), *RUN, "--out", str(out)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    return out / "results.csv"


@pytest.fixture(scope="module")
def fmi2_results(tmp_path_factory):
    for n in SUITE:
        assert (FMU_DIR / f"{n}.fmu").exists(), f"{FMU_DIR / n}.fmu is missing: run scripts/build-fmus"
    return run_system(SYSTEMS / "vmarths_state_space.ssd", tmp_path_factory.mktemp("fmi2"))


@pytest.mark.parametrize("ssd", ["vmarths_state_space_fmi3.ssd", "vmarths_virtual_camera_fmi3.ssd"])
def test_the_fmi3_systems_validate_against_the_ssp_1_0_schema(ssd):
    validate_tree(etree.parse(str(SYSTEMS / ssd)).getroot(), "SystemStructureDescription.xsd")


def test_the_fmi3_state_space_loop_gives_the_fmi2_loops_results_byte_for_byte(fmi2_results, tmp_path):
    for n in SUITE:
        fmu3_path(n)
    ours = run_system(SYSTEMS / "vmarths_state_space_fmi3.ssd", tmp_path)
    assert filecmp.cmp(fmi2_results, ours, shallow=False), "results.csv differs between FMI 2.0 and 3.0"


def test_a_system_mixing_fmi2_and_fmi3_gives_the_same_results(fmi2_results, tmp_path):
    # the FMI 2.0 structures with the FMI 3.0 build of every other FMU of the loop
    text = (SYSTEMS / "vmarths_state_space.ssd").read_text()
    for n in SUITE:
        path = FMU_DIR / f"{n}.fmu" if n == "structure" else fmu3_path(n)
        text = text.replace(f'source="../target/fmu/{n}.fmu"', f'source="{path}"')
    ssd = tmp_path / "mixed.ssd"
    ssd.write_text(text)
    r = subprocess.run([marths_bin(), "system", str(ssd)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    versions = {c["name"]: c["fmiVersion"] for c in json.loads(r.stdout)["components"]}
    assert versions == {"structure": "2.0", "controller": "3.0", "plant": "3.0", "reference": "2.0"}
    ours = run_system(ssd, tmp_path / "out")
    assert filecmp.cmp(fmi2_results, ours, shallow=False), "results.csv of the mixed system differs"


def test_marths_simulate_of_an_fmi3_fmu_gives_fmpys_values(tmp_path):
    fmu = str(fmu3_path("oscillator"))
    theirs = simulate_fmu(fmu, stop_time=0.25, output_interval=1.0 / 1024, fmi_type="CoSimulation")
    ours_csv = tmp_path / "ours.csv"
    r = subprocess.run([marths_bin(), "simulate", fmu, "--stop", "0.25", "--out", str(ours_csv)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    ours = np.genfromtxt(ours_csv, delimiter=",", names=True)
    assert len(ours) == len(theirs) == 257
    np.testing.assert_allclose(theirs["time"], ours["time"], rtol=0, atol=1e-12)
    shared = [c for c in theirs.dtype.names
              if c != "time" and c in ours.dtype.names and theirs[c].dtype.kind == "f"]
    assert shared, (theirs.dtype.names, ours.dtype.names)
    for c in shared:
        # the same FMU stepped by two hosts: the same doubles (the CSV writes them round-trip)
        np.testing.assert_array_equal(theirs[c], ours[c], err_msg=c)


def test_marths_check_refuses_an_fmi3_fmu_with_the_remedy():
    r = subprocess.run([marths_bin(), "check", str(fmu3_path("oscillator"))], capture_output=True, text=True)
    assert r.returncode != 0
    assert "FMI 3.0" in r.stderr and "FMI 2.0" in r.stderr, r.stderr
