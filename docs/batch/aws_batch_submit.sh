#!/bin/bash
# Submit a rotorfault campaign to AWS Batch: an array job of N shards (child i runs shard i,
# its index from AWS_BATCH_JOB_ARRAY_INDEX, the count given as --shard-count), then one job
# that finalizes the dataset after the whole array (--depends-on the array's id waits for
# every child). Both use the job definition aws_batch_job_definition.json beside this file
# (register it once: aws batch register-job-definition --cli-input-json file://...), whose
# EFS volume at /data every child shares; the campaign file must already be on it.
#
#   docs/batch/aws_batch_submit.sh QUEUE /data/campaigns/training_grid.toml /data/out 16
#
# A child exits 0 also when some of its cases did not converge (those are recorded rows), 2 on a
# configuration error (not retried), 3 on an I/O error (retried, see the definition's
# retryStrategy). Prints the two job ids. Needs the aws CLI (v2) configured, and rotorfault on
# PATH here to read the campaign's name.
set -euo pipefail
usage="usage: aws_batch_submit.sh QUEUE CAMPAIGN.toml OUT N (paths as the container sees them)"
QUEUE=${1:?$usage}
CAMPAIGN=${2:?$usage}
OUT=${3:?$usage}
SHARDS=${4:?$usage}
DEFINITION=${DEFINITION:-rotorfault}
if ! [ "$SHARDS" -ge 2 ] 2>/dev/null; then
  echo "aws_batch_submit.sh: an AWS Batch array has 2 to 10,000 children, got N=$SHARDS" >&2
  exit 2
fi
# The campaign's name (its directory under OUT), from the plan of a local copy when the
# container's path is not readable here: LOCAL_CAMPAIGN=campaigns/training_grid.toml.
name="$(rotorfault plan "${LOCAL_CAMPAIGN:-$CAMPAIGN}" --calibrate 0 --format json |
  sed -n 's/^ *"campaign": *"\([^"]*\)".*/\1/p' | head -n 1)"
if [ -z "$name" ]; then
  echo "aws_batch_submit.sh: could not read the campaign's name from rotorfault plan" >&2
  exit 2
fi
run="rotorfault run '$CAMPAIGN' --out '$OUT' --shard-count $SHARDS --jobs 2 --resume --progress log; code=\$?; [ \$code -eq 1 ] && exit 0; exit \$code"
overrides() { # a containerOverrides document running the shell command $1
  printf '{"command":["/bin/sh","-c","%s"]}' "$(printf '%s' "$1" | sed 's/\\/\\\\/g; s/"/\\"/g')"
}
array="$(aws batch submit-job --job-name "rotorfault-$name" --job-queue "$QUEUE" \
  --job-definition "$DEFINITION" --array-properties "size=$SHARDS" \
  --container-overrides "$(overrides "$run")" --query jobId --output text)"
final="$(aws batch submit-job --job-name "rotorfault-$name-finalize" --job-queue "$QUEUE" \
  --job-definition "$DEFINITION" --depends-on "jobId=$array" \
  --container-overrides "$(overrides "rotorfault finalize '$OUT/$name'")" \
  --query jobId --output text)"
echo "array job $array ($SHARDS shards), finalize job $final after it"
