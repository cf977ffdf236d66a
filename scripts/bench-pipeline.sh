#!/usr/bin/env bash
# Pipeline speed benchmark (release build): how many times faster than real time the whole
# multi-process pipeline runs in lockstep, and how closely realtime keeps to the wall clock.
#
#   scripts/bench-pipeline.sh [--runs N] [--scenario FILE]... [--no-realtime] [--json]
#
#  - lockstep: each scenario (default: the shipped default scenario, archipelago.toml, and the
#    300 s bench scenario) N times (default 3) through the full pipeline with its own
#    controller, and N times with the PID only; speed-up = simulated / wall time, p50 (nearest
#    rank, as every figure of the project), min and max over the runs. Wall time is the
#    recorder's (first tick to last), so process start-up is excluded; the speed-up with
#    start-up (the supervisor's wall time) is beside it.
#  - realtime at --time-scale 1: simulated against wall time of one 40 s run (drift in %);
#    --no-realtime leaves it out.
# --json prints one JSON document on stdout; without it, a table.
#
# A run that fails stops the benchmark with the supervisor's output and the last lines of each
# process's log on stderr, and exits with the run's status (2 bad input, 1 failure).
# FAIRWAY_BIN_DIR=DIR uses the binaries in DIR as they are and skips the build.
set -euo pipefail
# shellcheck source=scripts/build-lib.sh
source "$(dirname "$0")/build-lib.sh"

usage() { sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; }
bad() { echo "error: $1" >&2; usage >&2; exit 2; }

runs=3; json=0; realtime=1; scenario_files=()
while [ $# -gt 0 ]; do
  case "$1" in
    --runs)        [ $# -ge 2 ] && [[ $2 =~ ^[1-9][0-9]*$ ]] || bad "--runs needs a number >= 1"
                   runs=$2; shift 2 ;;
    --scenario)    [ $# -ge 2 ] || bad "--scenario needs a file"
                   f=$(fairway_abs "$2"); [ -f "$f" ] || bad "$f: no such file"
                   scenario_files+=("$f"); shift 2 ;;
    --no-realtime) realtime=0; shift ;;
    --json)        json=1; shift ;;
    -h|--help)     usage; exit 0 ;;
    *)             bad "unknown argument $1" ;;
  esac
done
if [ ${#scenario_files[@]} -eq 0 ]; then
  scenario_files=("$fairway_root/config/scenarios/archipelago.toml" "$fairway_root/config/scenarios/bench-300s.toml")
fi
fairway_build bench-pipeline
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

# Interleaved, so that a change of the machine's load falls on every configuration alike.
names=()
for f in "${scenario_files[@]}"; do
  n=$(basename "$f" .toml)
  names+=("$n")
  printf '%s\n' "$f" > "$tmp/$n.path"
done
for i in $(seq 1 "$runs"); do
  for k in "${!names[@]}"; do
    bench_run "${names[$k]}-full-$i" --scenario "${scenario_files[$k]}"
    bench_run "${names[$k]}-pid-$i" --scenario "${scenario_files[$k]}" --controller pid
  done
done
if [ "$realtime" = 1 ]; then
  bench_run realtime --scenario "$fairway_root/config/scenarios/smoke.toml" --clock realtime --time-scale 1
fi
python3 - "$tmp" "$runs" "$json" "$realtime" "${names[@]}" <<'PY'
import json, math, sys
tmp, runs, as_json, realtime, names = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1", sys.argv[4] == "1", sys.argv[5:]
def load(d):
    return json.load(open(f"{tmp}/{d}/summary.json")), json.load(open(f"{tmp}/{d}/run.json"))
def p50(v):
    # nearest rank, as fairway_runfiles::stats
    v = sorted(v)
    return v[max(0, math.ceil(0.5 * len(v)) - 1)]
def figures(v):
    return {"p50": p50(v), "min": min(v), "max": max(v)}
out = {"runs": runs, "scenarios": {}}
for n in names:
    full, total, pid = [], [], []
    for i in range(1, runs + 1):
        s, r = load(f"{n}-full-{i}")
        full.append(s["sim_time_s"] / s["wall_time_s"])
        total.append(s["sim_time_s"] / r["wall_time_s"])
        p, _ = load(f"{n}-pid-{i}")
        pid.append(p["sim_time_s"] / p["wall_time_s"])
    out["scenarios"][n] = {
        "file": open(f"{tmp}/{n}.path").read().strip(),
        "sim_time_s": s["sim_time_s"],
        "controller": s["controller"],
        "processes": sorted(s["processes"].keys()),
        "lockstep_speedup": figures(full),
        "lockstep_speedup_incl_startup": figures(total),
        "pid_only_lockstep_speedup": figures(pid),
    }
if realtime:
    rt, _ = load("realtime")
    out["realtime_time_scale_1"] = {
        "scenario": "smoke", "sim_time_s": rt["sim_time_s"], "wall_time_s": rt["wall_time_s"],
        "drift_percent": 100.0 * (rt["wall_time_s"] - rt["sim_time_s"]) / rt["sim_time_s"],
    }
if as_json:
    print(json.dumps(out, indent=2))
else:
    print(f"lockstep speed-up over real time, {runs} run(s) each: p50 [min, max]")
    print(f"{'scenario':<20} {'controller':<10} {'full pipeline':>24} {'with start-up':>24} {'PID only':>24}")
    fmt = lambda f: f"{f['p50']:7.1f}x [{f['min']:6.1f}, {f['max']:6.1f}]"
    for n, s in out["scenarios"].items():
        print(f"{n:<20} {s['controller']:<10} {fmt(s['lockstep_speedup']):>24} "
              f"{fmt(s['lockstep_speedup_incl_startup']):>24} {fmt(s['pid_only_lockstep_speedup']):>24}")
    if realtime:
        r = out["realtime_time_scale_1"]
        print(f"realtime x1 (smoke): {r['sim_time_s']:.1f} s simulated in {r['wall_time_s']:.2f} s wall "
              f"({r['drift_percent']:+.2f} %)")
PY
