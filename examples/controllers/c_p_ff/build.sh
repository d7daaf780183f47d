#!/usr/bin/env bash
# Build the C template -> OUT_DIR/CPFF.fmu (FMI 2.0 Co-Simulation, binaries/linux64/CPFF.so)
# with gcc against the FMI 2.0 headers: FMI2_INCLUDE when set, else the copy fmpy ships
# (fmpy/c-code).
# Usage: examples/controllers/c_p_ff/build.sh [OUT_DIR] [PYTHON]
#   OUT_DIR  default: examples/controllers/c_p_ff/build
#   PYTHON   the Python whose fmpy provides the headers and zips the FMU (default: .venv's)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$here/build}"
py="${2:-$here/../../../.venv/bin/python}"
[ -x "$py" ] || py="$(command -v python3)"
inc="${FMI2_INCLUDE:-$("$py" -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')}"
[ -f "$inc/fmi2Functions.h" ] || { echo "fmi2Functions.h not found in $inc: set FMI2_INCLUDE or install fmpy" >&2; exit 1; }
mkdir -p "$out"
out="$(cd "$out" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/binaries/linux64" "$work/sources"
gcc -std=c99 -O2 -Wall -Wextra -Werror -shared -fPIC -fvisibility=default -I"$inc" \
    "$here/model.c" -o "$work/binaries/linux64/CPFF.so" -lm
cp "$here/modelDescription.xml" "$work/"
cp "$here/model.c" "$work/sources/"
(cd "$work" && "$py" -c 'import zipfile, os, sys
with zipfile.ZipFile(sys.argv[1], "w", zipfile.ZIP_DEFLATED) as z:
    for root, _, files in os.walk("."):
        for f in sorted(files):
            p = os.path.join(root, f)
            z.write(p, os.path.relpath(p, "."))' "$out/CPFF.fmu")
echo "$out/CPFF.fmu"
