"""Binary outputs are never zero bytes long (issue 29): some hosts cannot record an empty Binary
(fmusim 0.0.39 crashed on the FMI 3.0 plant's empty `image`). Without a frame the plant's
`image` is the 20-byte header alone (magic MGF1, every other field 0), which the tracker FMU
reads as no frame."""

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave

from conftest import fmu3_path

NO_FRAME = b"MGF1" + bytes(16)


def _slave(name, **start):
    path = fmu3_path(name)
    md = read_model_description(path)
    s = FMU3Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    s.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    for k, v in start.items():
        s.setInt32([vr[k]], [v])
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    return s, vr


def test_the_plant_without_frames_outputs_the_header_alone():
    s, vr = _slave("plant")
    try:
        assert s.getBinary([vr["image"]]) == [NO_FRAME]
        t = 0.0
        for _ in range(5):
            s.doStep(t, 0.001)
            t += 0.001
        assert s.getBinary([vr["image"]]) == [NO_FRAME]
    finally:
        s.terminate()
        s.freeInstance()


def test_the_tracker_reads_the_header_alone_as_no_frame():
    s, vr = _slave("tracker")
    try:
        s.setBinary([vr["image"]], [NO_FRAME])
        s.doStep(0.0, 0.001)
        assert s.getInt32([vr["frame"]]) == [0]
        assert s.getFloat64([vr["x_camera"], vr["theta_camera"]]) == [0.0, 0.0]
        # a header with another magic is still an error that names it
        s.setBinary([vr["image"]], [b"MGF2" + bytes(16)])
        with pytest.raises(Exception):
            s.doStep(0.001, 0.001)
    finally:
        s.freeInstance()


def test_marths_pack_writes_the_fmi3_systems_signal_filter_without_the_binary_variables(tmp_path):
    import subprocess
    import zipfile
    import xml.etree.ElementTree as ET

    from conftest import ROOT, marths_bin

    ssp = tmp_path / "s.ssp"
    r = subprocess.run([marths_bin(), "pack", str(ROOT / "systems" / "vmarths_state_space_fmi3.ssd"), "--out", str(ssp)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with zipfile.ZipFile(ssp) as z:
        names = [e.get("name") for e in ET.fromstring(z.read("resources/signalFilter.xml"))]
    prefix = "vmarths_state_space_fmi3.vmarths_state_space_fmi3."
    assert names and all(n.startswith(prefix) for n in names)
    plant = {n[len(prefix) + len("plant."):] for n in names if n.startswith(prefix + "plant.")}
    md = read_model_description(fmu3_path("plant"))
    assert plant == {v.name for v in md.modelVariables if v.type != "Binary"}
    assert "image" not in plant and "x_camera" in plant
