#!/usr/bin/env bash
# Pipeline speed benchmark (release build), JSON on stdout:
#  - lockstep: the 300 s bench scenario through the full multi-process pipeline (NMPC, guidance,
#    observer, baseline, recorder), RUNS times, and with the PID-only pipeline beside it;
#    speed-up = simulated / wall time, with percentiles over the runs;
#  - realtime at --time-scale 1: simulated against wall time of one 40 s run (drift in %).
# Wall time is the recorder's (first tick to final tick), so process start-up is excluded;
# the supervisor's total is reported beside it.
#
#   scripts/bench-pipeline.sh [RUNS] > bench.json     (RUNS: default 5; -h, --help: this text)
#
# A run that fails stops the benchmark with the supervisor's output on stderr and its exit
# status (2 bad input, 1 failure).
set -euo pipefail
case "${1:-}" in
  -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
esac
[ $# -le 1 ] || { echo "error: one argument at most, RUNS (see --help)" >&2; exit 2; }
# shellcheck source=scripts/build-lib.sh
source "$(dirname "$0")/build-lib.sh"
runs=${1:-5}
[[ $runs =~ ^[1-9][0-9]*$ ]] || { echo "error: RUNS: expected a number >= 1, found $runs (see --help)" >&2; exit 2; }
fairway_build bench-pipeline
scenarios=$fairway_root/config/scenarios
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# bench_run NAME ARGS...: one supervised run into $tmp/NAME; its output is kept and shown if
# it fails.
bench_run() {
  local name=$1 rc=0
  shift
  "$bin/fairway-supervisor" "$@" --out "$tmp/$name" --quiet > "$tmp/$name.log" 2>&1 || rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "bench-pipeline: run $name failed (exit $rc):" >&2
    cat "$tmp/$name.log" >&2
    local f
    for f in "$tmp/$name"/logs/*.log; do
      [ -s "$f" ] || continue
      echo "--- $(basename "$f") (last lines)" >&2
      tail -n 5 "$f" >&2
    done
    exit "$rc"
  fi
}

for i in $(seq 1 "$runs"); do
  bench_run "lockstep-$i" --scenario "$scenarios/bench-300s.toml"
  bench_run "pid-$i" --scenario "$scenarios/bench-300s.toml" --controller pid
done
bench_run realtime --scenario "$scenarios/smoke.toml" --clock realtime --time-scale 1
python3 - "$tmp" "$runs" <<'PY'
import json, sys, statistics
tmp, runs = sys.argv[1], int(sys.argv[2])
def load(d):
    return json.load(open(f"{tmp}/{d}/summary.json")), json.load(open(f"{tmp}/{d}/run.json"))
speed, total, pid = [], [], []
for i in range(1, runs + 1):
    s, r = load(f"lockstep-{i}")
    speed.append(s["sim_time_s"] / s["wall_time_s"])
    total.append(s["sim_time_s"] / r["wall_time_s"])
    p, _ = load(f"pid-{i}")
    pid.append(p["sim_time_s"] / p["wall_time_s"])
def pct(v, p):
    v = sorted(v); k = (len(v) - 1) * p / 100; f = int(k); c = min(f + 1, len(v) - 1)
    return v[f] + (v[c] - v[f]) * (k - f)
rt, _ = load("realtime")
print(json.dumps({
    "scenario": "bench-300s",
    "lockstep": {
        "runs": runs,
        "sim_time_s": s["sim_time_s"],
        "speedup": {"p10": pct(speed, 10), "p50": pct(speed, 50), "p90": pct(speed, 90),
                    "min": min(speed), "max": max(speed)},
        "speedup_incl_startup_p50": pct(total, 50),
        "controller": s["controller"],
        "processes": sorted(s["processes"].keys()),
        "pid_only_speedup_p50": pct(pid, 50),
    },
    "realtime_time_scale_1": {
        "scenario": "smoke", "sim_time_s": rt["sim_time_s"], "wall_time_s": rt["wall_time_s"],
        "drift_percent": 100.0 * (rt["wall_time_s"] - rt["sim_time_s"]) / rt["sim_time_s"],
    },
}, indent=2))
PY
