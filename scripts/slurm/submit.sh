#!/usr/bin/env bash
# Runs a batch on a Slurm cluster: one array task per shard, then one merge step.
#
#   scripts/slurm/submit.sh DIR_OF_SCENARIOS --out DIR [--shards N] [--cpus-per-task C] [-- SBATCH_ARGS...]
#
# Builds the release binaries once (here, on the submit host; the checkout and DIR must be on a
# file system every node sees), submits scripts/slurm/batch.sbatch as an array of N tasks
# (default 4), and a merge job that runs when the whole array has ended, whatever its tasks'
# status: scripts/batch.sh --merge-only DIR, which writes DIR/summary.{csv,md}. Arguments after
# `--` go to both sbatch calls (a partition, an account, a time limit). Prints the two job ids.
# Exit status: 0 submitted, 1 the build or sbatch failed, 2 bad arguments.
set -euo pipefail
# shellcheck source=scripts/build-lib.sh
source "$(dirname "$0")/../build-lib.sh"

usage() { sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; }
bad() { echo "error: $1" >&2; usage >&2; exit 2; }

src=""; out=""; shards=4; cpus=1; extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out)           [ $# -ge 2 ] || bad "--out needs a folder"; out=$(fairway_abs "$2"); shift 2 ;;
    --shards)        [ $# -ge 2 ] && [[ $2 =~ ^[1-9][0-9]*$ ]] || bad "--shards needs a number >= 1"
                     shards=$2; shift 2 ;;
    --cpus-per-task) [ $# -ge 2 ] && [[ $2 =~ ^[1-9][0-9]*$ ]] || bad "--cpus-per-task needs a number >= 1"
                     cpus=$2; shift 2 ;;
    -h|--help)       usage; exit 0 ;;
    --)              shift; extra=("$@"); break ;;
    -*)              bad "unknown option $1" ;;
    *)               [ -z "$src" ] || bad "one scenario folder only (found $src and $1)"
                     src=$(fairway_abs "$1"); shift ;;
  esac
done
[ -n "$src" ] || bad "no scenario folder given"
[ -n "$out" ] || bad "--out is required (a folder every node sees)"
[ -d "$src" ] || bad "$src: no such folder"
compgen -G "$src/*.toml" > /dev/null || bad "$src holds no *.toml"
command -v sbatch > /dev/null || { echo "error: sbatch not found: is this a Slurm submit host?" >&2; exit 1; }

fairway_build "submit"
mkdir -p "$out/slurm"
export FAIRWAY_SCENARIOS="$src" FAIRWAY_OUT="$out" FAIRWAY_BIN_DIR="$bin" FAIRWAY_ROOT="$fairway_root"
array=$(sbatch --parsable --export=ALL --array="0-$((shards - 1))" --cpus-per-task="$cpus" \
  --output="$out/slurm/shard-%a.out" "${extra[@]}" "$fairway_root/scripts/slurm/batch.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --export=ALL --dependency="afterany:$array" --job-name=fairway-merge \
  --output="$out/slurm/merge.out" "${extra[@]}" \
  --wrap "\"$fairway_root/scripts/batch.sh\" --merge-only \"$out\"")
merge=${merge%%;*}
echo "array job $array ($shards shards), merge job $merge -> $out/summary.md"
