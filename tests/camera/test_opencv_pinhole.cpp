// OpenCV's pinhole model with its whole distortion (camera/OpenCvPinholeCamera.h) against OpenCV itself:
// projection against cv::projectPoints and lifting against cv::undistortPoints (iterated to convergence),
// on OpenCV's own sample calibration (samples/data/left_intrinsics.yml: k1 k2 p1 p2 k3) and on a rational
// model with thin-prism terms; the Jacobian against central differences; the polynomial's fold (projection
// and lifting refused beyond it, never NaN).
#include "uvs/camera/CameraFactory.h"
#include "uvs/camera/OpenCvPinholeCamera.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <random>
#include <vector>

namespace {

using uvs::camera::OpenCvDistortion;
using uvs::camera::OpenCvPinholeCamera;
using Eigen::Vector2d;
using Eigen::Vector3d;

// OpenCV's sample calibration of its left stereo camera (opencv-doc, samples/data/left_intrinsics.yml).
OpenCvPinholeCamera leftCamera() {
  return {535.91573396163199, 535.91573396163199, 342.28315473308373, 235.57082909788173,
          OpenCvDistortion::fromVector({-0.26637260909660682, -0.038588898922304653, 0.0017831947042852964,
                                        -0.00028122100441115472, 0.23839153080878486}),
          640, 480};
}
// A wide-angle lens in the rational model with thin-prism terms (values of the size such calibrations give).
OpenCvPinholeCamera rationalCamera() {
  return {410.0, 405.0, 322.0, 241.0,
          OpenCvDistortion::fromVector({0.61, -0.12, 8e-4, -5e-4, 0.021, 0.93, 0.08, 0.012, 1.2e-3, -2e-4, -9e-4, 1e-4}),
          640, 480};
}

std::vector<double> coefficients(const OpenCvPinholeCamera& cam) {
  const auto a = cam.distortion().asArray();
  return {a.begin(), a.end()};
}

cv::Matx33d cameraMatrix(const OpenCvPinholeCamera& cam) {
  return {cam.fx(), 0, cam.cx(), 0, cam.fy(), cam.cy(), 0, 0, 1};
}

// Points in front of the camera spread over the model's domain (incidence up to 95 % of its radius).
std::vector<Vector3d> pointsInDomain(const OpenCvPinholeCamera& cam, int n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const double r_max = std::min(cam.maxRadius(), 1.2);
  std::vector<Vector3d> out;
  while (static_cast<int>(out.size()) < n) {
    const double r = 0.95 * r_max * std::sqrt(u(g)), a = 6.283185307179586 * u(g), z = 0.3 + 3 * u(g);
    const Vector3d X(r * std::cos(a) * z, r * std::sin(a) * z, z);
    Vector2d p;
    if (cam.project(X, p)) out.push_back(X);
  }
  return out;
}

TEST(OpenCvPinholeCamera, ProjectionEqualsCvProjectPoints) {
  for (const OpenCvPinholeCamera& cam : {leftCamera(), rationalCamera()}) {
    const auto points = pointsInDomain(cam, 2000, 5);
    std::vector<cv::Point3d> object;
    for (const auto& X : points) object.emplace_back(X.x(), X.y(), X.z());
    std::vector<cv::Point2d> image;
    cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cameraMatrix(cam), coefficients(cam), image);
    double worst = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      Vector2d p;
      ASSERT_TRUE(cam.project(points[i], p));
      worst = std::max(worst, (p - Vector2d(image[i].x, image[i].y)).norm());
    }
    EXPECT_LT(worst, 1e-9) << cam.distortion().k4;
  }
}

// cv::undistortPoints iterated until its reprojection error is below 1e-13 px: the rays of the pixels
// across the whole image agree within 1e-9 (their normalised coordinates).
TEST(OpenCvPinholeCamera, LiftingEqualsCvUndistortPoints) {
  for (const OpenCvPinholeCamera& cam : {leftCamera(), rationalCamera()}) {
    std::vector<cv::Point2d> pixels;
    for (int v = 0; v <= 480; v += 16)
      for (int u = 0; u <= 640; u += 16) pixels.emplace_back(u, v);
    std::vector<cv::Point2d> rays;
    cv::undistortPoints(pixels, rays, cameraMatrix(cam), coefficients(cam), cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 2000, 1e-13));
    int lifted = 0;
    double worst = 0;
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      Vector3d s;
      if (!cam.lift(Vector2d(pixels[i].x, pixels[i].y), s)) continue;
      ++lifted;
      worst = std::max(worst, (Vector2d(s.x() / s.z(), s.y() / s.z()) - Vector2d(rays[i].x, rays[i].y)).norm());
    }
    EXPECT_EQ(lifted, static_cast<int>(pixels.size())) << "every pixel of the image lifts";
    EXPECT_LT(worst, 1e-9);
  }
}

TEST(OpenCvPinholeCamera, JacobianMatchesCentralDifferencesAndLiftRoundTrips) {
  for (const OpenCvPinholeCamera& cam : {leftCamera(), rationalCamera()}) {
    for (const Vector3d& X : pointsInDomain(cam, 300, 9)) {
      Vector2d p;
      OpenCvPinholeCamera::Matrix23 J;
      ASSERT_TRUE(cam.project(X, p, &J));
      OpenCvPinholeCamera::Matrix23 Jn;
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-6 * std::max(1.0, std::abs(X(k)));
        Vector3d a = X, b = X;
        a(k) += h;
        b(k) -= h;
        Vector2d pa, pb;
        ASSERT_TRUE(cam.project(a, pa) && cam.project(b, pb));
        Jn.col(k) = (pa - pb) / (2 * h);
      }
      EXPECT_LT((J - Jn).norm(), 1e-6 * (1 + J.norm()));
      Vector3d s;
      OpenCvPinholeCamera::Matrix32 ds;
      ASSERT_TRUE(cam.lift(p, s, &ds));
      EXPECT_LT((s - X.normalized()).norm(), 1e-11);
    }
  }
}

// k1 = -0.5 alone: r (1 − 0.5 r²) stops increasing at r² = 2/3. Beyond, projection and lifting refuse.
TEST(OpenCvPinholeCamera, TheFoldBoundsBothDomains) {
  const OpenCvPinholeCamera cam(400, 400, 320, 240, OpenCvDistortion::fromVector({-0.5, 0, 0, 0, 0}), 640, 480);
  EXPECT_NEAR(cam.maxRadius(), std::sqrt(2.0 / 3.0), 1e-9);
  EXPECT_NEAR(cam.maxIncidence(), std::atan(std::sqrt(2.0 / 3.0)), 1e-9);
  Vector2d p(-1, -1);
  EXPECT_FALSE(cam.project(Vector3d(0.9, 0, 1), p));
  EXPECT_EQ(p, Vector2d(-1, -1));
  ASSERT_TRUE(cam.project(Vector3d(0.8, 0, 1), p));
  // The pixel of the fold's image radius and one just beyond: the first lifts, the second does not.
  const double rd_max = std::sqrt(2.0 / 3.0) * (1 - 0.5 * 2.0 / 3.0);
  Vector3d s(7, 7, 7);
  EXPECT_TRUE(cam.lift(Vector2d(320 + 400 * rd_max * 0.999, 240), s));
  s = Vector3d(7, 7, 7);
  EXPECT_FALSE(cam.lift(Vector2d(320 + 400 * rd_max * 1.01, 240), s));
  EXPECT_EQ(s, Vector3d(7, 7, 7));
  // Behind the camera and non-finite: refused.
  EXPECT_FALSE(cam.project(Vector3d(0, 0, -1), p));
  EXPECT_FALSE(cam.project(Vector3d(NAN, 0, 1), p));
  // The left camera's polynomial never folds below 90 deg: the open half-space, like the pinhole model.
  EXPECT_EQ(leftCamera().maxIncidence(), 3.14159265358979323846 / 2);
}

// A tangential fold: p1 = 0.5 alone, det J_d = (1 + y)(1 + 3y) − x² on the y axis: negative for y in
// (−1, −1/3). Points there are refused by projection; on either side of it they project.
TEST(OpenCvPinholeCamera, TheTangentialFoldIsRefusedPointByPoint) {
  const OpenCvPinholeCamera cam(400, 400, 320, 240, OpenCvDistortion::fromVector({0, 0, 0.5, 0}), 640, 480);
  Vector2d p(-1, -1);
  EXPECT_FALSE(cam.project(Vector3d(0, -0.5, 1), p));
  EXPECT_EQ(p, Vector2d(-1, -1));
  EXPECT_TRUE(cam.project(Vector3d(0, -0.2, 1), p));
  Eigen::Matrix2d J;
  cam.distortion().apply(Eigen::Vector2d(0, -0.5), &J);
  EXPECT_NEAR(J.determinant(), (1 - 0.5) * (1 - 1.5), 1e-12);
}

TEST(OpenCvPinholeCamera, BadCoefficientVectorsAreRefused) {
  EXPECT_THROW(OpenCvDistortion::fromVector({0.1, 0, 0}), std::invalid_argument);
  EXPECT_THROW(OpenCvDistortion::fromVector(std::vector<double>(6, 0.0)), std::invalid_argument);
  std::vector<double> tilted(14, 0.0);
  tilted[12] = 0.01;
  EXPECT_THROW(OpenCvDistortion::fromVector(tilted), std::invalid_argument);
  EXPECT_THROW(OpenCvDistortion::fromVector({NAN, 0, 0, 0, 0}), std::invalid_argument);
  EXPECT_NO_THROW(OpenCvDistortion::fromVector(std::vector<double>(14, 0.0)));
  // The factory builds it from its name and parameters, the same camera.
  const OpenCvPinholeCamera a = rationalCamera();
  const auto b = uvs::camera::makeCamera("opencv-pinhole", a.parameters(), 640, 480);
  EXPECT_EQ(b->model(), "opencv-pinhole");
  EXPECT_EQ((b->parameters() - a.parameters()).norm(), 0.0);
}

}  // namespace
