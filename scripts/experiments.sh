#!/usr/bin/env bash
# Runs the paper's experiments and writes the report.
#
#   scripts/experiments.sh [--out DIR] [--jobs N]
#
# Builds the release binaries once, then runs every paper scenario (1-6 and the
# disturbance-correction experiment) with each controller (nmpc, nmpc-no-observer, pid)
# through the multi-process pipeline, N at a time (default: the core count), each run with
# its own iceoryx2 prefix (the supervisor makes a fresh one per run). Writes
# DIR/runs/<scenario>-<controller>/ (the run's outputs, supervisor.log, exit_code),
# DIR/plan.tsv, and DIR/report.md with DIR/figures/. Default DIR: out/experiments in the
# directory you run it from (paths are relative to it).
# Exit status: 0 every run completed, 1 a run or the report failed (the report, when
# written, names the failed runs), 2 bad arguments.
# FAIRWAY_BIN_DIR=DIR uses the binaries in DIR as they are and skips the build.
set -euo pipefail
# shellcheck source=scripts/build-lib.sh
source "$(dirname "$0")/build-lib.sh"
# shellcheck source=scripts/runs-lib.sh
source "$fairway_root/scripts/runs-lib.sh"

usage() { sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; }
out=$(fairway_abs out/experiments)
jobs=$(nproc 2>/dev/null || echo 2)
while [ $# -gt 0 ]; do
  case "$1" in
    --out)  [ $# -ge 2 ] || { echo "error: --out needs a folder" >&2; usage >&2; exit 2; }
            out=$(fairway_abs "$2"); shift 2 ;;
    --jobs) [ $# -ge 2 ] && [[ $2 =~ ^[1-9][0-9]*$ ]] || { echo "error: --jobs needs a number >= 1" >&2; usage >&2; exit 2; }
            jobs=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *)      echo "error: unknown argument $1" >&2; usage >&2; exit 2 ;;
  esac
done

scenarios=(head-on crossing-give-way overtaking anti-grounding
           crossing-give-way-disturbed combined-model-error disturbance-correction)
controllers=(nmpc nmpc-no-observer pid)

fairway_bins experiments

mkdir -p "$out/runs"
plan=$out/plan.tsv
echo "# run	scenario	controller" > "$plan"
names=(); files=(); ctls=()
for s in "${scenarios[@]}"; do
  for c in "${controllers[@]}"; do
    names+=("$s-$c"); files+=("$fairway_root/config/scenarios/$s.toml"); ctls+=("$c")
    printf '%s\t%s\t%s\n' "$s-$c" "$s" "$c" >> "$plan"
  done
done
total=${#names[@]}

# Run i: its outputs, the supervisor's output and its exit status in DIR/runs/<name>/.
run_one() {
  local file=${files[$1]} dir=$out/runs/${names[$1]}
  if [ ! -f "$file" ]; then
    rm -rf "$dir"
    mkdir -p "$dir"
    echo "error: $file: no such scenario file" > "$dir/supervisor.log"
    echo 2 > "$dir/exit_code"
    return 0
  fi
  run_supervised "$dir" --scenario "$file" --controller "${ctls[$1]}"
}

# Ctrl-C: stop the runs (each supervisor cleans up after its processes) and leave.
trap 'echo >&2; echo "experiments: interrupted" >&2; kill $(jobs -p) 2>/dev/null; wait; exit 130' INT TERM

echo "experiments: $total runs, $jobs at a time -> $out" >&2
run_pool experiments "$jobs" "$total" run_one

failed=()
for n in "${names[@]}"; do
  rc=$(cat "$out/runs/$n/exit_code" 2>/dev/null || echo missing)
  [ "$rc" = 0 ] || failed+=("$n (exit $rc)")
done

status=0
if ! "$bin/fairway-report" --runs "$out/runs" --plan "$plan" --out "$out"; then
  echo "error: the report could not be written" >&2
  status=1
fi
if [ ${#failed[@]} -gt 0 ]; then
  echo "experiments: ${#failed[@]} of $total runs failed: ${failed[*]}" >&2
  echo "experiments: see $out/runs/<run>/supervisor.log and logs/" >&2
  status=1
fi
echo "experiments: report: $out/report.md" >&2
exit "$status"
