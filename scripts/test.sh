#!/usr/bin/env bash
# The test suite: unit and numeric tests of every crate, and the multi-process end-to-end
# tests, which run the release binaries (built here first). Release mode throughout: the
# numerics are slow in debug and the end-to-end runs use the same binaries users run.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bins
cargo test --release --workspace "$@"
