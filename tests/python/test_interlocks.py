"""Safety interlocks: a run stops cleanly when an actuator stroke or a command voltage
passes its limit, or the response diverges, says which limit, when and where, and keeps the
results up to that step. The limits are the FMUs' own: the plant refuses commands beyond the
+/-50 mm stroke, the controller declares V1/V2 in [-10, 10] V (the servo-valve input range),
and the master stops on any Real output outside its declared [min, max] or not finite."""
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, fmu_path

# the module on one xdist worker (scripts/test: --dist loadgroup): its module fixtures run once
pytestmark = pytest.mark.xdist_group(__name__)

MARTHS = os.environ.get("MARTHS_BIN", str(ROOT / "target" / "release" / "marths"))
FMPY_MASTER = str(ROOT / "scripts" / "fmpy_master.py")
H = 1.0 / 1024
# El Centro x40 with the controller's command clamp opened past the actuator's stroke
STROKE_CASE = ["--scale", "40", "--trials", "1", "--set", "controller.u_max=100"]


def marths_run(out, *args):
    r = subprocess.run([MARTHS, "run", *args, "--quiet", "--no-plots", "--out", str(out)], capture_output=True,
                       text=True, timeout=600)
    return r


def fmpy_run(out, *args):
    return subprocess.run([sys.executable, FMPY_MASTER, *args, "--quiet", "--out", str(out)], capture_output=True,
                          text=True, timeout=900)


def rows_of(out):
    return np.genfromtxt(out / "results.csv", delimiter=",", names=True)


@pytest.fixture(scope="module")
def stroke_run(tmp_path_factory):
    """The stroke case through marths: it stops where the plant refuses a command."""
    fmu_path("plant")
    out = tmp_path_factory.mktemp("stroke")
    r = marths_run(out, *STROKE_CASE)
    assert r.returncode != 0
    return out


def test_a_stroke_past_its_limit_stops_the_run_and_keeps_the_rows(stroke_run):
    tmp_path = stroke_run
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


def first_past(x, lo, hi):
    """The first row whose value is outside [lo, hi]: the master checks the outputs after each
    step, so a run with that limit stops after step j - 1 and keeps rows 0 .. j - 1."""
    bad = (x < lo) | (x > hi)
    assert bad.any(), f"nothing outside [{lo}, {hi}]"
    return int(np.argmax(bad))


def assert_tripped_at(out, ref, instance, column, j, text):
    """The run in `out` stopped on `instance`'s interlock after step j - 1 with the message
    `text` (the value and the limit), keeping exactly the rows of the unlimited run `ref`
    before row j."""
    err = (out / "error.txt").read_text()
    t_trip = (j - 1) * H
    assert f"FMU {instance} " in err and f"at t = {t_trip} s (step {j - 1}," in err, (err, t_trip)
    assert text in err, (err, text)
    data = rows_of(out)
    assert len(data) == j and data["time"][-1] == pytest.approx(t_trip, abs=1e-12)
    assert np.array_equal(np.array(data.tolist()), np.array(ref[:j].tolist()))


def test_a_force_past_the_users_limit_stops_the_run(tmp_path):
    # an actuator's force capacity given on the command line (--limit NAME=MAX: [-MAX, MAX]):
    # El Centro x0.8 pushes load cell 1 past 1.5 kN early in the strong motion; the run stops
    # after the step before the first row of the unlimited run past it, with that row's value
    # in the message, and keeps the unlimited run's rows before it
    fmu_path("plant")
    ref_out = tmp_path / "unlimited"
    r = marths_run(ref_out, "--trials", "1", "--duration", "8")
    assert r.returncode == 0, r.stderr
    ref = rows_of(ref_out)
    j = first_past(ref["plantload1"], -1500, 1500)
    out = tmp_path / "limited"
    r = marths_run(out, "--trials", "1", "--limit", "plant.load1=1500")
    assert r.returncode != 0
    assert "interlock: output load1" in r.stderr and "[-1500, 1500] N" in r.stderr, r.stderr
    assert_tripped_at(out, ref, "plant", "plantload1", j,
                      f"interlock: output load1 = {float(ref['plantload1'][j])!r} N passed its limit [-1500, 1500] N")
    bad = subprocess.run([MARTHS, "run", "--trials", "1", "--quiet", "--no-plots", "--limit", "plant.nope=1",
                          "--out", str(tmp_path / "b")], capture_output=True, text=True, timeout=600)
    assert bad.returncode != 0 and 'plant has no Real output "nope"' in bad.stderr


def test_a_symmetric_limit_trips_on_its_lower_side_at_the_same_step_under_both_masters(stroke_run, tmp_path):
    """--limit plant.load1=100000 (the one-number form, [-100 kN, 100 kN]) in the stroke case,
    where load cell 1 passes -100 kN before +100 kN: marths and scripts/fmpy_master.py both stop
    after the step before that row, with the same message, and keep the unlimited run's rows
    before it, byte for byte between the two masters (a one-sided reading of the form, [0, MAX]
    or [-inf, MAX], stops elsewhere)."""
    ref = rows_of(stroke_run)
    load = ref["plantload1"]
    j = first_past(load, -100000, 100000)
    assert load[j] < -100000 and not (load[:j] > 100000).any(), "the lower side comes first"
    limit = ["--limit", "plant.load1=100000"]
    m, f = tmp_path / "marths", tmp_path / "fmpy"
    assert marths_run(m, *STROKE_CASE, *limit).returncode != 0
    assert_tripped_at(m, ref, "plant", "plantload1", j,
                      f"interlock: output load1 = {float(load[j])!r} N passed its limit [-100000, 100000] N")
    assert fmpy_run(f, *STROKE_CASE, *limit).returncode != 0
    f_err = (f / "error.txt").read_text()
    assert f"FMU plant at t = {(j - 1) * H} s (step {j - 1}): interlock: output load1 = {float(load[j])!r} N " \
           "passed its limit [-100000.0, 100000.0] N" in f_err, f_err
    assert (f / "results.csv").read_bytes() == (m / "results.csv").read_bytes()


def test_v_exceeded_is_true_exactly_where_a_voltage_passes_3_8_v(stroke_run):
    # its description: "|V1| or |V2| above 3.8 V (the realisability check)"; the stroke case
    # drives the voltages through 3.8 V both ways
    data = rows_of(stroke_run)
    v1, v2, flag = data["controllerV1"], data["controllerV2"], data["controllerV_exceeded"]
    want = (np.abs(v1) > 3.8) | (np.abs(v2) > 3.8)
    assert want.any() and (~want).any(), "the case crosses 3.8 V"
    assert np.array_equal(flag.astype(bool), want), np.flatnonzero(flag.astype(bool) != want)[:10]


@pytest.mark.parametrize("side", ["upper", "lower"])
def test_a_min_max_limit_trips_the_masters_interlock_before_the_plants_refusal(stroke_run, tmp_path, side):
    # --limit controller.u2=MIN:MAX with one side at 40 mm and the other out of reach: the
    # master stops on the controller's output at the first step whose u2 passes that side,
    # before the plant sees a command past its 50 mm stroke; the rows before that step are
    # the rows of the unlimited run, the failing step's row is not kept
    ref = rows_of(stroke_run)
    u2 = ref["controlleru2"]
    bad = u2 > 40 if side == "upper" else u2 < -40
    assert bad.any(), f"u2 passes the {side} 40 mm in the stroke case"
    j = int(np.argmax(bad))  # first row past the limit: the outputs after step j - 1
    limit = "controller.u2=-1e6:40" if side == "upper" else "controller.u2=-40:1e6"
    r = marths_run(tmp_path, *STROKE_CASE, "--limit", limit)
    assert r.returncode != 0
    err = (tmp_path / "error.txt").read_text()
    t_trip = (j - 1) * H
    assert f"FMU controller" in err and f"at t = {t_trip} s (step {j - 1}," in err, (err, t_trip)
    lo, hi = ("-1000000", "40") if side == "upper" else ("-40", "1000000")
    assert f"interlock: output u2 = {float(u2[j])!r} mm passed its limit [{lo}, {hi}] mm" in err, (err, u2[j])
    assert "is outside [-50, 50]" not in err, err  # not the plant's refusal
    data = rows_of(tmp_path)
    assert len(data) == j and data["time"][-1] == pytest.approx(t_trip, abs=1e-12)
    assert np.array_equal(np.array(data.tolist()), np.array(ref[:j].tolist()))
    t_refused = float((stroke_run / "error.txt").read_text().split("at t = ")[1].split(" s")[0])
    assert t_trip < t_refused


def test_the_fmpy_master_stops_on_the_same_interlocks_with_the_same_rows(stroke_run, tmp_path):
    """scripts/fmpy_master.py: the plant's refusal and the master's range check (a --limit)
    stop it at the same step as marths, with the same rows kept, byte for byte."""
    fa = tmp_path / "refused"
    r = fmpy_run(fa, *STROKE_CASE)
    assert r.returncode != 0
    err = (fa / "error.txt").read_text()
    t_m = (stroke_run / "error.txt").read_text().split("at t = ")[1].split(" s")[0]
    assert f"FMU plant at t = {t_m} s" in err , (err, t_m)
    assert (fa / "results.csv").read_bytes() == (stroke_run / "results.csv").read_bytes()
    ma, fb = tmp_path / "m_limit", tmp_path / "f_limit"
    limit = ["--limit", "controller.u2=-30:30"]
    assert marths_run(ma, *STROKE_CASE, *limit).returncode != 0
    r = fmpy_run(fb, *STROKE_CASE, *limit)
    assert r.returncode != 0
    m_err, f_err = (ma / "error.txt").read_text(), (fb / "error.txt").read_text()
    t_m = m_err.split("at t = ")[1].split(" s")[0]
    assert f"FMU controller at t = {t_m} s" in f_err and "interlock: output u2 = " in f_err, (f_err, t_m)
    assert "passed its limit [-30.0, 30.0] mm" in f_err, f_err
    assert (fb / "results.csv").read_bytes() == (ma / "results.csv").read_bytes()
    assert fmpy_run(tmp_path / "bad", "--limit", "controller.u2=5:-5").returncode != 0
    assert "MIN is above MAX" in (tmp_path / "bad" / "error.txt").read_text()
    assert fmpy_run(tmp_path / "nope", "--limit", "plant.nope=1").returncode != 0
    assert "plant has no Real output 'nope'" in (tmp_path / "nope" / "error.txt").read_text()
