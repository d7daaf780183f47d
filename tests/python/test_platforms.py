"""The FMUs' other platforms, run here: every .fmu carries linux64, win64 and aarch64-linux
binaries (scripts/build-fmus); the win64 ones run inside the win64 marths master under Wine,
the aarch64 ones inside the aarch64 master under qemu-user, and their results match linux64.

- Headers and exports: `file` names each binary's architecture; the export tables (objdump)
  hold every function FMI 2.0 requires of a co-simulation FMU, taken from the FMI 2.0 header
  fmi2Functions.h that fmpy ships (the common and co-simulation sections).
- win64 imports: only DLLs that Windows itself ships (no MinGW runtime next to the FMU).
- Runs: 10 s of El Centro through the state-space v-maRTHS loop, the same command on the three
  masters; every column equal to 1e-12 of its range (the report says how many are
  bit-identical), and the misuse sweep `marths check` on the win64 binaries under Wine.
"""
import csv
import os
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest

from conftest import ALL_FMUS, ROOT, fmu_path

ALL = ALL_FMUS
WIN_TARGET = ROOT / "target" / "cross" / "x86_64-pc-windows-gnu" / "release"
ARM_TARGET = ROOT / "target" / "cross" / "aarch64-unknown-linux-gnu" / "release"
# `file` says, per platform folder
ARCH = {
    "linux64": ("so", ("ELF 64-bit LSB shared object", "x86-64")),
    "win64": ("dll", ("PE32+ executable", "x86-64", "MS Windows")),
    "aarch64-linux": ("so", ("ELF 64-bit LSB shared object", "ARM aarch64")),
}
OBJDUMP = {"linux64": "objdump", "win64": "x86_64-w64-mingw32-objdump", "aarch64-linux": "aarch64-linux-gnu-objdump"}
# DLLs every 64-bit Windows 10/11 has in System32 (the Win32 API, the C runtime msvcrt/ucrt,
# the API sets, and for the plant's renderer the graphics stack): anything else, e.g.
# libgcc_s_seh-1.dll, libwinpthread-1.dll or vcruntime140.dll, would have to ship with the FMU
WINDOWS_DLLS = {
    "kernel32.dll", "ntdll.dll", "msvcrt.dll", "ucrtbase.dll", "userenv.dll", "ws2_32.dll",
    "bcryptprimitives.dll", "bcrypt.dll", "advapi32.dll", "user32.dll", "gdi32.dll", "opengl32.dll",
    "dxgi.dll", "d3d12.dll", "d3dcompiler_47.dll", "combase.dll", "ole32.dll", "oleaut32.dll",
    "rpcrt4.dll", "shell32.dll", "secur32.dll", "crypt32.dll", "dwmapi.dll", "uxtheme.dll", "setupapi.dll",
}
RUN = ["run", "--system", "systems/vmarths_state_space.ssd", "--duration", "10", "--trials", "2",
       "--quiet", "--no-plots"]


def required_fmi2_functions():
    """The FMI 2.0 co-simulation API: every fmi2FullName define of fmi2Functions.h outside its
    Model Exchange section."""
    import fmpy
    header = os.path.join(os.path.dirname(fmpy.__file__), "c-code", "fmi2Functions.h")
    names, section = [], "common"
    for line in open(header):
        if "Functions for FMI2 for Model Exchange" in line:
            section = "me"
        elif "Functions for FMI2 for Co-Simulation" in line:
            section = "cs"
        m = re.match(r"#define\s+(fmi2\w+)\s+fmi2FullName\(", line)
        if m and section != "me":
            names.append(m.group(1))
    assert len(names) > 30, f"could not read the function list from {header}"
    return set(names)


def binaries(name, tmp_path):
    """{platform folder: path of the unpacked binary} of a packaged FMU."""
    out = {}
    with zipfile.ZipFile(fmu_path(name)) as z:
        for n in z.namelist():
            m = re.fullmatch(r"binaries/([^/]+)/" + name + r"\.(so|dll)", n)
            if m:
                out[m.group(1)] = z.extract(n, tmp_path / name)
    return out


def tool(name):
    path = shutil.which(name)
    if path is None:
        pytest.fail(f"{name} is missing: scripts/setup installs it (scripts/test runs setup)")
    return path


@pytest.mark.parametrize("name", ALL)
def test_each_fmu_carries_three_platforms_that_export_the_fmi2_api(name, tmp_path):
    found = binaries(name, tmp_path)
    assert sorted(found) == sorted(ARCH), f"{name}.fmu has binaries for {sorted(found)}"
    need = required_fmi2_functions()
    for folder, path in found.items():
        ext, says = ARCH[folder]
        assert path.endswith("." + ext)
        desc = subprocess.run([tool("file"), "-b", path], capture_output=True, text=True, check=True).stdout
        assert all(s in desc for s in says), f"binaries/{folder}/{name}.{ext}: {desc}"
        if folder == "win64":
            dump = subprocess.run([tool(OBJDUMP[folder]), "-p", path], capture_output=True, text=True, check=True).stdout
            table = dump.split("[Ordinal/Name Pointer] Table", 1)[1].split("\n\n", 1)[0]
            exported = set(re.findall(r"\]\s+(\w+)", table))
        else:
            dump = subprocess.run([tool(OBJDUMP[folder]), "-T", path], capture_output=True, text=True, check=True).stdout
            exported = {ln.split()[-1] for ln in dump.splitlines() if " .text" in ln and " DF " in ln}
        missing = need - exported
        assert not missing, f"binaries/{folder}/{name}.{ext} does not export {sorted(missing)}"


@pytest.mark.parametrize("name", ALL)
def test_win64_binaries_import_only_windows_dlls(name, tmp_path):
    dll = binaries(name, tmp_path)["win64"]
    dump = subprocess.run([tool(OBJDUMP["win64"]), "-p", dll], capture_output=True, text=True, check=True).stdout
    imports = {m.lower() for m in re.findall(r"DLL Name: (\S+)", dump)}
    assert "kernel32.dll" in imports, f"no import table read from {dll}: {dump[:500]}"
    foreign = {d for d in imports if d not in WINDOWS_DLLS and not d.startswith("api-ms-win-")}
    assert not foreign, f"{name}.dll needs DLLs that Windows does not ship: {sorted(foreign)}"


def wine_env(tmp_path):
    """Wine in a prefix under target/ (created on first use), quiet, without the Mono and
    Gecko installers, preferring the ProcessPrng shim beside marths.exe (tests/python/wine)."""
    env = dict(os.environ)
    env.update(WINEPREFIX=str(ROOT / "target" / "wine-prefix"), WINEDEBUG="-all",
               WINEDLLOVERRIDES="mscoree,mshtml=d;bcryptprimitives=n,b")
    return env


@pytest.fixture(scope="module")
def win_master(tmp_path_factory):
    """marths.exe with the ProcessPrng shim (see tests/python/wine/bcryptprimitives.c)."""
    exe = WIN_TARGET / "marths.exe"
    if not exe.exists():
        pytest.fail(f"{exe} is missing: scripts/build-fmus --with-master builds it (scripts/test does)")
    d = tmp_path_factory.mktemp("win")
    shutil.copy(exe, d / "marths.exe")
    subprocess.run([tool("x86_64-w64-mingw32-gcc"), "-shared", "-O2", "-o", str(d / "bcryptprimitives.dll"),
                    str(ROOT / "tests" / "python" / "wine" / "bcryptprimitives.c"), "-ladvapi32"], check=True)
    return d / "marths.exe"


def arm_master():
    exe = ARM_TARGET / "marths"
    if not exe.exists():
        pytest.fail(f"{exe} is missing: scripts/build-fmus --with-master builds it (scripts/test does)")
    return exe


def host_command(platform, exe_args, tmp_path):
    """(argv, env) that runs marths with exe_args on `platform` from the repository root."""
    if platform == "win64":
        return [tool("wine"), str(exe_args[0]), *exe_args[1:]], wine_env(tmp_path)
    if platform == "aarch64-linux":
        env = dict(os.environ, QEMU_LD_PREFIX="/usr/aarch64-linux-gnu")
        return [tool("qemu-aarch64"), str(exe_args[0]), *exe_args[1:]], env
    return [str(x) for x in exe_args], dict(os.environ)


def run_on(platform, exe, args, tmp_path, timeout=900):
    argv, env = host_command(platform, [exe, *args], tmp_path)
    return subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def assert_same_results(linux_dir, other_dir, what):
    """Every column within 1e-12 of its range; returns how many columns are bit-identical."""
    head_a, a = read_csv(linux_dir / "results.csv")
    head_b, b = read_csv(other_dir / "results.csv")
    assert head_a == head_b, f"{what}: other columns"
    assert a.shape == b.shape, f"{what}: {b.shape} rows x columns, linux64 {a.shape}"
    scale = np.maximum(np.abs(a).max(axis=0), np.finfo(float).tiny)
    rel = (np.abs(a - b) / scale).max(axis=0)
    worst = int(np.argmax(rel))
    assert rel[worst] <= 1e-12, f"{what}: column {head_a[worst]} differs by {rel[worst]:.3g} of its range"
    return int(np.sum(np.all(a == b, axis=0))), len(head_a)


@pytest.fixture(scope="module")
def linux_run(marths, tmp_path_factory):
    out = tmp_path_factory.mktemp("linux64")
    r = subprocess.run([marths, *RUN, "--out", str(out)], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return out


def test_win64_master_under_wine_runs_the_win64_fmus_like_linux64(win_master, linux_run, tmp_path):
    out = tmp_path / "win64"
    r = run_on("win64", win_master, [*RUN, "--out", str(out)], tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    same, n = assert_same_results(linux_run, out, "win64 under wine")
    print(f"win64: {same} of {n} columns bit-identical to linux64")


def test_aarch64_master_under_qemu_runs_the_aarch64_fmus_like_linux64(linux_run, tmp_path):
    out = tmp_path / "aarch64"
    r = run_on("aarch64-linux", arm_master(), [*RUN, "--out", str(out)], tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    same, n = assert_same_results(linux_run, out, "aarch64 under qemu")
    print(f"aarch64-linux: {same} of {n} columns bit-identical to linux64")


@pytest.mark.parametrize("name", ALL)
def test_misuse_sweep_of_the_win64_binaries_under_wine(marths, win_master, name, tmp_path):
    """`marths check` (the Rust twin of test_fmi_misuse.py) through the Windows master: every
    case refused or allowed as FMI 2.0 says, the same cases as on linux64."""
    fault = ["--fault", "fail_at=0"] if name == "oscillator" else []
    summary = re.compile(r"(\d+) cases, (\d+) handled as FMI 2.0 says, (\d+) not")
    linux = subprocess.run([marths, "check", fmu_path(name), *fault], capture_output=True, text=True, timeout=600)
    win = run_on("win64", win_master, ["check", fmu_path(name), *fault], tmp_path)
    assert win.returncode == 0, win.stdout + win.stderr
    lin_cases, win_cases = summary.search(linux.stdout), summary.search(win.stdout)
    assert win_cases and win_cases.group(3) == "0", win.stdout
    assert lin_cases and lin_cases.groups() == win_cases.groups(), (linux.stdout, win.stdout)


VIRTUAL = ["run", "--system", "systems/vmarths_virtual_camera.ssd", "--trials", "1", "--quiet", "--no-plots"]


@pytest.mark.parametrize("platform,remedy", [("win64", "Direct3D 12"), ("aarch64-linux", "mesa-vulkan-drivers")])
def test_the_camera_without_an_adapter_fails_at_initialization_naming_the_remedy(platform, remedy, tmp_path,
                                                                                request):
    """Wine has no Direct3D 12 adapter and no Vulkan or GL for wgpu here, and qemu-user has no
    aarch64 graphics drivers: the virtual plant with its camera stops at initialization with
    that platform's remedy, not later and not silently."""
    exe = request.getfixturevalue("win_master") if platform == "win64" else arm_master()
    r = run_on(platform, exe, [*VIRTUAL, "--duration", "0.1", "--out", str(tmp_path / "cam")], tmp_path)
    if r.returncode == 0:
        pytest.fail(f"the camera found an adapter on {platform} here: this test expects none (update it to "
                    "compare the camera loop with linux64 instead)")
    assert "fmi2ExitInitializationMode" in r.stderr and "no graphics adapter found for the virtual camera" in r.stderr, r.stderr
    assert remedy in r.stderr and "camera = false" in r.stderr, r.stderr


def test_the_virtual_plant_without_camera_runs_under_wine(win_master, tmp_path):
    """The rapier bay needs no graphics: the virtual plant with camera = false runs on win64.
    rapier's own trigonometry comes from the platform's C library, so this compares loosely
    (1e-6 of each column's range) and prints how close it is."""
    args = [*VIRTUAL, "--feedback", "actuators", "--set", "plant.camera=false", "--duration", "6"]
    lin = subprocess.run([str(ROOT / "target" / "release" / "marths"), *args, "--out", str(tmp_path / "lin")],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert lin.returncode == 0, lin.stderr
    win = run_on("win64", win_master, [*args, "--out", str(tmp_path / "win")], tmp_path)
    assert win.returncode == 0, win.stdout + win.stderr
    head, a = read_csv(tmp_path / "lin" / "results.csv")
    _, b = read_csv(tmp_path / "win" / "results.csv")
    assert a.shape == b.shape
    rel = (np.abs(a - b) / np.maximum(np.abs(a).max(axis=0), np.finfo(float).tiny)).max(axis=0)
    assert rel.max() <= 1e-6, f"column {head[int(np.argmax(rel))]} differs by {rel.max():.3g} of its range"
    print(f"virtual plant, win64 vs linux64: worst {rel.max():.3g} of a column's range ({head[int(np.argmax(rel))]})")
