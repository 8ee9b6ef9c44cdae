#!/usr/bin/env bash
# Builds the Python package `linedraw` (python/) in a virtual environment and runs its tests.
#
#   scripts/test-python.sh [PYTEST ARGS...]
#
# The venv lives in ${TMPDIR:-/tmp}/linedraw-py-venv (made on first use, reused after; set
# LINEDRAW_PY_VENV to put it elsewhere). It gets maturin, pytest, numpy, ray, dask[distributed]
# and trimesh from PyPI, then the package by `maturin develop --release`. The tests compare
# with the `linedraw` binary (target/release/linedraw, built here if missing, or
# $LINEDRAW_BIN) and use the shared models (../shared/models or $LINEDRAW_MODELS). Ray and
# Dask tests are required here (LINEDRAW_REQUIRE_PYTHON=1 unless set otherwise).
# The extension crate is not a workspace member (it links against the venv's Python), so
# its fmt and clippy run here too. Exits non-zero on any failure, and when no test ran.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${LINEDRAW_PY_VENV:-${TMPDIR:-/tmp}/linedraw-py-venv}"
python="${PYTHON:-python3}"

if [[ ! -x "$venv/bin/python" ]]; then
    echo "test-python: making the venv $venv"
    "$python" -m venv "$venv"
fi
# shellcheck disable=SC1091
source "$venv/bin/activate"
if ! python -c "import maturin, pytest, numpy, ray, distributed, trimesh" 2>/dev/null; then
    echo "test-python: installing the test dependencies"
    python -m pip install --quiet maturin pytest numpy ray "dask[distributed]" trimesh
fi

export PYO3_PYTHON="$venv/bin/python"
if [[ -z "${LINEDRAW_BIN:-}" ]]; then
    (cd "$root" && cargo build --release --quiet -p linedraw)
    export LINEDRAW_BIN="$root/target/release/linedraw"
fi

cd "$root/python"
cargo fmt --check
cargo clippy --release --all-targets --quiet -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --release --no-deps --quiet
maturin develop --release --quiet

export LINEDRAW_REQUIRE_PYTHON="${LINEDRAW_REQUIRE_PYTHON:-1}"
set +e
python -m pytest -q tests "$@"
rc=$?
set -e
if [[ $rc -eq 5 ]]; then
    echo "test-python: pytest collected no tests" >&2
    exit 1
fi
exit $rc
