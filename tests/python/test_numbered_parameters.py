"""String parameters and their numbers (issue 29): every String parameter that picks one of a few
names has an Integer parameter `<name>_id` (1 = the first name), so that SSP hosts whose import
binds no Strings (OMSimulator) can choose a mode. The shipped systems bind only the numbers; the
FMUs keep the pair in step (the last set wins) and so does marths."""

import json
import pathlib
import re
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from conftest import ROOT, fmu3_path, fmu_path, marths_bin

SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
SYSTEMS = sorted((ROOT / "systems").glob("*.ssd"))

# (FMU, String parameter): its names in number order (what docs/HOSTS.md lists)
NAMES = {
    ("structure", "mode"): ["numerical", "reference"],
    ("structure", "record"): ["elcentro", "kobe", "morgan"],
    ("controller", "mode"): ["seed-pi", "improved"],
    ("controller", "feedback"): ["actuators", "camera"],
    ("plant", "mode"): ["state-space", "virtual"],
    ("plant", "tracker"): ["improved", "seed-lk", "external", "events"],
}


def names_in(description):
    m = re.search(r": ((?:\d+ = [^,(]+, )*\d+ = [^,(]+) \(0: another value of", description)
    assert m, description
    items = [i.split(" = ") for i in m.group(1).split(", ")]
    assert [int(k) for k, _ in items] == list(range(1, len(items) + 1))
    return [n for _, n in items]


@pytest.mark.parametrize("version", ["2.0", "3.0"])
@pytest.mark.parametrize("fmu,string", sorted(NAMES))
def test_each_mode_has_a_number_that_lists_its_names(fmu, string, version):
    path = fmu_path(fmu) if version == "2.0" else fmu3_path(fmu)
    md = read_model_description(path)
    by_name = {v.name: v for v in md.modelVariables}
    s, n = by_name[string], by_name[f"{string}_id"]
    assert s.type == "String" and s.causality == "parameter"
    assert n.type in ("Integer", "Int32") and n.causality == "parameter" and n.variability == "fixed"
    names = names_in(n.description)
    assert names == NAMES[(fmu, string)]
    assert int(n.start) == names.index(s.start) + 1, "the number's start names the String's start"
    assert (int(n.min), int(n.max)) == (0, len(names))


def _slave(fmu, version):
    path = fmu_path(fmu) if version == "2.0" else fmu3_path(fmu)
    md = read_model_description(path)
    d = extract(path)
    cls = FMU2Slave if version == "2.0" else FMU3Slave
    s = cls(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="n")
    s.instantiate()
    # reads are allowed from Initialization Mode on (each builds the model from what was set)
    if version == "2.0":
        s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    if version == "2.0":
        get_i, set_i = (lambda v: s.getInteger([vr[v]])[0]), (lambda v, x: s.setInteger([vr[v]], [x]))
    else:
        get_i, set_i = (lambda v: s.getInt32([vr[v]])[0]), (lambda v, x: s.setInt32([vr[v]], [x]))
    get_s = lambda v: s.getString([vr[v]])[0].decode() if isinstance(s.getString([vr[v]])[0], bytes) else s.getString([vr[v]])[0]
    set_s = lambda v, x: s.setString([vr[v]], [x])
    return s, get_i, set_i, get_s, set_s


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_setting_either_sets_both_and_the_last_set_wins(version, tmp_path):
    record = tmp_path / "my_record.csv"
    record.write_text("0,0\n1,0.1\n")
    s, get_i, set_i, get_s, set_s = _slave("structure", version)
    try:
        assert (get_s("mode"), get_i("mode_id")) == ("numerical", 1)
        set_i("mode_id", 2)
        assert (get_s("mode"), get_i("mode_id")) == ("reference", 2)
        set_s("mode", "numerical")
        assert (get_s("mode"), get_i("mode_id")) == ("numerical", 1)
        # a record file is none of the names: number 0; 0 set leaves the String as it is
        set_s("record", str(record))
        assert get_i("record_id") == 0
        set_i("record_id", 0)
        assert get_s("record") == str(record)
        set_i("record_id", 3)
        assert (get_s("record"), get_i("record_id")) == ("morgan", 3)
        # out of range: refused, nothing changes
        with pytest.raises(Exception):
            set_i("record_id", 4)
        assert (get_s("record"), get_i("record_id")) == ("morgan", 3)
    finally:
        s.freeInstance()


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_a_mode_chosen_by_number_runs_as_the_one_chosen_by_name(version):
    path = fmu_path("structure") if version == "2.0" else fmu3_path("structure")
    kw = dict(stop_time=7.0, output_interval=1 / 64, step_size=1 / 1024, output=["x27", "theta21", "x13", "ag"])
    by_name = simulate_fmu(path, start_values={"mode": "reference", "record": "kobe"}, **kw)
    by_number = simulate_fmu(path, start_values={"mode_id": 2, "record_id": 2}, **kw)
    default = simulate_fmu(path, **kw)
    for c in kw["output"]:
        assert np.array_equal(by_name[c], by_number[c]), c
    assert not np.array_equal(by_name["ag"], default["ag"]), "the record changed the run"
    assert not np.array_equal(by_name["x13"], default["x13"]), "the mode changed the run"


@pytest.mark.parametrize("ssd", SYSTEMS, ids=lambda p: p.name)
def test_the_shipped_systems_bind_no_strings(ssd):
    root = ET.parse(ssd).getroot()
    params = list(root.iter(f"{SSV}Parameter"))
    assert params
    for p in params:
        kinds = [c.tag.replace(SSV, "") for c in p]
        assert kinds[0] in ("Real", "Integer", "Boolean"), (p.get("name"), kinds)


def _run(tmp_path, name, *args):
    out = tmp_path / name
    r = subprocess.run(
        [marths_bin(), "run", "--trials", "1", "--duration", "0.5", "--no-plots", "--out", str(out), *args],
        capture_output=True,
        text=True,
    )
    return r, out


def test_marths_reads_the_numbers_as_names_and_a_name_overrides_a_bound_number(tmp_path):
    r, out = _run(tmp_path, "by_number", "--set", "controller.mode_id=2", "--set", "structure.record_id=2",
                  "--set", "reference.record_id=2")
    assert r.returncode == 0, r.stderr
    by_number = json.loads((out / "indices.json").read_text())
    assert by_number["settings"]["controller_mode"] == "improved"
    assert by_number["settings"]["record"] == "kobe"
    r, out = _run(tmp_path, "by_name", "--set", "controller.mode=improved", "--record", "kobe")
    assert r.returncode == 0, r.stderr
    by_name = json.loads((out / "indices.json").read_text())
    assert by_name["trials"] == by_number["trials"]
    assert (out / "results.csv").read_text() == (tmp_path / "by_number" / "results.csv").read_text()


def test_a_system_binding_a_string_and_its_number_to_different_names_is_refused(tmp_path):
    text = (ROOT / "systems" / "vmarths_state_space.ssd").read_text()
    both = text.replace(
        '<ssv:Parameter name="mode_id"><ssv:Integer value="1"/></ssv:Parameter><!-- mode = seed-pi -->',
        '<ssv:Parameter name="mode_id"><ssv:Integer value="1"/></ssv:Parameter>'
        '<ssv:Parameter name="mode"><ssv:String value="improved"/></ssv:Parameter>',
    )
    assert both != text
    ssd = tmp_path / "both.ssd"
    ssd.write_text(both.replace("../target/", f"{ROOT}/target/"))
    r, _ = _run(tmp_path, "both", "--system", str(ssd))
    assert r.returncode != 0
    assert "binds controller.mode = improved and controller.mode_id = 1 (seed-pi)" in r.stderr, r.stderr
