// Planar targets in the main job: the two-fold ambiguity of a plane seen in two views carried as
// hypotheses. A plane seen so that both decompositions put every point in front of both cameras: both are
// kept (two minima of the bundle adjustment, two plane normals); one where visibility removes the other:
// one kept; a plan safe under one and not the other: declined, naming the ambiguity and the rival; a stated
// normal keeps one.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>

#include "uvs/geometry/TwoView.h"
#include "uvs/planning/TwoViewPlanner.h"

namespace {

using namespace uvs::planning;

struct PlaneScene {
  uvs::camera::UnifiedCamera camera{400, 400, 400, 300, 0.0, 800, 600};
  Eigen::Matrix3Xd points;
  Eigen::Matrix3d R;
  Eigen::Vector3d d;
  Eigen::Vector3d normal;  // of the plane, in c0, away from camera 0
  Eigen::Matrix2Xd p0, p1;
  Eigen::Matrix2Xd m0, m1;  // normalised (perspective: the virtual plane itself)
};

// A 4 x 4 grid of points on a plane `tilt_deg` about y from facing camera 0, at distance 1; camera 1 at
// centre d, rotated by `yaw_deg` about y (c0Rc1).
PlaneScene planeScene(double tilt_deg, double half_size, const Eigen::Vector3d& d, double yaw_deg) {
  PlaneScene s;
  const Eigen::Matrix3d T = Eigen::AngleAxisd(tilt_deg * EIGEN_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  s.normal = T * Eigen::Vector3d::UnitZ();
  s.R = Eigen::AngleAxisd(yaw_deg * EIGEN_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  s.d = d;
  s.points.resize(3, 16);
  s.p0.resize(2, 16);
  s.p1.resize(2, 16);
  s.m0.resize(2, 16);
  s.m1.resize(2, 16);
  for (int i = 0; i < 16; ++i) {
    const Eigen::Vector3d local(half_size * (-1 + 2.0 * (i % 4) / 3), half_size * (-1 + 2.0 * (i / 4) / 3), 0.0);
    s.points.col(i) = Eigen::Vector3d(0, 0, 1) + T * local;
    const Eigen::Vector3d X1 = s.R.transpose() * (s.points.col(i) - s.d);
    Eigen::Vector2d a, b;
    EXPECT_TRUE(s.camera.project(s.points.col(i), a) && s.camera.project(X1, b));
    s.p0.col(i) = a;
    s.p1.col(i) = b;
    s.m0.col(i) = s.points.col(i).hnormalized();
    s.m1.col(i) = X1.hnormalized();
  }
  return s;
}

int decompositionsInFront(const PlaneScene& s) {
  int all = 0;
  for (const auto& p : uvs::geometry::homographyDecompositions(s.m0, s.m1)) all += p.in_front == s.points.cols();
  return all;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / EIGEN_PI;
}

// Both decompositions put every point in front of both cameras (checked on the linear decompositions):
// both are kept, each refined by the bundle adjustment to zero cost with a covariance, one of them the truth.
TEST(PlanarAmbiguity, BothDecompositionsInFrontAreBothKept) {
  const PlaneScene s = planeScene(20, 0.25, Eigen::Vector3d(-0.22, 0, 0.6), 20);
  ASSERT_EQ(decompositionsInFront(s), 2);
  const TwoViewEstimate e = estimateTwoView(s.camera, s.p0, s.p1, ScaleSource::robotMotion(s.d.norm()));
  ASSERT_TRUE(e.ok()) << e.status.message;
  EXPECT_TRUE(e.planar);
  ASSERT_EQ(e.rival_minima.size(), 1u);
  EXPECT_TRUE(e.rival_minima[0].covariance_ok);
  ASSERT_EQ(e.plane_normals.size(), 2u);
  const double a0 = angleDeg(e.plane_normals[0], s.normal), a1 = angleDeg(e.plane_normals[1], s.normal);
  EXPECT_LT(std::min(a0, a1), 1e-3) << a0 << " " << a1;  // one of them is the truth
  EXPECT_GT(angleDeg(e.plane_normals[0], e.plane_normals[1]), 5.0);  // and they are two planes
  // The true one's pose is the truth; both explain the images exactly.
  const auto& truth = a0 < a1 ? e.bundle : e.rival_minima[0];
  EXPECT_LT((truth.d - s.d.normalized()).norm(), 1e-6);
  EXPECT_LT(std::abs(e.bundle.final_cost - e.rival_minima[0].final_cost), 1e-8);
}

// A view where the other decompositions put points behind a camera: one kept, the others removed with
// their reason.
TEST(PlanarAmbiguity, VisibilityRemovesTheOtherDecomposition) {
  const PlaneScene s = planeScene(0, 0.25, Eigen::Vector3d(0.3, 0.05, 0.1), 20);
  ASSERT_EQ(decompositionsInFront(s), 1);
  const TwoViewEstimate e = estimateTwoView(s.camera, s.p0, s.p1, ScaleSource::robotMotion(s.d.norm()));
  ASSERT_TRUE(e.ok()) << e.status.message;
  EXPECT_TRUE(e.planar);
  EXPECT_TRUE(e.rival_minima.empty());
  ASSERT_EQ(e.plane_normals.size(), 1u);
  EXPECT_LT(angleDeg(e.plane_normals[0], s.normal), 1e-3);
  EXPECT_LT((e.bundle.d - s.d.normalized()).norm(), 1e-6);
}

// A view where no decomposition of the least-squares homography puts every point in front (the linear route
// fails): the bundle adjustment from the other starts (decompositions, essential candidates, rotation search)
// finds the truth, and the estimate says the linear route was passed over.
TEST(PlanarAmbiguity, ALinearRouteWithNoDecompositionInFrontFallsBackToTheOtherStarts) {
  const PlaneScene s = planeScene(63, 0.25, Eigen::Vector3d(0.5, 0.1, 0.3), 5);
  ASSERT_EQ(decompositionsInFront(s), 0);
  const auto linear = uvs::geometry::estimateRelativePose(s.m0, s.m1);
  ASSERT_FALSE(linear.ok());
  EXPECT_NE(linear.status().message.find("no homography decomposition puts every point in front"), std::string::npos);
  const TwoViewEstimate e = estimateTwoView(s.camera, s.p0, s.p1, ScaleSource::robotMotion(s.d.norm()));
  ASSERT_TRUE(e.ok()) << e.status.message;
  EXPECT_LT((e.bundle.d - s.d.normalized()).norm(), 1e-6);
  EXPECT_LT(Eigen::AngleAxisd(e.bundle.R.transpose() * s.R).angle(), 1e-6);
  bool said = false;
  for (const auto& r : e.removed) said = said || r.find("the linear route") != std::string::npos;
  EXPECT_TRUE(said);
}

// A plan that is safe under one decomposition and not under the other: an obstacle around where the camera
// would end if the rival were the truth (it ends where the goal image is seen). Declined, the message naming
// the ambiguity and a hypothesis of the rival's region; with the normal stated, the rival is removed and the
// same obstacle, away from the kept minimum's path, does not stop the plan.
TEST(PlanarAmbiguity, APlanSafeUnderOneDecompositionOnlyIsDeclined) {
  const PlaneScene s = planeScene(20, 0.25, Eigen::Vector3d(-0.22, 0, 0.6), 20);
  TwoViewPlannerOptions options;
  options.uncertainty.focal_sigma_rel = 0.0;
  options.uncertainty.principal_sigma_px = 0.0;
  const TwoViewEstimate e = estimateTwoView(s.camera, s.p0, s.p1, ScaleSource::robotMotion(s.d.norm()), options);
  ASSERT_TRUE(e.ok() && e.rival_minima.size() == 1) << e.status.message;
  const Eigen::Vector3d best_goal = e.bundle.d * e.scale, rival_goal = e.rival_minima[0].d * e.scale;
  const double gap = (best_goal - rival_goal).norm();
  ASSERT_GT(gap, 0.1);  // m: the two truths end the motion apart
  TwoViewPlanConstraints constraints;
  constraints.obstacles.push_back({rival_goal, 0.3 * gap});
  const TwoViewPlan plan = planFromEstimate(e, constraints, options);
  ASSERT_TRUE(plan.plan.feasible) << plan.status.message;  // the best's own path is clear of it
  EXPECT_TRUE(plan.declined()) << plan.status.message;
  EXPECT_NE(plan.status.message.find("2 planes explain the images"), std::string::npos) << plan.status.message;
  EXPECT_NE(plan.status.message.find("under 'rival minimum 1: "), std::string::npos) << plan.status.message;
  // The normal stated: the minimum nearest it is kept, the other removed with the reason.
  TwoViewPlannerOptions told = options;
  told.plane_normal_known = true;
  told.two_view.plane_normal_prior = s.normal;
  const TwoViewEstimate k = estimateTwoView(s.camera, s.p0, s.p1, ScaleSource::robotMotion(s.d.norm()), told);
  ASSERT_TRUE(k.ok()) << k.status.message;
  EXPECT_TRUE(k.rival_minima.empty());
  ASSERT_EQ(k.plane_normals.size(), 1u);
  EXPECT_LT(angleDeg(k.plane_normals[0], s.normal), 1e-3);
  bool said = false;
  for (const auto& r : k.removed) said = said || r.find("stated") != std::string::npos;
  EXPECT_TRUE(said);
  TwoViewPlanConstraints away;  // the same obstacle, now around the removed minimum's goal
  away.obstacles.push_back({(k.bundle.d - s.d.normalized()).norm() < 1e-6 ? rival_goal : best_goal, 0.3 * gap});
  const TwoViewPlan kept = planFromEstimate(k, away, told);
  EXPECT_TRUE(kept.planned()) << kept.status.message;
}

// The points of a scene in a frame of the object's own (any rigid motion away from c0): the known model.
Eigen::Matrix3Xd objectModel(const Eigen::Matrix3Xd& points) {
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  return (Q * points).colwise() + Eigen::Vector3d(0.3, -0.2, 1.5);
}

// The same two views with the object known (the main job's default for scale: known): the model bundle
// adjustment fits the true decomposition exactly; the other one cannot place the rigid board to explain both
// images (the perspective the model predicts differs), its cost beyond the 12-dof test: removed, said why.
// The region is the model's (12 pose dofs and 4 intrinsics) and its centre is the estimate's scene.
TEST(PlanarAmbiguity, TheObjectsModelRulesOutTheOtherDecomposition) {
  const PlaneScene s = planeScene(20, 0.25, Eigen::Vector3d(-0.22, 0, 0.6), 20);
  ASSERT_EQ(decompositionsInFront(s), 2);
  TwoViewPlannerOptions options;
  const TwoViewEstimate e = estimateTwoView(s.camera, s.p0, s.p1, ScaleSource::knownObject(objectModel(s.points)), options);
  ASSERT_TRUE(e.ok()) << e.status.message;
  ASSERT_TRUE(e.model.has_value());
  EXPECT_TRUE(e.planar);
  EXPECT_TRUE(e.rival_minima.empty());
  EXPECT_LT(Eigen::AngleAxisd(e.model->R.transpose() * s.R).angle(), 1e-7);
  EXPECT_LT((e.model->t - s.d).norm(), 1e-7);  // metric: the model's units
  EXPECT_LT((e.problem.points - s.points).norm(), 1e-6);
  bool said = false;
  std::string removed;
  for (const auto& r : e.removed) {
    removed += r + "\n";
    said = said || r.find("with the object's model it is no minimum") != std::string::npos ||
           r.find("a model fit") != std::string::npos;
  }
  EXPECT_TRUE(said) << removed;
  ASSERT_EQ(regionDimensionsOf(e, options), 16);
  const auto centre = sceneInRegion(e, options, Eigen::VectorXd::Zero(16));
  ASSERT_TRUE(centre.has_value());
  EXPECT_LT((centre->points - e.problem.points).norm(), 1e-9);
  EXPECT_LT((centre->d_goal - e.problem.d_goal).norm(), 1e-9);
}

// A small board far away (weak perspective): the model cannot tell the two decompositions apart either;
// both kept, each with its own 12-dof covariance, one of them the truth.
TEST(PlanarAmbiguity, UnderWeakPerspectiveTheModelKeepsBoth) {
  const PlaneScene s = planeScene(20, 0.03, Eigen::Vector3d(-0.22, 0, 0.6), 20);
  ASSERT_EQ(decompositionsInFront(s), 2);
  const TwoViewEstimate e = estimateTwoView(s.camera, s.p0, s.p1, ScaleSource::knownObject(objectModel(s.points)));
  ASSERT_TRUE(e.ok()) << e.status.message;
  ASSERT_TRUE(e.model.has_value());
  ASSERT_EQ(e.rival_minima.size(), 1u);
  ASSERT_EQ(e.model_rivals.size(), 1u);
  EXPECT_TRUE(e.model_rivals[0].covariance_ok);
  const bool best_true = (e.model->t - s.d).norm() < 1e-6, rival_true = (e.model_rivals[0].t - s.d).norm() < 1e-6;
  EXPECT_TRUE(best_true != rival_true);
  EXPECT_GT(angleDeg(e.plane_normals[0], e.plane_normals[1]), 5.0);
}

}  // namespace
