#!/usr/bin/env bash
# Runs a folder of scenario files through the pipeline and merges their summaries.
#
#   scripts/batch.sh DIR_OF_SCENARIOS [--out DIR] [--jobs N] [--shard I/N] [--controller C]
#   scripts/batch.sh --merge-only ROOT... [--out DIR]
#
# Runs every DIR_OF_SCENARIOS/*.toml (sorted by file name), N at a time (default: the core
# count), each through the supervisor with its own iceoryx2 prefix, into
# DIR/runs/<file stem>/ (outputs, supervisor.log, exit_code), then merges the summaries into
# DIR/summary.csv and DIR/summary.md; a failed run is a row with its status.
# Default DIR: out/batch/<name of DIR_OF_SCENARIOS> in the directory you run it from (paths are
# relative to it). --controller overrides every scenario's.
#
# --shard I/N (0-based, 0 <= I < N) runs only the files whose sorted index k has k % N == I,
# and writes that shard's table to DIR/shard-I-of-N/summary.{csv,md}. On a cluster, one job
# per shard, all with the same --out on a shared file system:
#   Slurm:      sbatch --array=0-31 --wrap 'scripts/batch.sh mc/ --out /scratch/mc --jobs 1 --shard $SLURM_ARRAY_TASK_ID/32'
#   Kubernetes: an Indexed Job with completions: 32 running
#               scripts/batch.sh mc/ --out /data/mc --shard $JOB_COMPLETION_INDEX/32
# then once, after all of them: scripts/batch.sh --merge-only /scratch/mc
# --merge-only merges every run under the ROOTs (a batch output folder with runs/, a folder
# of run folders, or run folders; default --out: the first ROOT) without running anything.
#
# Exit status: 0 every run completed, 1 a run failed (the tables name it), 2 bad arguments
# (also a scenario folder that cannot be listed or holds no *.toml).
# FAIRWAY_BIN_DIR=DIR uses the binaries in DIR as they are and skips the build.
set -euo pipefail
# shellcheck source=scripts/build-lib.sh
source "$(dirname "$0")/build-lib.sh"
# shellcheck source=scripts/runs-lib.sh
source "$fairway_root/scripts/runs-lib.sh"

usage() { sed -n '2,26p' "$0" | sed 's/^# \{0,1\}//'; }
bad() { echo "error: $1" >&2; usage >&2; exit 2; }

src=""; out=""; shard="0/1"; sharded=0; merge_only=0; controller=""; roots=()
jobs=$(nproc 2>/dev/null || echo 2)
while [ $# -gt 0 ]; do
  case "$1" in
    --out)        [ $# -ge 2 ] || bad "--out needs a folder"; out=$(fairway_abs "$2"); shift 2 ;;
    --jobs)       [ $# -ge 2 ] && [[ $2 =~ ^[1-9][0-9]*$ ]] || bad "--jobs needs a number >= 1"
                  jobs=$2; shift 2 ;;
    --shard)      [ $# -ge 2 ] && [[ $2 =~ ^[0-9]+/[0-9]+$ ]] || bad "--shard needs I/N, e.g. 0/4"
                  i=${2%/*}; n=${2#*/}
                  [ "$n" -ge 1 ] && [ "$i" -lt "$n" ] || bad "--shard $2: expected 0 <= I < N (0-based)"
                  shard=$2; sharded=1; shift 2 ;;
    --controller) [ $# -ge 2 ] || bad "--controller needs nmpc, nmpc-no-observer or pid"
                  controller=$2; shift 2 ;;
    --merge-only) merge_only=1; shift ;;
    -h|--help)    usage; exit 0 ;;
    -*)           bad "unknown option $1" ;;
    *)            if [ "$merge_only" = 1 ]; then roots+=("$(fairway_abs "$1")"); elif [ -z "$src" ]; then src=$(fairway_abs "$1")
                  else bad "one scenario folder only (found $src and $1)"; fi
                  shift ;;
  esac
done

if [ "$merge_only" = 1 ]; then
  [ ${#roots[@]} -gt 0 ] || bad "--merge-only needs at least one folder"
  for r in "${roots[@]}"; do [ -d "$r" ] || bad "$r: no such folder"; done
else
  [ -n "$src" ] || bad "no scenario folder given"
  [ -d "$src" ] || bad "$src: no such folder"
  case "$controller" in ""|nmpc|nmpc-no-observer|pid) ;; *) bad "--controller $controller: expected nmpc, nmpc-no-observer or pid" ;; esac
fi

fairway_bins batch

if [ "$merge_only" = 1 ]; then
  out=${out:-${roots[0]}}
  # Failed runs are rows in the table; --check makes the exit status say whether there were any.
  exec "$bin/fairway-batch" merge "${roots[@]}" --out "$out" --check
fi

out=${out:-$(fairway_abs "out/batch/$(basename "$(cd "$src" && pwd)")")}

# The selection's own status counts (a process substitution would lose it): a folder that
# cannot be listed, or holds no scenario file at all, is bad input; an empty shard of a
# folder that has some is not (more shards than files).
listing=$("$bin/fairway-batch" select "$src" --shard "$shard") || bad "cannot select the scenarios of $src"
compgen -G "$src/*.toml" > /dev/null || bad "$src: no scenario files (*.toml)"
files=()
[ -z "$listing" ] || mapfile -t files <<< "$listing"
total=${#files[@]}
mkdir -p "$out/runs"
if [ "$total" -eq 0 ]; then
  echo "batch: shard $shard of $src has no scenario files" >&2
fi

# Run i: DIR/runs/<file stem>/.
run_one() {
  local file=${files[$1]} args=()
  args=(--scenario "$file")
  [ -z "$controller" ] || args+=(--controller "$controller")
  run_supervised "$out/runs/$(basename "$file" .toml)" "${args[@]}"
}
trap 'echo >&2; echo "batch: interrupted" >&2; kill $(jobs -p) 2>/dev/null; wait; exit 130' INT TERM

echo "batch: $total scenarios (shard $shard), $jobs at a time -> $out" >&2
run_pool batch "$jobs" "$total" run_one

dirs=()
status=0
for f in "${files[@]}"; do
  d=$out/runs/$(basename "$f" .toml)
  dirs+=("$d")
  [ "$(cat "$d/exit_code" 2>/dev/null)" = 0 ] || status=1
done
table_dir=$out
[ "$sharded" = 0 ] || table_dir=$out/shard-${shard%/*}-of-${shard#*/}
if [ ${#dirs[@]} -gt 0 ]; then
  "$bin/fairway-batch" merge "${dirs[@]}" --out "$table_dir"
fi
[ "$status" = 0 ] || echo "batch: some runs failed; see the status column of $table_dir/summary.md" >&2
exit "$status"
