// The linear two-view step on unit bearings (TwoView.h): every direction a central camera sees, beyond 90 deg
// from its axis included. Exact on noise-free bearings (the true pose among the plane's decompositions, the
// essential matrix's pose), the same pose as the virtual-plane route where both exist, close under noise,
// and bad bearings refused.
#include "uvs/geometry/TwoView.h"
#include "uvs/geometry/TwoViewBundleAdjustment.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

namespace {

using namespace uvs::geometry;
using uvs::common::StatusCode;

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / EIGEN_PI; }
double angleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / EIGEN_PI;
}

// Points around camera 0 up to `max_deg` off its axis (ranges 1-2), seen from camera 1 at (R, d), |d| = 1:
// each point's largest angle from either camera's axis is recorded.
struct BearingScene {
  Eigen::Matrix3d R;
  Eigen::Vector3d d;
  Eigen::Matrix3Xd b, s0, s1;
  double widest_deg = 0.0;  // the largest angle off an axis of any point in either view

  BearingScene(std::uint64_t seed, bool planar, double max_deg, int n = 24) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    R = Eigen::AngleAxisd(0.35, Eigen::Vector3d(0.2, 1.0, -0.1).normalized()).toRotationMatrix();
    d = Eigen::Vector3d(0.6, -0.2, 0.3).normalized();
    const Eigen::Vector3d normal = Eigen::Vector3d(1.0, 0.3, -0.2).normalized();  // a wall at the side
    b.resize(3, n);
    s0.resize(3, n);
    s1.resize(3, n);
    for (int i = 0; i < n;) {
      Eigen::Vector3d X;
      if (planar) {
        // On the plane normalᵀ X = 1.2, off to the side: much of it beyond 90 deg of camera 0's axis.
        const Eigen::Vector3d t1 = normal.unitOrthogonal(), t2 = normal.cross(t1);
        X = 1.2 * normal + 1.5 * u(g) * t1 + 1.5 * u(g) * t2;
      } else {
        const double theta = max_deg * EIGEN_PI / 180.0 * std::sqrt(0.5 * (u(g) + 1.0)), phi = EIGEN_PI * u(g);
        X = (1.5 + 0.5 * u(g)) * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      }
      const Eigen::Vector3d X1 = R.transpose() * (X - d);
      const double a0 = angleBetweenDeg(X, Eigen::Vector3d::UnitZ()), a1 = angleBetweenDeg(X1, Eigen::Vector3d::UnitZ());
      if (a0 > max_deg || a1 > max_deg || X1.norm() < 0.3) continue;
      widest_deg = std::max({widest_deg, a0, a1});
      b.col(i) = X;
      s0.col(i) = X.normalized();
      s1.col(i) = X1.normalized();
      ++i;
    }
  }
  int behind() const { return int((s0.row(2).array() <= 0).count() + (s1.row(2).array() <= 0).count()); }
};

TEST(TwoViewBearings, AScenePartlyBeyondNinetyDegreesGivesTheTruePoseFromTheEssentialMatrix) {
  const BearingScene sc(3, false, 130.0);
  ASSERT_GT(sc.widest_deg, 110.0);
  ASSERT_GE(sc.behind(), 4);  // these points have no virtual-plane image
  const auto pose = estimateRelativePoseFromBearings(sc.s0, sc.s1);
  ASSERT_TRUE(pose.ok()) << pose.status().message;
  EXPECT_EQ(pose->source, PoseSource::essential);
  EXPECT_LT(angleDeg(pose->R.transpose() * sc.R), 1e-8);
  EXPECT_LT((pose->d - sc.d).norm(), 1e-8);
  EXPECT_EQ(pose->inliers, sc.s0.cols());
  // Every candidate the refinement would start from puts at least 5 points in front; the true one is first.
  const auto candidates = essentialCandidatesFromBearings(sc.s0, sc.s1);
  ASSERT_FALSE(candidates.empty());
  EXPECT_LT(angleDeg(candidates.front().R.transpose() * sc.R), 1e-8);
}

TEST(TwoViewBearings, APlaneBeyondNinetyDegreesHasTheTruePoseAmongItsDecompositions) {
  const BearingScene sc(4, true, 150.0);
  ASSERT_GE(sc.behind(), 4);
  const auto planes = homographyDecompositionsFromBearings(sc.s0, sc.s1);
  ASSERT_FALSE(planes.empty());
  EXPECT_LT(planes.front().transfer_rms, 1e-9);  // the homography transfers every bearing exactly
  int truths = 0;
  for (const auto& p : planes)
    if (angleDeg(p.pose.R.transpose() * sc.R) < 1e-7 && (p.pose.d - sc.d).norm() < 1e-7) {
      ++truths;
      EXPECT_EQ(p.in_front, sc.s0.cols());
      EXPECT_LT(angleBetweenDeg(p.normal, Eigen::Vector3d(1.0, 0.3, -0.2)), 1e-6);
    }
  EXPECT_EQ(truths, 1);
  // The planar route with the stated normal picks it.
  TwoViewOptions o;
  o.plane_normal_prior = Eigen::Vector3d(1.0, 0.3, -0.2);
  const auto pose = estimateRelativePoseFromBearings(sc.s0, sc.s1, o);
  ASSERT_TRUE(pose.ok()) << pose.status().message;
  EXPECT_EQ(pose->source, PoseSource::homography);
  EXPECT_LT(angleDeg(pose->R.transpose() * sc.R), 1e-7);
}

TEST(TwoViewBearings, InFrontOfBothImagePlanesTheBearingsAndTheVirtualPlaneAgree) {
  for (bool planar : {false, true}) {
    const BearingScene sc(5, planar, planar ? 80.0 : 60.0);
    ASSERT_EQ(sc.behind(), 0);
    Eigen::Matrix2Xd m0 = sc.s0.colwise().hnormalized(), m1 = sc.s1.colwise().hnormalized();
    TwoViewOptions o;
    o.plane_normal_prior = Eigen::Vector3d(1.0, 0.3, -0.2);
    const auto a = estimateRelativePoseFromBearings(sc.s0, sc.s1, o);
    const auto b = estimateRelativePose(m0, m1, o);
    ASSERT_TRUE(a.ok() && b.ok()) << a.status().message << " / " << b.status().message;
    EXPECT_EQ(a->source, b->source);
    EXPECT_LT(angleDeg(a->R.transpose() * sc.R), 1e-8) << planar;
    EXPECT_LT((a->d - sc.d).norm(), 1e-8) << planar;
    // OpenCV's homography on the virtual plane (coordinates up to tan 80 deg = 5.7) is the less exact.
    EXPECT_LT(angleDeg(a->R.transpose() * b->R), 1e-5) << planar;
    EXPECT_LT((a->d - b->d).norm(), 1e-6) << planar;
  }
}

TEST(TwoViewBearings, UnderNoiseTheEstimateIsNearTheTruth) {
  // 0.05 deg of noise on each bearing (about 0.3 px for a 400 px focal length): a start for the bundle
  // adjustment, within a degree or two.
  const BearingScene sc(6, false, 130.0, 40);
  std::mt19937_64 g(11);
  std::normal_distribution<double> nd(0.0, 0.05 * EIGEN_PI / 180.0);
  Eigen::Matrix3Xd s0 = sc.s0, s1 = sc.s1;
  for (Eigen::Index i = 0; i < s0.cols(); ++i) {
    s0.col(i) = (s0.col(i) + Eigen::Vector3d(nd(g), nd(g), nd(g))).normalized();
    s1.col(i) = (s1.col(i) + Eigen::Vector3d(nd(g), nd(g), nd(g))).normalized();
  }
  const auto pose = estimateRelativePoseFromBearings(s0, s1);
  ASSERT_TRUE(pose.ok()) << pose.status().message;
  EXPECT_LT(angleDeg(pose->R.transpose() * sc.R), 1.0);
  EXPECT_LT(angleBetweenDeg(pose->d, sc.d), 3.0);
}

TEST(TwoViewBearings, BadBearingsAreRefusedNamingTheProblem) {
  const BearingScene sc(7, false, 120.0, 10);
  Eigen::Matrix3Xd s = sc.s0;
  s.col(2) *= 2.0;
  auto r = estimateRelativePoseFromBearings(s, sc.s1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code, StatusCode::invalid_input);
  EXPECT_NE(r.status().message.find("bearing 3 is not a unit vector"), std::string::npos) << r.status().message;
  r = estimateRelativePoseFromBearings(sc.s0.leftCols(3), sc.s1.leftCols(3));
  EXPECT_EQ(r.status().code, StatusCode::invalid_input);
  r = estimateRelativePoseFromBearings(sc.s0, sc.s1.leftCols(9));
  EXPECT_EQ(r.status().code, StatusCode::invalid_input);
  // Every ray in one plane through the centre (the points collinear in the image).
  Eigen::Matrix3Xd flat = sc.s0;
  for (Eigen::Index i = 0; i < flat.cols(); ++i) flat.col(i) = Eigen::Vector3d(flat(0, i), 0.0, flat(2, i)).normalized();
  r = estimateRelativePoseFromBearings(flat, sc.s1);
  EXPECT_EQ(r.status().code, StatusCode::degenerate);
  EXPECT_NE(r.status().message.find("collinear"), std::string::npos);
  // Fewer than 8 points off a plane: the essential matrix is not fixed linearly (a rotation search starts).
  r = estimateRelativePoseFromBearings(sc.s0.leftCols(6), sc.s1.leftCols(6), TwoViewOptions{PoseMethod::essential});
  EXPECT_EQ(r.status().code, StatusCode::degenerate);
  EXPECT_TRUE(essentialCandidatesFromBearings(sc.s0.leftCols(6), sc.s1.leftCols(6)).empty());
}

}  // namespace
