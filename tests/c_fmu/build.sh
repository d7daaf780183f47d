#!/usr/bin/env bash
# Build the C test FMU tests/c_fmu -> OUT_DIR/lag.fmu against the FMI 2.0 headers that fmpy
# ships (fmpy/c-code). Usage: tests/c_fmu/build.sh OUT_DIR [PYTHON]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
exec "$here/compile.sh" "$here" lag "${1:?usage: build.sh OUT_DIR [PYTHON]}" "${2:-}"
