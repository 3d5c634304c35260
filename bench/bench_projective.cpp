// The three-step projective calibration of the default scenario, one
// forward-kinematics-plus-projection evaluation of the calibrated model, and
// one control iteration of each arm-servo controller of `uvs projective servo`
// beside ViSP's eye-to-hand IBVS (vpServo EYETOHAND_L_cVf_fJe on vpViper850).
#include <benchmark/benchmark.h>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/robot/vpViper850.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

#include "uvs/projective/ProjectiveServo.h"
#include "uvs/sim/ArmWorld.h"
#include "experiments/projective/CalibrationReport.h"

namespace {

const uvs::experiments::ProjectiveCalibrationRun& defaultRun() {
  static const uvs::experiments::ProjectiveCalibrationRun run = uvs::experiments::runProjectiveCalibration({}, 1);
  return run;
}

void calibrateDefault(benchmark::State& state) {
  const auto& data = defaultRun().data;
  for (auto _ : state) {
    const auto r = uvs::projective::calibrate(data);
    benchmark::DoNotOptimize(r.ok());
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

// The same iteration through the simulation's controllers (ArmImageJacobian + the law), at the default
// servo scenario's start; the Jacobian sources differ, the law is shared.
struct ArmState {
  uvs::sim::ArmWorld world;
  uvs::sim::Vector6 q;
  Eigen::Matrix2Xd l, r, gl, gr;
  ArmState() : world(uvs::sim::ArmWorld::of(uvs::sim::ArmKind::puma560, uvs::sim::plateMarkers(), 0.0)) {
    q << 0.3, -0.5, 0.4, 0.6, -0.4, 0.5;
    {  // the noise-free pixels
      const auto pixels = uvs::sim::markerPixels(world.arm, world.rig, world.markers, q);
      l = pixels.left;
      r = pixels.right;
    }
    {  // the noise-free pixels
      const auto pixels = uvs::sim::markerPixels(world.arm, world.rig, world.markers, q + uvs::sim::Vector6::Constant(0.2));
      gl = pixels.left;
      gr = pixels.right;
    }
  }
};

void armIteration(benchmark::State& state, uvs::sim::ArmImageJacobian& jac) {
  static const ArmState a;
  Eigen::MatrixXd J(16, 6);
  Eigen::VectorXd s, sg, e;
  uvs::sim::stackFeatures(a.gl, a.gr, sg);
  const uvs::projective::ProjectiveServoOptions o;
  for (auto _ : state) {
    jac.jacobian(a.q, a.l, a.r, J);
    uvs::sim::stackFeatures(a.l, a.r, s);
    e = s - sg;
    const auto c = uvs::projective::projectiveServoLaw(o, J, e, a.q, 0.02, {}, {});
    benchmark::DoNotOptimize(c.dq.data());
  }
}

void armProjective(benchmark::State& state) {
  uvs::sim::ProjectiveImageJacobian jac(defaultRun().result.model);
  armIteration(state, jac);
}

void armMetric(benchmark::State& state) {
  const ArmState a;
  uvs::sim::MetricImageJacobian jac(
      uvs::sim::miscalibratedModel(uvs::sim::ArmKind::puma560, a.world.rig, a.world.markers, uvs::sim::Miscalibration{}, 1.0, 1));
  armIteration(state, jac);
}

void armBroyden(benchmark::State& state) {
  const ArmState a;
  uvs::sim::Random rng(1);
  uvs::sim::BroydenImageJacobian jac(uvs::sim::probeJacobian(a.world, a.q, 0.02, rng), uvs::arm::BroydenImageJacobianOptions{});
  armIteration(state, jac);
}

// ViSP's eye-to-hand IBVS of one camera and 4 points on vpViper850: features from pixels, fJe, the law
// (8 rows; the uvs controllers above stack two cameras, 16 rows).
void armVisp(benchmark::State& state) {
  const vpViper850 robot;
  vpColVector q(6);
  for (unsigned i = 0; i < 6; ++i) q[i] = 0.1 * (i + 1);
  vpHomogeneousMatrix fMe;
  robot.get_fMe(q, fMe);
  const vpHomogeneousMatrix cMf(1.5, 0.1, 0.2, 0.1, -0.2, 0.3);
  const vpCameraParameters cam(900, 880, 330, 250);
  std::vector<vpFeaturePoint> s(4), sd(4);
  vpServo task;
  task.setServo(vpServo::EYETOHAND_L_cVf_fJe);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(0.5);
  task.set_cVf(vpVelocityTwistMatrix(cMf));
  std::vector<vpColVector> pts;
  for (int i = 0; i < 4; ++i) {
    vpColVector X(4);
    X[0] = 0.05 * ((i & 1) ? 1 : -1);
    X[1] = 0.05 * ((i & 2) ? 1 : -1);
    X[2] = 0.08;
    X[3] = 1;
    const vpColVector c = cMf * fMe * X;
    pts.push_back(c);
    sd[i].buildFrom(c[0] / c[2] + 0.01, c[1] / c[2] - 0.01, c[2]);
    task.addFeature(s[i], sd[i]);
  }
  vpMatrix fJe;
  for (auto _ : state) {
    for (int i = 0; i < 4; ++i) {
      const double u = cam.get_u0() + cam.get_px() * pts[i][0] / pts[i][2], v = cam.get_v0() + cam.get_py() * pts[i][1] / pts[i][2];
      s[i].buildFrom((u - cam.get_u0()) / cam.get_px(), (v - cam.get_v0()) / cam.get_py(), pts[i][2]);
    }
    robot.get_fJe(q, fJe);
    task.set_fJe(fJe);
    vpColVector dq = task.computeControlLaw();
    benchmark::DoNotOptimize(dq.data);
  }
}

}  // namespace

BENCHMARK(armProjective)->Name("arm_servo_iteration/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK(armMetric)->Name("arm_servo_iteration/uvs_metric_ibvs")->Unit(benchmark::kMicrosecond);
BENCHMARK(armBroyden)->Name("arm_servo_iteration/uvs_broyden")->Unit(benchmark::kMicrosecond);
BENCHMARK(armVisp)->Name("arm_servo_iteration/visp_eye_to_hand_1_camera")->Unit(benchmark::kMicrosecond);
BENCHMARK(controlIteration)->Name("projective_servo_iteration_4_markers_2_cameras")->Unit(benchmark::kMicrosecond);
BENCHMARK(calibrateDefault)->Name("projective_calibration/default")->Unit(benchmark::kMillisecond);
BENCHMARK(forwardAndProject)->Name("projective_forward_kinematics_4_markers_2_cameras")->Unit(benchmark::kMicrosecond);
