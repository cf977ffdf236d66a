#!/usr/bin/env bash
# Runs one scenario through the full multi-process pipeline.
#
#   scripts/run-all.sh [--scenario FILE] [--out DIR] [--controller NAME]
#                      [--clock lockstep|realtime] [--time-scale X]
#
# Builds the release binaries if needed, then hands over to the supervisor, which writes
# DIR/summary.json, DIR/trajectory.png, DIR/states.png, DIR/run.mcap and DIR/logs/.
# Defaults: the shipped default scenario, DIR = out/<scenario name>.
# Exit status: 0 run completed (whatever its metrics), 2 bad input, 1 system failure,
# 130 interrupted (Ctrl-C).
set -euo pipefail
cd "$(dirname "$0")/.."

scenario=config/scenarios/archipelago.toml
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) [ $# -ge 2 ] || { echo "error: --scenario needs a file" >&2; exit 2; }
                scenario=$2; shift 2 ;;
    --out|--controller|--clock|--time-scale)
                [ $# -ge 2 ] || { echo "error: $1 needs a value" >&2; exit 2; }
                args+=("$1" "$2"); shift 2 ;;
    --quiet)    args+=("$1"); shift ;;
    -h|--help)  sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *)          echo "error: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done

# cargo only rebuilds what changed; quiet unless it has something to say.
if ! cargo build --release --quiet --bins; then
  echo "error: the build failed" >&2
  exit 1
fi
exec "${CARGO_TARGET_DIR:-target}/release/fairway-supervisor" --scenario "$scenario" "${args[@]}"
