#!/usr/bin/env bash
# Runs every default run, every shipped example and a 100-trial study of each method into DIR, so that two
# builds can be compared with scripts/compare-outputs.py (summary.json without its timing keys, every CSV).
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
run ex_homography_noise homography examples/homography_noise_calibration.yaml
run ex_ibvs_mirror ibvs examples/ibvs_hyperbolic_mirror.yaml
run ex_ibvs_perspective ibvs examples/ibvs_perspective.json
run ex_plan_dead_zone plan examples/plan_catadioptric_dead_zone.yaml
run ex_plan_planar plan examples/plan_planar_target.yaml
run ex_servo_planned projective servo examples/projective-servo_planned-large-rotation.yaml
run ex_servo_viper projective servo examples/projective-servo_viper850.yaml
run ex_calibrate_viper projective calibrate examples/projective_viper850.yaml
run ex_img_bias bias examples/images/bias_plan_scene.yaml
run ex_img_homography_tag homography examples/images/homography_apriltag.yaml
run ex_img_homography homography examples/images/homography_images.yaml
run ex_img_ibvs ibvs examples/images/ibvs_images.yaml
run ex_img_ibvs_distorted ibvs examples/images/ibvs_images_distorted.yaml
run ex_img_plan plan examples/images/plan_images.yaml
run study_plan plan study --trials 100 --jobs 2
run study_homography homography study --trials 100 --jobs 2
run study_projective projective study --trials 100 --jobs 2
echo done >"$out/done"
