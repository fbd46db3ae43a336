#!/usr/bin/env bash
# Creates .venv with what the Python tests and the peer comparison need, and installs the
# posekit wheel into it (maturin develop, release build). Sourced by scripts/test.sh; usable
# alone: `source scripts/python_env.sh`.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

if ! python3 -m venv --help >/dev/null 2>&1 || ! python3 -c 'import ensurepip' >/dev/null 2>&1; then
    # Debian splits venv/ensurepip out of python3.
    if [ "$(id -u)" = 0 ]; then apt-get update -q && apt-get install -y -q python3-venv;
    else sudo apt-get update -q && sudo apt-get install -y -q python3-venv; fi
fi
[ -x .venv/bin/python ] || python3 -m venv .venv
# The versions the tests and BENCHMARKS.md were measured with.
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q \
    "maturin==1.16.0" "numpy==2.4.6" "scipy==1.17.1" "pytest==9.2.0" \
    "opencv-python-headless==5.1.0.95" "poselib==2.0.5" "dask[distributed]==2026.11.0"
export VIRTUAL_ENV="$PWD/.venv"
export PATH="$VIRTUAL_ENV/bin:$PATH"
maturin develop --release -q -m crates/pose-py/Cargo.toml
