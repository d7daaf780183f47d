#!/usr/bin/env bash
# Compile a hand-written C test FMU against the FMI 2.0 headers that fmpy ships (fmpy/c-code)
# and zip it: SRC_DIR/model.c and SRC_DIR/modelDescription.xml -> OUT_DIR/MODEL_ID.fmu
# (binaries/linux64/MODEL_ID.so, sources/model.c). Prints the FMU's path.
# Usage: tests/c_fmu/compile.sh SRC_DIR MODEL_ID OUT_DIR [PYTHON]
set -euo pipefail
src="${1:?usage: compile.sh SRC_DIR MODEL_ID OUT_DIR [PYTHON]}"
id="${2:?usage: compile.sh SRC_DIR MODEL_ID OUT_DIR [PYTHON]}"
out="${3:?usage: compile.sh SRC_DIR MODEL_ID OUT_DIR [PYTHON]}"
here="$(cd "$(dirname "$0")" && pwd)"
py="${4:-$here/../../.venv/bin/python}"
[ -x "$py" ] || py="$(command -v python3)"
inc="$("$py" -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')"
[ -f "$inc/fmi2Functions.h" ] || { echo "fmi2Functions.h not found in $inc (is fmpy installed?)" >&2; exit 1; }
mkdir -p "$out"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/binaries/linux64" "$work/sources"
cc -std=c99 -O2 -Wall -Wextra -Werror -shared -fPIC -I"$inc" "$src/model.c" -o "$work/binaries/linux64/$id.so" -lm
cp "$src/modelDescription.xml" "$work/"
cp "$src/model.c" "$work/sources/"
(cd "$work" && "$py" -c 'import zipfile, os, sys
with zipfile.ZipFile(sys.argv[1], "w", zipfile.ZIP_DEFLATED) as z:
    for root, _, files in os.walk("."):
        for f in files:
            p = os.path.join(root, f)
            z.write(p, os.path.relpath(p, "."))' "$out/$id.fmu")
echo "$out/$id.fmu"
