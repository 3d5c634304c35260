// The central camera interface and its models, each against an independent implementation: Kannala-Brandt
// against OpenCV's cv::fisheye in front of the image plane (and the equations written out beyond it), Mei's
// model against cv::omnidir, the Double Sphere and the Enhanced Unified model against constructions from
// the unified model (the DS is the unified model applied after a shift on a first sphere, the EUCM the
// unified model of a point scaled by sqrt(beta)); lift-project round trips, both Jacobians against finite
// differences, and the domains' edges (false, never NaN); the pinhole model against cv::projectPoints, and
// every model rebuilt by the one factory from its name and parameters.
#include "uvs/camera/CameraModels.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <opencv2/calib3d.hpp>
#include <opencv2/ccalib/omnidir.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <random>
#include <vector>

namespace {

using namespace uvs::camera;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

// Published calibrations (parameter values): TUM VI 512 x 512 fisheye in the Kannala-Brandt, Double Sphere
// and EUCM models (basalt's test cameras, Usenko et al. 2018), EuRoC in the EUCM.
KannalaBrandtCamera tumKb() {
  return {190.97847715128717, 190.9733070521226, 254.93170605935475, 256.8974428996504,
          Eigen::Vector4d(0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202, 0.00020293673591811182),
          512, 512};
}
DoubleSphereCamera tumDs() {
  return {158.28600034966977, 158.2743455478755, 254.96116578191653, 256.8894218032305, -0.17213086034353243,
          0.5931177593944744, 512, 512};
}
EnhancedUnifiedCamera tumEucm() {
  return {191.14799816648748, 191.13150946585135, 254.95857715233118, 256.8815466235898, 0.6291060871161842,
          1.0418067403139693, 512, 512};
}
UnifiedRadTanCamera mei() {
  return UnifiedRadTanCamera(UnifiedCamera(560, 555, 640, 480, 1.1, 1280, 960), RadTanDistortion{-0.28, 0.07, 1e-4, -2e-4},
                             0.3);
}

std::vector<std::unique_ptr<CentralCamera>> allModels() {
  std::vector<std::unique_ptr<CentralCamera>> v;
  v.push_back(std::make_unique<KannalaBrandtCamera>(tumKb()));
  v.push_back(std::make_unique<DoubleSphereCamera>(tumDs()));
  v.push_back(std::make_unique<EnhancedUnifiedCamera>(tumEucm()));
  v.push_back(std::make_unique<UnifiedRadTanCamera>(mei()));
  v.push_back(std::make_unique<PinholeCamera>(520.5, 519.0, 325.1, 249.7, 640, 480));
  // OpenCV's sample calibration (samples/data/left_intrinsics.yml: k1 k2 p1 p2 k3).
  v.push_back(std::make_unique<OpenCvPinholeCamera>(
      535.916, 535.916, 342.283, 235.571, OpenCvDistortion::fromVector({-0.26637, -0.038589, 0.0017832, -0.00028122, 0.23839}),
      640, 480));
  return v;
}

// A direction at incidence up to max_deg from the axis, uniform in azimuth.
Vector3d direction(std::mt19937_64& g, double max_rad) {
  std::uniform_real_distribution<double> u(0, 1);
  const double t = max_rad * std::sqrt(u(g)), a = 2 * kPi * u(g);
  return Vector3d(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t));
}

TEST(CentralCamera, KannalaBrandtAgreesWithOpenCvFisheye) {
  const KannalaBrandtCamera cam = tumKb();
  const Eigen::VectorXd q = cam.parameters();
  std::mt19937_64 g(3);
  std::vector<cv::Point3d> object;
  std::vector<Vector3d> points;
  for (int i = 0; i < 2000; ++i) {
    const Vector3d X = direction(g, 89.0 * kPi / 180) * (0.5 + i % 7);
    points.push_back(X);
    object.emplace_back(X.x(), X.y(), X.z());
  }
  const cv::Matx33d K(q(0), 0, q(2), 0, q(1), q(3), 0, 0, 1);
  std::vector<cv::Point2d> image;
  cv::fisheye::projectPoints(object, image, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
                             cv::Vec4d(q(4), q(5), q(6), q(7)));
  for (std::size_t i = 0; i < points.size(); ++i) {
    Vector2d p;
    ASSERT_TRUE(cam.project(points[i], p));
    EXPECT_NEAR(p.x(), image[i].x, 1e-9);
    EXPECT_NEAR(p.y(), image[i].y, 1e-9);
  }
  // Beyond the image plane (cv::fisheye divides by z first): the equations written out.
  const Vector3d X(std::sin(2.0), 0.0, std::cos(2.0));  // 115 deg
  Vector2d p;
  ASSERT_TRUE(cam.project(X, p));
  const double t = 2.0, td = t * (1 + q(4) * t * t + q(5) * std::pow(t, 4) + q(6) * std::pow(t, 6) + q(7) * std::pow(t, 8));
  EXPECT_NEAR(p.x(), q(0) * td + q(2), 1e-9);
  EXPECT_NEAR(p.y(), q(3), 1e-9);
}

// The lift's θ against bisection on θ_d(θ) = |m| (60 halvings of [0, θ_max]: an independent inverse) over
// the whole lifted domain: the TUM VI calibration (no fold up to pi) and a model that folds at 125 deg,
// where the table's one-step cells give way to iterated Newton near the fold.
TEST(CentralCamera, KannalaBrandtLiftsToTheBisectedInverseOverItsDomain) {
  const KannalaBrandtCamera folded(300, 300, 400, 300, Eigen::Vector4d(-0.07, 0.0, 0.0, 0.0), 800, 600);
  ASSERT_LT(folded.maxIncidence(), 130.0 * kPi / 180);
  for (const KannalaBrandtCamera& cam : {tumKb(), folded}) {
    const Eigen::VectorXd q = cam.parameters();
    auto thetaD = [&](double t) {
      const double t2 = t * t;
      return t * (1 + t2 * (q(4) + t2 * (q(5) + t2 * (q(6) + t2 * q(7)))));
    };
    const double td_max = thetaD(cam.maxIncidence());
    auto thetaDPrime = [&](double t) {
      const double t2 = t * t;
      return 1 + t2 * (3 * q(4) + t2 * (5 * q(5) + t2 * (7 * q(6) + t2 * 9 * q(7))));
    };
    double worst = 0.0, worst_residual = 0.0;
    for (int i = 1; i <= 20000; ++i) {
      const double td = td_max * i / 20000.0 * (1 - 1e-9), phi = 0.7 * i;
      const Vector2d p(q(0) * td * std::cos(phi) + q(2), q(1) * td * std::sin(phi) + q(3));
      Vector3d s;
      ASSERT_TRUE(cam.lift(p, s)) << "theta_d " << td;
      double lo = 0.0, hi = cam.maxIncidence();
      for (int k = 0; k < 60; ++k) (thetaD(0.5 * (lo + hi)) < td ? lo : hi) = 0.5 * (lo + hi);
      const double t = std::atan2(std::hypot(s.x(), s.y()), s.z());
      // Where θ_d' vanishes (at a fold) θ is ill-conditioned, δθ = δθ_d / θ_d': there the residual is the measure.
      if (thetaDPrime(t) > 0.01) worst = std::max(worst, std::abs(t - 0.5 * (lo + hi)));
      worst_residual = std::max(worst_residual, std::abs(thetaD(t) - td) / (1 + td));
      EXPECT_NEAR(s.norm(), 1.0, 1e-15);
    }
    EXPECT_LT(worst, 1e-13) << cam.maxIncidence();  // rounding: the bisection's own θ is as uncertain
    EXPECT_LT(worst_residual, 1e-15) << cam.maxIncidence();
  }
}

TEST(CentralCamera, UnifiedRadTanAgreesWithOpenCvOmnidir) {
  const UnifiedRadTanCamera cam = mei();
  const Eigen::VectorXd q = cam.parameters();
  std::mt19937_64 g(4);
  std::vector<cv::Vec3d> object;
  std::vector<Vector3d> points;
  for (int i = 0; i < 1000; ++i) {
    const Vector3d X = direction(g, 100.0 * kPi / 180) * 2.0;
    points.push_back(X);
    object.emplace_back(X.x(), X.y(), X.z());
  }
  const cv::Matx33d K(q(0), q(9), q(2), 0, q(1), q(3), 0, 0, 1);
  std::vector<cv::Vec2d> image;
  cv::omnidir::projectPoints(object, image, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, q(4),
                             cv::Vec4d(q(5), q(6), q(7), q(8)));
  for (std::size_t i = 0; i < points.size(); ++i) {
    Vector2d p;
    ASSERT_TRUE(cam.project(points[i], p));
    EXPECT_NEAR(p.x(), image[i][0], 1e-9);
    EXPECT_NEAR(p.y(), image[i][1], 1e-9);
  }
}

// The Double Sphere as two steps of the unified model's own construction: onto the first unit sphere,
// shifted by xi along the axis; then the unified projection with xi' = alpha / (1 - alpha) and focal
// lengths f / (1 - alpha). The EUCM: the unified projection (same xi', focal f / ((1 - alpha) sqrt beta))
// of the point with x, y scaled by sqrt(beta).
TEST(CentralCamera, DoubleSphereAndEucmAgreeWithUnifiedConstructions) {
  const DoubleSphereCamera ds = tumDs();
  const EnhancedUnifiedCamera eu = tumEucm();
  const Eigen::VectorXd a = ds.parameters(), b = eu.parameters();
  const double ga = a(5) / (1 - a(5)), gb = b(4) / (1 - b(4)), sb = std::sqrt(b(5));
  const UnifiedCamera uds(a(0) / (1 - a(5)), a(1) / (1 - a(5)), a(2), a(3), ga, 512, 512);
  const UnifiedCamera ueu(b(0) / ((1 - b(4)) * sb), b(1) / ((1 - b(4)) * sb), b(2), b(3), gb, 512, 512);
  std::mt19937_64 g(5);
  int compared = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vector3d X = direction(g, 0.98 * std::min(ds.maxIncidence(), eu.maxIncidence())) * (0.3 + i % 5);
    Vector2d p, q;
    ASSERT_TRUE(ds.project(X, p));
    ASSERT_TRUE(uds.project(X.normalized() + Vector3d(0, 0, a(4)), q));
    EXPECT_NEAR((p - q).norm(), 0.0, 1e-9);
    ASSERT_TRUE(eu.project(X, p));
    ASSERT_TRUE(ueu.project(Vector3d(sb * X.x(), sb * X.y(), X.z()), q));
    EXPECT_NEAR((p - q).norm(), 0.0, 1e-9);
    ++compared;
  }
  EXPECT_EQ(compared, 2000);
}

// Every model: lift then project returns the pixel (1e-9 px) over the image's liftable pixels, and project
// then lift returns the bearing, up to the model's largest incidence.
TEST(CentralCamera, RoundTripsOverTheDomain) {
  for (const auto& cam : allModels()) {
    int lifted = 0;
    for (int v = 0; v < cam->height(); v += 7)
      for (int u = 0; u < cam->width(); u += 7) {
        const Vector2d p(u + 0.25, v + 0.5);
        Vector3d s;
        if (!cam->lift(p, s)) continue;
        ++lifted;
        EXPECT_NEAR(s.norm(), 1.0, 1e-12);
        Vector2d q;
        ASSERT_TRUE(cam->project(s, q)) << cam->model();
        EXPECT_LT((q - p).norm(), 1e-9) << cam->model() << " at " << p.transpose();
      }
    EXPECT_GT(lifted, 1000) << cam->model();
    std::mt19937_64 g(6);
    for (int i = 0; i < 500; ++i) {
      const Vector3d s = direction(g, 0.99 * cam->maxIncidence());
      Vector2d p;
      Vector3d back;
      ASSERT_TRUE(cam->project(s * 3.0, p)) << cam->model();
      ASSERT_TRUE(cam->lift(p, back)) << cam->model() << " at " << std::acos(s.z()) * 180 / kPi << " deg";
      EXPECT_LT((back - s).norm(), 1e-9) << cam->model();
    }
  }
}

// d p / d X and d s / d p against central differences, 1e-6 relative.
TEST(CentralCamera, JacobiansAgreeWithFiniteDifferences) {
  for (const auto& cam : allModels()) {
    std::mt19937_64 g(7);
    for (int i = 0; i < 200; ++i) {
      const Vector3d X = direction(g, 0.95 * cam->maxIncidence()) * 2.0;
      Vector2d p;
      Eigen::Matrix<double, 2, 3> J;
      ASSERT_TRUE(cam->project(X, p, &J));
      Eigen::Matrix<double, 2, 3> N;
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-6;
        Vector2d a, b;
        ASSERT_TRUE(cam->project(X + h * Vector3d::Unit(k), a) && cam->project(X - h * Vector3d::Unit(k), b));
        N.col(k) = (a - b) / (2 * h);
      }
      EXPECT_LT((J - N).norm(), 1e-6 * std::max(1.0, N.norm())) << cam->model();
      Vector3d s;
      Eigen::Matrix<double, 3, 2> L;
      ASSERT_TRUE(cam->lift(p, s, &L)) << cam->model();
      Eigen::Matrix<double, 3, 2> M;
      for (int k = 0; k < 2; ++k) {
        const double h = 1e-4;
        Vector3d a, b;
        ASSERT_TRUE(cam->lift(p + h * Vector2d::Unit(k), a) && cam->lift(p - h * Vector2d::Unit(k), b));
        M.col(k) = (a - b) / (2 * h);
      }
      EXPECT_LT((L - M).norm(), 1e-6 * std::max(1e-3, M.norm())) << cam->model();
    }
  }
}

// Beyond the largest incidence nothing projects; pixels beyond the lifting domain do not lift; the origin
// and non-finite input give false; no output is NaN.
TEST(CentralCamera, TheDomainsEdgesAreExplicit) {
  for (const auto& cam : allModels()) {
    const double t = cam->maxIncidence();
    Vector2d p(-1, -1);
    if (t < kPi - 1e-3) {
      EXPECT_FALSE(cam->project(Vector3d(std::sin(t + 1e-3), 0, std::cos(t + 1e-3)), p)) << cam->model();
      EXPECT_EQ(p, Vector2d(-1, -1));
    }
    EXPECT_TRUE(cam->project(Vector3d(std::sin(t - 1e-3), 0, std::cos(t - 1e-3)), p)) << cam->model();
    EXPECT_TRUE(p.allFinite());
    EXPECT_FALSE(cam->project(Vector3d::Zero(), p)) << cam->model();
    EXPECT_FALSE(cam->project(Vector3d(0, 0, -1), p)) << cam->model();  // straight behind
    Vector3d s(9, 9, 9);
    EXPECT_FALSE(cam->lift(Vector2d(std::nan(""), 0), s));
    // A model that projects the open half-space without a fold (the pinhole camera, OpenCV's sample
    // calibration) lifts every finite pixel.
    if (cam->maxIncidence() != kPi / 2) {
      EXPECT_FALSE(cam->lift(Vector2d(1e9, 1e9), s)) << cam->model();
      EXPECT_EQ(s, Vector3d(9, 9, 9));
    }
  }
  EXPECT_THROW(KannalaBrandtCamera(0, 1, 0, 0, Eigen::Vector4d::Zero(), 10, 10), std::invalid_argument);
  EXPECT_THROW(DoubleSphereCamera(1, 1, 0, 0, 0, 1.5, 10, 10), std::invalid_argument);
  EXPECT_THROW(EnhancedUnifiedCamera(1, 1, 0, 0, 0.5, 0, 10, 10), std::invalid_argument);
}

// The TUM VI fisheye sees about 190 deg: each model of it lifts the whole border, beyond 90 deg. The pinhole
// camera's view is its image's: atan of the farthest corner, every border pixel lifted.
TEST(CentralCamera, FieldOfViewOfAPublishedFisheye) {
  const PinholeCamera pinhole(520.5, 519.0, 325.1, 249.7, 640, 480);
  const CentralCamera::FieldOfView pf = pinhole.fieldOfView();
  EXPECT_NEAR(pf.max_incidence, std::atan(std::hypot(325.1 / 520.5, 249.7 / 519.0)), 2e-3);
  EXPECT_EQ(pf.border_lifted, 1.0);
  for (const auto& cam : allModels()) {
    if (cam->model() == "unified-radtan" || cam->model() == "pinhole" || cam->model() == "opencv-pinhole") continue;
    const CentralCamera::FieldOfView f = cam->fieldOfView();
    EXPECT_GT(f.max_incidence * 180 / kPi, 90.0) << cam->model();
    EXPECT_GT(f.border_lifted, 0.5) << cam->model();
  }
}

}  // namespace

namespace {

// The point at range rho on the ray of normalised coordinates n, moved by the camera twist (v, w) for dt:
// the camera's motion is dX/dt = -v - w x X in its own frame (ViSP's convention), integrated to first order
// at both ends (central difference).
Vector2d normalisedAfter(const CentralCamera& cam, const Vector3d& X, const Eigen::Matrix<double, 6, 1>& twist, double dt) {
  const Vector3d v = twist.head<3>(), w = twist.tail<3>();
  const Vector3d Y = X + dt * (-v - w.cross(X));
  Vector2d p;
  EXPECT_TRUE(cam.project(Y, p));
  return cam.pixelToNormalized(p);
}

}  // namespace

TEST(CentralCamera, InteractionMatricesAgreeWithFiniteDifferencesOfTheMotion) {
  auto models = allModels();
  models.push_back(std::make_unique<UnifiedCamera>(560, 540, 640, 480, 1.3, 1280, 960));
  std::mt19937_64 g(11);
  std::normal_distribution<double> normal(0, 1);
  for (const auto& cam : models) {
    for (int k = 0; k < 200; ++k) {
      const Vector3d X = direction(g, 0.9 * std::min(cam->maxIncidence(), 1.5)) * (0.4 + 0.01 * k);
      Vector2d p;
      ASSERT_TRUE(cam->project(X, p)) << cam->model();
      const Vector2d n = cam->pixelToNormalized(p);
      CentralCamera::Matrix26 L;
      ASSERT_TRUE(cam->interactionMatrix(n, X.norm(), L)) << cam->model();
      Eigen::Matrix<double, 6, 1> twist;
      for (int i = 0; i < 6; ++i) twist(i) = normal(g);
      const double h = 1e-6;
      const Vector2d fd = (normalisedAfter(*cam, X, twist, h) - normalisedAfter(*cam, X, twist, -h)) / (2 * h);
      const Vector2d analytic = L * twist;
      EXPECT_LT((analytic - fd).norm(), 1e-6 * (1 + fd.norm())) << cam->model() << " at " << X.transpose();
    }
  }
  // Outside the domain: false, L untouched.
  const KannalaBrandtCamera kb = tumKb();
  CentralCamera::Matrix26 L = CentralCamera::Matrix26::Constant(7.0);
  EXPECT_FALSE(kb.interactionMatrix(Vector2d(50, 0), 1.0, L));
  EXPECT_FALSE(kb.interactionMatrix(Vector2d(0.1, 0), 0.0, L));
  EXPECT_TRUE((L.array() == 7.0).all());
}

TEST(CentralCamera, TheUnifiedModelsClosedFormsEqualTheInterfacesGenericOnes) {
  // The closed forms UnifiedCamera overrides (interaction matrix, virtual plane, image scale) against the
  // interface's own computation from project and lift, called past the override.
  std::mt19937_64 g(12);
  for (const double xi : {0.0, 0.6, 1.0, 1.7}) {
    const UnifiedCamera cam(420, 380, 400, 300, xi, 800, 600);
    for (int k = 0; k < 200; ++k) {
      const Vector3d X = direction(g, 0.95 * std::min(cam.maxIncidence(), 1.5)) * (0.3 + 0.02 * k);
      Vector2d p;
      ASSERT_TRUE(cam.project(X, p));
      const Vector2d n = cam.pixelToNormalized(p);
      CentralCamera::Matrix26 closed, generic;
      ASSERT_TRUE(cam.interactionMatrix(n, X.norm(), closed));
      ASSERT_TRUE(cam.CentralCamera::interactionMatrix(n, X.norm(), generic));
      EXPECT_LT((closed - generic).norm(), 1e-9 * (1 + closed.norm())) << "xi " << xi;
      Vector2d m_closed, m_generic;
      ASSERT_TRUE(cam.toVirtualPlane(p, m_closed));
      ASSERT_TRUE(cam.CentralCamera::toVirtualPlane(p, m_generic));
      EXPECT_LT((m_closed - m_generic).norm(), 1e-11 * (1 + m_closed.norm()));
      EXPECT_LT((m_closed - X.head<2>() / X.z()).norm(), 1e-11 * (1 + m_closed.norm()));
      Eigen::RowVector3d d_closed, d_generic;
      const double s_closed = cam.imageScale(X, &d_closed), s_generic = cam.CentralCamera::imageScale(X, &d_generic);
      // The generic scale uses each focal length along its own axis, the closed form their mean: equal for
      // a square pixel only, so compare on the camera with fx = fy too.
      const UnifiedCamera square(400, 400, 400, 300, xi, 800, 600);
      EXPECT_NEAR(square.imageScale(X), square.CentralCamera::imageScale(X), 1e-9 * s_closed);
      EXPECT_NEAR(s_closed, s_generic, 0.06 * s_closed);
      EXPECT_LT((d_closed - d_generic).norm(), 0.06 * d_closed.norm() + 1e-9);
    }
  }
}

TEST(CentralCamera, ImageScaleGradientsAgreeWithFiniteDifferences) {
  auto models = allModels();
  models.push_back(std::make_unique<UnifiedCamera>(400, 400, 400, 300, 1.0, 800, 600));
  std::mt19937_64 g(13);
  for (const auto& cam : models)
    for (int k = 0; k < 100; ++k) {
      const Vector3d X = direction(g, 0.9 * std::min(cam->maxIncidence(), 1.5)) * (0.5 + 0.01 * k);
      Eigen::RowVector3d d;
      const double s = cam->imageScale(X, &d);
      ASSERT_GT(s, 0) << cam->model();
      for (int i = 0; i < 3; ++i) {
        const double h = 1e-5;
        Vector3d a = X, b = X;
        a(i) += h;
        b(i) -= h;
        EXPECT_NEAR(d(i), (cam->imageScale(a) - cam->imageScale(b)) / (2 * h), 1e-4 * (std::abs(d(i)) + s / X.norm()))
            << cam->model();
      }
      // A disc of radius r facing the centre: its image's tangential half-width, projected, is r s.
      const Vector3d t = Vector3d(-X.y(), X.x(), 0).normalized();
      Vector2d p0, p1;
      const double r = 1e-4 * X.norm();
      ASSERT_TRUE(cam->project(X - r * t, p0) && cam->project(X + r * t, p1));
      const CentralCamera::Intrinsics K = cam->intrinsics();
      const Vector2d dn((p1.x() - p0.x()) / K.fx, (p1.y() - p0.y()) / K.fy);
      EXPECT_NEAR(0.25 * (K.fx + K.fy) * dn.norm(), r * s, 1e-6 * r * s) << cam->model();
    }
}

// The pinhole model against OpenCV's cv::projectPoints without distortion and the unified model at xi = 0.
TEST(CentralCamera, PinholeAgreesWithOpenCvAndTheUnifiedModelAtXiZero) {
  const PinholeCamera cam(520.5, 519.0, 325.1, 249.7, 640, 480);
  const UnifiedCamera unified(520.5, 519.0, 325.1, 249.7, 0.0, 640, 480);
  std::mt19937_64 g(11);
  std::vector<cv::Point3d> object;
  std::vector<Vector3d> points;
  for (int i = 0; i < 500; ++i) {
    points.push_back(direction(g, 80.0 * kPi / 180) * (0.3 + i % 5));
    object.emplace_back(points.back().x(), points.back().y(), points.back().z());
  }
  const cv::Matx33d K(520.5, 0, 325.1, 0, 519.0, 249.7, 0, 0, 1);
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, cv::Mat(), image);
  for (std::size_t i = 0; i < points.size(); ++i) {
    Vector2d p, q;
    ASSERT_TRUE(cam.project(points[i], p));
    ASSERT_TRUE(unified.project(points[i], q));
    EXPECT_LT((p - Vector2d(image[i].x, image[i].y)).norm(), 1e-9 * std::max(1.0, p.norm()));
    EXPECT_LT((p - q).norm(), 1e-9 * std::max(1.0, p.norm()));
  }
  Vector2d p;
  EXPECT_FALSE(cam.project(Vector3d(0.1, 0.0, 0.0), p));  // on the image plane's level: not in front
  EXPECT_THROW(PinholeCamera(0, 1, 0, 0, 10, 10), std::invalid_argument);
  EXPECT_THROW(PinholeCamera(1, 1, 0, std::nan(""), 10, 10), std::invalid_argument);
}

// One factory for every model: the parameter vector of any camera builds the same camera again; unknown
// names and wrong lengths are refused, naming them.
TEST(CameraFactory, EveryModelIsRebuiltFromItsNameAndParameters) {
  std::vector<std::unique_ptr<CentralCamera>> cams = allModels();
  cams.push_back(std::make_unique<UnifiedCamera>(400, 400, 400, 300, 1.0, 800, 600));
  std::vector<std::string> seen;
  for (const auto& cam : cams) {
    seen.push_back(cam->model());
    EXPECT_EQ(cameraParameterNames(cam->model()), cam->parameterNames());
    const std::unique_ptr<CentralCamera> again = makeCamera(cam->model(), cam->parameters(), cam->width(), cam->height());
    EXPECT_EQ(again->model(), cam->model());
    EXPECT_EQ(again->parameters(), cam->parameters());
    EXPECT_EQ(again->width(), cam->width());
    std::mt19937_64 g(12);
    for (int i = 0; i < 50; ++i) {
      const Vector3d X = direction(g, 0.9 * cam->maxIncidence());
      Vector2d a, b;
      ASSERT_TRUE(cam->project(X, a) && again->project(X, b));
      EXPECT_EQ(a, b) << cam->model();
    }
    const Eigen::VectorXd longer = Eigen::VectorXd::Ones(cam->parameters().size() + 1);
    try {
      makeCamera(cam->model(), longer, 100, 100);
      ADD_FAILURE() << "a wrong number of parameters was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("parameters expected"), std::string::npos) << e.what();
    }
  }
  for (const CameraModelInfo& m : cameraModels())
    EXPECT_NE(std::find(seen.begin(), seen.end(), m.name), seen.end()) << m.name << " is not tested";
  try {
    makeCamera("scaramuzza", Eigen::VectorXd::Ones(4), 100, 100);
    ADD_FAILURE() << "an unknown model was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown camera model 'scaramuzza'"), std::string::npos) << e.what();
  }
  // A value the model refuses, named by its constructor.
  Eigen::VectorXd ds(6);
  ds << 300, 300, 320, 240, 0.1, 1.5;
  EXPECT_THROW(makeCamera("double-sphere", ds, 640, 480), std::invalid_argument);
}

// d p / d (fx, fy, cx, cy) at a fixed ray against central differences of the projection through
// withIntrinsics: every model, the skewed one included.
TEST(CentralCamera, IntrinsicsJacobianMatchesFiniteDifferences) {
  std::vector<std::unique_ptr<CentralCamera>> cams = allModels();
  cams.push_back(std::make_unique<UnifiedCamera>(400, 410, 400, 300, 1.0, 800, 600));
  std::mt19937_64 g(11);
  for (const auto& cam : cams) {
    const CentralCamera::Intrinsics k = cam->intrinsics();
    for (int trial = 0; trial < 20; ++trial) {
      const Vector3d X = direction(g, 0.8 * std::min(cam->maxIncidence(), 1.4));
      Vector2d p;
      ASSERT_TRUE(cam->project(X, p)) << cam->model();
      const Eigen::Matrix<double, 2, 4> J = cam->intrinsicsJacobian(p);
      for (int j = 0; j < 4; ++j) {
        double q[4] = {k.fx, k.fy, k.cx, k.cy};
        const double h = 1e-4 * (j < 2 ? q[j] : 100.0);
        q[j] += h;
        const auto plus = cam->withIntrinsics({q[0], q[1], q[2], q[3]});
        q[j] -= 2 * h;
        const auto minus = cam->withIntrinsics({q[0], q[1], q[2], q[3]});
        Vector2d a, b;
        ASSERT_TRUE(plus->project(X, a) && minus->project(X, b));
        EXPECT_LT((J.col(j) - (a - b) / (2 * h)).norm(), 1e-6 * (1 + J.col(j).norm())) << cam->model() << " column " << j;
      }
    }
  }
}

TEST(CentralCamera, OtherIntrinsicsKeepTheModel) {
  for (const auto& cam : allModels()) {
    const CentralCamera::Intrinsics k = cam->intrinsics();
    const std::unique_ptr<CentralCamera> other = cam->withIntrinsics({1.1 * k.fx, 0.9 * k.fy, k.cx + 3, k.cy - 2});
    EXPECT_EQ(other->model(), cam->model());
    EXPECT_EQ(other->width(), cam->width());
    const Eigen::VectorXd q = cam->parameters(), r = other->parameters();
    EXPECT_DOUBLE_EQ(r(0), 1.1 * k.fx);
    EXPECT_DOUBLE_EQ(r(3), k.cy - 2);
    EXPECT_EQ((q.tail(q.size() - 4) - r.tail(r.size() - 4)).norm(), 0.0) << cam->model();
    EXPECT_THROW(cam->withIntrinsics({-1, k.fy, k.cx, k.cy}), std::invalid_argument) << cam->model();
    // The normalised coordinates of a point's image do not depend on the pinhole part (but for a skew,
    // which the normalised coordinates leave in).
    if (cam->model() == "unified-radtan") continue;
    const Vector3d X(0.2, -0.1, 1.0);
    Vector2d a, b;
    ASSERT_TRUE(cam->project(X, a) && other->project(X, b));
    EXPECT_LT((cam->pixelToNormalized(a) - other->pixelToNormalized(b)).norm(), 1e-9);
  }
}
