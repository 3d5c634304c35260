// The robust certificate: resection reproduces the planned path for the estimate itself; a plan safe at the
// estimate is unsafe for a scene hypothesis that moves the executed path into an obstacle (a scaled scene
// scales the path about c0, since images are invariant to scale).
#include "uvs/planning/RobustCertificate.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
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

// A scene that explains the bearings only approximately (one the certificate checked in the default study,
// recorded with the bearings it was asked to show and the pose it started from): Gauss-Newton alone oscillated
// across one direction and crept along another (its step shrinking by 0.976 a step, not converged after 200).
// The resection converges in its default iterations to a minimum of the cost sum(1 - (s_i . u_i)^2), computed
// here on its own: at the result, the Newton step of that cost's central differences is under 1e-7 and the
// Hessian positive definite.
TEST(RobustCertificate, ResectionConvergesWhereTheSceneExplainsTheBearingsOnlyApproximately) {
  Eigen::Matrix<double, 3, 15> points, bearings;
  points << -0.086543410515064104, 0.069454571073225793, 0.13024969245370699, 0.00019298818917497099, 0.0084572101365648703,
         0.017807752197632899, -0.066888891605024606, -0.0615398974810768, -0.068953404570992499, -0.062369974667593697,
         0.051673318333555401, 0.0534293993094574, 0.056317640418703303, 0.056144936375685101, 0.056614695465663202,
         0.063346186311797906, 0.069766919956047696, 0.13126951781635501, -0.032969954441955197, -0.023558745409936101,
         -0.0138623814043371, -0.056501833218804698, -0.054616892134560502, -0.042287014028426002, -0.039980157899304203,
         -0.043084880804236197, -0.044471761509974402, -0.032786796782036998, -0.025900221931887801, -0.024766847598613698,
         0.286991530250577, 0.332932462820755, 0.45184795895476598, 0.28676624897764302, 0.28884870204547802,
         0.29339520082249199, 0.30087438058909399, 0.28752505032431702, 0.312193118023737, 0.29878272665530198,
         0.32637090819876602, 0.30630267941064399, 0.32756270019200401, 0.34408340946737498, 0.32507275341109998;
  bearings << -0.57402802545607201, -0.112805307625546, 0.0211475955074895, -0.277125706621978, -0.25510830277184998,
         -0.225538546010248, -0.42391222624461899, -0.43460763203837299, -0.42485096815703399, -0.43308653751903398,
         -0.026040391183309301, -0.032455614929239998, -0.014806188201641301, -0.010381738735132699, -0.021498299771629498,
         0.439552243402207, 0.55389405401185998, 0.66323901671538998, 0.101795124748477, 0.14493870431863501,
         0.19166077472547899, 0.033714687639936201, 0.025029275055290401, 0.096684277986355399, 0.091750772245787607,
         0.068570036719583297, 0.047214168787152601, 0.110868943101217, 0.147348092366231, 0.145128859045561,
         0.69085863337667797, 0.82490989780812596, 0.74810880619777198, 0.95542613283639599, 0.95598772264464804,
         0.95519553584342798, 0.90507554617151897, 0.90027203753321405, 0.90008544330318396, 0.89667042262588104,
         0.99730639629518802, 0.99835737856005402, 0.99372473766458902, 0.98903021145810699, 0.98917917354696805;
  CameraPose start;
  start.R << 0.995516341229848, 0.088872994936173594, -0.032385260774237402,
           -0.094381564593793807, 0.91059088902577401, -0.40238831132138603,
           -0.0062717309546970199, 0.40364071102197402, 0.91489608251238397;
  start.c << 0.071696006129614895, 0.036473236281834701, 0.059316098294343901;
  const auto pose = resectFromBearings(points, bearings, start);
  ASSERT_TRUE(pose) << pose.status().message;
  auto cost = [&](const Eigen::Matrix<double, 6, 1>& d) {
    const Eigen::Matrix3d R =
        pose->R * (d.head<3>().norm() > 0 ? Eigen::AngleAxisd(d.head<3>().norm(), d.head<3>().normalized()).toRotationMatrix()
                                          : Eigen::Matrix3d::Identity());
    const Eigen::Vector3d c = pose->c + d.tail<3>();
    double f = 0;
    for (int i = 0; i < points.cols(); ++i) {
      const double cosine = bearings.col(i).normalized().dot((R.transpose() * (points.col(i) - c)).normalized());
      f += 1 - cosine * cosine;
    }
    return f;
  };
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  const double h = 1e-4, hg = 1e-6;  // the Hessian's step, the gradient's
  Vector6 gradient;
  Eigen::Matrix<double, 6, 6> hessian;
  for (int a = 0; a < 6; ++a) {
    const Vector6 ea = h * Vector6::Unit(a);
    gradient(a) = (cost(hg * Vector6::Unit(a)) - cost(-hg * Vector6::Unit(a))) / (2 * hg);
    for (int b = 0; b < 6; ++b) {
      const Vector6 eb = h * Vector6::Unit(b);
      hessian(a, b) = (cost(ea + eb) - cost(ea - eb) - cost(eb - ea) + cost(-ea - eb)) / (4 * h * h);
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen(0.5 * (hessian + hessian.transpose()));
  EXPECT_GT(eigen.eigenvalues().minCoeff(), 0.0);
  const Vector6 newton = -hessian.ldlt().solve(gradient);
  EXPECT_LT(newton.norm(), 1e-7);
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
  h.range.setOnes(samples, 2);  // unit distances: the margin per unit distance is the depth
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

// Each point's allowance is its own: a point whose margin curves strongly (1e4 (1 + w(1 - w)): second
// differences of 8, an allowance of 1) does not take its dip off a straight point's margin of 0.02, nor is
// its own bounded minimum anywhere near it. A pooled allowance would certify -0.98 and decline the plan.
// The margin is per unit distance (here the distances are 1, and 3 for the second point: 0.06 / 3 = 0.02).
TEST(RobustCertificate, AFarPointsDipIsNotTakenOffANearPointsMargin) {
  const int samples = 51;
  HypothesisMargins h;
  h.depth.resize(samples, 2);
  h.range.setOnes(samples, 2);
  h.range.col(1).setConstant(3.0);
  for (int k = 0; k < samples; ++k) {
    const double w = double(k) / (samples - 1);
    h.depth(k, 0) = 1e4 * (1 + w * (1 - w));
    h.depth(k, 1) = 3.0 * (0.02 + 0.01 * w);
  }
  const RobustMargin m = marginOf(h, 0);
  EXPECT_NEAR(m.depth, 0.02, 1e-12);
  EXPECT_NEAR(m.depth_range, 3.0, 1e-12);
  EXPECT_EQ(m.point, 1);
  EXPECT_NEAR(m.depth_w, 0.0, 1e-12);
}

}  // namespace
