// The robust certificate: resection reproduces the planned path for the estimate itself; a plan safe at the
// estimate is unsafe for a scene hypothesis that moves the executed path into an obstacle (a scaled scene
// scales the path about c0, since images are invariant to scale).
#include "uvs/planning/RobustCertificate.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace {

using namespace uvs::planning;

PlanningProblem problem() {
  PlanningProblem pb(uvs::camera::UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600));
  pb.points.resize(3, 8);
  int k = 0;
  for (double x : {-0.1, 0.1})
    for (double y : {-0.1, 0.1})
      for (double z : {0.45, 0.55}) pb.points.col(k++) = Eigen::Vector3d(x, y + 0.02 * x, z + 0.1 * x);
  pb.R_goal = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pb.d_goal = Eigen::Vector3d(-0.25, 0.0, 0.1);
  pb.eps_start.setZero(2, 8);
  pb.eps_goal.setZero(2, 8);
  pb.eps_virtual_start.setZero(2, 8);
  pb.eps_virtual_goal.setZero(2, 8);
  pb.length_scale = pb.d_goal.norm();
  return pb;
}

TEST(RobustCertificate, TheEstimateItselfReproducesThePlannedPath) {
  PlanningProblem pb = problem();
  const PolynomialPath path(1, 1, pb.R_goal, pb.d_goal);  // the straight path
  pb.obstacles = {{Eigen::Vector3d(-0.125, 0.05, 0.05), 0.02}};
  SceneHypothesis nominal{pb.points, pb.R_goal, pb.d_goal, "estimate", {}};
  const RobustMargin m = certifyUnderHypotheses(pb, path, {nominal}, 201);
  ASSERT_TRUE(m.resected);
  // The straight path's clearance, computed directly.
  double direct = 1e9;
  for (int k = 0; k <= 2000; ++k) direct = std::min(direct, (path.d(k / 2000.0) - pb.obstacles[0].centre).norm() - 0.02);
  EXPECT_NEAR(m.clearance, direct, 2e-4);
  EXPECT_TRUE(m.safe());
}

TEST(RobustCertificate, AScaledSceneMovesThePathIntoAnObstacleAndIsUnsafe) {
  PlanningProblem pb = problem();
  const PolynomialPath path(1, 1, pb.R_goal, pb.d_goal);
  // An obstacle beyond the goal on the path's line, where the path would pass if the scene were 1.6 times
  // larger (the straight path then ends at 1.6 d_goal): clear at the estimate.
  pb.obstacles = {{1.5 * pb.d_goal, 0.02}};
  const SceneHypothesis nominal{pb.points, pb.R_goal, pb.d_goal, "estimate", {}};
  const SceneHypothesis larger{1.6 * pb.points, pb.R_goal, 1.6 * pb.d_goal, "scale x1.6", {}};
  EXPECT_TRUE(certifyUnderHypotheses(pb, path, {nominal}).safe());
  const RobustMargin m = certifyUnderHypotheses(pb, path, {nominal, larger}, 201);
  EXPECT_FALSE(m.safe());
  EXPECT_EQ(m.clearance_hypothesis, 1);
  EXPECT_EQ(m.obstacle, 0);
  EXPECT_NEAR(m.clearance, -0.02, 2e-3);  // 201 samples: the grid misses the exact crossing by < 1.1 mm
  EXPECT_NEAR(m.clearance_w, 1.5 / 1.6, 0.01);
}

TEST(RobustCertificate, ResectionRecoversAKnownPose) {
  const PlanningProblem pb = problem();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  const Eigen::Vector3d c(0.05, -0.02, 0.1);
  Eigen::Matrix3Xd s(3, pb.points.cols());
  for (Eigen::Index i = 0; i < s.cols(); ++i) s.col(i) = (R.transpose() * (pb.points.col(i) - c)).normalized();
  ResectionOptions o;
  o.max_iterations = 30;
  const auto pose = resectFromBearings(pb.points, s, CameraPose{}, o);
  ASSERT_TRUE(pose) << pose.status().message;
  EXPECT_LT((pose->R - R).norm(), 1e-9);
  EXPECT_LT((pose->c - c).norm(), 1e-9);
  // A point on the camera centre: named, not a NaN.
  const auto degenerate = resectFromBearings(pb.points, s, CameraPose{Eigen::Matrix3d::Identity(), pb.points.col(0)}, o);
  EXPECT_FALSE(degenerate);
  EXPECT_EQ(degenerate.status().code, uvs::common::StatusCode::degenerate);
}

// The depth's allowance for the gaps in w: a depth that dips to its minimum between two samples (a parabola
// whose vertex falls half-way between them) is certified at no more than that minimum, and no more than the
// dip's own size below it.
TEST(RobustCertificate, TheDepthMarginCoversADipBetweenSamples) {
  const int samples = 51;
  const double step = 1.0 / (samples - 1), a = 3.0, floor = 0.05;
  const double vertex = 25.5 * step;  // between the samples 25 and 26
  HypothesisMargins h;
  h.depth.resize(samples, 2);
  for (int k = 0; k < samples; ++k) {
    const double w = k * step;
    h.depth(k, 0) = floor + a * (w - vertex) * (w - vertex);
    h.depth(k, 1) = 0.4 + 0.1 * w;  // a straight depth: no allowance of its own
  }
  const double sampled = h.depth.col(0).minCoeff();
  ASSERT_GT(sampled - floor, 0.5 * a * step * step / 4);  // the samples alone would miss the dip
  const RobustMargin m = marginOf(h, 0);
  EXPECT_LE(m.depth, floor + 1e-12);
  EXPECT_GE(m.depth, floor - a * step * step / 4 - 1e-12);
  EXPECT_EQ(m.point, 0);
}

}  // namespace
