#!/usr/bin/env bash
# One shard of a batch per Slurm array task. Submit it through scripts/slurm/submit.sh, which
# builds once, then queues the array and the merge step that waits for it.
#
# The shard is the array task: task I of an array of N runs the scenario files whose sorted index
# k has k % N == I (scripts/batch.sh --shard I/N), with as many runs at a time as the task has
# CPUs. Every task writes into the same --out on a shared file system; nothing is merged here.
#
# Environment (set by submit.sh): FAIRWAY_SCENARIOS (folder of *.toml), FAIRWAY_OUT (output
# root), FAIRWAY_BIN_DIR (the built binaries), FAIRWAY_ROOT (the checkout).
#SBATCH --job-name=fairway-batch
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
: "${FAIRWAY_SCENARIOS:?set by submit.sh}" "${FAIRWAY_OUT:?}" "${FAIRWAY_BIN_DIR:?}" "${FAIRWAY_ROOT:?}"
: "${SLURM_ARRAY_TASK_ID:?run as an array job (sbatch --array=0-(N-1))}" "${SLURM_ARRAY_TASK_COUNT:?}"
# A task's status is its shard's: 1 when a run failed, so `sacct` shows which shard to look at.
exec "$FAIRWAY_ROOT/scripts/batch.sh" "$FAIRWAY_SCENARIOS" --out "$FAIRWAY_OUT" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
