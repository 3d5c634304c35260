// The main job as a library call (TwoViewPlanner.h): two images in, a decision out. Noise-free images give
// back the true pose, scene and scale; each way of not planning has its own status and names its cause; the
// planned image trajectory starts and ends at the measured images; and the decision, tracked by the IBVS
// controller on vpSimulatorCamera, reaches the goal with the obstacle clear by the truth.
#include "uvs/planning/TwoViewPlanner.h"
#include "uvs/servo/VpRobotAdapter.h"

#include <gtest/gtest.h>
#include <visp3/robot/vpSimulatorCamera.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <type_traits>

#include "uvs/servo/EyeInHandLoop.h"
#include "uvs/servo/IbvsController.h"
#include "uvs/sim/Random.h"
#include "uvs/sim/SimulatedCamera.h"

namespace {

using namespace uvs::planning;
using uvs::common::StatusCode;

// The seed paper's example (§IV): fisheye camera (xi = 1), a cloud of points about 0.4 m ahead, the goal
// camera at [-0.22, 0, 0.60] m rotated 2.1991 rad about y (c0Mc1), an obstacle on the straight path.
struct Scene {
  uvs::camera::UnifiedCamera camera{400, 400, 400, 300, 1.0, 800, 600};
  Eigen::Matrix3Xd points;  // c0, metres
  Eigen::Matrix3d R = Eigen::AngleAxisd(2.1991, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Eigen::Vector3d d{-0.22, 0.0, 0.60};
  Eigen::Matrix2Xd p0, p1;
  TwoViewPlanConstraints constraints;

  explicit Scene(double noise_px = 0.0, std::uint64_t seed = 1) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-0.1, 0.1), noise(-noise_px, noise_px);
    points.resize(3, 15);
    for (int i = 0; i < 15; ++i) points.col(i) = Eigen::Vector3d(u(rng), 0.8 * u(rng), 0.42 + 0.7 * u(rng));
    p0.resize(2, 15);
    p1.resize(2, 15);
    for (int i = 0; i < 15; ++i) {
      Eigen::Vector2d a, b;
      EXPECT_TRUE(camera.project(points.col(i), a));
      EXPECT_TRUE(camera.project(R.transpose() * (points.col(i) - d), b));
      p0.col(i) = a + Eigen::Vector2d(noise(rng), noise(rng));
      p1.col(i) = b + Eigen::Vector2d(noise(rng), noise(rng));
    }
    constraints.obstacles.push_back({Eigen::Vector3d(-0.11, 0.0, 0.30), 0.06});
  }
};

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / EIGEN_PI; }

TEST(TwoViewPlanner, NoiseFreeImagesGiveTheTruePoseSceneAndScaleAndACertifiedPlan) {
  const Scene sc;
  TwoViewPlannerOptions options;
  const TwoViewPlan plan = planFromImages(sc.camera, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm(), 0.01),
                                          sc.constraints, options);
  ASSERT_TRUE(plan.planned()) << toString(plan.status.code) << ": " << plan.status.message;
  const TwoViewEstimate& e = plan.estimate;
  EXPECT_LT(angleDeg(e.pose.R.transpose() * sc.R), 1e-6);
  EXPECT_LT((e.pose.d - sc.d.normalized()).norm(), 1e-8);
  EXPECT_NEAR(e.scale, sc.d.norm(), 1e-12);
  EXPECT_LT((plan.problem.points - sc.points).cwiseAbs().maxCoeff(), 1e-7);  // metres
  EXPECT_LT((plan.problem.d_goal - sc.d).norm(), 1e-7);
  EXPECT_TRUE(e.bundle.covariance_ok);
  // Certified: the nominal margins and every hypothesis' clearance positive; the hypotheses start with the
  // estimate and include both scale bounds.
  EXPECT_GT(plan.plan.certificate.G, 0.0);
  EXPECT_GT(plan.certificate.clearance, options.uncertainty.clearance_margin);
  ASSERT_GE(plan.hypotheses.size(), 3u);
  EXPECT_EQ(plan.hypotheses.front().label, "the estimate");
  int scale_hypotheses = 0;
  for (const auto& h : plan.hypotheses) scale_hypotheses += h.label.rfind("scale ", 0) == 0;
  EXPECT_EQ(scale_hypotheses, 2);
  // The planned image trajectory starts at the measured current image and ends at the measured goal image.
  const PlannedImageReference reference = plan.reference(8.0);
  uvs::servo::ImageReferenceSample s0, s1;
  for (auto* s : {&s0, &s1}) {  // sized by the caller, as the controller does
    s->s.resize(30);
    s->s_dot.resize(30);
    s->rho.resize(15);
    s->pixels.resize(2, 15);
  }
  reference.at(0.0, s0);
  reference.at(8.0, s1);
  EXPECT_LT((s0.pixels - sc.p0).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((s1.pixels - sc.p1).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(TwoViewPlanner, TheScaleComesFromTheSourceOnly) {
  const Scene sc;
  TwoViewPlannerOptions options;
  options.uncertainty.enabled = false;
  // A known object: the points' model in another frame (rotated, moved): the same size.
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3Xd model = (Q * sc.points).colwise() + Eigen::Vector3d(3, -1, 2);
  const TwoViewEstimate known = estimateTwoView(sc.camera, sc.p0, sc.p1, ScaleSource::knownObject(model), options);
  ASSERT_TRUE(known.ok()) << known.status.message;
  EXPECT_NEAR(known.scale, sc.d.norm(), 1e-7);
  EXPECT_NEAR(known.problem.d_goal.norm(), sc.d.norm(), 1e-7);
  // No scale: the plan is in units of |d|.
  const TwoViewEstimate none = estimateTwoView(sc.camera, sc.p0, sc.p1, ScaleSource::none(), options);
  ASSERT_TRUE(none.ok()) << none.status.message;
  EXPECT_EQ(none.scale, 1.0);
  EXPECT_NEAR(none.problem.d_goal.norm(), 1.0, 1e-12);
  EXPECT_LT((none.problem.points * sc.d.norm() - sc.points).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(TwoViewPlanner, APlanUnsafeUnderTheUncertaintyIsDeclinedNamingTheHypothesisAndTheObstacle) {
  const Scene sc(1.0);
  TwoViewPlannerOptions options;
  options.pixel_sigma_px = 1.0 / std::sqrt(3.0);
  options.uncertainty.rounds = 0;
  options.uncertainty.clearance_margin = 0.5;  // more than any path can keep from this obstacle
  const TwoViewPlan plan = planFromImages(sc.camera, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm(), 0.01),
                                          sc.constraints, options);
  ASSERT_TRUE(plan.estimated());
  ASSERT_TRUE(plan.plan.feasible);
  EXPECT_TRUE(plan.declined());
  EXPECT_EQ(plan.status.code, StatusCode::declined);
  ASSERT_TRUE(plan.certificate.clearance_hypothesis);
  const std::string& label = plan.hypotheses[static_cast<std::size_t>(*plan.certificate.clearance_hypothesis)].label;
  EXPECT_NE(plan.status.message.find("under '" + label + "'"), std::string::npos) << plan.status.message;
  EXPECT_NE(plan.status.message.find("obstacle 1"), std::string::npos) << plan.status.message;
  EXPECT_NE(plan.status.message.find("3-sigma"), std::string::npos) << plan.status.message;
}

TEST(TwoViewPlanner, NoPathThroughAnObstacleAroundTheGoalIsInfeasibleNotDeclined) {
  Scene sc;
  sc.constraints.obstacles = {{sc.d, 0.05}};  // the goal camera's centre inside the obstacle
  const TwoViewPlan plan = planFromImages(sc.camera, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm()),
                                          sc.constraints);
  ASSERT_TRUE(plan.estimated());
  EXPECT_FALSE(plan.plan.feasible);
  EXPECT_EQ(plan.status.code, StatusCode::infeasible);
  EXPECT_NE(plan.status.message.find("obstacle"), std::string::npos) << plan.status.message;
  EXPECT_TRUE(plan.hypotheses.empty());  // nothing to certify
}

TEST(TwoViewPlanner, ImagesThatDoNotDetermineThePoseAreAnEstimationFailure) {
  const Scene sc;
  // Points on a line through the principal point in both images: a radial line of the unified image is a
  // line on the virtual plane too, so the points are collinear for the pose estimation.
  Eigen::Matrix2Xd line(2, 8), line1(2, 8);
  for (int i = 0; i < 8; ++i) {
    line.col(i) << 400 + 20 * (i + 1), 300 + 5 * (i + 1);
    line1.col(i) << 400 - 15 * (i + 1), 300 + 9 * (i + 1);
  }
  const TwoViewPlan plan = planFromImages(sc.camera, line, line1, ScaleSource::none(), {});
  EXPECT_FALSE(plan.estimated());
  EXPECT_FALSE(plan.planned());
  EXPECT_EQ(plan.status.code, StatusCode::degenerate);
  EXPECT_NE(plan.status.message.find("collinear"), std::string::npos) << plan.status.message;
  // Sizes that disagree, too few points, or bad options are the caller's error.
  EXPECT_THROW(estimateTwoView(sc.camera, sc.p0, sc.p1.leftCols(14), ScaleSource::none()), std::invalid_argument);
  EXPECT_THROW(estimateTwoView(sc.camera, sc.p0.leftCols(3), sc.p1.leftCols(3), ScaleSource::none()),
               std::invalid_argument);
  EXPECT_THROW(estimateTwoView(sc.camera, sc.p0, sc.p1, ScaleSource::knownObject(sc.points.leftCols(5))),
               std::invalid_argument);
  TwoViewPlannerOptions bad;
  bad.pixel_sigma_px = 0.0;
  EXPECT_THROW(estimateTwoView(sc.camera, sc.p0, sc.p1, ScaleSource::none(), bad), std::invalid_argument);
}

// The reference refers to the plan: a temporary plan's reference would dangle, and does not compile.
template <class T, class = void>
struct HasReference : std::false_type {};
template <class T>
struct HasReference<T, std::void_t<decltype(std::declval<T>().reference(1.0))>> : std::true_type {};
static_assert(HasReference<const TwoViewPlan&>::value, "an lvalue plan gives its reference");
static_assert(!HasReference<TwoViewPlan&&>::value, "a temporary plan gives no reference");
static_assert(!std::is_constructible_v<uvs::servo::IbvsController, const uvs::camera::UnifiedCamera&,
                                       PlannedImageReference&&, const uvs::servo::IbvsControllerOptions&>,
              "the controller refuses a temporary reference");

TEST(TwoViewPlanner, TheDecisionTrackedByIbvsReachesTheGoalWithTheObstacleClearByTheTruth) {
  const Scene sc(1.0, 3);
  const uvs::camera::UnifiedCamera estimated(412, 390, 405, 302, 1.0, 800, 600);  // the paper's K̃ (eq. 33)
  TwoViewPlannerOptions options;
  options.pixel_sigma_px = 1.0 / std::sqrt(3.0);
  const TwoViewPlan plan = planFromImages(estimated, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm() * 1.005, 0.01),
                                          sc.constraints, options);
  ASSERT_TRUE(plan.planned()) << plan.status.message;
  const PlannedImageReference reference = plan.reference(8.0);
  uvs::servo::IbvsControllerOptions control;
  control.law.lambda = 5.0;
  control.convergence_px = 0.5 + 1.25 * std::sqrt(2.0 / 3.0);
  control.dt = 0.02;  // the loop's period, given once
  uvs::servo::IbvsController controller(estimated, reference, control);
  vpSimulatorCamera robot;
  uvs::sim::configureSimulatedCamera(robot, 0.02, vpHomogeneousMatrix());
  uvs::sim::Random rng(5);
  uvs::sim::ProjectedPointSource source(sc.camera, sc.points, robot,
                                        uvs::sim::PixelNoise{uvs::sim::PixelNoise::Model::uniform, 1.0}, rng);
  uvs::servo::VpRobotAdapter plant(robot);
  uvs::servo::EyeInHandLoopLimits limits;
  limits.max_time_s = 14.0;
  double clearance = 1e9;
  const auto& o = sc.constraints.obstacles.front();
  const uvs::servo::EyeInHandLoopEnd end =
      uvs::servo::runEyeInHandLoop(plant, source, controller, limits, [&](const uvs::servo::EyeInHandPeriod&) {
        const vpHomogeneousMatrix wMc = robot.getPosition();
        clearance = std::min(clearance, (Eigen::Vector3d(wMc[0][3], wMc[1][3], wMc[2][3]) - o.centre).norm() - o.radius);
      });
  EXPECT_EQ(end.stop, uvs::servo::LoopStop::converged) << uvs::servo::toString(end.stop) << ": " << end.controller.message;
  EXPECT_GT(clearance, 0.0);
  const vpHomogeneousMatrix wMc = robot.getPosition();
  EXPECT_LT((Eigen::Vector3d(wMc[0][3], wMc[1][3], wMc[2][3]) - sc.d).norm(), 0.01);
}

}  // namespace

namespace {

// The joint region's radius: the chi-square quantile against exact values (the closed-form CDF for integer
// k, checked by a 4e6-draw Monte Carlo in an independent script), and the 1-D level of a sigma bound.
TEST(TwoViewPlanner, TheRegionsChiSquareQuantileMatchesExactValues) {
  EXPECT_NEAR(uvs::planning::confidenceLevel(3.0), 0.9973002, 1e-7);
  EXPECT_NEAR(uvs::planning::confidenceLevel(1.0), 0.6826895, 1e-7);
  struct Case { int k; double p, exact, rel; };
  for (const Case c : {Case{5, 0.9973002, 18.205, 0.0075}, Case{10, 0.9973002, 26.901, 0.004},
                       Case{3, 0.95, 7.8147, 0.006}, Case{10, 0.99, 23.2093, 0.006}, Case{6, 0.9973002, 20.062, 0.0065}}) {
    const double q = uvs::planning::chiSquareQuantile(c.k, c.p);
    EXPECT_NEAR(q, c.exact, c.rel * c.exact) << "k = " << c.k << ", p = " << c.p;
    if (c.p > 0.99) {
      EXPECT_GE(q, c.exact) << "the region errs large at high confidence";
    }
  }
  EXPECT_THROW(uvs::planning::chiSquareQuantile(0, 0.9), std::invalid_argument);
  EXPECT_THROW(uvs::planning::chiSquareQuantile(5, 1.0), std::invalid_argument);
}

}  // namespace

namespace {

// The certificate's coverage, measured: the scenes of the joint region on its boundary sphere |z| = c, in
// uniformly random directions (most of them far from every principal axis), each with the margins of the
// motion that shows the planned pixels. Every one keeps at least the certified clearance (the certificate
// is the linearised worst case over the ellipsoid, and the nonlinear margin at its worst point), where the
// principal-axis points at the same radius, the certificate of before, miss the worst directions.
// One case: pose and scale (6 dimensions), or with the intrinsics too (10; each of their scenes redoes a
// bundle adjustment, so fewer draws).
void coverageOfTheCertificate(bool intrinsics) {
  SCOPED_TRACE(intrinsics ? "pose, scale and intrinsics" : "pose and scale");
  const Scene sc(1.0, 2);
  TwoViewPlannerOptions options;
  options.pixel_sigma_px = 1.0 / std::sqrt(3.0);
  if (!intrinsics) {
    options.uncertainty.focal_sigma_rel = 0.0;
    options.uncertainty.principal_sigma_px = 0.0;
  }
  options.uncertainty.rounds = 0;
  options.uncertainty.clearance_margin = 0.0;  // planned or declined: the margins are what is measured
  const TwoViewPlan plan = planFromImages(sc.camera, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm(), 0.02),
                                          sc.constraints, options);
  ASSERT_TRUE(plan.estimated() && plan.plan.feasible) << plan.status.message;
  const int k = regionDimensionsOf(plan.estimate, options);
  ASSERT_EQ(k, intrinsics ? 10 : 6);
  ASSERT_EQ(plan.region_dimensions, k);
  const double c = plan.region_radius;
  const auto planned = plannedPixelsAt(plan.problem, plan.plan.path, 51);
  ASSERT_TRUE(planned) << planned.status().message;
  const std::vector<Eigen::Matrix2Xd>& pixels = *planned;
  auto clearanceAt = [&](const Eigen::VectorXd& z) {
    const std::optional<SceneHypothesis> h = sceneInRegion(plan.estimate, options, z);
    if (!h) return -std::numeric_limits<double>::infinity();
    const HypothesisMargins m = marginsUnderHypothesis(plan.problem, pixels, *h);
    return m.resected ? m.clearance.minCoeff() : -std::numeric_limits<double>::infinity();
  };
  const double g0 = clearanceAt(Eigen::VectorXd::Zero(k));
  double axes = std::numeric_limits<double>::infinity();
  Eigen::VectorXd b(k);  // the clearance's gradient in z, central differences at ±1
  for (int l = 0; l < k; ++l) {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(k);
    z(l) = 1;
    b(l) = 0.5 * (clearanceAt(z) - clearanceAt(-z));
    z(l) = c;
    axes = std::min({axes, clearanceAt(z), clearanceAt(-z)});
  }
  std::mt19937_64 rng(17);
  std::normal_distribution<double> n01(0.0, 1.0);
  double sphere = std::numeric_limits<double>::infinity();
  int below_axes = 0;
  const int draws = intrinsics ? 100 : 300;
  for (int d = 0; d < draws; ++d) {
    Eigen::VectorXd u = Eigen::VectorXd::NullaryExpr(k, [&] { return n01(rng); });
    u.normalize();
    const double g = clearanceAt(c * u);
    sphere = std::min(sphere, g);
    below_axes += g < axes;
  }
  const double linear = g0 - c * b.norm();
  const double worst = clearanceAt(-c * b / b.norm());  // the exact worst direction of the linearisation
  ::testing::Test::RecordProperty(std::string(intrinsics ? "10" : "6") +
                     "-dof clearance: estimate, linearised worst, certified, at the worst point, sphere minimum, axes minimum",
                 std::to_string(g0) + ", " + std::to_string(linear) + ", " + std::to_string(plan.certificate.clearance) +
                     ", " + std::to_string(worst) + ", " + std::to_string(sphere) + ", " + std::to_string(axes));
  // The construction: the worst direction is off every principal axis (measured: cosine 0.80 with the
  // nearest, 37 deg), and the axis points at radius c see only part of the excursion (measured: 0.017 m
  // against 0.022 at the worst point and 0.026 linearised; clearance 0.095 at the estimate).
  EXPECT_LT(b.cwiseAbs().maxCoeff() / b.norm(), 0.9);
  EXPECT_LT(worst, axes);
  EXPECT_GT(below_axes, 0);
  // The coverage: the certificate is at or below every scene of the sphere sampled, and the worst point's.
  EXPECT_LE(plan.certificate.clearance, sphere);
  EXPECT_LE(plan.certificate.clearance, worst + 1e-9);
  // The linearisation is close to the nonlinear margin there, and on the safe side (measured, 6 and 10 dof:
  // 0.069 and 0.062 linearised, 0.073 and 0.066 at the worst point, 0.069 and 0.061 certified, 0.075 and
  // 0.074 the smallest sampled, 0.079 and 0.077 on the axes).
  EXPECT_NEAR(worst, linear, 0.2 * (g0 - linear));
}

// The region's coordinates of the truth (regionCoordinatesOf) invert its scenes (sceneInRegion): a scene drawn
// anywhere in the 10-dof region, taken as the truth, is placed back at its own z.
TEST(TwoViewPlanner, TheRegionCoordinatesOfASceneOfTheRegionAreItsOwn) {
  const Scene sc(1.0, 2);
  TwoViewPlannerOptions options;
  options.pixel_sigma_px = 1.0 / std::sqrt(3.0);
  const TwoViewEstimate e = estimateTwoView(sc.camera, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm(), 0.02), options);
  ASSERT_TRUE(e.ok() && e.bundle.covariance_ok) << e.status.message;
  const int k = regionDimensionsOf(e, options);
  ASSERT_EQ(k, 10);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::VectorXd z0 = Eigen::VectorXd::NullaryExpr(k, [&] { return 1.5 * n01(rng); });
    const std::optional<SceneHypothesis> h = sceneInRegion(e, options, z0);
    ASSERT_TRUE(h);
    TrueGeometry truth;
    truth.R_goal = h->R_goal;
    truth.d_goal = h->d_goal;
    const uvs::camera::CentralCamera& cam = h->camera ? **h->camera : *e.problem.camera;
    truth.intrinsics << cam.fx(), cam.fy(), cam.cx(), cam.cy();
    const std::optional<Eigen::VectorXd> z = regionCoordinatesOf(e, options, truth);
    ASSERT_TRUE(z);
    EXPECT_LT((*z - z0).norm(), 1e-6 * (1 + z0.norm())) << "z0 = " << z0.transpose() << "\nz  = " << z->transpose();
  }
}

// The likelihood ratio of a scene of the region (likelihoodRatioOf) is its squared radius |z|² where the cost
// is quadratic, near the estimate: the region's construction (the intrinsics' posterior, the pose's whitening
// given them, the scale) is the cost's second-order expansion. Zero at the estimate; infinite for a truth
// that moves an intrinsic the prior holds.
TEST(TwoViewPlanner, TheLikelihoodRatioOfASceneNearTheEstimateIsItsSquaredRadius) {
  const Scene sc(1.0, 2);
  TwoViewPlannerOptions options;
  options.pixel_sigma_px = 1.0 / std::sqrt(3.0);
  const TwoViewEstimate e = estimateTwoView(sc.camera, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm(), 0.02), options);
  ASSERT_TRUE(e.ok() && e.bundle.covariance_ok && e.calibration) << e.status.message;
  const int k = regionDimensionsOf(e, options);
  ASSERT_EQ(k, 10);
  const auto truthOf = [&](const SceneHypothesis& h) {
    TrueGeometry t;
    t.R_goal = h.R_goal;
    t.d_goal = h.d_goal;
    const uvs::camera::CentralCamera& cam = h.camera ? **h.camera : *e.problem.camera;
    t.intrinsics << cam.fx(), cam.fy(), cam.cx(), cam.cy();
    return t;
  };
  const std::optional<SceneHypothesis> centre = sceneInRegion(e, options, Eigen::VectorXd::Zero(k));
  ASSERT_TRUE(centre);
  const std::optional<double> l0 = likelihoodRatioOf(e, options, truthOf(*centre));
  ASSERT_TRUE(l0);
  // The estimate's own intrinsics, pose and points: zero by construction (a check of the bookkeeping).
  EXPECT_NEAR(*l0, 0.0, 1e-6);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::VectorXd z = Eigen::VectorXd::NullaryExpr(k, [&] { return 0.3 * n01(rng); });
    const std::optional<SceneHypothesis> h = sceneInRegion(e, options, z);
    ASSERT_TRUE(h);
    const std::optional<double> l = likelihoodRatioOf(e, options, truthOf(*h));
    ASSERT_TRUE(l);
    EXPECT_NEAR(*l, z.squaredNorm(), 0.1 * z.squaredNorm()) << "z = " << z.transpose();
  }
  // The principal point held (sigma 0) at the camera's: a truth there has a finite ratio, one 1 px off it is
  // outside any region.
  TwoViewPlannerOptions held = options;
  held.uncertainty.principal_sigma_px = 0.0;
  const TwoViewEstimate eh = estimateTwoView(sc.camera, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm(), 0.02), held);
  ASSERT_TRUE(eh.ok() && eh.bundle.ok() && eh.calibration);
  ASSERT_EQ(eh.problem.camera->cx(), sc.camera.cx());
  TrueGeometry at = truthOf(*centre);
  at.intrinsics(2) = sc.camera.cx();
  at.intrinsics(3) = sc.camera.cy();
  const std::optional<double> finite = likelihoodRatioOf(eh, held, at);
  ASSERT_TRUE(finite);
  EXPECT_TRUE(std::isfinite(*finite));
  TrueGeometry off = at;
  off.intrinsics(2) += 1.0;
  const std::optional<double> inf = likelihoodRatioOf(eh, held, off);
  ASSERT_TRUE(inf);
  EXPECT_TRUE(std::isinf(*inf));
  // Held altogether (no estimate of the intrinsics, the region still has them): no ratio.
  TwoViewPlannerOptions fixed = options;
  fixed.uncertainty.estimate_intrinsics = false;
  const TwoViewEstimate ef = estimateTwoView(sc.camera, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm(), 0.02), fixed);
  ASSERT_TRUE(ef.ok() && ef.bundle.ok() && !ef.calibration);
  EXPECT_FALSE(likelihoodRatioOf(ef, fixed, at));
}

// The truth's likelihood ratio is chi-square with the region's dimensions (Wilks) over a Monte Carlo of noise
// and calibration: 150 draws of uniform pixel noise (±1 px, sigma 1/sqrt 3) and of the given camera from its
// prior (3 % in focal length, 5 px in the principal point) around the true one, the scale known (9 dofs: the
// pose's 5, the intrinsics' 4). Over 300 draws its mean is 9 (within 3 standard errors of a chi-square mean,
// ±0.73) and the fractions at or below the median and the 90 % quantile are 0.5 and 0.9 within 3 standard
// errors (±0.087, ±0.052): the likelihood-ratio region at a level holds the truth at that level, and one
// dof more or less would fail (χ²₁₀ puts 0.40 below χ²₉'s median, χ²₈ 0.60).
TEST(TwoViewPlanner, TheTruthsLikelihoodRatioIsChiSquareWithTheRegionsDimensions) {
  TwoViewPlannerOptions options;
  options.pixel_sigma_px = 1.0 / std::sqrt(3.0);
  options.uncertainty.focal_sigma_rel = 0.03;
  options.uncertainty.principal_sigma_px = 5.0;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  const int runs = 300;
  double sum = 0;
  int below = 0, below_median = 0, counted = 0;
  for (int t = 0; t < runs; ++t) {
    const Scene sc(1.0, 1000 + t);
    const double f = 1.0 + 0.03 * n01(rng);
    const double g = 1.0 + 0.03 * n01(rng);
    const double cx = 400 + 5 * n01(rng), cy = 300 + 5 * n01(rng);
    const uvs::camera::UnifiedCamera given(400 * f, 400 * g, cx, cy, 1.0, 800, 600);
    const TwoViewEstimate e = estimateTwoView(given, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm(), 0.0), options);
    if (!e.ok() || !e.bundle.covariance_ok) continue;
    ASSERT_TRUE(e.calibration);
    ASSERT_EQ(regionDimensionsOf(e, options), 9);
    TrueGeometry truth;
    truth.R_goal = sc.R;
    truth.d_goal = sc.d;
    truth.intrinsics << 400, 400, 400, 300;
    const std::optional<double> l = likelihoodRatioOf(e, options, truth);
    ASSERT_TRUE(l);
    ++counted;
    sum += *l;
    below += *l <= chiSquareQuantile(9, 0.9) ? 1 : 0;
    below_median += *l <= 8.3428 ? 1 : 0;  // χ²₉'s median
  }
  ASSERT_GE(counted, runs - 5);
  const double mean = sum / counted, fraction = double(below) / counted, half = double(below_median) / counted;
  RecordProperty("mean likelihood ratio (9 expected), fractions below the median and the 90 % quantile",
                 std::to_string(mean) + ", " + std::to_string(half) + ", " + std::to_string(fraction));
  EXPECT_NEAR(mean, 9.0, 3 * std::sqrt(18.0 / counted));
  EXPECT_NEAR(half, 0.5, 3 * std::sqrt(0.25 / counted));
  EXPECT_NEAR(fraction, 0.9, 3 * std::sqrt(0.09 / counted));
}

// The paper's K̃ (eq. 33) given as the camera with a prior it is a draw of (3 %, 5 px): the intrinsics are
// estimated with the pose, the plan's camera has them, the posterior is no wider than the prior, and the truth
// (K, the true pose and scale) lies inside the region. Held (estimate_intrinsics = false): the camera stays K̃.
TEST(TwoViewPlanner, TheIntrinsicsAreEstimatedUnderTheirPriorAndTheTruthIsInTheRegion) {
  const Scene sc(1.0, 3);
  const uvs::camera::UnifiedCamera given(412, 390, 405, 302, 1.0, 800, 600);
  TwoViewPlannerOptions options;
  options.pixel_sigma_px = 1.0 / std::sqrt(3.0);
  options.uncertainty.focal_sigma_rel = 0.03;
  options.uncertainty.principal_sigma_px = 5.0;
  const ScaleSource scale = ScaleSource::robotMotion(sc.d.norm(), 0.01);
  const TwoViewPlan plan = planFromImages(given, sc.p0, sc.p1, scale, sc.constraints, options);
  ASSERT_TRUE(plan.estimated()) << plan.status.message;
  const TwoViewEstimate& e = plan.estimate;
  ASSERT_TRUE(e.calibration);
  const CalibrationEstimate& c = *e.calibration;
  EXPECT_EQ(c.prior.mean, Eigen::Vector4d(412, 390, 405, 302));
  EXPECT_EQ(plan.camera().fx(), c.intrinsics(0));
  EXPECT_EQ(plan.camera().cy(), c.intrinsics(3));
  EXPECT_EQ(plan.camera().model(), "unified");
  for (int j = 0; j < 4; ++j) EXPECT_LE(c.covariance(j, j), std::pow(c.prior.sigma(j), 2) * (1 + 1e-9));
  EXPECT_NEAR(c.prior_mahalanobis2, (c.intrinsics - c.prior.mean).cwiseQuotient(c.prior.sigma).squaredNorm(), 1e-9);
  TrueGeometry truth;
  truth.R_goal = sc.R;
  truth.d_goal = sc.d;
  truth.intrinsics << 400, 400, 400, 300;
  const std::optional<Eigen::VectorXd> z = regionCoordinatesOf(e, options, truth);
  ASSERT_TRUE(z);
  EXPECT_LT(z->norm(), plan.region_radius) << z->transpose();
  options.uncertainty.estimate_intrinsics = false;
  const TwoViewEstimate held = estimateTwoView(given, sc.p0, sc.p1, scale, options);
  ASSERT_TRUE(held.ok());
  EXPECT_FALSE(held.calibration);
  EXPECT_EQ(held.problem.camera->fx(), 412.0);
}

// Where the images determine the intrinsics (noise-free pixels weighted as 0.01 px), a camera far outside its
// stated prior (K̃, 3 % off, told 0.5 %) fails the goodness of fit, which counts the prior's residuals.
TEST(TwoViewPlanner, ACameraOutsideItsPriorFailsTheFitWhereTheImagesDetermineIt) {
  const Scene sc;
  const uvs::camera::UnifiedCamera given(412, 390, 405, 302, 1.0, 800, 600);
  TwoViewPlannerOptions options;
  options.pixel_sigma_px = 0.01;
  options.uncertainty.focal_sigma_rel = 0.005;
  options.uncertainty.principal_sigma_px = 0.5;
  const TwoViewPlan plan = planFromImages(given, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm(), 0.01),
                                          sc.constraints, options);
  ASSERT_TRUE(plan.estimate.calibration) << plan.status.message;
  EXPECT_TRUE(plan.declined());
  EXPECT_NE(plan.status.message.find("fit no relative pose at the stated noise and calibration"), std::string::npos)
      << plan.status.message;
  options.uncertainty.focal_sigma_rel = 0.05;  // told honestly: it fits
  options.uncertainty.principal_sigma_px = 8.0;
  const TwoViewEstimate honest = estimateTwoView(given, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm(), 0.01), options);
  ASSERT_TRUE(honest.calibration);
  // Each intrinsic pulled most of the way to the truth (fy, which these images determine least, three quarters).
  const Eigen::Vector4d before = Eigen::Vector4d(412, 390, 405, 302) - Eigen::Vector4d(400, 400, 400, 300);
  const Eigen::Vector4d after = honest.calibration->intrinsics - Eigen::Vector4d(400, 400, 400, 300);
  for (int j = 0; j < 4; ++j) EXPECT_LT(std::abs(after(j)), 0.3 * std::abs(before(j))) << after.transpose();
  EXPECT_LT(after.norm(), 0.2 * before.norm());
}

TEST(TwoViewPlanner, TheCertificateCoversTheJointRegionOffItsPrincipalAxes) {
  for (const bool intrinsics : {false, true}) coverageOfTheCertificate(intrinsics);
}

}  // namespace
