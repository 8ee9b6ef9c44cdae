#!/usr/bin/env bash
# The whole test suite, as the README gives it and as .ci/run runs it:
#   1. every Rust test of the workspace, in release (unit, integration, doc tests);
#   2. the Python package's tests (scripts/test-python.sh: a virtual environment with maturin,
#      pytest, NumPy, Ray, Dask and trimesh, the package built by maturin, then pytest).
# Set LINEDRAW_SKIP_PYTHON=1 to run the Rust part alone.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --release
if [ "${LINEDRAW_SKIP_PYTHON:-0}" != 1 ]; then
    bash scripts/test-python.sh
fi
