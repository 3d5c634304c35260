// Points beyond 90 deg from the camera's axis (a wide fisheye): the view cone's margin (Planner.h) is the
// distance to the cone, with the gradient of finite differences; and a Double Sphere camera that sees part of
// a scene behind its image plane is estimated and planned with those points, the plan keeping the true scene
// in view of the true camera.
#include "uvs/camera/DoubleSphereCamera.h"
#include "uvs/planning/TwoViewPlanner.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

namespace {

using namespace uvs::planning;

// The distance from X to the cone's surface by brute force: in X's azimuthal half-plane (where the nearest
// surface point lies, by the cone's symmetry) the nearest point of the ray t (sin a, cos a), t >= 0.
double bruteConeDistance(const Eigen::Vector3d& X, double a) {
  const Eigen::Vector2d q(std::hypot(X.x(), X.y()), X.z()), u(std::sin(a), std::cos(a));
  double best = q.norm();
  for (int k = 0; k <= 200000; ++k) best = std::min(best, (q - (4.0 * k / 200000) * u).norm());
  const double theta = std::atan2(q.x(), q.y());
  return theta < a ? best : -best;
}

TEST(ViewCone, TheMarginIsTheDistanceToTheConeWithTheGradientOfFiniteDifferences) {
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double a : {kFrontCone, 1.9, 2.3, 2.8, double(EIGEN_PI)}) {
    for (int k = 0; k < 40; ++k) {
      const Eigen::Vector3d X(u(g), u(g), u(g));
      Eigen::RowVector3d grad;
      const double m = viewConeMargin(X, a, &grad);
      if (a == kFrontCone) {
        EXPECT_EQ(m, X.z());  // the paper's depth, bit for bit
      }
      EXPECT_NEAR(m, bruteConeDistance(X, a), 2e-5) << "a = " << a << ", X = " << X.transpose();
      for (int j = 0; j < 3; ++j) {
        const double h = 1e-6;
        Eigen::Vector3d Xp = X, Xm = X;
        Xp(j) += h;
        Xm(j) -= h;
        EXPECT_NEAR(grad(j), (viewConeMargin(Xp, a) - viewConeMargin(Xm, a)) / (2 * h), 1e-6) << a << " " << j;
      }
    }
  }
  // Directly behind the camera: outside every cone narrower than pi.
  EXPECT_LT(viewConeMargin(Eigen::Vector3d(0.01, 0.0, -1.0), 2.8), 0.0);
}

// A Double Sphere fisheye (its image circle reaches its 122 deg domain inside the image sideways, 97 deg at
// the top and bottom borders) looking ahead at a scene
// that reaches 107 deg off its axis to the side; the goal camera is turned 45 deg towards it.
struct WideScene {
  uvs::camera::DoubleSphereCamera camera{150, 150, 400, 300, -0.2, 0.6, 800, 600};
  Eigen::Matrix3Xd points;  // c0, metres
  Eigen::Matrix3d R = Eigen::AngleAxisd(45.0 * EIGEN_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Eigen::Vector3d d{0.15, 0.0, 0.05};
  Eigen::Matrix2Xd p0, p1;
  int behind_start = 0;

  explicit WideScene(double noise_px, std::uint64_t seed) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::normal_distribution<double> noise(0.0, noise_px);
    const int n = 20;
    points.resize(3, n);
    p0.resize(2, n);
    p1.resize(2, n);
    for (int i = 0; i < n; ++i) {
      // 63-107 deg off the start axis towards +X, +-25 deg up and down, 0.6-1.0 m away.
      const double theta = (85.0 + 22.0 * u(g)) * EIGEN_PI / 180, phi = 25.0 * u(g) * EIGEN_PI / 180;
      const double r = 0.8 + 0.2 * u(g);
      points.col(i) = r * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(phi), std::cos(theta) * std::cos(phi));
      if (points(2, i) < 0) ++behind_start;
      Eigen::Vector2d a, b;
      EXPECT_TRUE(camera.project(points.col(i), a) && camera.isInsideImage(a)) << i;
      EXPECT_TRUE(camera.project(R.transpose() * (points.col(i) - d), b) && camera.isInsideImage(b)) << i;
      p0.col(i) = a + Eigen::Vector2d(noise(g), noise(g));
      p1.col(i) = b + Eigen::Vector2d(noise(g), noise(g));
    }
  }
};

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / EIGEN_PI; }

TEST(WideView, ADoubleSphereFisheyeSeeingPointsBeyondNinetyDegreesEstimatesAndPlansWithThem) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const WideScene sc(0.3, seed);
    ASSERT_GE(sc.behind_start, 3) << "the scene must reach behind the start camera's image plane";
    TwoViewPlannerOptions options;
    options.pixel_sigma_px = 0.3;
    TwoViewPlanConstraints constraints;
    constraints.image_margin_px = 10.0;
    const TwoViewPlan plan =
        planFromImages(sc.camera, sc.p0, sc.p1, ScaleSource::robotMotion(sc.d.norm(), 0.01), constraints, options);
    ASSERT_TRUE(plan.estimate.status.ok()) << plan.estimate.status.message;
    EXPECT_LT(angleDeg(plan.estimate.pose.R.transpose() * sc.R), 1.0) << seed;
    EXPECT_GT(plan.problem.view_cone, kFrontCone + 0.1);
    ASSERT_EQ(plan.problem.points.cols(), sc.points.cols());  // every point used
    ASSERT_TRUE(plan.planned()) << seed << ": " << plan.status.message;
    // The truth along the plan: the true scene, seen by the true camera from the planned poses, stays
    // projectable and inside the image at every one of 400 samples of the path.
    for (int k = 0; k <= 400; ++k) {
      for (Eigen::Index i = 0; i < sc.points.cols(); ++i) {
        Eigen::Vector3d X;
        Eigen::Vector2d p;
        ASSERT_TRUE(plan.plan.path.pointInCamera(sc.points.col(i), k / 400.0, X));
        ASSERT_TRUE(sc.camera.project(X, p)) << "seed " << seed << ", point " << i + 1 << " at w = " << k / 400.0;
        EXPECT_TRUE(sc.camera.isInsideImage(p)) << "seed " << seed << ", point " << i + 1 << " at w = " << k / 400.0;
        EXPECT_GT(viewConeMargin(X, plan.problem.view_cone), 0.0);
      }
    }
  }
}

}  // namespace
