"""Shared fixtures: the packaged FMUs (built by scripts/build-fmus, which scripts/test runs)."""
import os
import pathlib
import sys

import shutil
import subprocess
from importlib.machinery import SourceFileLoader
from importlib.util import module_from_spec, spec_from_loader

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmu"
# the FMI 3.0 archives of the same FMUs (scripts/build-fmus packages both)
FMU3_DIR = ROOT / "target" / "fmu3"
# the benchmark's data: MARTHS_BENCHMARK_DIR, or ../shared/benchmark beside the checkout
BENCH = pathlib.Path(os.environ.get("MARTHS_BENCHMARK_DIR") or ROOT.parent / "shared" / "benchmark")
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))


def _fmu_list():
    """scripts/fmu-list as a module: the workspace's one list of FMUs."""
    loader = SourceFileLoader("fmu_list", str(ROOT / "scripts" / "fmu-list"))
    module = module_from_spec(spec_from_loader("fmu_list", loader))
    loader.exec_module(module)
    return module


# every FMU of the workspace's list, and the FMUs of the v-maRTHS loop among them
_FMU_LIST = _fmu_list()
ALL_FMUS = [e["id"] for e in _FMU_LIST.fmus(fmi="2.0")]
SUITE = [e["id"] for e in _FMU_LIST.fmus(suite_only=True, fmi="2.0")]
# the FMUs packaged for FMI 3.0 (target/fmu3), and the loop's among them
ALL_FMUS3 = [e["id"] for e in _FMU_LIST.fmus(fmi="3.0")]
SUITE3 = [e["id"] for e in _FMU_LIST.fmus(suite_only=True, fmi="3.0")]


def fmu_path(name):
    p = FMU_DIR / f"{name}.fmu"
    if not p.exists():
        pytest.fail(f"{p} is missing: run scripts/build-fmus first (scripts/test does)")
    return str(p)


def fmu3_path(name):
    p = FMU3_DIR / f"{name}.fmu"
    if not p.exists():
        pytest.fail(f"{p} is missing: run scripts/build-fmus first (scripts/test does)")
    return str(p)


@pytest.fixture(scope="module")
def suite_fmus():
    """The suite's packaged FMUs by name: a missing one fails with the remedy (fmu_path), it
    does not skip the tests that need it."""
    return {n: fmu_path(n) for n in SUITE}


@pytest.fixture
def oscillator_fmu():
    return fmu_path("oscillator")


def pytest_configure(config):
    """Every skip prints its reason in the summary (as -rs would): outside CI a skip is allowed,
    never silent."""
    chars = config.option.reportchars
    if "s" not in chars and "a" not in chars and "A" not in chars:
        config.option.reportchars = chars + "s"


def _no_skip_under_ci(rep):
    """Under CI (CI=true) nothing may be skipped: scripts/test builds every FMU and installs
    every package first, so a skip there means something is missing, which is a failure.
    Outside CI a skip stays a skip, and pytest's summary (-rs) prints its reason."""
    if os.environ.get("CI") and rep.skipped:
        rep.outcome = "failed"
        rep.longrepr = f"skipped under CI, which must run everything: {rep.longrepr}"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """A test's skip (pytest.skip, skipif) under CI is a failure (see _no_skip_under_ci)."""
    outcome = yield
    _no_skip_under_ci(outcome.get_result())


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    """A module's skip at collection (pytest.importorskip at import time) under CI is a
    failure too: pytest_runtest_makereport never sees a module that was not collected."""
    outcome = yield
    _no_skip_under_ci(outcome.get_result())


def marths_bin():
    """The release `marths` (MARTHS_BIN if set; scripts/test sets it to the binary it built)."""
    if os.environ.get("MARTHS_BIN"):
        return os.environ["MARTHS_BIN"]
    subprocess.run(["cargo", "build", "-q", "--release", "-p", "marths"], cwd=ROOT, check=True)
    return os.path.join(ROOT, "target", "release", "marths")


@pytest.fixture(scope="session")
def opencv_tracker_fmu():
    """The outside tracker FMU (tests/opencv_tracker), built by scripts/build-opencv-tracker at
    the path systems/vmarths_virtual_camera_opencv_fmi3.ssd names. The modules that use it share
    the xdist group OPENCV_GROUP, so one worker builds it once a run."""
    r = subprocess.run([os.path.join(ROOT, "scripts", "build-opencv-tracker")], capture_output=True, text=True,
                       cwd=ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout.strip().splitlines()[-1]


OPENCV_GROUP = "opencv_tracker"


@pytest.fixture(scope="module")
def marths():
    """Path of the release `marths` binary (see marths_bin)."""
    return marths_bin()


@pytest.fixture(scope="module")
def lag(tmp_path_factory):
    """The C test FMUs (tests/c_fmu, compiled now against fmpy's FMI 2.0 headers) and their
    three-FMU loop system, in a fresh directory."""
    d = tmp_path_factory.mktemp("lag")
    subprocess.run([os.path.join(ROOT, "tests", "c_fmu", "build.sh"), str(d), sys.executable], check=True,
                   stdout=subprocess.DEVNULL)
    shutil.copy(os.path.join(ROOT, "tests", "c_fmu", "lag_loop.ssd"), d / "lag_loop.ssd")
    return d
