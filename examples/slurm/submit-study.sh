#!/bin/bash
# Submits a study as a Slurm job array of K shards and the merge job that runs when every shard succeeded.
#   examples/slurm/submit-study.sh K
# with the variables of study-array.sbatch, and SBATCH_OPTIONS for both jobs (e.g. "--partition=long
# --cpus-per-task=4": they override the scripts' #SBATCH lines), e.g.
#   STUDY=plan TRIALS=1000 OUT=$PWD/runs/plan-study examples/slurm/submit-study.sh 8
#   STUDY=homography SCENARIO=examples/homography_noise_calibration.yaml examples/slurm/submit-study.sh 4
# The jobs run in the submitting folder (relative paths are its); logs in $OUT/logs.
# Prints the two job ids (array, merge). The results: $OUT/merged/{summary.json,trials.csv,failures.csv,study.png}.
set -euo pipefail
K=${1:?usage: submit-study.sh K (the number of shards)}
case $K in '' | *[!0-9]* | 0) echo "submit-study.sh: K must be a positive integer (got $K)" >&2; exit 2 ;; esac
here=$(cd "$(dirname "$0")" && pwd)
export UVS=${UVS:-uvs} STUDY=${STUDY:-plan} TRIALS=${TRIALS:-1000}
export OUT=${OUT:-$PWD/runs/$STUDY-study} SCENARIO=${SCENARIO:-} STUDY_OPTIONS=${STUDY_OPTIONS:-}
mkdir -p "$OUT/logs"
# shellcheck disable=SC2086  # SBATCH_OPTIONS is a word list
array=$(sbatch --parsable ${SBATCH_OPTIONS:-} --array=0-$((K - 1)) --output="$OUT/logs/shard-%a.log" "$here/study-array.sbatch")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_OPTIONS:-} --dependency=afterok:"$array" --output="$OUT/logs/merge.log" "$here/merge.sbatch")
echo "$array ${merge%%;*}"
