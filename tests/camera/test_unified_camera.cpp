// Tests of uvs::camera::UnifiedCamera: domains, round trips, closed forms against
// ViSP and OpenCV, Jacobians against central finite differences.
#include "uvs/camera/UnifiedCamera.h"

#include <gtest/gtest.h>
#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/core.hpp>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMeterPixelConversion.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

using namespace uvs;

using uvs::camera::UnifiedCamera;
using Eigen::Vector2d;
using Eigen::Vector3d;

const double kXis[] = {0.0, 0.5, 1.0, 1.5};

camera::UnifiedCamera paperCamera(double xi) { return {400.0, 400.0, 400.0, 300.0, xi, 800, 600}; }

// Random unit direction whose angle to the projectable cone's boundary is at
// least `clearance` (radians): Z/rho > -c + sin(clearance)-ish.
Vector3d randomDirection(std::mt19937_64& rng, double xi, double clearance) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double c = uvs::camera::unified::coneCoefficient(xi);
  const double limit = std::cos(std::acos(-c) - clearance);  // Z/rho must exceed this
  for (;;) {
    Vector3d d(n(rng), n(rng), n(rng));
    d.normalize();
    if (d.z() > limit) return d;
  }
}

class UnifiedCameraXi : public ::testing::TestWithParam<double> {};

TEST_P(UnifiedCameraXi, ProjectThenLiftRecoversTheDirection) {
  const camera::UnifiedCamera cam = paperCamera(GetParam());
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> range(0.01, 100.0);
  for (int i = 0; i < 20000; ++i) {
    const Vector3d X = randomDirection(rng, cam.xi(), 0.02) * range(rng);
    Vector2d m;
    ASSERT_TRUE(cam.projectNormalized(X, m));
    Vector3d s;
    ASSERT_TRUE(cam.liftNormalized(m, s));
    EXPECT_LT((s - X.normalized()).norm(), 1e-12) << "xi " << cam.xi() << " X " << X.transpose();
  }
}

TEST_P(UnifiedCameraXi, LiftThenProjectRecoversThePixel) {
  const camera::UnifiedCamera cam = paperCamera(GetParam());
  std::mt19937_64 rng(7);
  // Pixels over a wide area; keep the liftable ones.
  std::uniform_real_distribution<double> u(-2000.0, 2800.0), v(-2000.0, 2600.0);
  int lifted = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vector2d p(u(rng), v(rng));
    Vector3d s;
    if (!cam.lift(p, s)) continue;
    ++lifted;
    EXPECT_NEAR(s.norm(), 1.0, 1e-12);
    Vector2d q;
    ASSERT_TRUE(cam.project(s * 3.7, q));
    EXPECT_LT((q - p).norm(), 1e-12 * std::max(1.0, p.norm())) << "xi " << cam.xi();
  }
  EXPECT_GT(lifted, 300);
}

TEST_P(UnifiedCameraXi, RoundTripNearTheDomainEdge) {
  const camera::UnifiedCamera cam = paperCamera(GetParam());
  const double c = uvs::camera::unified::coneCoefficient(cam.xi());
  for (double eps : {1e-2, 1e-4, 1e-6}) {
    for (double phi = 0.0; phi < 6.28; phi += 0.5) {
      // Direction at polar angle acos(-c) - eps from +Z: just inside the cone.
      const double theta = std::acos(-c) - eps;
      const Vector3d X(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      Vector2d m;
      ASSERT_TRUE(cam.projectNormalized(X, m)) << "eps " << eps;
      Vector3d s;
      ASSERT_TRUE(cam.liftNormalized(m, s)) << "eps " << eps;
      // Conditioning degrades like 1/eps near the fold (xi > 1) or the pole (xi = 1).
      EXPECT_LT((s - X).norm(), 1e-14 / (eps * eps) + 1e-12) << "xi " << cam.xi() << " eps " << eps;
    }
  }
}

TEST_P(UnifiedCameraXi, PointsOutsideTheDomainAreInvalidAndOutputsUntouched) {
  const camera::UnifiedCamera cam = paperCamera(GetParam());
  const double c = uvs::camera::unified::coneCoefficient(cam.xi());
  Vector2d p(-7.0, -7.0);
  Eigen::Matrix<double, 2, 3> J = Eigen::Matrix<double, 2, 3>::Constant(-7.0);
  if (c < 1.0) {  // for xi = 1 the cone is everything but the back pole
    const double theta = std::acos(-c) + 1e-3;  // just outside the cone
    const Vector3d outside(std::sin(theta), 0.0, std::cos(theta));
    EXPECT_FALSE(cam.project(outside, p, &J));
    EXPECT_FALSE(cam.isProjectable(outside));
  }
  EXPECT_FALSE(cam.project(Vector3d(0.0, 0.0, -2.0), p, &J));
  EXPECT_FALSE(cam.project(Vector3d::Zero(), p));
  EXPECT_FALSE(cam.project(Vector3d(0.0, 0.0, -1.0), p));  // the back pole is never projectable
  EXPECT_FALSE(cam.project(Vector3d(NAN, 0.0, 1.0), p));
  EXPECT_EQ(p, Vector2d(-7.0, -7.0));
  EXPECT_EQ(J, (Eigen::Matrix<double, 2, 3>::Constant(-7.0)));
}

INSTANTIATE_TEST_SUITE_P(Xi, UnifiedCameraXi, ::testing::ValuesIn(kXis));

TEST(UnifiedCamera, LiftingDomainForWideFisheye) {
  const double xi = 1.5;
  const camera::UnifiedCamera cam = paperCamera(xi);
  const double r_max = 1.0 / std::sqrt(xi * xi - 1.0);
  Vector3d s(9.0, 9.0, 9.0);
  EXPECT_TRUE(cam.liftNormalized(Vector2d(r_max * (1 - 1e-9), 0.0), s));
  EXPECT_FALSE(cam.isLiftableNormalized(Vector2d(r_max * (1 + 1e-9), 0.0)));
  s = Vector3d(9.0, 9.0, 9.0);
  EXPECT_FALSE(cam.liftNormalized(Vector2d(0.0, r_max * 1.01), s));
  EXPECT_EQ(s, Vector3d(9.0, 9.0, 9.0));
  EXPECT_FALSE(cam.liftNormalized(Vector2d(NAN, 0.0), s));
  // xi <= 1: every finite point lifts.
  for (double x : {0.0, 0.5, 1.0})
    EXPECT_TRUE(paperCamera(x).liftNormalized(Vector2d(1e6, -3e5), s));
}

TEST(UnifiedCamera, PerspectiveEqualsVispExactly) {
  const camera::UnifiedCamera cam(512.3, 498.7, 321.1, 245.9, 0.0, 640, 480);
  const vpCameraParameters vcam = cam.toVisp();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> xy(-2.0, 2.0), z(0.1, 5.0);
  for (int i = 0; i < 10000; ++i) {
    const Vector3d X(xy(rng), xy(rng), z(rng));
    Vector2d p;
    ASSERT_TRUE(cam.project(X, p));
    double u = 0.0, v = 0.0;
    vpMeterPixelConversion::convertPoint(vcam, X.x() / X.z(), X.y() / X.z(), u, v);
    EXPECT_EQ(p.x(), u);
    EXPECT_EQ(p.y(), v);
  }
}

TEST(UnifiedCamera, ProjectionEqualsOpenCvOmnidir) {
  std::mt19937_64 rng(11);
  for (double xi : kXis) {
    const camera::UnifiedCamera cam = paperCamera(xi);
    std::vector<cv::Vec3d> object;
    std::vector<Vector3d> points;
    for (int i = 0; i < 2000; ++i) {
      const Vector3d X = randomDirection(rng, xi, 0.05) * 2.5;
      points.push_back(X);
      object.emplace_back(X.x(), X.y(), X.z());
    }
    const cv::Matx33d K(cam.fx(), 0, cam.cx(), 0, cam.fy(), cam.cy(), 0, 0, 1);
    std::vector<cv::Vec2d> image;
    cv::omnidir::projectPoints(object, image, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, xi,
                               cv::Vec4d(0, 0, 0, 0));
    ASSERT_EQ(image.size(), points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      Vector2d p;
      ASSERT_TRUE(cam.project(points[i], p));
      EXPECT_NEAR(p.x(), image[i][0], 1e-9) << "xi " << xi;
      EXPECT_NEAR(p.y(), image[i][1], 1e-9) << "xi " << xi;
    }
  }
}

TEST(UnifiedCamera, VirtualPlaneIsThePerspectiveProjection) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (double xi : kXis) {
    const camera::UnifiedCamera cam = paperCamera(xi);
    int in_front = 0, behind = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vector3d X(n(rng), n(rng), n(rng));
      Vector2d mbar;
      if (!cam.projectNormalized(X, mbar)) continue;
      Vector2d m(5.0, 5.0);
      const bool ok = cam.normalizedToVirtualPlane(mbar, m);
      if (X.z() > 1e-9 * X.norm()) {
        ASSERT_TRUE(ok) << "xi " << xi << " X " << X.transpose();
        ++in_front;
        const Vector2d expected(X.x() / X.z(), X.y() / X.z());
        EXPECT_LT((m - expected).norm(), 1e-12 * std::max(1.0, expected.squaredNorm())) << "xi " << xi;
        EXPECT_LT((cam.virtualPlaneToNormalized(m) - mbar).norm(), 1e-12) << "xi " << xi;
      } else if (X.z() < -1e-9 * X.norm()) {
        EXPECT_FALSE(ok) << "a point behind the camera has no virtual-plane image";
        EXPECT_EQ(m, Vector2d(5.0, 5.0));
        ++behind;
      }
    }
    EXPECT_GT(in_front, 1000);
    if (xi > 0.0) {
      EXPECT_GT(behind, 100) << "xi " << xi;
    }
  }
}

TEST(UnifiedCamera, VirtualPlaneOnTheOpticalAxisAndInPixels) {
  const camera::UnifiedCamera cam = paperCamera(1.0);
  Vector2d m(1.0, 1.0);
  ASSERT_TRUE(cam.normalizedToVirtualPlane(Vector2d::Zero(), m));
  EXPECT_EQ(m, Vector2d::Zero());
  // On an axis of the image (the seed's case split of eq. 6).
  const Vector3d X(0.0, 0.3, 0.7);
  Vector2d p_bar, p;
  ASSERT_TRUE(cam.project(X, p_bar));
  ASSERT_TRUE(cam.pixelToVirtualPixel(p_bar, p));
  EXPECT_NEAR(p.x(), 400.0, 1e-12);
  EXPECT_NEAR(p.y(), 300.0 + 400.0 * 0.3 / 0.7, 1e-10);
  EXPECT_LT((cam.virtualPixelToPixel(p) - p_bar).norm(), 1e-10);
}

// Central differences; step h, truncation error O(h²).
template <typename F>
Eigen::Matrix<double, 2, 3> numericJacobian(F f, const Vector3d& X, double h) {
  Eigen::Matrix<double, 2, 3> J;
  for (int k = 0; k < 3; ++k) {
    Vector3d a = X, b = X;
    a(k) += h;
    b(k) -= h;
    J.col(k) = (f(a) - f(b)) / (2.0 * h);
  }
  return J;
}

TEST(UnifiedCamera, ProjectionJacobiansMatchFiniteDifferences) {
  std::mt19937_64 rng(9);
  for (double xi : kXis) {
    const camera::UnifiedCamera cam = paperCamera(xi);
    for (int i = 0; i < 500; ++i) {
      const Vector3d X = randomDirection(rng, xi, 0.2) * 2.0;
      Eigen::Matrix<double, 2, 3> Jm, Jp;
      Vector2d m, p;
      ASSERT_TRUE(cam.projectNormalized(X, m, &Jm));
      ASSERT_TRUE(cam.project(X, p, &Jp));
      auto fm = [&](const Vector3d& Y) { Vector2d r; EXPECT_TRUE(cam.projectNormalized(Y, r)); return r; };
      auto fp = [&](const Vector3d& Y) { Vector2d r; EXPECT_TRUE(cam.project(Y, r)); return r; };
      const double h = 1e-5;
      EXPECT_LT((Jm - numericJacobian(fm, X, h)).norm(), 1e-7 * std::max(1.0, Jm.norm())) << "xi " << xi;
      EXPECT_LT((Jp - numericJacobian(fp, X, h)).norm(), 1e-7 * std::max(1.0, Jp.norm())) << "xi " << xi;
    }
  }
}

Eigen::Matrix3d skew(const Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

TEST(UnifiedCamera, InteractionMatrixMatchesCameraMotion) {
  // d m̄/dt under a camera twist (v, w) in the camera frame, by ViSP's own
  // exponential map: the camera moves by c0Mc1 = exp(twist h); the static
  // point is then c1_X = c1Mc0 c0_X.
  std::mt19937_64 rng(13);
  std::normal_distribution<double> n(0.0, 1.0);
  for (double xi : kXis) {
    const camera::UnifiedCamera cam = paperCamera(xi);
    for (int i = 0; i < 300; ++i) {
      const Vector3d X = randomDirection(rng, xi, 0.2) * (0.5 + std::abs(n(rng)));
      Vector2d m;
      ASSERT_TRUE(cam.projectNormalized(X, m));
      camera::UnifiedCamera::Matrix26 L;
      ASSERT_TRUE(cam.interactionMatrix(m, X.norm(), L));
      // Product form L = (dm̄/dX) [-I, [X]x].
      Eigen::Matrix<double, 2, 3> J;
      cam.projectNormalized(X, m, &J);
      camera::UnifiedCamera::Matrix26 Lp;
      Lp << -J, J * skew(X);
      EXPECT_LT((L - Lp).norm(), 1e-10 * std::max(1.0, L.norm())) << "xi " << xi;

      vpColVector twist(6);
      for (unsigned k = 0; k < 6; ++k) twist[k] = n(rng);
      auto imageAfter = [&](double h) {
        const vpHomogeneousMatrix c0Mc1 = vpExponentialMap::direct(twist, h);
        const vpHomogeneousMatrix c1Mc0 = c0Mc1.inverse();
        vpColVector Xh(4);
        Xh[0] = X.x(); Xh[1] = X.y(); Xh[2] = X.z(); Xh[3] = 1.0;
        const vpColVector Y = c1Mc0 * Xh;
        Vector2d r;
        EXPECT_TRUE(cam.projectNormalized(Vector3d(Y[0], Y[1], Y[2]), r));
        return r;
      };
      const double h = 1e-6;
      const Vector2d numeric = (imageAfter(h) - imageAfter(-h)) / (2.0 * h);
      Eigen::Matrix<double, 6, 1> tw;
      for (int k = 0; k < 6; ++k) tw(k) = twist[static_cast<unsigned>(k)];
      EXPECT_LT((L * tw - numeric).norm(), 1e-6 * std::max(1.0, numeric.norm())) << "xi " << xi;
    }
  }
}

TEST(UnifiedCamera, InteractionMatrixOutsideTheDomainIsRejected) {
  const camera::UnifiedCamera cam = paperCamera(1.5);
  camera::UnifiedCamera::Matrix26 L = camera::UnifiedCamera::Matrix26::Constant(3.0);
  EXPECT_FALSE(cam.interactionMatrix(Vector2d(10.0, 0.0), 1.0, L));  // beyond the liftable disc
  EXPECT_FALSE(cam.interactionMatrix(Vector2d(0.1, 0.0), 0.0, L));
  EXPECT_FALSE(cam.interactionMatrix(Vector2d(0.1, 0.0), -1.0, L));
  EXPECT_FALSE(cam.interactionMatrix(Vector2d(0.1, 0.0), NAN, L));
  EXPECT_EQ(L, camera::UnifiedCamera::Matrix26::Constant(3.0));
}

TEST(UnifiedCamera, InvalidParametersThrowNamingTheParameter) {
  auto message = [](auto&& make) -> std::string {
    try {
      make();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no exception";
  };
  EXPECT_NE(message([] { camera::UnifiedCamera(400, 400, 400, 300, -0.1, 800, 600); }).find("'xi'"), std::string::npos);
  EXPECT_NE(message([] { camera::UnifiedCamera(0, 400, 400, 300, 1, 800, 600); }).find("'fx'"), std::string::npos);
  EXPECT_NE(message([] { camera::UnifiedCamera(400, -1, 400, 300, 1, 800, 600); }).find("'fy'"), std::string::npos);
  EXPECT_NE(message([] { camera::UnifiedCamera(400, 400, NAN, 300, 1, 800, 600); }).find("'cx'"), std::string::npos);
  EXPECT_NE(message([] { camera::UnifiedCamera(400, 400, 400, INFINITY, 1, 800, 600); }).find("'cy'"), std::string::npos);
  EXPECT_NE(message([] { camera::UnifiedCamera(400, 400, 400, 300, NAN, 800, 600); }).find("'xi'"), std::string::npos);
  EXPECT_NE(message([] { camera::UnifiedCamera(400, 400, 400, 300, 1, 0, 600); }).find("'width'"), std::string::npos);
  EXPECT_NE(message([] { camera::UnifiedCamera(400, 400, 400, 300, 1, 800, -5); }).find("'height'"), std::string::npos);
}

TEST(UnifiedCamera, VispConversionRoundTrip) {
  const vpCameraParameters v(412.0, 390.0, 405.0, 302.0);
  const camera::UnifiedCamera cam = camera::UnifiedCamera::fromVisp(v, 1.0, 800, 600);
  EXPECT_EQ(cam.fx(), 412.0);
  EXPECT_EQ(cam.fy(), 390.0);
  EXPECT_EQ(cam.cx(), 405.0);
  EXPECT_EQ(cam.cy(), 302.0);
  const vpCameraParameters back = cam.toVisp();
  EXPECT_EQ(back.get_px(), 412.0);
  EXPECT_EQ(back.get_v0(), 302.0);
  EXPECT_EQ(cam.K()(0, 2), 405.0);
  EXPECT_EQ(cam.withXi(0.0).xi(), 0.0);
}

TEST(UnifiedCamera, VisibilityHelpers) {
  const camera::UnifiedCamera cam = paperCamera(1.0);
  EXPECT_DOUBLE_EQ(cam.imageMargin(Vector2d(400, 300)), 300.0);
  EXPECT_DOUBLE_EQ(cam.imageMargin(Vector2d(790, 300)), 10.0);
  EXPECT_DOUBLE_EQ(cam.imageMargin(Vector2d(-5, 300)), -5.0);
  EXPECT_TRUE(cam.isInsideImage(Vector2d(10, 10), 10.0));
  EXPECT_FALSE(cam.isInsideImage(Vector2d(10, 10), 10.5));
  EXPECT_FALSE(cam.isInsideImage(Vector2d(400, 601)));
  EXPECT_DOUBLE_EQ(camera::UnifiedCamera::deadZoneMargin(Vector2d(403, 304), Vector2d(400, 300), 2.0), 3.0);
  EXPECT_FALSE(camera::UnifiedCamera::isOutsideDeadZone(Vector2d(401, 300), Vector2d(400, 300), 2.0));
  EXPECT_TRUE(camera::UnifiedCamera::isInFront(Vector3d(0, 0, 1e-9)));
  EXPECT_FALSE(camera::UnifiedCamera::isInFront(Vector3d(0, 0, 0)));
  // A point 80 deg off-axis: visible to the fisheye, not to the pinhole.
  const Vector3d X(std::sin(1.4), 0.0, std::cos(1.4));
  EXPECT_TRUE(cam.isVisible(X));
  EXPECT_FALSE(cam.withXi(0.0).isVisible(X));
}

TEST(UnifiedCamera, BatchFormsEqualSinglePointForms) {
  const camera::UnifiedCamera cam = paperCamera(1.5);
  std::mt19937_64 rng(21);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix3Xd X(3, 500);
  for (int i = 0; i < X.cols(); ++i) X.col(i) = Vector3d(n(rng), n(rng), n(rng));
  Eigen::Matrix2Xd pixels;
  Eigen::Array<bool, 1, Eigen::Dynamic> valid;
  const int count = cam.projectBatch(X, pixels, valid);
  int expected = 0;
  for (int i = 0; i < X.cols(); ++i) {
    Vector2d p;
    const bool ok = cam.project(X.col(i), p);
    ASSERT_EQ(ok, valid(i));
    if (!ok) continue;
    ++expected;
    EXPECT_EQ(pixels.col(i), p);
  }
  EXPECT_EQ(count, expected);
  EXPECT_LT(count, X.cols());  // some of a Gaussian cloud are outside xi = 1.5's cone

  Eigen::Matrix3Xd S;
  Eigen::Array<bool, 1, Eigen::Dynamic> lifted;
  cam.liftBatch(pixels, S, lifted);
  for (int i = 0; i < X.cols(); ++i) {
    if (!valid(i)) continue;
    ASSERT_TRUE(lifted(i));
    EXPECT_LT((S.col(i) - X.col(i).normalized()).norm(), 1e-9);
  }
}

}  // namespace
