#!/bin/bash
# Joins the shards of a study ($OUT/shard-*) into $OUT/merged: the outputs of one run of all the trials, byte
# for byte. Submitted by submit-study.sh after the array, with --dependency=afterok:<array job>.
# Variables: UVS, STUDY, OUT as for study-array.sbatch.
#SBATCH --job-name=uvs-study-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=uvs-study-merge-%j.log
set -euo pipefail
UVS=${UVS:-uvs}
STUDY=${STUDY:-plan}
OUT=${OUT:-runs/$STUDY-study}
exec "$UVS" study merge "$OUT"/shard-* --out "$OUT/merged"
