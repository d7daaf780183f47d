"""The marths master on an FMU it did not build: `lag`, a small C FMU compiled here against the
FMI 2.0 headers that fmpy ships (tests/c_fmu). Its results must match fmpy's, alone
(`marths simulate` vs fmpy.simulate_fmu) and in a system (`marths run` vs
scripts/fmpy_master.py, byte for byte); the master's errors must name the cause."""

import os
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import fmpy_master  # noqa: E402
from conftest import fmu_path, marths_bin



def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def read_csv(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def test_simulate_matches_fmpy(marths, lag, tmp_path):
    out = tmp_path / "lag.csv"
    # a power-of-two step: fmpy passes h = t_{n+1} - t_n, which is then exactly h (with 0.01
    # it differs from 0.01 in the last bits and so does y)
    h = 2.0**-7
    r = run([marths, "simulate", str(lag / "lag.fmu"), "--stop", "1", "--step", str(h), "--set", "u=1.5",
             "--set", "k=3", "--set", "label=x y", "--out", str(out)])
    assert r.returncode == 0, r.stderr
    ours = read_csv(out)
    ref = simulate_fmu(str(lag / "lag.fmu"), stop_time=1.0, step_size=h, output_interval=h,
                       start_values={"u": 1.5, "k": 3.0, "label": "x y"}, output=["y", "ft", "steps", "positive"])
    assert len(ours) == len(ref) == 129
    for name in ("y", "ft", "steps", "positive"):
        np.testing.assert_array_equal(ours[name], ref[name].astype(float), err_msg=name)
    np.testing.assert_allclose(ours["time"], ref["time"], rtol=0, atol=1e-12)
    # the closed form of the lag: y(t) = k u (1 - exp(-t / tau))
    np.testing.assert_allclose(ours["y"], 4.5 * (1 - np.exp(-ours["time"] / 0.1)), rtol=1e-12, atol=1e-12)


def test_system_run_equals_fmpy_master_byte_for_byte(marths, lag, tmp_path):
    a, b = tmp_path / "rust", tmp_path / "fmpy"
    args = ["--system", str(lag / "lag_loop.ssd"), "--trials", "1", "--duration", "2", "--set", "c.tau=0.3"]
    r = run([marths, "run", *args, "--out", str(a), "--no-plots"])
    assert r.returncode == 0, r.stderr
    assert fmpy_master.main([*args, "--out", str(b), "--quiet"]) == 0
    ra, rb = (open(p / "results.csv").read() for p in (a, b))
    assert ra == rb
    data = read_csv(a / "results.csv")
    assert len(data) == 2 * 1024 + 1
    assert data.dtype.names[:5] == ("time", "by", "bft", "bsteps", "bpositive")  # b.y etc., dots dropped by numpy
    # order b -> a -> c: b steps first on a's old output, c sees a's new one in the same step
    t = data["time"]
    np.testing.assert_array_equal(t, np.arange(len(t)) / 1024.0)


def test_gauss_seidel_order_and_jacobi_by_hand(marths, lag, tmp_path):
    """First step of the loop b -> a -> c, by hand: y(h) = k u + (y0 - k u) exp(-h / tau).
    Gauss-Seidel: b sees a.y(0) = 1, a sees b's new y, c sees a's new y.
    Jacobi: every input is the output at t = 0."""
    res = {}
    for mode in ("gs", "jacobi"):
        out = tmp_path / mode
        extra = ["--jacobi"] if mode == "jacobi" else []
        r = run([marths, "run", "--system", str(lag / "lag_loop.ssd"), "--trials", "1", "--duration", "0.01",
                 "--out", str(out), "--no-plots", "--quiet", *extra])
        assert r.returncode == 0, r.stderr
        res[mode] = read_csv(out / "results.csv")
    h = 1 / 1024
    step = lambda k, u, y0, tau: k * u + (y0 - k * u) * np.exp(-h / tau)
    b1 = step(-0.5, 1.0, 0.0, 0.05)  # b: k -0.5, tau 0.05, u = a.y(0) = 1 in both schemes
    a_gs, a_jac = step(2.0, b1, 1.0, 0.2), step(2.0, 0.0, 1.0, 0.2)
    c_gs, c_jac = step(1.5, a_gs, 0.0, 0.1), step(1.5, 1.0, 0.0, 0.1)
    for mode, a1, c1 in (("gs", a_gs, c_gs), ("jacobi", a_jac, c_jac)):
        row = res[mode]
        assert row["by"][1] == pytest.approx(b1, rel=1e-14), mode
        assert row["ay"][1] == pytest.approx(a1, rel=1e-14), mode
        assert row["cy"][1] == pytest.approx(c1, rel=1e-14), mode
    assert abs(a_gs - a_jac) > 1e-5 and abs(c_gs - c_jac) > 1e-5  # the schemes are told apart


def test_fmu_error_mid_run_stops_keeps_results_and_says_where(marths, lag, tmp_path):
    out = tmp_path / "fail"
    r = run([marths, "run", "--system", str(lag / "lag_loop.ssd"), "--trials", "1", "--duration", "1",
             "--set", "a.fail_time=0.25", "--out", str(out), "--no-plots", "--quiet"])
    assert r.returncode != 0
    assert "FMU a " in r.stderr and "fmi2DoStep" in r.stderr and "fmi2Error" in r.stderr
    assert "t = 0.25 s" in r.stderr
    assert "failing at t = 0.250000" in r.stderr  # the FMU's own log message, formatted
    data = read_csv(out / "results.csv")
    assert data["time"][-1] == 0.25 and len(data) == 257
    assert "fmi2DoStep" in open(out / "error.txt").read()
    # fmi2Fatal: same report, and the master must not call the instance again (no crash)
    r = run([marths, "simulate", str(lag / "lag.fmu"), "--stop", "0.1", "--step", "0.01", "--set", "fatal=true",
             "--set", "fail_time=0.05", "--out", str(tmp_path / "fatal.csv")])
    assert r.returncode == 1 and "fmi2Fatal" in r.stderr
    assert len(read_csv(tmp_path / "fatal.csv")) == 6


def test_non_finite_outputs_are_not_passed_on(marths, lag, tmp_path):
    r = run([marths, "simulate", str(lag / "lag.fmu"), "--set", "k=1e308", "--set", "u=10", "--out", str(tmp_path / "x.csv")])
    assert r.returncode == 1 and "output ft is inf" in r.stderr and "not passed on" in r.stderr, r.stderr
    # mid-run: y grows to k u = 1e308 * 3 = inf only after the first step (y0 = 0)
    r = run([marths, "run", "--system", str(lag / "lag_loop.ssd"), "--trials", "1", "--duration", "1", "--set", "c.k=1e308",
             "--set", "a.y0=3", "--out", str(tmp_path / "nan"), "--quiet", "--no-plots"])
    assert r.returncode == 1 and "FMU c " in r.stderr and "output y is NaN" in r.stderr, r.stderr
    assert len(open(tmp_path / "nan" / "results.csv").readlines()) == 2  # header and the row at t0


def write_variant(lag, name, old, new):
    text = open(lag / "lag_loop.ssd").read()
    assert old in text
    p = lag / name
    p.write_text(text.replace(old, new))
    return p


def test_algebraic_loop_type_mismatch_unknown_variable_are_refused(marths, lag, tmp_path):
    # direct feedthrough both ways: ft depends on u (ModelStructure)
    loop = write_variant(lag, "alg.ssd", 'startElement="a" startConnector="y" endElement="b"',
                         'startElement="a" startConnector="ft" endElement="b"')
    loop.write_text(loop.read_text().replace('startElement="b" startConnector="y"', 'startElement="b" startConnector="ft"'))
    r = run([marths, "run", "--system", str(loop), "--trials", "1", "--out", str(tmp_path / "x")])
    assert r.returncode == 1 and "algebraic loop among b, a" in r.stderr, r.stderr
    with pytest.raises(fmpy_master.MasterError, match="algebraic loop"):
        fmpy_master.run(fmpy_master_args(["--system", str(loop), "--trials", "1", "--out", str(tmp_path / "y")]))
    # one direct connection in the loop is fine: it runs forward (b before a)
    ok = write_variant(lag, "ok.ssd", 'startElement="b" startConnector="y"', 'startElement="b" startConnector="ft"')
    r = run([marths, "run", "--system", str(ok), "--trials", "1", "--duration", "0.1", "--out", str(tmp_path / "z"),
             "--quiet", "--no-plots"])
    assert r.returncode == 0, r.stderr
    mism = write_variant(lag, "mism.ssd", 'startElement="a" startConnector="y" endElement="c"',
                         'startElement="a" startConnector="steps" endElement="c"')
    r = run([marths, "run", "--system", str(mism), "--trials", "1", "--out", str(tmp_path / "m")])
    assert r.returncode == 1 and "type mismatch, Integer output to Real input" in r.stderr, r.stderr
    unk = write_variant(lag, "unk.ssd", 'endConnector="u"/>\n    </ssd:Connections>', 'endConnector="uu"/>\n    </ssd:Connections>')
    r = run([marths, "run", "--system", str(unk), "--trials", "1", "--out", str(tmp_path / "u")])
    assert r.returncode == 1 and 'no variable "uu"' in r.stderr, r.stderr
    r = run([marths, "run", "--system", str(lag / "lag_loop.ssd"), "--set", "a.nope=1", "--trials", "1",
             "--out", str(tmp_path / "n")])
    assert r.returncode == 1 and 'no variable "nope"' in r.stderr
    r = run([marths, "run", "--system", str(lag / "lag_loop.ssd"), "--set", "q.k=1", "--trials", "1",
             "--out", str(tmp_path / "q")])
    assert r.returncode == 1 and 'no instance "q"' in r.stderr and "b, c, a" in r.stderr


def fmpy_master_args(argv):
    # the parsed options of fmpy_master.main, for calling run() directly
    return fmpy_master.parser().parse_args([*argv, "--quiet"])


def test_missing_corrupt_and_foreign_platform_fmus(marths, lag, tmp_path):
    r = run([marths, "simulate", str(tmp_path / "none.fmu")])
    assert r.returncode == 1 and "does not exist" in r.stderr
    bad = tmp_path / "bad.fmu"
    bad.write_bytes(b"not a zip at all")
    r = run([marths, "simulate", str(bad)])
    assert r.returncode == 1 and "not a valid zip" in r.stderr
    win = tmp_path / "win.fmu"
    with zipfile.ZipFile(lag / "lag.fmu") as src, zipfile.ZipFile(win, "w") as dst:
        dst.writestr("modelDescription.xml", src.read("modelDescription.xml"))
        dst.writestr("binaries/win64/lag.dll", b"MZ")
    r = run([marths, "simulate", str(win)])
    assert r.returncode == 1 and "no binary for this platform (linux64" in r.stderr and "it has: win64" in r.stderr
    # an aarch64 library in linux64 (FMPy's layout on ARM): the x86-64 master names the mismatch
    arm = tmp_path / "arm.fmu"
    elf = bytearray(64)
    elf[:7] = b"\x7fELF\x02\x01\x01"
    elf[18:20] = (0xB7).to_bytes(2, "little")
    with zipfile.ZipFile(lag / "lag.fmu") as src, zipfile.ZipFile(arm, "w") as dst:
        dst.writestr("modelDescription.xml", src.read("modelDescription.xml"))
        dst.writestr("binaries/linux64/lag.so", bytes(elf))
    r = run([marths, "simulate", str(arm)])
    assert r.returncode == 1 and "binaries/linux64/lag.so is built for ELF aarch64, not ELF x86-64" in r.stderr, r.stderr
    assert "mislabelled" in r.stderr
    evil = tmp_path / "evil.fmu"
    with zipfile.ZipFile(evil, "w") as z:
        z.writestr("../escape.txt", "x")
    r = run([marths, "simulate", str(evil)])
    assert r.returncode == 1 and "leaves the archive" in r.stderr
    # a GUID that does not match the binary: the FMU refuses, the master says so
    guid = tmp_path / "guid.fmu"
    with zipfile.ZipFile(lag / "lag.fmu") as src, zipfile.ZipFile(guid, "w") as dst:
        for n in src.namelist():
            data = src.read(n)
            if n == "modelDescription.xml":
                data = data.replace(b"8c4e810f", b"00000000")
            dst.writestr(n, data)
    r = run([marths, "simulate", str(guid)])
    assert r.returncode == 1 and "fmi2Instantiate" in r.stderr and "does not match" in r.stderr, r.stderr


def test_ssp_archive_runs_like_the_ssd(marths, lag, tmp_path):
    ssp = tmp_path / "loop.ssp"
    with zipfile.ZipFile(ssp, "w") as z:
        z.write(lag / "lag_loop.ssd", "SystemStructure.ssd")
        z.write(lag / "lag.fmu", "lag.fmu")
    outs = []
    for i, system in enumerate((ssp, lag / "lag_loop.ssd")):
        out = tmp_path / f"o{i}"
        r = run([marths, "run", "--system", str(system), "--trials", "1", "--duration", "0.5", "--out", str(out),
                 "--quiet", "--no-plots"])
        assert r.returncode == 0, r.stderr
        outs.append(open(out / "results.csv").read())
    assert outs[0] == outs[1]


def test_ryu_layout_of_the_python_writer():
    f = fmpy_master.fmt
    cases = {100.0: "100.0", 1e-5: "0.00001", 1e-6: "1e-6", 1.5e16: "1.5e16", 1e16: "1e16", 1e15: "1000000000000000.0",
             123.456: "123.456", -0.0: "-0.0", 0.1: "0.1", -2.5e-7: "-2.5e-7", 9.889476616025544e-05: "0.00009889476616025544"}
    for x, s in cases.items():
        assert f(x) == s, x
        assert float(f(x)) == x


def test_oscillator_fmu_matches_fmpy(marths, tmp_path):
    fmu = fmu_path("oscillator")
    out = tmp_path / "osc.csv"
    r = run([marths, "simulate", fmu, "--stop", "2", "--out", str(out)])
    assert r.returncode == 0, r.stderr
    ours = read_csv(out)
    names = [n for n in ours.dtype.names if n != "time"]
    ref = simulate_fmu(fmu, stop_time=2.0, step_size=1 / 1024, output_interval=1 / 1024, output=names)
    assert len(ours) == len(ref)
    for n in names:
        np.testing.assert_array_equal(ours[n], ref[n].astype(float), err_msg=n)


def test_realtime_pacing_does_not_change_the_results(marths, lag, tmp_path):
    """--realtime only waits: the rows are those of the same run without it, byte for byte, and
    the pacing report is printed. (How the waiting follows the clock is a question for the
    pacing logic's own tests, with a fake clock; wall time is measured by scripts/bench.)"""
    args = ["run", "--system", str(lag / "lag_loop.ssd"), "--trials", "1", "--duration", "0.5", "--no-plots"]
    paced = run([marths, *args, "--realtime", "--out", str(tmp_path / "rt")])
    assert paced.returncode == 0, paced.stderr
    assert "real-time pacing, trial 0: 512 steps paced" in paced.stdout and " missed (" in paced.stdout, paced.stdout
    free = run([marths, *args, "--quiet", "--out", str(tmp_path / "free")])
    assert free.returncode == 0, free.stderr
    a = (tmp_path / "rt" / "results.csv").read_text()
    assert a == (tmp_path / "free" / "results.csv").read_text()
    assert len(a.splitlines()) == 1 + 513  # header, t = 0 .. 0.5 s at 1/1024


def test_trials_default_to_one_without_a_plant_trial_parameter(marths, lag, tmp_path):
    r = run([marths, "run", "--system", str(lag / "lag_loop.ssd"), "--duration", "0.1", "--out", str(tmp_path / "a"),
             "--quiet", "--no-plots"])
    assert r.returncode == 0, r.stderr
    r = run([marths, "run", "--system", str(lag / "lag_loop.ssd"), "--trials", "2", "--out", str(tmp_path / "b")])
    assert r.returncode == 1 and "needs an instance `plant`" in r.stderr
