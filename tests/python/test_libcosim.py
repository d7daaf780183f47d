"""The v-maRTHS state-space system in libcosim (Open Simulation Platform), loaded by libcosim's
own SSP parser from systems/vmarths_state_space.ssd as shipped, stepped with libcosim's
integer-nanosecond fixed step (1/1024 s -> 976562 ns) over the whole El Centro x0.8 record;
`marths indices` evaluates what libcosim recorded.

libcosim's fixed-step master is Jacobi-type, so the seed PI is compared with
`marths run --jacobi`; the improved controller must meet its tracking goals there too.

The virtual camera system (systems/vmarths_virtual_camera.ssd) at a 1 ms step through 1 s of
motion: with `plant.camera_pipeline` on, the camera readings are those of the inline camera
one step later, bit for bit, and the bay's motion is unchanged.
"""
import json
import subprocess

import numpy as np
import pytest

from conftest import ROOT
from libcosim_run import run_ssp

# the module on one xdist worker (scripts/test: --dist loadgroup): its module fixtures run once
pytestmark = pytest.mark.xdist_group(__name__)

SSD = ROOT / "systems" / "vmarths_state_space.ssd"
STEP_NS = 976_562
RECORD_S = 41.18


def indices(marths, csv):
    out = subprocess.run([marths, "indices", str(csv), "--fs", repr(1e9 / STEP_NS)], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)["indices"]


@pytest.fixture(scope="module")
def improved(marths, tmp_path_factory):
    csv = tmp_path_factory.mktemp("libcosim") / "improved" / "results.csv"
    _, rows = run_ssp(SSD, STEP_NS, RECORD_S, initial={("controller", "mode"): "improved"}, out_csv=str(csv))
    assert len(rows) == RECORD_S * 1e9 // STEP_NS
    return indices(marths, csv)


def test_improved_controller_tracks_in_libcosim(improved):
    print(f"libcosim, improved: J1 = {improved['J1']} ms, J2 = {improved['J2']} %")
    assert max(improved["J2"]) <= 2.0
    assert max(abs(j) for j in improved["J1"]) <= 1.0


def test_seed_pi_in_libcosim_is_marths_jacobi(marths, tmp_path):
    csv = tmp_path / "seed" / "results.csv"
    run_ssp(SSD, STEP_NS, RECORD_S, out_csv=str(csv))
    lc = indices(marths, csv)
    subprocess.run([marths, "run", "--jacobi", "--trials", "1", "--no-plots", "--quiet", "--out",
                    str(tmp_path / "m")], check=True)
    ref = json.load(open(tmp_path / "m" / "indices.json"))["trials"][0]
    print(f"seed PI: libcosim J2 = {lc['J2']}, marths --jacobi J2 = {ref['J2']}; "
          f"J1 {lc['J1']} vs {ref['J1']} ms")
    # one entry per actuator in both (zip would stop at the shorter list)
    for j in ("J1", "J2"):
        assert len(lc[j]) == len(ref[j]) == 2, (j, lc[j], ref[j])
    for a, b in zip(lc["J2"], ref["J2"], strict=True):
        assert abs(a - b) <= 1.0
    for a, b in zip(lc["J1"], ref["J1"], strict=True):
        assert abs(a - b) <= 1.0


def test_a_packed_ssp_archive_runs_in_libcosim_as_the_ssd(marths, tmp_path):
    ssp = tmp_path / "vmarths.ssp"
    subprocess.run([marths, "pack", str(SSD), "--out", str(ssp)], check=True)
    _, a = run_ssp(ssp, STEP_NS, 0.2)
    _, b = run_ssp(SSD, STEP_NS, 0.2)
    assert len(a) == 204 and a == b


def test_the_pipelined_camera_in_libcosim_at_1ms_is_the_inline_camera_one_step_later():
    ssd = ROOT / "systems" / "vmarths_virtual_camera.ssd"
    runs = {}
    for pipe in (False, True):
        columns, rows = run_ssp(ssd, 1_000_000, 6.0, initial={("plant", "camera_pipeline"): pipe})
        runs[pipe] = np.array(rows)
    col = {name: j for j, name in enumerate(columns)}
    inline, piped = runs[False], runs[True]
    assert len(inline) == 6000
    for name in ("plant.x_camera", "plant.theta_camera"):
        j = col[name]
        assert np.ptp(inline[:, j]) > 1e-4, f"{name}: the camera must see El Centro's motion (from 4.98 s)"
        assert np.array_equal(piped[1:, j], inline[:-1, j]), name
    j = col["plant.x_node"]
    assert np.array_equal(piped[:, j], inline[:, j]), "the camera's timing must not move the bay"
