#!/bin/bash
# Submit a rotorfault campaign to Slurm: an array of N shards (slurm_array.sh beside this
# file), then one job that finalizes the dataset once every shard has ended well
# (--dependency=afterok: a shard exits 0 also when some of its cases did not converge, since
# those are recorded rows; a configuration error ends the array and the finalize never runs).
#
#   docs/batch/slurm_submit.sh campaigns/training_grid.toml /shared/rotorfault 16
#
# Resubmitting failed shards later (say 3 and 7) goes straight to the array script, then a
# finalize of its own:
#   sbatch --array=3,7 docs/batch/slurm_array.sh campaigns/training_grid.toml /shared/rotorfault 16
# Prints the two job ids. Needs sbatch and rotorfault on PATH.
set -euo pipefail
usage="usage: slurm_submit.sh CAMPAIGN.toml OUT N"
CAMPAIGN=${1:?$usage}
OUT=${2:?$usage}
SHARDS=${3:?$usage}
here="$(cd "$(dirname "$0")" && pwd)"
# The campaign's name (its directory under OUT), from the plan; --calibrate 0 runs nothing.
name="$(rotorfault plan "$CAMPAIGN" --calibrate 0 --format json |
  sed -n 's/^ *"campaign": *"\([^"]*\)".*/\1/p' | head -n 1)"
if [ -z "$name" ]; then
  echo "slurm_submit.sh: could not read the campaign's name from rotorfault plan" >&2
  exit 2
fi
array="$(sbatch --parsable --array="0-$((SHARDS - 1))" "$here/slurm_array.sh" "$CAMPAIGN" "$OUT" "$SHARDS")"
array="${array%%;*}"   # --parsable prints "jobid" or "jobid;cluster"
final="$(sbatch --parsable --job-name=rotorfault-finalize --dependency="afterok:$array" \
  --kill-on-invalid-dep=yes \
  --wrap "rotorfault finalize '$OUT/$name'")"
echo "array job $array ($SHARDS shards), finalize job ${final%%;*} after it"
