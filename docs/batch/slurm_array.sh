#!/bin/bash
# Run a rotorfault campaign as a Slurm job array: one shard per array task, all writing into
# the same shared directory. slurm_submit.sh beside it submits the array and the dependent job
# that finalizes the dataset.
#
#   sbatch --array=0-15 docs/batch/slurm_array.sh campaigns/training_grid.toml /shared/rotorfault 16
#   (then, or with --dependency=afterok:<array job id>)
#   rotorfault finalize /shared/rotorfault/training_grid
#
# The shard index is SLURM_ARRAY_TASK_ID as it is, and the shard count the third argument
# (--shard-count), so that resubmitting failed tasks runs those shards and no others:
#   sbatch --array=3,7 docs/batch/slurm_array.sh campaigns/training_grid.toml /shared/rotorfault 16
# (Slurm's own SLURM_ARRAY_TASK_MIN and _COUNT describe the tasks submitted, here 3 and 2.)
# Requeued or repeated tasks rewrite identical files; --resume keeps the complete ones.
# Exit codes: 0 all converged, 1 some cases did not converge (the shard is complete: do not
# requeue), 2 configuration error (do not requeue), 3 I/O error (requeued at most
# MAX_REQUEUES times, default 3, counted by Slurm's SLURM_RESTART_COUNT; then the task fails).
#SBATCH --job-name=rotorfault
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=02:00:00
#SBATCH --output=rotorfault-%A_%a.log

set -euo pipefail
usage="usage: sbatch --array=0-(N-1) slurm_array.sh CAMPAIGN.toml OUT N"
CAMPAIGN=${1:?$usage}
OUT=${2:?$usage}
SHARDS=${3:?$usage}

set +e
rotorfault run "$CAMPAIGN" --out "$OUT" --shard-count "$SHARDS" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --progress log
code=$?
set -e
case $code in
  0|1) exit 0 ;;          # the shard's files are complete (1: some cases are recorded as failed)
  3)
    if [ "${SLURM_RESTART_COUNT:-0}" -lt "${MAX_REQUEUES:-3}" ]; then
      scontrol requeue "${SLURM_JOB_ID}"
    fi
    exit 3 ;;
  *) exit "$code" ;;
esac
