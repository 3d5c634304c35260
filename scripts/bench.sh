#!/usr/bin/env bash
# Runs every benchmark with 10 repetitions (medians, spread, peer/uvs ratios).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
for b in build/bench/bench_*; do
  [ -x "$b" ] || continue
  echo "== $b"
  "$b" --benchmark_repetitions=10 --benchmark_report_aggregates_only=true --benchmark_color=false "$@"
done
