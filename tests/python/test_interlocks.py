"""Safety interlocks (issue 8): a run stops cleanly when an actuator stroke or a command voltage
passes its limit, or the response diverges, says which limit, when and where, and keeps the
results up to that step. The limits are the FMUs' own: the plant refuses commands beyond the
+/-50 mm stroke, the controller declares V1/V2 in [-10, 10] V (the servo-valve input range),
and the master stops on any Real output outside its declared [min, max] or not finite."""
import os
import subprocess

import numpy as np

from conftest import ROOT, fmu_path

MARTHS = os.environ.get("MARTHS_BIN", str(ROOT / "target" / "release" / "marths"))


def test_a_stroke_past_its_limit_stops_the_run_and_keeps_the_rows(tmp_path):
    fmu_path("plant")
    # El Centro x40 with the controller's command clamp opened past the actuator's stroke
    r = subprocess.run([MARTHS, "run", "--scale", "40", "--trials", "1", "--quiet", "--no-plots",
                        "--set", "controller.u_max=100", "--out", str(tmp_path)], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode != 0
    err = (tmp_path / "error.txt").read_text()
    assert "FMU plant" in err and "is outside [-50, 50]" in err and "at t = " in err, err
    data = np.genfromtxt(tmp_path / "results.csv", delimiter=",", names=True)
    t_stop = float(err.split("at t = ")[1].split(" s")[0])
    assert 5.0 < t_stop < 41.0 and abs(data["time"][-1] - t_stop) < 1e-9
    # the rows kept are those before the refusal: every recorded stroke inside the stroke
    assert "plantstroke1" in data.dtype.names and "plantstroke2" in data.dtype.names, data.dtype.names
    assert np.all(np.abs(data["plantstroke1"]) <= 50) and np.all(np.abs(data["plantstroke2"]) <= 50)
    assert np.isfinite(data["structurex27"]).all()


def test_a_command_voltage_past_its_limit_stops_the_run(tmp_path):
    out = tmp_path / "c.csv"
    r = subprocess.run([MARTHS, "simulate", fmu_path("controller"), "--set", "x_target=0.1", "--set", "u_max=200",
                        "--stop", "0.5", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert r.returncode != 0
    assert "interlock: output V1" in r.stderr and "[-10, 10] V" in r.stderr and "t = 0 s" in r.stderr, r.stderr
    assert out.exists()  # the rows so far are kept


def test_a_diverging_response_is_not_passed_on(tmp_path):
    # an oscillator at 1e308 m and 1e6 rad/s: its velocity overflows to infinity; the master
    # stops at the first non-finite output and says so
    out = tmp_path / "o.csv"
    r = subprocess.run([MARTHS, "simulate", fmu_path("oscillator"), "--set", "x0=1e308", "--set", "omega=1e6",
                        "--stop", "1", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert r.returncode != 0
    assert "is inf" in r.stderr and "diverged" in r.stderr, r.stderr


def test_a_force_past_the_users_limit_stops_the_run(tmp_path):
    # an actuator's force capacity given on the command line (--limit): El Centro x0.8 pushes
    # load cell 1 past 1.5 kN early in the strong motion
    fmu_path("plant")
    r = subprocess.run([MARTHS, "run", "--trials", "1", "--quiet", "--no-plots", "--limit", "plant.load1=1500",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert r.returncode != 0
    assert "interlock: output load1" in r.stderr and "[-1500, 1500] N" in r.stderr, r.stderr
    data = np.genfromtxt(tmp_path / "results.csv", delimiter=",", names=True)
    assert 5.0 < data["time"][-1] < 41.0
    bad = subprocess.run([MARTHS, "run", "--trials", "1", "--quiet", "--no-plots", "--limit", "plant.nope=1",
                          "--out", str(tmp_path / "b")], capture_output=True, text=True, timeout=600)
    assert bad.returncode != 0 and 'plant has no Real output "nope"' in bad.stderr
