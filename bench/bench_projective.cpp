// The three-step projective calibration of the default scenario, and one
// forward-kinematics-plus-projection evaluation of the calibrated model.
#include <benchmark/benchmark.h>

#include "uvs/projective/ProjectiveServo.h"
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

// One control iteration: reconstruct 4 markers from both images, their motor-image Jacobians in both
// cameras (16 x 6), the pseudo-inverse and the law.
void controlIteration(benchmark::State& state) {
  const auto& run = defaultRun();
  const auto& model = run.result.model;
  const auto& trial = run.data.trials[2];
  uvs::projective::ProjectiveData ws(model);
  Eigen::VectorXd q = trial.q_start;
  const Eigen::Matrix2Xd& l = trial.left[3];
  const Eigen::Matrix2Xd& r = trial.right[3];
  const Eigen::Matrix2Xd gl = trial.left[0], gr = trial.right[0];
  Eigen::MatrixXd J(16, 6);
  Eigen::VectorXd e(16);
  const uvs::projective::ProjectiveServoOptions o;
  Eigen::Matrix<double, 2, Eigen::Dynamic> Jl(2, 6), Jr(2, 6);
  for (auto _ : state) {
    uvs::projective::forwardKinematics(model, ws, q);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector4d M = uvs::projective::triangulate(model.P, model.Pp, l.col(i), r.col(i));
      uvs::projective::motorImageJacobian(model, ws, M, Jl, Jr);
      J.middleRows(4 * i, 2) = Jl;
      J.middleRows(4 * i + 2, 2) = Jr;
      e.segment<2>(4 * i) = l.col(i) - gl.col(i);
      e.segment<2>(4 * i + 2) = r.col(i) - gr.col(i);
    }
    const auto c = uvs::projective::projectiveServoLaw(o, J, e, q, 0.02, {}, {});
    benchmark::DoNotOptimize(c.dq.data());
  }
}

}  // namespace

BENCHMARK(controlIteration)->Name("projective_servo_iteration_4_markers_2_cameras")->Unit(benchmark::kMicrosecond);
BENCHMARK(calibrateDefault)->Name("projective_calibration/default")->Unit(benchmark::kMillisecond);
BENCHMARK(forwardAndProject)->Name("projective_forward_kinematics_4_markers_2_cameras")->Unit(benchmark::kMicrosecond);
