"""The shipped SSP systems are standard SSP 1.0: they validate against the SSP 1.0 schema that
fmpy ships, fmpy's own SSP reader reads the same components, parameters and connections as
the master (`marths system`), and the master derives the loop order structure -> controller
-> plant with the reference alongside."""

import json
import os
import shutil
import subprocess
import sys
import zipfile

import pytest
from lxml import etree
from fmpy.ssp.ssd import read_ssd, validate_tree
from conftest import marths_bin

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SYSTEMS = [os.path.join(ROOT, "systems", f) for f in ("vmarths_state_space.ssd", "vmarths_virtual_camera.ssd")]


@pytest.mark.parametrize("ssd", SYSTEMS, ids=os.path.basename)
def test_shipped_system_validates_against_the_ssp_1_0_schema(ssd):
    validate_tree(etree.parse(ssd).getroot(), "SystemStructureDescription.xsd")


def fmpy_view(ssd, tmp_path):
    ssp = tmp_path / "system.ssp"
    with zipfile.ZipFile(ssp, "w") as z:
        z.write(ssd, "SystemStructure.ssd")
    s = read_ssd(str(ssp))
    comps = {}
    for c in s.system.elements:
        params = {}
        for b in c.parameterBindings:
            for ps in b.parameterValues:
                for p in ps.parameters:
                    params[p.name] = str(p.value)
        comps[c.name] = (os.path.basename(c.source), params)
    conns = [f"{c.startElement}.{c.startConnector} -> {c.endElement}.{c.endConnector}" for c in s.system.connections]
    return comps, conns


@pytest.mark.usefixtures("suite_fmus")
@pytest.mark.parametrize("ssd", SYSTEMS, ids=os.path.basename)
def test_fmpy_reads_what_the_master_reads_and_the_order_is_the_loop(ssd, tmp_path):
    r = subprocess.run([marths_bin(), "system", ssd], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    ours = json.loads(r.stdout)
    comps, conns = fmpy_view(ssd, tmp_path)
    assert [c["name"] for c in ours["components"]] == list(comps)
    same_up_to_number_text(ours, comps)
    assert ours["connections"] == conns
    assert ours["order"] == ["structure", "controller", "plant", "reference"]


def same_up_to_number_text(ours, comps):
    # fmpy parses ssv:Real to float and ssv:Integer to int: compare values as numbers where they are
    for c in ours["components"]:
        src, params = comps[c["name"]]
        assert os.path.basename(c["source"]) == src
        assert set(c["parameters"]) == set(params)
        for k, v in c["parameters"].items():
            try:
                assert float(v) == float(params[k])
            except ValueError:
                assert v == params[k]


def test_the_c_fmu_loop_order_is_derived_from_the_connections(tmp_path):
    d = tmp_path / "lag"
    subprocess.run([os.path.join(ROOT, "tests", "c_fmu", "build.sh"), str(d), sys.executable], check=True,
                   stdout=subprocess.DEVNULL)
    shutil.copy(os.path.join(ROOT, "tests", "c_fmu", "lag_loop.ssd"), d / "lag_loop.ssd")
    r = subprocess.run([marths_bin(), "system", str(d / "lag_loop.ssd")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    ours = json.loads(r.stdout)
    assert ours["order"] == ["b", "a", "c"]
    assert ours["components"][0]["parameters"] == {"k": "-0.5", "tau": "0.05", "label": "b lag"}
    comps, conns = fmpy_view(d / "lag_loop.ssd", tmp_path)
    same_up_to_number_text(ours, comps)
    assert ours["connections"] == conns
