#!/bin/bash
# One shard of a uvs study per array task: task I of K runs the trials t with t mod K = I into $OUT/shard-I.
# Submit with submit-study.sh (the array and its merge), or by hand:
#   STUDY=plan TRIALS=1000 OUT=runs/plan-study sbatch --array=0-7 examples/slurm/study-array.sbatch
# The array must be 0-(K-1) with step 1: K is the number of tasks.
#
# Variables (exported to the job: sbatch passes the submitting environment by default):
#   UVS            the uvs program (default: uvs on the PATH)
#   STUDY          plan | homography | projective (default plan)
#   SCENARIO       the study's scenario file (default: none, the study's built-in scenario)
#   TRIALS         trials of the whole study, all shards together (default 1000)
#   OUT            the study's folder; shard I writes $OUT/shard-I (default runs/$STUDY-study)
#   STUDY_OPTIONS  any further options of `uvs $STUDY study`, e.g. "--seed 7"
#
# A task that is preempted or killed and requeued resumes after the trials it had finished (the shard's
# journal in its folder), with the same result as an uninterrupted run.
#SBATCH --job-name=uvs-study
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=uvs-study-%A_%a.log
set -euo pipefail
UVS=${UVS:-uvs}
STUDY=${STUDY:-plan}
TRIALS=${TRIALS:-1000}
OUT=${OUT:-runs/$STUDY-study}
: "${SLURM_ARRAY_TASK_ID:?submit this script as an array: sbatch --array=0-K-1}"
if [ "${SLURM_ARRAY_TASK_MIN}" != 0 ] || [ "$((SLURM_ARRAY_TASK_MAX + 1))" != "${SLURM_ARRAY_TASK_COUNT}" ]; then
  echo "study-array.sbatch: the array must be 0-(K-1) with step 1 (got ${SLURM_ARRAY_TASK_MIN}-${SLURM_ARRAY_TASK_MAX}, ${SLURM_ARRAY_TASK_COUNT} tasks)" >&2
  exit 2
fi
# --progress-every: a progress line in the task's log every minute.
# shellcheck disable=SC2086  # SCENARIO and STUDY_OPTIONS are word lists
exec "$UVS" "$STUDY" study ${SCENARIO:-} --trials "$TRIALS" \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" --jobs "${SLURM_CPUS_PER_TASK:-0}" \
  --out "$OUT/shard-${SLURM_ARRAY_TASK_ID}" --progress-every 60 ${STUDY_OPTIONS:-}
