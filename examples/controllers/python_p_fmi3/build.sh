#!/usr/bin/env bash
# Build the pythonfmu3 0.3.4 template -> OUT_DIR/PythonPFmi3.fmu (FMI 3.0 Co-Simulation).
# Usage: examples/controllers/python_p_fmi3/build.sh [OUT_DIR] [PYTHON]
#   OUT_DIR  default: examples/controllers/python_p_fmi3/build
#   PYTHON   a Python with pythonfmu3==0.3.4 (default: the project's .venv)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$here/build}"
py="${2:-$here/../../../.venv/bin/python}"
[ -x "$py" ] || py="$(command -v python3)"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp "$here/p_controller.py" "$here/p_coupler.py" "$work/"
# build from the staging copy: pythonfmu3 imports the script, and its __pycache__ stays there
(cd "$work" && "$py" -m pythonfmu3 build -f p_controller.py -d "$out" p_coupler.py >/dev/null)
echo "$out/PythonPFmi3.fmu"
