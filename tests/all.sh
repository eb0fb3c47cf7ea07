#!/usr/bin/env bash
# Every test: the Rust workspace's (engine, sampling, analysis, the
# runner and the command line end to end), then the Python package's
# (tests/python.sh). This is README's test command, and what .ci/run calls.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --release
tests/python.sh
