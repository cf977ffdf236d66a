#!/usr/bin/env bash
# The test suite: unit and numeric tests of every crate, and the multi-process end-to-end
# tests, which run the release binaries (built here first, as every script builds them:
# scripts/build-lib.sh). Release mode throughout: the numerics are slow in debug and the
# end-to-end runs use the same binaries users run. Arguments go to `cargo test`.
set -euo pipefail
# shellcheck source=scripts/build-lib.sh
source "$(dirname "$0")/build-lib.sh"
"$fairway_root/scripts/system-deps.sh"
fairway_cargo build --release --bins
fairway_cargo test --release --workspace "$@"
