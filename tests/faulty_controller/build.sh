#!/usr/bin/env bash
# Build the failing test controller -> OUT_DIR/faulty.fmu against the FMI 2.0 headers that fmpy
# ships (fmpy/c-code). Usage: tests/faulty_controller/build.sh OUT_DIR [PYTHON]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
exec "$here/../c_fmu/compile.sh" "$here" faulty "${1:?usage: build.sh OUT_DIR [PYTHON]}" "${2:-}"
