#!/bin/bash
# The same study on one or a few machines without a scheduler: GNU parallel runs the K shards (one thread
# each), then they are merged. Re-running the line after an interruption resumes every unfinished shard.
#   examples/slurm/parallel.sh K [study options...]     e.g.  examples/slurm/parallel.sh 4 --trials 1000
# Variables: UVS (default uvs), STUDY (default plan), OUT (default runs/$STUDY-study).
set -euo pipefail
K=${1:?usage: parallel.sh K [options of uvs STUDY study]}
shift
UVS=${UVS:-uvs} STUDY=${STUDY:-plan} OUT=${OUT:-runs/${STUDY:-plan}-study}
parallel --halt now,fail=1 --line-buffer "$UVS" "$STUDY" study "$@" --jobs 1 --shard {}/"$K" --out "$OUT"/shard-{} \
  ::: $(seq 0 $((K - 1)))
"$UVS" study merge "$OUT"/shard-* --out "$OUT/merged"
