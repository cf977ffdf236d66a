#!/usr/bin/env bash
# Pipeline speed benchmark (release build), JSON on stdout:
#  - lockstep: the 300 s bench scenario through the full multi-process pipeline (NMPC, guidance,
#    observer, baseline, recorder), RUNS times, and with the PID-only pipeline beside it;
#    speed-up = simulated / wall time, with percentiles over the runs;
#  - realtime at --time-scale 1: simulated against wall time of one 40 s run (drift in %).
# Wall time is the recorder's (first tick to final tick), so process start-up is excluded;
# the supervisor's total is reported beside it.
#
#   scripts/bench-pipeline.sh [RUNS] > bench.json
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
cargo build --release --quiet --bins
sup="${CARGO_TARGET_DIR:-target}/release/fairway-supervisor"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

for i in $(seq 1 "$runs"); do
  "$sup" --scenario config/scenarios/bench-300s.toml --out "$tmp/lockstep-$i" --quiet 2>/dev/null
  "$sup" --scenario config/scenarios/bench-300s.toml --out "$tmp/pid-$i" --controller pid --quiet 2>/dev/null
done
"$sup" --scenario config/scenarios/smoke.toml --out "$tmp/realtime" --clock realtime \
  --time-scale 1 --quiet 2>/dev/null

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
