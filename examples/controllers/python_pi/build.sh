#!/usr/bin/env bash
# Build the PythonFMU 0.7.0 template -> OUT_DIR/PythonPi.fmu (FMI 2.0 Co-Simulation), with the
# identified plant file in its resources/control_plant/ (the FMU is then self-contained).
# Usage: examples/controllers/python_pi/build.sh [OUT_DIR] [PYTHON]
#   OUT_DIR  default: examples/controllers/python_pi/build
#   PYTHON   a Python with pythonfmu==0.7.0, numpy and scipy (default: the project's .venv)
# The plant file comes from MARTHS_BENCHMARK_DIR, else ../shared/benchmark beside the checkout.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$here/build}"
py="${2:-$here/../../../.venv/bin/python}"
[ -x "$py" ] || py="$(command -v python3)"
bench="${MARTHS_BENCHMARK_DIR:-$here/../../../../shared/benchmark}"
plant="$bench/control_plant/identified_plant_zpk.json"
[ -f "$plant" ] || { echo "$plant not found: set MARTHS_BENCHMARK_DIR to the benchmark data" >&2; exit 1; }
mkdir -p "$out"
out="$(cd "$out" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/control_plant"
cp "$plant" "$work/control_plant/"
cp "$here/pi_controller.py" "$here/pi_coupler.py" "$work/"
# build from the staging copy: pythonfmu imports the script, and its __pycache__ stays there
(cd "$work" && "$py" -m pythonfmu build -f pi_controller.py -d "$out" pi_coupler.py control_plant >/dev/null)
echo "$out/PythonPi.fmu"
