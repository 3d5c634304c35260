// The three-step projective calibration on a simulated PUMA 560 seen by an
// uncalibrated stereo rig: every step lowers the residual, the last reaches
// the noise floor, held-out configurations are predicted within the noise,
// and the estimator sees nothing but images and joint readings.
#include "uvs/projective/Calibration.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>

#include "uvs/projective/JointFrameManifold.h"
#include "uvs/common/Error.h"
#include "uvs/sim/ArmSimulation.h"
#include "experiments/projective/CalibrationReport.h"
#include "projective/ChainCost.h"
#include "uvs/projective/MetricUpgrade.h"

#include <random>

namespace {

using namespace uvs;

using namespace uvs::projective;
using namespace uvs::experiments;
using namespace uvs::io;
using namespace uvs::sim;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using uvs::camera::StereoRig;

struct World {
  DhArm arm = DhArm::puma560();
  camera::StereoRig rig;
  std::vector<Eigen::Vector3d> markers = plateMarkers();
  World() { rig = rigLookingAt((arm.forward(Vector6::Zero()) * Eigen::Vector4d(0, 0, 0, 1)).head<3>()); }
};

double heldOutRms(const World& w, const ProjectiveModel& model, std::uint64_t seed, double* max_px) {
  Random rng(seed);
  ProjectiveData ws(model);
  double sum = 0.0, worst = 0.0;
  int count = 0;
  for (int trial = 0; trial < 30; ++trial) {
    Vector6 q;
    for (int i = 0; i < 6; ++i) q(i) = rng.uniform(-0.5, 0.5);
    Eigen::Matrix2Xd l, r;
    {  // the noise-free pixels
      const auto pixels = markerPixels(forwardOf(w.arm), w.rig, w.markers, q);
      l = pixels.left;
      r = pixels.right;
    }
    forwardKinematics(model, ws, q);
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector2d pl, pr;
      EXPECT_TRUE(predictMarker(model, ws, k, pl, pr));
      for (const double e : {(pl - l.col(k)).norm(), (pr - r.col(k)).norm()}) {
        sum += e * e / 2.0;  // per coordinate
        worst = std::max(worst, e);
        count += 1;
      }
    }
  }
  *max_px = worst;
  return std::sqrt(sum / count);
}

TEST(Calibration, ThreeStepsReachTheNoiseFloorAndPredictHeldOutConfigurations) {
  const World w;
  Random rng(1);
  TrialSpec spec;
  const CalibrationData data = simulateTrials(forwardOf(w.arm), w.rig, w.markers, spec, rng);
  const CalibrationResult res = calibrate(data);
  ASSERT_TRUE(res.ok()) << res.status.message;
  ASSERT_EQ(res.steps.size(), 3u);
  for (const StepReport& s : res.steps) {
    EXPECT_LE(s.final_rms_px, s.initial_rms_px + 1e-12) << s.name;
    EXPECT_TRUE(s.converged) << s.name << ": " << s.message;
  }
  EXPECT_LE(res.steps[2].final_rms_px, res.steps[1].final_rms_px + 1e-12);
  // Noise floor: sigma sqrt(1 - p/N) per residual coordinate.
  const double floor = spec.sigma_px * std::sqrt(1.0 - static_cast<double>(res.free_parameters) / res.residual_coordinates);
  EXPECT_NEAR(res.steps[2].final_rms_px, floor, 0.2 * floor);
  double worst = 0.0;
  const double held = heldOutRms(w, res.model, 99, &worst);
  EXPECT_LT(held, 3.0 * spec.sigma_px) << "max " << worst;
}

TEST(Calibration, RigRefinementLowersTheReprojectionErrorOfTheEightPointRig) {
  const World w;
  Random rng(5);
  const CalibrationData data = simulateTrials(forwardOf(w.arm), w.rig, w.markers, TrialSpec{}, rng);
  std::vector<Eigen::Vector2d> a, b;
  for (const auto& t : data.trials)
    for (std::size_t k = 0; k < t.angles.size(); ++k)
      for (Eigen::Index m = 0; m < t.left[k].cols(); ++m) {
        a.push_back(t.left[k].col(m));
        b.push_back(t.right[k].col(m));
      }
  Eigen::Matrix2Xd L(2, static_cast<Eigen::Index>(a.size())), R = L;
  for (std::size_t i = 0; i < a.size(); ++i) {
    L.col(static_cast<Eigen::Index>(i)) = a[i];
    R.col(static_cast<Eigen::Index>(i)) = b[i];
  }
  Matrix34 P, Pp;
  canonicalCameras(*fundamentalMatrix(L, R), P, Pp);
  double before = 0.0;
  for (Eigen::Index i = 0; i < L.cols(); ++i) {
    const Vector4d M = triangulate(P, Pp, L.col(i), R.col(i));
    Eigen::Vector2d x, y;
    projectPoint(P, M, x);
    projectPoint(Pp, M, y);
    before += ((x - L.col(i)).squaredNorm() + (y - R.col(i)).squaredNorm()) / 4.0;
  }
  before = std::sqrt(before / L.cols());
  const double after = refineRig(L, R, P, Pp);
  EXPECT_LE(after, before + 1e-12);
  // Each point has 3 free coordinates against 4 measured ones: the floor is sigma sqrt(1 - 3/4).
  EXPECT_NEAR(after, 0.1 * std::sqrt(0.25), 0.3 * 0.05);
}

TEST(Calibration, AnotherSeedAndMarkerLayoutAlsoConverge) {
  World w;
  w.markers = {{-0.04, -0.06, 0.07}, {0.06, -0.03, 0.09}, {0.03, 0.05, 0.05}, {-0.05, 0.04, 0.11}, {0.0, 0.0, 0.14}};
  Random rng(7);
  TrialSpec spec;
  spec.positions = 6;
  spec.step = 0.2;
  const CalibrationResult res = calibrate(simulateTrials(forwardOf(w.arm), w.rig, w.markers, spec, rng));
  ASSERT_TRUE(res.ok()) << res.status.message;
  const double floor = spec.sigma_px * std::sqrt(1.0 - static_cast<double>(res.free_parameters) / res.residual_coordinates);
  EXPECT_NEAR(res.steps[2].final_rms_px, floor, 0.2 * floor);
}

TEST(Calibration, BadDataIsRejectedWithTheReason) {
  const World w;
  Random rng(2);
  CalibrationData data = simulateTrials(forwardOf(w.arm), w.rig, w.markers, TrialSpec{}, rng);
  CalibrationData uneven = data;
  uneven.trials[2].angles[3] += 0.01;
  EXPECT_THROW(calibrate(uneven), std::invalid_argument);
  CalibrationData moved = data;
  moved.trials[3].q_start(1) = 0.2;  // a joint before the moving one is not at zero
  EXPECT_THROW(calibrate(moved), std::invalid_argument);
  CalibrationData none;
  EXPECT_THROW(calibrate(none), std::invalid_argument);
  CalibrationOptions o;
  o.max_iterations = 0;
  EXPECT_THROW(calibrate(data, o), std::invalid_argument);
}

TEST(JointFrameManifold, PlusMinusRoundTripsAndPlusJacobianMatchesFiniteDifferences) {
  const JointFrameManifold manifold;
  Eigen::Matrix<double, 16, 1> x;
  Random rng(3);
  for (int i = 0; i < 16; ++i) x(i) = (i % 5 == 0 ? 1.0 : 0.0) + 0.3 * rng.gaussian();
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix<double, 10, 1> d;
    for (int k = 0; k < 10; ++k) d(k) = 0.1 * rng.gaussian();
    Eigen::Matrix<double, 16, 1> y;
    manifold.Plus(x.data(), d.data(), y.data());
    Eigen::Matrix<double, 10, 1> back;
    manifold.Minus(y.data(), x.data(), back.data());
    EXPECT_LT((back - d).norm(), 1e-9) << trial;
    // Ĥ changes along every tangent direction (the commutant is excluded).
    const Eigen::Matrix4d Hx = operatorFromFrame(Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(x.data()));
    const Eigen::Matrix4d Hy = operatorFromFrame(Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(y.data()));
    EXPECT_GT((Hx - Hy).norm(), 1e-4);
  }
  Eigen::Matrix<double, 16, 10, Eigen::RowMajor> J;
  manifold.PlusJacobian(x.data(), J.data());
  const double h = 1e-6;
  for (int k = 0; k < 10; ++k) {
    Eigen::Matrix<double, 10, 1> dp = Eigen::Matrix<double, 10, 1>::Zero(), dm = dp;
    dp(k) = h;
    dm(k) = -h;
    Eigen::Matrix<double, 16, 1> yp, ym;
    manifold.Plus(x.data(), dp.data(), yp.data());
    manifold.Plus(x.data(), dm.data(), ym.data());
    EXPECT_LT(((yp - ym) / (2 * h) - J.col(k)).norm(), 1e-8);
  }
  Eigen::Matrix<double, 10, 16, Eigen::RowMajor> Jm;
  manifold.MinusJacobian(x.data(), Jm.data());
  EXPECT_LT((Jm * J - Eigen::Matrix<double, 10, 10>::Identity()).norm(), 1e-9);
}

}  // namespace

namespace {

// The Viper 850 with five non-coplanar markers: before the initial operators were tried at every stride, two
// of these seeds ended step 1 in a wrong basin (joint 3 at 138 px) and the run reported a model anyway.
TEST(CalibrationRun, ViperCalibratesFromEverySeedAndRefusesTrialsOutOfView) {
  uvs::experiments::ProjectiveCalibrationScenario sc;
  sc.arm = uvs::sim::ArmKind::viper850;
  sc.trials = uvs::sim::defaultTrials(uvs::sim::ArmKind::viper850);
  sc.markers = {{-0.04, -0.06, 0.07}, {0.06, -0.03, 0.09}, {0.03, 0.05, 0.05}, {-0.05, 0.04, 0.11}, {0.0, 0.0, 0.14}};
  for (std::uint64_t seed : {1u, 5u}) {
    const auto run = uvs::experiments::runProjectiveCalibration(sc, seed);
    ASSERT_TRUE(run.result.ok()) << seed << ": " << run.result.status.message;
    EXPECT_LT(run.result.steps.back().final_rms_px, 1.2 * run.noise_floor_px) << seed;
    EXPECT_LT(run.heldout_rms_px, 1.0) << seed;
    EXPECT_EQ(run.heldout_configurations, sc.validation_configurations);
    // The summary holds both counts, each key once (the text is parsed, not the object it came from).
    const std::string text = uvs::experiments::projectiveCalibrationSummary(sc, run).dump();
    EXPECT_EQ(text.find("\"heldout_configurations\""), text.rfind("\"heldout_configurations\""));
    const nlohmann::json back = nlohmann::json::parse(text);
    EXPECT_EQ(back["heldout_configurations"].get<int>(), run.heldout_configurations);
    EXPECT_EQ(back["heldout_configurations_requested"].get<int>(), sc.validation_configurations);
  }
  // Too few iterations to get there: reported as a failure, not as a model.
  uvs::experiments::ProjectiveCalibrationScenario few = sc;
  few.calibration.max_iterations = 1;
  const auto bad = uvs::experiments::runProjectiveCalibration(few, 1);
  EXPECT_FALSE(bad.result.ok());
  EXPECT_NE(bad.result.status.message.find("far above the noise floor"), std::string::npos) << bad.result.status.message;
  // The PUMA's trial motions would take the Viper's markers out of the images.
  uvs::experiments::ProjectiveCalibrationScenario out = sc;
  out.trials = uvs::sim::TrialSpec{};
  try {
    uvs::experiments::runProjectiveCalibration(out, 1);
    ADD_FAILURE() << "trials out of view were accepted";
  } catch (const uvs::common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("outside a camera's image"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

// The analytic Jacobians of the chain residuals of steps 1-3 against central differences: every frame
// entry and every marker coordinate, a 3-joint chain and a single joint, markers free and fixed.
TEST(ChainCost, JacobiansMatchCentralDifferences) {
  std::mt19937_64 g(4);
  std::normal_distribution<double> nd(0.0, 1.0);
  auto randomMatrix = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) M(i, j) = nd(g);
    return M;
  };
  uvs::projective::Matrix34 P = randomMatrix(3, 4), Pp = randomMatrix(3, 4);
  for (int joints : {1, 3})
    for (bool free_markers : {true, false}) {
      const int markers = 3;
      std::vector<std::vector<double>> frames;
      for (int j = 0; j < joints; ++j) {
        const Eigen::Matrix4d A = Eigen::Matrix4d::Identity() + 0.3 * randomMatrix(4, 4);
        const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> R = A;
        frames.emplace_back(R.data(), R.data() + 16);
      }
      Eigen::Matrix4Xd M(4, markers);
      std::vector<std::vector<double>> marker_blocks;
      for (int m = 0; m < markers; ++m) {
        M.col(m) = (Eigen::Vector4d(0.2 * nd(g), 0.2 * nd(g), 2.0 + 0.2 * nd(g), 1.0)).normalized();
        marker_blocks.emplace_back(M.col(m).data(), M.col(m).data() + 4);
      }
      std::vector<Eigen::Vector2d> s(markers, Eigen::Vector2d(0.1, -0.2)), sp(markers, Eigen::Vector2d(0.3, 0.1));
      Eigen::VectorXd q(joints);
      for (int j = 0; j < joints; ++j) q(j) = 0.7 * nd(g);
      const uvs::projective::ChainCost cost(P, Pp, s, sp, q, free_markers ? nullptr : &M);
      std::vector<double*> params;
      for (auto& f : frames) params.push_back(f.data());
      if (free_markers)
        for (auto& b : marker_blocks) params.push_back(b.data());
      const int nr = 4 * markers;
      std::vector<std::vector<double>> jac(params.size());
      std::vector<double*> jp;
      for (std::size_t b = 0; b < params.size(); ++b) {
        jac[b].resize(static_cast<std::size_t>(nr * cost.parameter_block_sizes()[b]));
        jp.push_back(jac[b].data());
      }
      std::vector<double> r0(nr), rp(nr), rm(nr);
      ASSERT_TRUE(cost.Evaluate(params.data(), r0.data(), jp.data()));
      double worst = 0, scale = 0;
      for (std::size_t b = 0; b < params.size(); ++b) {
        const int size = cost.parameter_block_sizes()[b];
        for (int k = 0; k < size; ++k) {
          const double h = 1e-6, saved = params[b][k];
          params[b][k] = saved + h;
          ASSERT_TRUE(cost.Evaluate(params.data(), rp.data(), nullptr));
          params[b][k] = saved - h;
          ASSERT_TRUE(cost.Evaluate(params.data(), rm.data(), nullptr));
          params[b][k] = saved;
          for (int i = 0; i < nr; ++i) {
            const double fd = (rp[i] - rm[i]) / (2 * h), an = jac[b][static_cast<std::size_t>(i * size + k)];
            worst = std::max(worst, std::abs(fd - an));
            scale = std::max(scale, std::abs(fd));
          }
        }
      }
      EXPECT_LT(worst, 1e-6 * std::max(1.0, scale)) << joints << " joints, free markers " << free_markers;
    }
}

}  // namespace

namespace {

// A model that generalises: with the default multi-joint configurations besides the sweeps, held-out
// configurations are predicted within 1.5 sigma RMS and 5 sigma at worst against noise-free truth, on the
// default PUMA scenario and on the Viper example's set-up; from the sweeps alone they are not.
TEST(CalibrationRun, MultiJointConfigurationsMakeTheModelPredictHeldOutConfigurations) {
  uvs::experiments::ProjectiveCalibrationScenario puma;
  uvs::experiments::ProjectiveCalibrationScenario viper;
  viper.arm = uvs::sim::ArmKind::viper850;
  viper.trials = uvs::sim::defaultTrials(uvs::sim::ArmKind::viper850);
  viper.trials.sigma_px = 0.2;
  viper.markers = {{-0.04, -0.06, 0.07}, {0.06, -0.03, 0.09}, {0.03, 0.05, 0.05}, {-0.05, 0.04, 0.11}, {0.0, 0.0, 0.14}};
  for (auto* sc : {&puma, &viper}) {
    ASSERT_EQ(sc->trials.configurations, 24);
    const double sigma = sc->trials.sigma_px;
    const auto run = uvs::experiments::runProjectiveCalibration(*sc, sc == &puma ? 1 : 4);
    ASSERT_TRUE(run.result.ok()) << run.result.status.message;
    EXPECT_EQ(run.data.configurations.size(), 24u);
    EXPECT_LT(run.heldout_rms_px, 1.5 * sigma) << uvs::sim::toString(sc->arm);
    EXPECT_LT(run.heldout_max_px, 5.0 * sigma) << uvs::sim::toString(sc->arm);
    EXPECT_LT(run.result.steps.back().final_rms_px, 1.2 * run.noise_floor_px) << uvs::sim::toString(sc->arm);  // still at the floor
    uvs::experiments::ProjectiveCalibrationScenario sweeps = *sc;
    sweeps.trials.configurations = 0;
    const auto alone = uvs::experiments::runProjectiveCalibration(sweeps, sc == &puma ? 1 : 4);
    ASSERT_TRUE(alone.result.ok()) << alone.result.status.message;
    EXPECT_GT(alone.heldout_max_px, 2.0 * run.heldout_max_px) << uvs::sim::toString(sc->arm);
  }
}

}  // namespace

namespace {

// The metric upgrade: exact from noise-free operators (the invariants of the simulated PUMA's axes),
// close under 0.1 px of noise, and refused when the operators leave the quadric undetermined.
TEST(MetricUpgrade, RecoversTheArmsAxisInvariantsAndRefusesUndeterminedOperators) {
  uvs::experiments::ProjectiveCalibrationScenario exact;
  exact.trials.sigma_px = 0.0;
  const auto run = uvs::experiments::runProjectiveCalibration(exact, 1);
  ASSERT_TRUE(run.result.ok()) << run.result.status.message;
  ASSERT_TRUE(run.upgrade.ok()) << run.upgrade.status.message;
  ASSERT_EQ(run.upgrade.invariants.angle_deg.size(), 5u);
  // The PUMA's truth, independently: consecutive axes at 90, 0, 90, 90, 90 deg; a2 = 431.8 mm the largest
  // distance, a3 = 20.3 mm between axes 3 and 4 (offset d3 = 150.05 mm is along an axis, not between).
  const double angles[5] = {90, 0, 90, 90, 90}, ratios[5] = {0, 1, 20.3 / 431.8, 0, 0};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(run.true_invariants.angle_deg[i], angles[i], 1e-6) << i;
    EXPECT_NEAR(run.true_invariants.distance_ratio[i], ratios[i], 1e-6) << i;
    EXPECT_NEAR(run.upgrade.invariants.angle_deg[i], angles[i], 1e-5) << i;
    EXPECT_NEAR(run.upgrade.invariants.distance_ratio[i], ratios[i], 1e-5) << i;
  }
  for (double e : run.upgrade.non_euclidean) EXPECT_LT(e, 1e-8);
  // Each upgraded operator is the rotation generator about its axis: H T H⁻¹ reproduces the operator.
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& a = run.upgrade.axes[i];
    Eigen::Matrix4d T = Eigen::Matrix4d::Zero();
    T.topLeftCorner<3, 3>() << 0, -a.direction.z(), a.direction.y(), a.direction.z(), 0, -a.direction.x(),
        -a.direction.y(), a.direction.x(), 0;
    T.block<3, 1>(0, 3) = -a.direction.cross(a.point);
    const Eigen::Matrix4d back = run.upgrade.H * T * run.upgrade.H.inverse();
    EXPECT_LT((back - run.result.model.operators[i]).norm(), 1e-6 * run.result.model.operators[i].norm()) << i;
  }
  // With the default noise (0.1 px): the angles within 1 deg, the distance ratios within 0.03.
  const auto noisy = uvs::experiments::runProjectiveCalibration(uvs::experiments::ProjectiveCalibrationScenario{}, 1);
  ASSERT_TRUE(noisy.upgrade.ok()) << noisy.upgrade.status.message;
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(noisy.upgrade.invariants.angle_deg[i], angles[i], 1.0) << i;
    EXPECT_NEAR(noisy.upgrade.invariants.distance_ratio[i], ratios[i], 0.03) << i;
  }
  // Undetermined: one joint, or the two parallel joints 2 and 3 alone (planar motions keep more quadrics).
  const auto& H = run.result.model.operators;
  const uvs::projective::MetricUpgrade one = uvs::projective::metricUpgrade({H[0]});
  EXPECT_FALSE(one.ok());
  EXPECT_EQ(one.status.message, "needs the operators of at least 2 joints (got 1)");
  const uvs::projective::MetricUpgrade parallel = uvs::projective::metricUpgrade({H[1], H[2]});
  EXPECT_FALSE(parallel.ok());
  EXPECT_NE(parallel.status.message.find("do not determine the upgrade"), std::string::npos) << parallel.status.message;
}

}  // namespace
