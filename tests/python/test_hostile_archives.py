"""Hostile and broken FMU archives given to the master: each is refused with a clear
error, nothing is written outside the master's temporary directory, and that directory is
removed afterwards. The master's temp dirs go to TMPDIR, which each case points at a fresh
directory that must be empty again when `marths simulate` returns."""
import json
import os
import stat
import subprocess
import uuid
import zipfile

import pytest

from conftest import ROOT, fmu_path

MARTHS = os.environ.get("MARTHS_BIN", str(ROOT / "target" / "release" / "marths"))
# this process's figures; under pytest-xdist every worker has its own (its part of the cases) in
# its own file, which scripts/reliability-report adds up over the workers of the latest run
REPORT = {"run": os.environ.get("PYTEST_XDIST_TESTRUNUID") or uuid.uuid4().hex,
          "cases": 0, "handled": 0, "failures": []}


@pytest.fixture(scope="module", autouse=True)
def write_report():
    yield
    out = ROOT / "target" / "reliability"
    out.mkdir(parents=True, exist_ok=True)
    worker = os.environ.get("PYTEST_XDIST_WORKER", "main")
    (out / f"hostile_archives.{worker}.json").write_text(json.dumps(REPORT, indent=1))


def good_entries():
    with zipfile.ZipFile(fmu_path("oscillator")) as z:
        return {n: z.read(n) for n in z.namelist()}


def write_zip(path, entries, symlink=None):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in entries.items():
            z.writestr(name, data)
        if symlink:
            info = zipfile.ZipInfo(symlink[0])
            info.external_attr = (stat.S_IFLNK | 0o777) << 16
            z.writestr(info, symlink[1])


def case_escape(p, tmp):
    e = good_entries()
    e["../../escaped.txt"] = b"owned"
    write_zip(p, e)
    return "escaped.txt"


def case_absolute(p, tmp):
    e = good_entries()
    e[str(tmp / "absolute.txt")] = b"owned"
    write_zip(p, e)
    return str(tmp / "absolute.txt")


def case_symlink(p, tmp):
    write_zip(p, good_entries(), symlink=("resources/link", "/etc/passwd"))


def case_bomb(p, tmp):
    # 5 GiB of zeros compress to a few MB: refused by the size limit before it is written out
    # (deflate level 1: the archive in a third of the default level's time, as small)
    with zipfile.ZipFile(p, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as z:
        for n, d in good_entries().items():
            z.writestr(n, d)
        with z.open("resources/bomb.bin", "w", force_zip64=True) as f:
            chunk = b"\0" * (1 << 24)
            for _ in range(320):
                f.write(chunk)


def case_truncated(p, tmp):
    data = open(fmu_path("oscillator"), "rb").read()
    open(p, "wb").write(data[: len(data) // 2])


def case_no_model_description(p, tmp):
    e = good_entries()
    del e["modelDescription.xml"]
    write_zip(p, e)


def case_malformed_model_description(p, tmp):
    e = good_entries()
    e["modelDescription.xml"] = e["modelDescription.xml"][:300]
    write_zip(p, e)


def case_other_platform(p, tmp):
    e = good_entries()
    so = e.pop("binaries/linux64/oscillator.so")
    e["binaries/win64/oscillator.dll"] = so
    write_zip(p, e)


def case_not_a_library(p, tmp):
    e = good_entries()
    e["binaries/linux64/oscillator.so"] = b"\x7fELF this is not a library"
    write_zip(p, e)


def case_guid_mismatch(p, tmp):
    e = good_entries()
    xml = e["modelDescription.xml"].decode()
    import re
    e["modelDescription.xml"] = re.sub(r'guid="[^"]+"', 'guid="{00000000-0000-0000-0000-000000000000}"', xml).encode()
    write_zip(p, e)


def case_not_a_zip(p, tmp):
    open(p, "wb").write(b"this is not a zip archive at all")


CASES = {
    "entry escaping with ../": (case_escape, "leaves the archive"),
    "absolute entry path": (case_absolute, "absolute"),
    "symlink entry": (case_symlink, 'entry "resources/link" is a symbolic link; refusing to unpack it'),
    "zip bomb (5 GiB of zeros)": (case_bomb, "zip bomb"),
    "truncated archive": (case_truncated, "is not a valid zip archive"),
    "missing modelDescription.xml": (case_no_model_description, "modelDescription.xml"),
    "malformed modelDescription.xml": (case_malformed_model_description, "modelDescription"),
    "binary for another platform only": (case_other_platform, "linux64"),
    "corrupt binary": (case_not_a_library, "the binary is corrupt or built for another system"),
    "GUID mismatch": (case_guid_mismatch, "GUID"),
    "not a zip": (case_not_a_zip, "is not a valid zip archive"),
}


@pytest.mark.parametrize("what", list(CASES))
def test_hostile_archive_is_refused_and_leaves_nothing(what, tmp_path):
    make, needle = CASES[what]
    assert needle, f"{what}: name the message the refusal must give"
    work = tmp_path / "work" / "deep"
    work.mkdir(parents=True)
    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir()
    fmu = work / "hostile.fmu"
    outside = make(fmu, tmp_path)
    r = subprocess.run([MARTHS, "simulate", str(fmu), "--stop", "0.01", "--out", str(work / "out.csv")],
                       capture_output=True, text=True, timeout=300, env={**os.environ, "TMPDIR": str(tmpdir)})
    leftovers = list(tmpdir.iterdir())
    escaped = [p for p in [tmp_path / "escaped.txt", tmp_path / "work" / "escaped.txt", work / "escaped.txt",
                           tmp_path / "absolute.txt"] if p.exists()]
    ok = (r.returncode != 0 and needle.lower() in r.stderr.lower() and not leftovers and not escaped
          and "panicked" not in r.stderr)
    REPORT["cases"] += 1
    REPORT["handled"] += ok
    if not ok:
        REPORT["failures"].append(what)
    assert r.returncode != 0, f"{what}: accepted"
    assert "panicked" not in r.stderr, r.stderr
    assert needle.lower() in r.stderr.lower(), f"{what}: unclear error: {r.stderr}"
    assert not leftovers, f"{what}: temporary files left: {leftovers}"
    assert not escaped, f"{what}: wrote outside: {escaped}"
