#!/usr/bin/env bash
# Runs one scenario through the full multi-process pipeline.
#
#   scripts/run-all.sh [--scenario FILE] [--out DIR] [--controller NAME]
#                      [--clock lockstep|realtime] [--time-scale X]
#                      [--fault process:kind:at_s[:duration_s]]...
#
# Builds the release binaries if needed (with GDAL when it is installed: scripts/build-lib.sh),
# then hands over to the supervisor, which writes DIR/summary.json, DIR/trajectory.png,
# DIR/states.png, DIR/run.mcap and DIR/logs/. Paths are relative to the directory you run it
# from. Defaults: the shipped default scenario, DIR = out/<scenario name> (in that directory).
# --fault adds a fault to the scenario's [[faults]] (kind kill, stop, crash_loop, stall_solve;
# e.g. guidance:kill:20, nmpc:stop:30:3); the supervisor restarts what it kills.
# Exit status: 0 run completed (whatever its metrics), 2 bad input (or DIR held by another
# live run), 1 system failure, 130 interrupted (Ctrl-C).
set -euo pipefail
# shellcheck source=scripts/build-lib.sh
source "$(dirname "$0")/build-lib.sh"

scenario=$fairway_root/config/scenarios/archipelago.toml
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) [ $# -ge 2 ] || { echo "error: --scenario needs a file" >&2; exit 2; }
                scenario=$(fairway_abs "$2"); shift 2 ;;
    --out)      [ $# -ge 2 ] || { echo "error: $1 needs a value" >&2; exit 2; }
                args+=("$1" "$(fairway_abs "$2")"); shift 2 ;;
    --controller|--clock|--time-scale|--fault)
                [ $# -ge 2 ] || { echo "error: $1 needs a value" >&2; exit 2; }
                args+=("$1" "$2"); shift 2 ;;
    --quiet)    args+=("$1"); shift ;;
    -h|--help)  sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *)          echo "error: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done

fairway_build run-all
# The supervisor runs in the caller's directory: its default out/<name> lands there.
exec "$bin/fairway-supervisor" --scenario "$scenario" "${args[@]}"
