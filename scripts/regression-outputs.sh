#!/usr/bin/env bash
# Runs every default run, every shipped example (examples/ and examples/images/) and a 100-trial study of each
# method into DIR, so that two builds can be compared with scripts/compare-outputs.py (summary.json without its
# timing keys, every CSV).
#   scripts/regression-outputs.sh DIR [UVS]     (UVS: the program, default build/apps/uvs)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: regression-outputs.sh DIR [UVS]}
uvs=${2:-build/apps/uvs}
mkdir -p "$out"
run() {  # name, arguments...
  local name=$1; shift
  if ! "$uvs" "$@" --out "$out/$name" --quiet >"$out/$name.log" 2>&1; then echo "exit $? : $name" >>"$out/exits.txt"; fi
}
run plan plan
run ibvs ibvs
run homography homography
run calibrate projective calibrate
run servo projective servo
run bias bias
# Every example, by the subcommand its name starts with.
for f in examples/*.yaml examples/*.json examples/images/*.yaml; do
  base=$(basename "${f%.*}")
  case "$(dirname "$f")" in examples/images) name="ex_img_$base" ;; *) name="ex_$base" ;; esac
  case "$base" in
    plan_*) run "$name" plan "$f" ;;
    ibvs_*) run "$name" ibvs "$f" ;;
    homography_*) run "$name" homography "$f" ;;
    projective-servo_*) run "$name" projective servo "$f" ;;
    projective_*) run "$name" projective calibrate "$f" ;;
    bias_*) run "$name" bias "$f" ;;
    *) echo "regression-outputs: no subcommand for $f" >&2; exit 2 ;;
  esac
done
run study_plan plan study --trials 100 --jobs 2
run study_homography homography study --trials 100 --jobs 2
run study_projective projective study --trials 100 --jobs 2
echo done >"$out/done"
