#!/bin/bash
# Run a rotorfault campaign as a Slurm job array: one shard per array task, all writing into
# the same shared directory, then one dependent job that finalizes the dataset.
#
#   sbatch --array=0-15 docs/batch/slurm_array.sh campaigns/training_grid.toml /shared/rotorfault
#   (then, or with --dependency=afterok:<array job id>)
#   rotorfault finalize /shared/rotorfault/training_grid
#
# The shard index comes from SLURM_ARRAY_TASK_ID (minus SLURM_ARRAY_TASK_MIN, divided by the
# array step) and the shard count from SLURM_ARRAY_TASK_COUNT, so neither flag is needed.
# Requeued or repeated tasks rewrite identical files; --resume keeps the complete ones.
# Exit codes: 0 all converged, 1 some cases did not converge (the shard is complete: do not
# requeue), 2 configuration error (do not requeue), 3 I/O error (requeue).
#SBATCH --job-name=rotorfault
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=02:00:00
#SBATCH --output=rotorfault-%A_%a.log

set -euo pipefail
CAMPAIGN=${1:?usage: sbatch --array=0-N slurm_array.sh CAMPAIGN.toml OUT}
OUT=${2:?usage: sbatch --array=0-N slurm_array.sh CAMPAIGN.toml OUT}

set +e
rotorfault run "$CAMPAIGN" --out "$OUT" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --progress log
code=$?
set -e
case $code in
  0|1) exit 0 ;;          # the shard's files are complete (1: some cases are recorded as failed)
  3) scontrol requeue "${SLURM_JOB_ID}"; exit 3 ;;
  *) exit "$code" ;;
esac
