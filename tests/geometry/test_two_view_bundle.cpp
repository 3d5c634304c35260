// Two-view bundle adjustment on the unit sphere: exact without noise from a perturbed start, better than the
// linear estimate under noise, and a covariance that agrees with the spread of a Monte Carlo (NEES).
#include "uvs/geometry/TwoViewBundleAdjustment.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

#include "uvs/geometry/TwoView.h"
#include "FisheyeTwoViewScene.h"

namespace {

using namespace uvs;

using namespace uvs::geometry;
using uvs::camera::UnifiedCamera;
using Scene = uvs::testing::FisheyeTwoViewScene;

double rotationErrorDeg(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(Eigen::Matrix3d(A.transpose() * B)).angle() * 180 / EIGEN_PI;
}

TEST(TwoViewBundle, RecoversTheTruthWithoutNoiseFromAPerturbedStart) {
  const Scene sc;
  const auto lifted = bearingsFromPixels(sc.cam, sc.p0, sc.p1, 0.5);
  ASSERT_TRUE(lifted) << lifted.status().message;
  BearingObservations obs = *lifted;
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(0.08, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix() * sc.R;
  const Eigen::Vector3d d0 = (sc.d + Eigen::Vector3d(0.05, -0.04, 0.03)).normalized();
  const Eigen::Matrix3Xd b0 = sc.b * 1.1;
  const TwoViewBundleResult r = refineTwoView(obs, R0, d0, b0);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_LT(rotationErrorDeg(r.R, sc.R), 1e-6);
  EXPECT_LT((r.d - sc.d).norm(), 1e-8);
  EXPECT_LT((r.points - sc.b).norm(), 1e-6);
  EXPECT_LT(r.final_cost, 1e-12);
  EXPECT_GT(r.initial_cost, 1.0);
  EXPECT_TRUE(r.covariance_ok);
}

// A start a little off SO(3) (as a chain of refinements, each from the last, or a linear estimate gives) gives
// a rotation: the refinement does not pass the start's error on (found at trial 3943 of a 10 000-trial study,
// where |RᵀR - I| grew to 5e-6 and the planner refused the goal pose).
TEST(TwoViewBundle, AStartOffTheRotationsGivesARotation) {
  const Scene sc;
  const auto lifted = bearingsFromPixels(sc.cam, sc.p0, sc.p1, 0.5);
  ASSERT_TRUE(lifted) << lifted.status().message;
  Eigen::Matrix3d R0 = sc.R;
  R0(0, 1) += 1e-5;
  R0(2, 0) -= 2e-5;
  ASSERT_GT((R0.transpose() * R0 - Eigen::Matrix3d::Identity()).norm(), 1e-5);
  const TwoViewBundleResult r = refineTwoView(*lifted, R0, sc.d, sc.b);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_LT((r.R.transpose() * r.R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(r.R.determinant(), 1.0, 1e-12);
  EXPECT_LT(rotationErrorDeg(r.R, sc.R), 1e-6);
}

// The global rotation search: the eigenvalue cost vanishes at the truth (with the true d), and the search
// finds the truth's basin when every known start lies in another one 60 deg away; it offers nothing that
// the known starts already cover.
TEST(TwoViewBundle, RotationSearchFindsTheBasinTheKnownStartsMiss) {
  const Scene sc;
  const auto lifted = bearingsFromPixels(sc.cam, sc.p0, sc.p1, 0.5);
  ASSERT_TRUE(lifted) << lifted.status().message;
  BearingObservations obs = *lifted;
  Eigen::Vector3d d;
  EXPECT_LT(epipolarEigenCost(obs.s0, obs.s1, sc.R, d), 1e-20);
  EXPECT_LT((d - sc.d).norm(), 1e-9);  // the sign too: the points in front of both views
  const Eigen::Matrix3d wrong = Eigen::AngleAxisd(60.0 * EIGEN_PI / 180, Eigen::Vector3d(0, 0, 1)).toRotationMatrix() * sc.R;
  EXPECT_GT(epipolarEigenCost(obs.s0, obs.s1, wrong, d), 1e-4);
  const std::vector<RelativePose> starts = rotationSearchStarts(obs.s0, obs.s1, {wrong}, []{ RotationSearchOptions o; o.competitive = 1e9; return o; }());
  ASSERT_FALSE(starts.empty());
  EXPECT_LT(rotationErrorDeg(starts.front().R, sc.R), 5.0);  // a start in the basin: the adjustment refines it
  EXPECT_LT((starts.front().d - sc.d).norm(), 0.1);
  // From that start the bundle adjustment reaches the truth.
  const Eigen::Matrix3Xd b0 = sc.b * 1.2;
  const TwoViewBundleResult r = refineTwoView(obs, starts.front().R, starts.front().d, b0);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_LT(rotationErrorDeg(r.R, sc.R), 1e-6);
  // Known starts at the truth: nothing competitive is left to offer (the default factor 3).
  for (const auto& s : rotationSearchStarts(obs.s0, obs.s1, {sc.R})) EXPECT_GT(rotationErrorDeg(s.R, sc.R), 20.0);
  EXPECT_TRUE(rotationSearchStarts(obs.s0, obs.s1, {sc.R}).empty());
}

TEST(TwoViewBundle, LowersThePoseErrorOfTheLinearEstimateUnderNoise) {
  const Scene sc;
  std::mt19937_64 g(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  double linear = 0, refined = 0;
  int runs = 0;
  for (int k = 0; k < 40; ++k) {
    Eigen::Matrix2Xd p0 = sc.p0, p1 = sc.p1;
    for (Eigen::Index i = 0; i < p0.size(); ++i) p0.data()[i] += noise(g), p1.data()[i] += noise(g);
    Eigen::Matrix2Xd m0(2, p0.cols()), m1(2, p0.cols());
    for (Eigen::Index i = 0; i < p0.cols(); ++i) {
      Eigen::Vector2d a, c;
      ASSERT_TRUE(sc.cam.normalizedToVirtualPlane(sc.cam.pixelToNormalized(p0.col(i)), a));
      ASSERT_TRUE(sc.cam.normalizedToVirtualPlane(sc.cam.pixelToNormalized(p1.col(i)), c));
      m0.col(i) = a;
      m1.col(i) = c;
    }
    TwoViewOptions o;
    o.method = PoseMethod::essential;
    const auto pose = estimateRelativePose(m0, m1, o);
    if (!pose) continue;
    const auto lifted = bearingsFromPixels(sc.cam, p0, p1, 1.0);
    ASSERT_TRUE(lifted) << lifted.status().message;
    BearingObservations obs = *lifted;
    Eigen::Matrix3Xd b0(3, p0.cols());
    for (Eigen::Index i = 0; i < p0.cols(); ++i) {
      const auto bi = triangulateBearings(obs.s0.col(i), obs.s1.col(i), pose->R, pose->d);
      b0.col(i) = bi ? *bi : Eigen::Vector3d(obs.s0.col(i));  // a failed ray: on its bearing at range 1
    }
    const TwoViewBundleResult r = refineTwoView(obs, pose->R, pose->d, b0);
    if (!r.ok()) continue;
    linear += rotationErrorDeg(pose->R, sc.R);
    refined += rotationErrorDeg(r.R, sc.R);
    ++runs;
  }
  ASSERT_GT(runs, 30);
  RecordProperty("mean rotation error, linear (deg)", std::to_string(linear / runs));
  RecordProperty("mean rotation error, bundle adjustment (deg)", std::to_string(refined / runs));
  EXPECT_LT(refined, 0.7 * linear) << "linear " << linear / runs << " deg, refined " << refined / runs << " deg";
}

TEST(TwoViewBundle, CovarianceAgreesWithTheSpreadOfAMonteCarlo) {
  // Gaussian pixel noise of 0.5 px; the normalised estimation error squared e^T C^-1 e of the 5 pose dofs
  // averages 5 when the covariance is right (chi-square with 5 dofs).
  const Scene sc;
  const double sigma = 0.5;
  std::mt19937_64 g(23);
  std::normal_distribution<double> noise(0.0, sigma);
  double nees = 0;
  int runs = 0;
  for (int k = 0; k < 200; ++k) {
    Eigen::Matrix2Xd p0 = sc.p0, p1 = sc.p1;
    for (Eigen::Index i = 0; i < p0.size(); ++i) p0.data()[i] += noise(g), p1.data()[i] += noise(g);
    const auto lifted = bearingsFromPixels(sc.cam, p0, p1, sigma);
    ASSERT_TRUE(lifted) << lifted.status().message;
    BearingObservations obs = *lifted;
    const TwoViewBundleResult r = refineTwoView(obs, sc.R, sc.d, sc.b);
    if (!r.ok() || !r.covariance_ok) continue;
    // The error in the covariance's tangent space: R_true = exp([dθ]x) R, d_true ≈ normalise(d + B dd).
    const Eigen::AngleAxisd aa(Eigen::Matrix3d(sc.R * r.R.transpose()));
    Eigen::Matrix<double, 5, 1> e;
    e.head<3>() = aa.angle() * aa.axis();
    e.tail<2>() = r.d_basis.transpose() * sc.d / r.d.dot(sc.d);
    nees += e.dot(r.covariance.ldlt().solve(e));
    ++runs;
  }
  ASSERT_GT(runs, 190);
  nees /= runs;
  RecordProperty("mean NEES (5 expected)", std::to_string(nees));
  EXPECT_GT(nees, 5.0 * 0.75) << nees;
  EXPECT_LT(nees, 5.0 * 1.3) << nees;
}

TEST(TwoViewBundle, BadInputIsRejected) {
  const Scene sc;
  const auto lifted = bearingsFromPixels(sc.cam, sc.p0, sc.p1, 0.5);
  ASSERT_TRUE(lifted) << lifted.status().message;
  BearingObservations obs = *lifted;
  EXPECT_THROW(refineTwoView(obs, sc.R, sc.d, sc.b.leftCols(3)), std::invalid_argument);
  BearingObservations few = obs;
  few.s0 = obs.s0.leftCols(4);
  few.s1 = obs.s1.leftCols(4);
  few.W0.resize(4);
  few.W1.resize(4);
  EXPECT_FALSE(refineTwoView(few, sc.R, sc.d, sc.b.leftCols(4)).ok());
  EXPECT_THROW(bearingsFromPixels(sc.cam, sc.p0, sc.p1.leftCols(3), 0.5), std::invalid_argument);
  EXPECT_THROW(bearingsFromPixels(sc.cam, sc.p0, sc.p1, 0.0), std::invalid_argument);
  TwoViewBundleOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(refineTwoView(obs, sc.R, sc.d, sc.b, bad), std::invalid_argument);
  RotationSearchOptions search;
  search.samples = 0;
  EXPECT_THROW(rotationSearchStarts(obs.s0, obs.s1, {sc.R}, search), std::invalid_argument);
}

TEST(TwoViewBundle, APixelOutsideTheModelsDomainIsNamed) {
  // xi = 1.4 > 1: lifting is valid only for r² <= 1/(xi² - 1) (docs/notes.md §1); a pixel far off-axis is not.
  const uvs::camera::UnifiedCamera cam(300, 300, 400, 300, 1.4, 800, 600);
  Eigen::Matrix2Xd p0(2, 5), p1(2, 5);
  p0 << 400, 410, 420, 430, 5000, 300, 310, 320, 330, 300;
  p1 = p0;
  const auto lifted = bearingsFromPixels(cam, p0, p1, 0.5);
  ASSERT_FALSE(lifted);
  EXPECT_EQ(lifted.status().code, uvs::common::StatusCode::outside_domain);
  EXPECT_NE(lifted.status().message.find("point 5"), std::string::npos) << lifted.status().message;
}

// A point whose rays diverge at the pose: the tangent residual has the same zero at a bearing's antipode, so
// re-optimised at that pose the point slides behind the cameras; keepPointsInFront puts it at infinity in
// front (along the rays' bisector, at `far`), leaves the point in front alone, and the cost there is the
// residual of the diverging rays (computed here from the angle between them), not the antipode's; with
// unequal weights, the least weighted residual's direction rather than the bisector.
TEST(TwoViewBundle, APointWhoseRaysDivergeIsKeptInFrontAtInfinity) {
  BearingObservations obs;
  obs.s0.resize(3, 2);
  obs.s1.resize(3, 2);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d d = Eigen::Vector3d::UnitX();
  // Point 1: ray 0 along z from the origin, ray 1 from d tilted away from it by 0.05 rad (they diverge).
  // Point 2: a point in front of both, seen exactly.
  const double tilt = 0.05;
  obs.s0.col(0) = Eigen::Vector3d::UnitZ();
  obs.s1.col(0) = Eigen::Vector3d(std::sin(tilt), 0, std::cos(tilt));
  const Eigen::Vector3d b2(0.3, 0.2, 2.0);
  obs.s0.col(1) = b2.normalized();
  obs.s1.col(1) = (b2 - d).normalized();
  EXPECT_FALSE(triangulateBearings(obs.s0.col(0), obs.s1.col(0), R, d).ok());
  Eigen::Matrix3Xd start(3, 2), points;
  start << 0, 0.3, 0, 0.2, -10, 2.0;  // point 1 started behind, where the antipode's zero residual is
  const double antipode = costAtPose(obs, R, d, start, points);
  ASSERT_TRUE(std::isfinite(antipode));
  ASSERT_LT(obs.s0.col(0).dot(points.col(0)), 0.0) << "the re-optimised point should be behind camera 0";
  EXPECT_EQ(keepPointsInFront(obs, R, d, points, 1e4), 1);
  EXPECT_LT((points.col(1) - b2).norm(), 1e-6);
  EXPECT_GT(obs.s0.col(0).dot(points.col(0)), 0.0);
  EXPECT_GT(obs.s1.col(0).dot(R.transpose() * (points.col(0) - d)), 0.0);
  EXPECT_NEAR(points.col(0).norm(), 1e4, 1e-6);
  // At infinity along the bisector each ray is tilt/2 off: the tangent residual sin(tilt/2) in each view,
  // cost ½ · 2 sin²(tilt/2) (unit weights), up to the parallax of 1e4 baselines (1e-4 rad against 0.025: the
  // cost within 1 %).
  const double expected = std::pow(std::sin(tilt / 2), 2);
  EXPECT_NEAR(sceneCost(obs, R, d, points), expected, 1e-2 * expected);
  EXPECT_GT(sceneCost(obs, R, d, points), antipode);
  // With camera 1's residual weighted twice camera 0's, the point at infinity leans toward ray 1: the cost
  // ½ (sin²φ + 4 sin²(tilt - φ)) at its least over φ (a scan here), below the bisector's.
  obs.W0 = {Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity()};
  obs.W1 = {2 * Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity()};
  points.col(0) = Eigen::Vector3d(0, 0, -10);
  EXPECT_EQ(keepPointsInFront(obs, R, d, points, 1e4), 1);
  double least = 1e9;
  for (int k = 0; k <= 10000; ++k) {
    const double phi = tilt * k / 10000;
    least = std::min(least, 0.5 * (std::pow(std::sin(phi), 2) + 4 * std::pow(std::sin(tilt - phi), 2)));
  }
  const double bisector = 0.5 * 5 * std::pow(std::sin(tilt / 2), 2);
  EXPECT_NEAR(sceneCost(obs, R, d, points), least, 1e-2 * least);
  EXPECT_LT(least, 0.7 * bisector);
}

}  // namespace
