// Relative pose and triangulation from two views (seed eq. 9): exact on
// noise-free data up to scale, planar scenes through the homography,
// degenerate input reported.
#include "uvs/geometry/TwoView.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

namespace {

using namespace uvs::geometry;

struct Views {
  Eigen::Matrix3Xd b;
  Eigen::Matrix2Xd m0, m1;
  Eigen::Matrix3d R;
  Eigen::Vector3d d;
};

Views makeViews(std::mt19937_64& rng, bool planar, int n = 15) {
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  Views v;
  v.R = Eigen::AngleAxisd(0.9 + u(rng), Eigen::Vector3d(u(rng), 1.0, u(rng)).normalized()).toRotationMatrix();
  const Eigen::Vector3d target(0, 0, 0.5);
  v.d = target - v.R.col(2) * 0.4;
  v.b.resize(3, n);
  v.m0.resize(2, n);
  v.m1.resize(2, n);
  for (int i = 0; i < n; ++i) {
    v.b.col(i) = target + Eigen::Vector3d(u(rng), u(rng), planar ? 0.3 * u(rng) * 0 : u(rng));
    if (planar) v.b(2, i) = 0.5 + 0.2 * v.b(0, i);  // an inclined plane
    const Eigen::Vector3d X1 = v.R.transpose() * (v.b.col(i) - v.d);
    v.m0.col(i) = v.b.col(i).hnormalized();
    v.m1.col(i) = X1.hnormalized();
  }
  return v;
}

TEST(TwoView, NoiseFreePoseAndReconstructionAreExactUpToScale) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Views v = makeViews(rng, false);
    const auto pose = estimateRelativePose(v.m0, v.m1);
    ASSERT_TRUE(pose) << pose.status().message;
    EXPECT_EQ(pose->source, PoseSource::essential);
    EXPECT_LT((pose->R - v.R).norm(), 1e-8);
    EXPECT_LT((pose->d - v.d.normalized()).norm(), 1e-8);
    const Eigen::Matrix3Xd b = triangulate(v.m0, v.m1, pose->R, pose->d);
    const double scale = v.d.norm();
    EXPECT_LT((b * scale - v.b).norm(), 1e-7);
  }
}

TEST(TwoView, PlanarScenesUseTheHomography) {
  std::mt19937_64 rng(2);
  for (int trial = 0; trial < 10; ++trial) {
    const Views v = makeViews(rng, true, 10);
    const auto pose = estimateRelativePose(v.m0, v.m1);
    ASSERT_TRUE(pose) << pose.status().message;
    EXPECT_EQ(pose->source, PoseSource::homography);
    EXPECT_LT(pose->homography_rms_px, 1e-4);
    // cv::findHomography's least squares works on normal equations: ~1e-6 px transfer, ~1e-7 in R.
    EXPECT_LT((pose->R - v.R).norm(), 1e-5);
    EXPECT_LT((pose->d - v.d.normalized()).norm(), 1e-5);
  }
}

TEST(TwoView, PlanarAmbiguityFollowsTheNormalPrior) {
  std::mt19937_64 rng(5);
  const Views v = makeViews(rng, true, 10);
  TwoViewOptions o;
  o.method = PoseMethod::homography;
  const auto right = estimateRelativePose(v.m0, v.m1, o);
  o.plane_normal_prior = -o.plane_normal_prior;  // a prior pointing the wrong way picks the other solution
  const auto other = estimateRelativePose(v.m0, v.m1, o);
  ASSERT_TRUE(right && other);
  EXPECT_LT((right->R - v.R).norm(), 1e-5);
  EXPECT_GT((other->R - v.R).norm(), 1e-3);
}

TEST(TwoView, TriangulationIsExactForKnownPoses) {
  std::mt19937_64 rng(3);
  const Views v = makeViews(rng, false);
  EXPECT_LT((triangulate(v.m0, v.m1, v.R, v.d) - v.b).norm(), 1e-12);
}

TEST(TwoView, DegenerateInputIsReported) {
  std::mt19937_64 rng(4);
  const Views v = makeViews(rng, false);
  const auto few = estimateRelativePose(v.m0.leftCols(3), v.m1.leftCols(3));
  EXPECT_FALSE(few);
  EXPECT_EQ(few.status().code, uvs::common::StatusCode::invalid_input);
  EXPECT_NE(few.status().message.find("at least 4"), std::string::npos);
  Eigen::Matrix2Xd line(2, 6), line1(2, 6);
  for (int i = 0; i < 6; ++i) {
    line.col(i) << 0.1 * i, 0.05 * i;
    line1.col(i) << 0.1 * i + 0.01, 0.02 * i;
  }
  const auto collinear = estimateRelativePose(line, line1);
  EXPECT_FALSE(collinear);
  EXPECT_EQ(collinear.status().code, uvs::common::StatusCode::degenerate);
  EXPECT_NE(collinear.status().message.find("collinear"), std::string::npos);
  Eigen::Matrix2Xd bad = v.m0;
  bad(0, 0) = NAN;
  const auto nan = estimateRelativePose(bad, v.m1);
  EXPECT_FALSE(nan);
  EXPECT_NE(nan.status().message.find("non-finite"), std::string::npos);
  EXPECT_THROW(nan.value(), std::logic_error);
}

TEST(TwoView, OptionsOutOfRangeAreRefusedNamingTheField) {
  std::mt19937_64 rng(6);
  const Views v = makeViews(rng, false);
  TwoViewOptions o;
  o.focal_px = 0.0;
  try {
    estimateRelativePose(v.m0, v.m1, o);
    FAIL() << "focal_px = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("focal_px"), std::string::npos) << e.what();
  }
  o = TwoViewOptions{};
  o.plane_normal_prior.setZero();
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = TwoViewOptions{};
  o.ransac_threshold_px = -1.0;
  EXPECT_THROW(essentialCandidates(v.m0, v.m1, o), std::invalid_argument);
}

}  // namespace
