#!/usr/bin/env bash
# Build the failing test controller -> OUT_DIR/faulty.fmu against the FMI 2.0 headers that fmpy
# ships (fmpy/c-code). Usage: tests/faulty_controller/build.sh OUT_DIR [PYTHON]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:?usage: build.sh OUT_DIR [PYTHON]}"
py="${2:-$here/../../.venv/bin/python}"
[ -x "$py" ] || py="$(command -v python3)"
inc="$("$py" -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')"
mkdir -p "$out"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/binaries/linux64"
cc -std=c99 -O2 -Wall -Wextra -Werror -shared -fPIC -I"$inc" "$here/model.c" -o "$work/binaries/linux64/faulty.so" -lm
cp "$here/modelDescription.xml" "$work/"
(cd "$work" && "$py" -c 'import zipfile, os, sys
with zipfile.ZipFile(sys.argv[1], "w", zipfile.ZIP_DEFLATED) as z:
    for root, _, files in os.walk("."):
        for f in files:
            p = os.path.join(root, f)
            z.write(p, os.path.relpath(p, "."))' "$out/faulty.fmu")
echo "$out/faulty.fmu"
