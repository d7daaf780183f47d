"""The release archive (scripts/release): what a lab downloads holds the FMI 2.0 and 3.0 FMUs
with their three platforms, the SSP systems, marths for linux64, win64 and aarch64-linux, the
docs and checksums; unpacked into an empty folder it runs the state-space loop on its own (only
MARTHS_BENCHMARK_DIR set), natively and with the win64 marths.exe under Wine."""
import os
import shutil
import subprocess
import tarfile
import zipfile

import numpy as np
import pytest

from conftest import BENCH, ROOT, _FMU_LIST

# the module on one xdist worker (scripts/test: --dist loadgroup): its module fixtures run once
pytestmark = pytest.mark.xdist_group(__name__)

RUN = ["run", "--trials", "1", "--duration", "1", "--no-plots", "--quiet"]


def tool(name):
    p = shutil.which(name)
    if not p:
        pytest.fail(f"{name} is missing: scripts/setup installs it")
    return p


@pytest.fixture(scope="module")
def release(tmp_path_factory):
    out = tmp_path_factory.mktemp("dist")
    r = subprocess.run([str(ROOT / "scripts" / "release"), "--prebuilt", "--out", str(out)], cwd=ROOT,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    tgz, zp = r.stdout.split()
    unpacked = tmp_path_factory.mktemp("unpacked")
    with tarfile.open(tgz) as t:
        t.extractall(unpacked, filter="data")
    (root,) = list(unpacked.iterdir())
    return root, tgz, zp, r.stderr


def test_the_archive_holds_every_fmu_system_binary_and_its_checksums(release):
    root, tgz, zp, notes = release
    assert root.name.startswith("marths-")
    fmu2 = sorted(p.stem for p in (root / "fmu").glob("*.fmu"))
    fmu3 = sorted(p.stem for p in (root / "fmu3").glob("*.fmu"))
    assert fmu2 == sorted(e["id"] for e in _FMU_LIST.fmus(fmi="2.0"))
    assert fmu3 == sorted(e["id"] for e in _FMU_LIST.fmus(fmi="3.0"))
    with zipfile.ZipFile(root / "fmu" / "plant.fmu") as z:
        folders = {n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") > 1}
    assert folders == {"linux64", "win64", "aarch64-linux"}
    for b in ("bin/linux64/marths", "bin/win64/marths.exe", "bin/aarch64-linux/marths", "README.md",
              "docs/CONTROLLER_INTERFACE.md", "docs/examples/controllers/python_pi/pi_controller.py"):
        assert (root / b).is_file(), b
    for ssd in (root / "systems").glob("*.ssd"):
        assert "../target/" not in ssd.read_text(), ssd
    assert (root / "systems" / "vmarths_state_space.ssd").is_file()
    assert "vmarths_virtual_camera_opencv_fmi3.ssd left out" in notes
    r = subprocess.run(["sha256sum", "-c", "--quiet", "SHA256SUMS"], cwd=root, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    listed = len((root / "SHA256SUMS").read_text().splitlines())
    assert listed == sum(1 for p in root.rglob("*") if p.is_file()) - 1
    with zipfile.ZipFile(zp) as z, tarfile.open(tgz) as t:
        assert sorted(n for n in z.namelist() if not n.endswith("/")) == sorted(m.name for m in t.getmembers()
                                                                                if m.isfile())


def clean_env(**extra):
    """Only what a user's shell has: no MARTHS_* but the benchmark data, no venv."""
    env = {k: os.environ[k] for k in ("PATH", "HOME", "LANG") if k in os.environ}
    env["MARTHS_BENCHMARK_DIR"] = str(BENCH)
    env.update(extra)
    return env


def results(path):
    with open(path) as f:
        head = f.readline().strip().split(",")
    return head, np.loadtxt(path, delimiter=",", skiprows=1)


def test_the_unpacked_release_runs_the_loop_alone_natively_and_under_wine(release, tmp_path):
    root, _, _, _ = release
    work = tmp_path / "empty"
    work.mkdir()
    r = subprocess.run([str(root / "bin" / "linux64" / "marths"), *RUN, "--out", str(work / "linux")], cwd=work,
                       env=clean_env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    report = (work / "linux" / "report.html").read_text()
    assert str(root / "systems") in report and str(ROOT) not in report, "the run used files outside the release"
    # the win64 master, from the release's bin/win64 (it finds systems/ above itself); Wine 8
    # lacks ProcessPrng, which Windows has: the test's shim goes beside the exe
    exe = root / "bin" / "win64" / "marths.exe"
    subprocess.run([tool("x86_64-w64-mingw32-gcc"), "-shared", "-O2", "-o", str(exe.parent / "bcryptprimitives.dll"),
                    str(ROOT / "tests" / "python" / "wine" / "bcryptprimitives.c"), "-ladvapi32"], check=True)
    env = clean_env(WINEPREFIX=str(ROOT / "target" / "wine-prefix"), WINEDEBUG="-all",
                    WINEDLLOVERRIDES="mscoree,mshtml=d;bcryptprimitives=n,b")
    r = subprocess.run([tool("wine"), str(exe), *RUN, "--out", str(work / "win")], cwd=work, env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    (ha, a), (hb, b) = results(work / "linux" / "results.csv"), results(work / "win" / "results.csv")
    assert ha == hb and a.shape == b.shape
    scale = np.maximum(np.abs(a).max(axis=0), np.finfo(float).tiny)
    assert ((np.abs(a - b) / scale).max()) <= 1e-12
