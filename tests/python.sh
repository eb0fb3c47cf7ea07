#!/usr/bin/env bash
# The Python package's tests: a virtual environment (target/python-venv,
# made on the first run), the test requirements from PyPI, the package
# built from ./python by pip (maturin, sharing cargo's target directory, so
# it reuses the release build), then pytest on python/tests and the example
# notebook. Needs python3 (3.9 or later) with venv, and the network to PyPI
# on the first run.
set -euo pipefail
cd "$(dirname "$0")/.."
target="$(realpath -m "${CARGO_TARGET_DIR:-target}")"
venv="$target/python-venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet -r python/requirements-test.txt
"$venv/bin/python" -m pip install --quiet --force-reinstall --no-deps ./python
cargo build --release --quiet
DESPIN_BIN="$target/release/despin" PATH="$venv/bin:$PATH" \
    "$venv/bin/python" -m pytest -q python/tests "$@"
