"""`marths info FMU` against fmpy's reading of the same modelDescription.xml: the model, the
GUID (FMI 3.0: the instantiationToken), the default experiment and every variable with its
causality, for every FMU of the suite in both FMI versions."""
import re
import subprocess

import pytest
from fmpy import read_model_description

from conftest import ALL_FMUS, ALL_FMUS3, fmu3_path, fmu_path

CASES = [(n, fmu_path) for n in ALL_FMUS] + [(n, fmu3_path) for n in ALL_FMUS3]


@pytest.mark.parametrize("name,path_of", CASES, ids=[f"{n}-{p.__name__}" for n, p in CASES])
def test_info_lists_what_fmpy_reads(marths, name, path_of):
    path = path_of(name)
    r = subprocess.run([marths, "info", path], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    md = read_model_description(path)
    out = r.stdout
    assert re.search(rf"FMI Version +{re.escape(md.fmiVersion)}$", out, re.M), out[:400]
    assert re.search(rf"Model Name +{re.escape(md.modelName)}$", out, re.M)
    assert md.guid in out
    if md.defaultExperiment is not None and md.defaultExperiment.stepSize is not None:
        assert re.search(rf"Step Size +{float(md.defaultExperiment.stepSize)!r}$", out, re.M), out[:600]
    rows = {m.group(1): m.group(2) for m in re.finditer(r"^  (\S+) +(\w+) +(?:Real|Integer|Boolean|String|Binary) ",
                                                        out, re.M)}
    # every variable the host moves (FMI 3.0: the scalar ones of the types it supports) is listed
    want = {v.name: v.causality for v in md.modelVariables
            if v.type in ("Real", "Integer", "Enumeration", "Boolean", "String", "Float64", "Int32", "Binary")
            and not getattr(v, "dimensions", None)}
    assert rows == want


def test_info_of_a_missing_file_says_so(marths, tmp_path):
    r = subprocess.run([marths, "info", str(tmp_path / "none.fmu")], capture_output=True, text=True)
    assert r.returncode == 1 and "does not exist" in r.stderr
