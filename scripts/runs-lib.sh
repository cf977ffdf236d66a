# Shared by experiments.sh and batch.sh (sourced, not run, after build-lib.sh): the binaries,
# one supervised run, and a pool of background runs with a progress bar.

# Sets $bin: FAIRWAY_BIN_DIR as it is (the tests set it), else the release build of
# build-lib.sh. $1: label.
fairway_bins() {
  [ -n "${FAIRWAY_BIN_DIR:-}" ] || echo "$1: building the release binaries" >&2
  fairway_build "$1"
}

# run_supervised DIR ARGS...: one run of the supervisor with ARGS into a fresh DIR, its output
# in DIR/supervisor.log and its exit status in DIR/exit_code.
run_supervised() {
  local dir=$1 rc=0
  shift
  rm -rf "$dir"
  mkdir -p "$dir"
  "$bin/fairway-supervisor" "$@" --out "$dir" --quiet > "$dir/supervisor.log" 2>&1 || rc=$?
  echo "$rc" > "$dir/exit_code"
}

pool_progress() {
  local label=$1 done=$2 total=$3 width=30
  local filled=$((done * width / total)) bar
  bar=$(printf '%*s' "$filled" '' | tr ' ' '#')$(printf '%*s' $((width - filled)) '' | tr ' ' '.')
  if [ -t 2 ]; then
    printf '\r%s: [%s] %d/%d runs done' "$label" "$bar" "$done" "$total" >&2
    [ "$done" -lt "$total" ] || echo >&2
  else
    printf '%s: [%s] %d/%d runs done\n' "$label" "$bar" "$done" "$total" >&2
  fi
}

# run_pool LABEL JOBS TOTAL FN: runs `FN i` for i in 0..TOTAL-1 in the background, JOBS at a
# time, with a progress bar. Runs in the calling shell, so its trap can kill the jobs.
run_pool() {
  local label=$1 jobs=$2 total=$3 fn=$4 running=0 finished=0 i
  [ "$total" -gt 0 ] || return 0
  pool_progress "$label" 0 "$total"
  for ((i = 0; i < total; i++)); do
    while [ "$running" -ge "$jobs" ]; do
      wait -n || true
      running=$((running - 1)); finished=$((finished + 1)); pool_progress "$label" "$finished" "$total"
    done
    "$fn" "$i" &
    running=$((running + 1))
  done
  while [ "$running" -gt 0 ]; do
    wait -n || true
    running=$((running - 1)); finished=$((finished + 1)); pool_progress "$label" "$finished" "$total"
  done
}
