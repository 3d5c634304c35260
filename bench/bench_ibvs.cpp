// One IBVS iteration (features from camera-frame points, interaction matrix,
// control law) with 4 and 25 points: uvs (unified features, IbvsLaw) vs ViSP
// (vpFeaturePoint in a vpServo), and uvs's feature inside a vpServo. The same
// iteration through the camera interface (CentralCamera, held as the
// controller holds it: an AnyCamera, so every call is virtual) on the unified
// model (its cost over the direct call: interface_unified/uvs) and on the
// Kannala-Brandt and Double Sphere models (their generic interaction matrix:
// a lift and a projection with its Jacobian per point).
#include <benchmark/benchmark.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

#include <memory>
#include <random>
#include <vector>

#include <visp3/core/vpRobust.h>

#include "uvs/camera/CameraModels.h"
#include "uvs/servo/IbvsController.h"
#include "uvs/servo/IbvsLaw.h"
#include "uvs/servo/FeaturePointUnified.h"

namespace {

const uvs::camera::UnifiedCamera kCam(400, 400, 400, 300, 1.0, 800, 600);

struct Scene {
  std::vector<Eigen::Vector3d> current, desired;
};

Scene scene(int n) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> xy(-0.3, 0.3), z(0.8, 1.2);
  Scene s;
  for (int i = 0; i < n; ++i) {
    s.desired.emplace_back(xy(rng), xy(rng), z(rng));
    s.current.push_back(s.desired.back() + Eigen::Vector3d(0.05, -0.03, 0.1));
  }
  return s;
}

void iterationUvs(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene sc = scene(n);
  Eigen::Matrix2Xd sd(2, n);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector2d m;
    kCam.projectNormalized(sc.desired[i], m);
    sd.col(i) = m;
  }
  const uvs::servo::IbvsLaw law;
  Eigen::Matrix<double, Eigen::Dynamic, 6> L(2 * n, 6);
  Eigen::VectorXd e(2 * n);
  uvs::camera::UnifiedCamera::Matrix26 Li;
  uvs::common::Vector6d v;
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) {
      Eigen::Vector2d m;
      kCam.projectNormalized(sc.current[i], m);
      kCam.interactionMatrix(m, sc.current[i].norm(), Li);
      L.middleRows<2>(2 * i) = Li;
      e.segment<2>(2 * i) = m - sd.col(i);
    }
    law.compute(L, e, nullptr, v);
    benchmark::DoNotOptimize(v.data());
  }
}

// The same iteration as iterationUvs (pixels from the points, normalised coordinates, interaction matrix,
// law) through the interface.
void iterationInterface(benchmark::State& state, const uvs::camera::AnyCamera& camera) {
  const int n = static_cast<int>(state.range(0));
  const Scene sc = scene(n);
  const uvs::camera::CentralCamera& cam = *camera;
  Eigen::Matrix2Xd sd(2, n);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector2d p;
    if (!cam.project(sc.desired[i], p)) state.SkipWithError("a desired point does not project");
    sd.col(i) = cam.pixelToNormalized(p);
  }
  const uvs::servo::IbvsLaw law;
  Eigen::Matrix<double, Eigen::Dynamic, 6> L(2 * n, 6);
  Eigen::VectorXd e(2 * n);
  uvs::camera::CentralCamera::Matrix26 Li;
  uvs::common::Vector6d v;
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) {
      Eigen::Vector2d p;
      cam.project(sc.current[i], p);
      const Eigen::Vector2d m = cam.pixelToNormalized(p);
      cam.interactionMatrix(m, sc.current[i].norm(), Li);
      L.middleRows<2>(2 * i) = Li;
      e.segment<2>(2 * i) = m - sd.col(i);
    }
    law.compute(L, e, nullptr, v);
    benchmark::DoNotOptimize(v.data());
  }
}

void iterationInterfaceUnified(benchmark::State& state) { iterationInterface(state, uvs::camera::AnyCamera(kCam)); }

// TUM VI's coefficients at 800 x 600 (examples/cameras).
void iterationInterfaceKannalaBrandt(benchmark::State& state) {
  iterationInterface(state, uvs::camera::AnyCamera(uvs::camera::KannalaBrandtCamera(
                                260, 260, 400, 300, Eigen::Vector4d(0.00348, 0.000715, -0.00205, 0.000203), 800, 600)));
}

void iterationInterfaceDoubleSphere(benchmark::State& state) {
  iterationInterface(state, uvs::camera::AnyCamera(uvs::camera::DoubleSphereCamera(205, 205, 400, 300, -0.172, 0.593, 800, 600)));
}

void iterationVisp(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene sc = scene(n);
  std::vector<vpFeaturePoint> s(n), sd(n);
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(0.5);
  for (int i = 0; i < n; ++i) {
    const auto& X = sc.desired[i];
    sd[i].buildFrom(X.x() / X.z(), X.y() / X.z(), X.z());
    task.addFeature(s[i], sd[i]);
  }
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) {
      const auto& X = sc.current[i];
      s[i].buildFrom(X.x() / X.z(), X.y() / X.z(), X.z());
    }
    vpColVector v = task.computeControlLaw();
    benchmark::DoNotOptimize(v.data);
  }
}

void iterationUvsFeatureInVpServo(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene sc = scene(n);
  std::vector<uvs::servo::FeaturePointUnified> s(n, uvs::servo::FeaturePointUnified(1.0)), sd(n, uvs::servo::FeaturePointUnified(1.0));
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(0.5);
  for (int i = 0; i < n; ++i) {
    sd[i].buildFrom(kCam, sc.desired[i]);
    task.addFeature(s[i], sd[i]);
  }
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) s[i].buildFrom(kCam, sc.current[i]);
    vpColVector v = task.computeControlLaw();
    benchmark::DoNotOptimize(v.data);
  }
}

// One IbvsController::update on a measurement 2 periods old (the fault handling's inputs), with 8 commands
// of history: the plain controller (options as today), and with the delay compensation and the robust
// weighting; beside ViSP's robust visual servoing step: vpFeaturePoint in a vpServo, vpRobust's Tukey
// weights of the task's error, v = -lambda (W L)⁺ W e.
struct ControllerBench {
  Scene sc;
  Eigen::Matrix2Xd desired;
  Eigen::VectorXd rho;
  std::unique_ptr<uvs::servo::FixedImageReference> reference;
  uvs::servo::PointMeasurement m;
  explicit ControllerBench(int n) : sc(scene(n)), desired(2, n), rho(n) {
    m.pixels.resize(2, n);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector2d p;
      kCam.project(sc.desired[i], p);
      desired.col(i) = p;
      rho(i) = sc.desired[i].norm();
      kCam.project(sc.current[i], p);
      m.pixels.col(i) = p;
    }
    reference = std::make_unique<uvs::servo::FixedImageReference>(kCam, desired, rho);
  }
};

void controllerIteration(benchmark::State& state, bool handling) {
  const int n = static_cast<int>(state.range(0));
  ControllerBench b(n);
  uvs::servo::IbvsControllerOptions o;
  o.faults.robust = handling;
  o.faults.compensate_delay = handling;
  uvs::servo::IbvsController c(kCam, *b.reference, o);
  b.m.age_periods = 2;
  uvs::common::Vector6d v;
  double t = 0;
  for (int k = 0; k < 8; ++k) c.update(t += 0.04, b.m, v);
  for (auto _ : state) {
    c.update(t += 0.04, b.m, v);
    benchmark::DoNotOptimize(v.data());
  }
}
void controllerPlain(benchmark::State& state) { controllerIteration(state, false); }
void controllerHandling(benchmark::State& state) { controllerIteration(state, true); }

void controllerVispRobust(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene sc = scene(n);
  std::vector<vpFeaturePoint> s(n), sd(n);
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(0.5);
  for (int i = 0; i < n; ++i) {
    const auto& X = sc.desired[i];
    sd[i].buildFrom(X.x() / X.z(), X.y() / X.z(), X.z());
    task.addFeature(s[i], sd[i]);
  }
  vpRobust robust;
  robust.setMinMedianAbsoluteDeviation(0.5 / 400.0);
  vpColVector w(2 * n, 1.0);
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) {
      const auto& X = sc.current[i];
      s[i].buildFrom(X.x() / X.z(), X.y() / X.z(), X.z());
    }
    task.computeControlLaw();
    const vpColVector e = task.getError();
    const vpMatrix L = task.getInteractionMatrix();
    robust.MEstimator(vpRobust::TUKEY, e, w);
    vpMatrix WL = L;
    vpColVector We = e;
    for (unsigned r = 0; r < WL.getRows(); ++r) {
      for (unsigned c = 0; c < 6; ++c) WL[r][c] *= w[r];
      We[r] *= w[r];
    }
    const vpColVector v = -0.5 * (WL.pseudoInverse() * We);
    benchmark::DoNotOptimize(v.data);
  }
}

}  // namespace

BENCHMARK(controllerPlain)->Name("ibvs_controller/uvs")->Arg(8)->Arg(25)->Unit(benchmark::kMicrosecond);
BENCHMARK(controllerHandling)->Name("ibvs_controller/uvs_robust_compensated")->Arg(8)->Arg(25)->Unit(benchmark::kMicrosecond);
BENCHMARK(controllerVispRobust)->Name("ibvs_controller/visp_vpServo_vpRobust")->Arg(8)->Arg(25)->Unit(benchmark::kMicrosecond);
BENCHMARK(iterationUvs)->Name("ibvs_iteration/uvs")->Arg(4)->Arg(25)->Unit(benchmark::kMicrosecond);
BENCHMARK(iterationInterfaceUnified)->Name("ibvs_iteration/interface_unified")->Arg(4)->Arg(25)->Unit(benchmark::kMicrosecond);
BENCHMARK(iterationInterfaceKannalaBrandt)
    ->Name("ibvs_iteration/interface_kannala_brandt")
    ->Arg(4)
    ->Arg(25)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(iterationInterfaceDoubleSphere)
    ->Name("ibvs_iteration/interface_double_sphere")
    ->Arg(4)
    ->Arg(25)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(iterationVisp)->Name("ibvs_iteration/visp_vpFeaturePoint")->Arg(4)->Arg(25)->Unit(benchmark::kMicrosecond);
BENCHMARK(iterationUvsFeatureInVpServo)
    ->Name("ibvs_iteration/visp_vpServo_with_uvs_feature")
    ->Arg(4)
    ->Arg(25)
    ->Unit(benchmark::kMicrosecond);
