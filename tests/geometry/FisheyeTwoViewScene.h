#pragma once
// The two-view test scene of the geometry suites: a fisheye camera (xi = 1) seeing a small non-planar cluster
// of 15 points from two poses 70 deg apart, |d| = 1, with its noise-free pixels.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

#include "uvs/camera/UnifiedCamera.h"

namespace uvs::testing {

struct FisheyeTwoViewScene {
  camera::UnifiedCamera cam{400, 400, 400, 300, 1.0, 800, 600};
  Eigen::Matrix3Xd b;  // frame 0, |d| = 1 units
  Eigen::Matrix3d R;
  Eigen::Vector3d d;
  Eigen::Matrix2Xd p0, p1;  // noise-free pixels
  FisheyeTwoViewScene() {
    std::mt19937_64 g(5);
    std::uniform_real_distribution<double> u(-0.25, 0.25);
    const Eigen::Vector3d target(0.2, -0.1, 1.0);
    R = Eigen::AngleAxisd(70.0 * EIGEN_PI / 180, Eigen::Vector3d(0.1, 1.0, 0.2).normalized()).toRotationMatrix();
    d = target - R.col(2) * target.norm();
    const double s = 1.0 / d.norm();
    d *= s;
    const int n = 15;
    b.resize(3, n);
    p0.resize(2, n);
    p1.resize(2, n);
    for (int i = 0; i < n; ++i) {
      b.col(i) = s * (target + Eigen::Vector3d(u(g), u(g), u(g)));
      Eigen::Vector2d q0, q1;
      EXPECT_TRUE(cam.project(b.col(i), q0) && cam.project(R.transpose() * (b.col(i) - d), q1));
      p0.col(i) = q0;
      p1.col(i) = q1;
    }
  }
};

}  // namespace uvs::testing
