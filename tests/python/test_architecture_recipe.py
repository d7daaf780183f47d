"""docs/ARCHITECTURE.md's "Declaring a variable" recipe (a controller input `stroke_offset`) as
the patch docs/recipes/controller-input.patch: the diff the page shows is that file, it applies
to a scratch copy of the tree (`patch --dry-run`, then for real), the patched controller crate
compiles (`cargo check`, against the workspace's target directory so that the dependencies
already checked by clippy are reused) and every patched .ssd declares the connector as the
variable is declared. A change of the controller or the shipped systems that the recipe no
longer fits fails here, so the page cannot rot."""
import os
import pathlib
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET

ROOT = pathlib.Path(__file__).resolve().parents[2]
PATCH = ROOT / "docs" / "recipes" / "controller-input.patch"
SSD_NS = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"


def _tree_files():
    """The files of the checkout (tracked and new, not ignored)."""
    out = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT,
                         capture_output=True, check=True)
    return [f for f in out.stdout.decode().split("\0") if f]


def _patched_files():
    return re.findall(r"^\+\+\+ b/(\S+)", PATCH.read_text(), flags=re.M)


def test_the_page_shows_the_patch_file():
    page = (ROOT / "docs" / "ARCHITECTURE.md").read_text()
    blocks = re.findall(r"```diff\n(.*?)```", page, flags=re.S)
    assert PATCH.read_text() in blocks, (
        "docs/ARCHITECTURE.md's diff block is not docs/recipes/controller-input.patch: "
        "paste the file into the page (or regenerate the file from the page)")


def test_the_recipe_applies_and_the_patched_controller_compiles(tmp_path):
    scratch = tmp_path / "tree"
    for f in _tree_files():
        src = ROOT / f
        if src.is_file():
            dst = scratch / f
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst)
    for args in (["--dry-run"], []):
        r = subprocess.run(["patch", "-p1", "--forward", "--fuzz=0", *args, "-i", str(PATCH)],
                           cwd=scratch, capture_output=True, text=True)
        assert r.returncode == 0, (
            f"docs/recipes/controller-input.patch does not apply ({' '.join(args) or 'apply'}):\n"
            f"{r.stdout}{r.stderr}\nupdate the patch and docs/ARCHITECTURE.md to the tree")
    for f in _patched_files():
        if f.endswith(".ssd"):
            root = ET.parse(scratch / f).getroot()
            comp = next(c for c in root.iter(SSD_NS + "Component") if c.get("name") == "controller")
            con = [c for c in comp.iter(SSD_NS + "Connector") if c.get("name") == "stroke_offset"]
            assert len(con) == 1 and con[0].get("kind") == "input", f
            real = con[0].find("{http://ssp-standard.org/SSP1/SystemStructureCommon}Real")
            assert real is not None and real.get("unit") == "mm", f
    env = dict(os.environ, CARGO_TARGET_DIR=str(ROOT / "target"))
    r = subprocess.run(["cargo", "check", "--release", "--offline", "--quiet", "-p", "controller"],
                       cwd=scratch, env=env, capture_output=True, text=True)
    assert r.returncode == 0, f"the patched controller does not compile:\n{r.stderr[-4000:]}"
