// uvs::servo::FeaturePointUnified: equality with vpFeaturePoint at xi = 0, use in a
// vpServo loop (also with a point behind the camera plane), selection, domain.
#include "uvs/servo/FeaturePointUnified.h"

#include <gtest/gtest.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

#include <memory>
#include <random>
#include <vector>

namespace {

using namespace uvs;

using uvs::servo::FeaturePointUnified;
using uvs::camera::UnifiedCamera;

Eigen::Vector3d transform(const vpHomogeneousMatrix& aMb, const Eigen::Vector3d& b_X) {
  const vpColVector X = aMb * vpColVector({b_X.x(), b_X.y(), b_X.z(), 1.0});
  return {X[0], X[1], X[2]};
}

TEST(FeaturePointUnified, PerspectiveCaseEqualsVispFeaturePoint) {
  const camera::UnifiedCamera cam(400, 400, 400, 300, 0.0, 800, 600);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> xy(-1.0, 1.0), z(0.2, 4.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d X(xy(rng), xy(rng), z(rng));
    servo::FeaturePointUnified s(0.0);
    ASSERT_TRUE(s.buildFrom(cam, X));
    vpFeaturePoint p;
    p.buildFrom(X.x() / X.z(), X.y() / X.z(), X.z());
    const vpMatrix Lu = s.interaction(), Lp = p.interaction();
    ASSERT_EQ(Lu.getRows(), 2u);
    for (unsigned r = 0; r < 2; ++r)
      for (unsigned c = 0; c < 6; ++c) EXPECT_NEAR(Lu[r][c], Lp[r][c], 1e-12 * (1.0 + std::abs(Lp[r][c])));
    EXPECT_NEAR(s.x(), p.get_x(), 1e-15);
    EXPECT_NEAR(s.y(), p.get_y(), 1e-15);
  }
}

TEST(FeaturePointUnified, SelectionAndDuplicate) {
  servo::FeaturePointUnified s(1.0, Eigen::Vector2d(0.2, -0.1), 2.0);
  const vpMatrix Lx = s.interaction(servo::FeaturePointUnified::selectX());
  const vpMatrix Ly = s.interaction(servo::FeaturePointUnified::selectY());
  const vpMatrix L = s.interaction();
  ASSERT_EQ(Lx.getRows(), 1u);
  ASSERT_EQ(Ly.getRows(), 1u);
  for (unsigned c = 0; c < 6; ++c) {
    EXPECT_EQ(Lx[0][c], L[0][c]);
    EXPECT_EQ(Ly[0][c], L[1][c]);
  }
  std::unique_ptr<vpBasicFeature> copy(s.duplicate());
  auto* d = dynamic_cast<servo::FeaturePointUnified*>(copy.get());
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->x(), 0.2);
  EXPECT_EQ(d->rho(), 2.0);
  EXPECT_EQ(d->xi(), 1.0);
  const vpColVector e = s.error(servo::FeaturePointUnified(1.0, Eigen::Vector2d(0.1, 0.1), 1.0));
  EXPECT_NEAR(e[0], 0.1, 1e-15);
  EXPECT_NEAR(e[1], -0.2, 1e-15);
}

TEST(FeaturePointUnified, InvalidInputIsRejected) {
  EXPECT_THROW(servo::FeaturePointUnified(-1.0), std::invalid_argument);
  EXPECT_THROW(servo::FeaturePointUnified(1.0, Eigen::Vector2d(0, 0), 0.0), std::invalid_argument);
  EXPECT_THROW(servo::FeaturePointUnified(1.0, Eigen::Vector2d(NAN, 0), 1.0), std::invalid_argument);
  const camera::UnifiedCamera cam(400, 400, 400, 300, 1.5, 800, 600);
  servo::FeaturePointUnified s(1.5, Eigen::Vector2d(0.1, 0.2), 1.0);
  EXPECT_FALSE(s.buildFrom(cam, Eigen::Vector3d(0, 0, -1)));        // not projectable
  EXPECT_FALSE(s.buildFrom(cam, Eigen::Vector2d(5000.0, 300), 1.0)); // outside the liftable disc
  EXPECT_FALSE(s.buildFrom(cam, Eigen::Vector2d(400.0, 300), -1.0));
  EXPECT_EQ(s.x(), 0.1);
  EXPECT_EQ(s.y(), 0.2);
  servo::FeaturePointUnified far(1.5, Eigen::Vector2d(3.0, 0.0), 1.0);  // set() accepts it; interaction cannot
  EXPECT_ANY_THROW(far.interaction());
}

// Runs a vpServo loop with the unified features; returns the final error norm.
double servoLoop(const camera::UnifiedCamera& cam, const std::vector<Eigen::Vector3d>& w_X, const vpHomogeneousMatrix& wMc0,
                 const vpHomogeneousMatrix& wMcd, int iterations, double* min_depth) {
  const std::size_t n = w_X.size();
  std::vector<servo::FeaturePointUnified> s(n, servo::FeaturePointUnified(cam.xi())), sd(n, servo::FeaturePointUnified(cam.xi()));
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(0.8);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_TRUE(sd[i].buildFrom(cam, transform(wMcd.inverse(), w_X[i])));
    EXPECT_TRUE(s[i].buildFrom(cam, transform(wMc0.inverse(), w_X[i])));
    task.addFeature(s[i], sd[i]);
  }
  vpSimulatorCamera robot;
  robot.setSamplingTime(0.05);
  robot.setMaxTranslationVelocity(100.0);
  robot.setMaxRotationVelocity(100.0);
  robot.setPosition(wMc0);
  *min_depth = 1e9;
  for (int k = 0; k < iterations; ++k) {
    const vpHomogeneousMatrix cMw = robot.getPosition().inverse();
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d c_X = transform(cMw, w_X[i]);
      *min_depth = std::min(*min_depth, c_X.z());
      EXPECT_TRUE(s[i].buildFrom(cam, c_X));
    }
    robot.setVelocity(vpRobot::CAMERA_FRAME, task.computeControlLaw());
  }
  return task.getError().frobeniusNorm();
}

TEST(FeaturePointUnified, ConvergesInAVpServoLoop) {
  const camera::UnifiedCamera cam(400, 400, 400, 300, 1.0, 800, 600);
  const std::vector<Eigen::Vector3d> w_X = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}, {0, 0, -0.1}};
  const vpHomogeneousMatrix wMcd(0, 0, -0.5, 0, 0, 0);
  const vpHomogeneousMatrix wMc0(0.2, -0.1, -0.8, vpMath::rad(10), vpMath::rad(-40), vpMath::rad(30));
  double min_depth = 0.0;
  const double final_error = servoLoop(cam, w_X, wMc0, wMcd, 400, &min_depth);
  EXPECT_LT(final_error, 1e-6);
}

TEST(FeaturePointUnified, ConvergesWithAPointBehindTheCameraPlane) {
  // Start rotated 100 deg: one point is behind the camera plane (Z < 0), which
  // vpFeaturePoint rejects; the fisheye model still sees and servoes it.
  const camera::UnifiedCamera cam(400, 400, 400, 300, 1.0, 800, 600);
  const std::vector<Eigen::Vector3d> w_X = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}};
  const vpHomogeneousMatrix wMcd(0, 0, -0.5, 0, 0, 0);
  const vpHomogeneousMatrix wMc0(0.0, 0.0, -0.5, 0, vpMath::rad(-100), 0);
  bool some_behind = false;
  for (const auto& X : w_X) some_behind |= transform(wMc0.inverse(), X).z() < 0.0;
  ASSERT_TRUE(some_behind);
  vpFeaturePoint p;
  const Eigen::Vector3d behind = transform(wMc0.inverse(), w_X[1]).z() < 0 ? transform(wMc0.inverse(), w_X[1])
                                                                          : transform(wMc0.inverse(), w_X[0]);
  EXPECT_ANY_THROW({
    p.buildFrom(behind.x() / behind.z(), behind.y() / behind.z(), behind.z());
    p.interaction();
  });

  double min_depth = 0.0;
  const double final_error = servoLoop(cam, w_X, wMc0, wMcd, 600, &min_depth);
  EXPECT_LT(min_depth, 0.0);
  EXPECT_LT(final_error, 1e-6);
}

}  // namespace
