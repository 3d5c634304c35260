// The three-step projective calibration of the default scenario, and one
// forward-kinematics-plus-projection evaluation of the calibrated model.
#include <benchmark/benchmark.h>

#include "uvs/sim/ProjectiveCalibrationRun.h"

namespace {

const uvs::sim::ProjectiveCalibrationRun& defaultRun() {
  static const uvs::sim::ProjectiveCalibrationRun run = uvs::sim::runProjectiveCalibration({}, 1);
  return run;
}

void calibrateDefault(benchmark::State& state) {
  const auto& data = defaultRun().data;
  for (auto _ : state) {
    const auto r = uvs::projective::calibrate(data);
    benchmark::DoNotOptimize(r.ok);
  }
}

void forwardAndProject(benchmark::State& state) {
  const auto& model = defaultRun().result.model;
  uvs::projective::ProjectiveData ws(model);
  Eigen::VectorXd q(6);
  q << 0.1, -0.2, 0.3, 0.1, 0.2, -0.1;
  Eigen::Vector2d l, r;
  for (auto _ : state) {
    uvs::projective::forwardKinematics(model, ws, q);
    for (int k = 0; k < 4; ++k) uvs::projective::predictMarker(model, ws, k, l, r);
    benchmark::DoNotOptimize(l.data());
  }
}

}  // namespace

BENCHMARK(calibrateDefault)->Name("projective_calibration/default")->Unit(benchmark::kMillisecond);
BENCHMARK(forwardAndProject)->Name("projective_forward_kinematics_4_markers_2_cameras")->Unit(benchmark::kMicrosecond);
