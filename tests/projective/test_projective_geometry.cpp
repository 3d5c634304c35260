// Projective stereo, space homographies and projective rotations (Ruf et al.,
// eq. 2-3, 6, 13-15): exact on noise-free data, invariants, round trips.
#include "uvs/projective/ProjectiveGeometry.h"

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <random>

namespace {

using namespace uvs::projective;

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

struct Rig {
  Matrix34 P0, P1;  // metric cameras K [R | t], world frame
  Eigen::Matrix3Xd X;
  Eigen::Matrix2Xd x0, x1;
};

Rig makeRig(std::mt19937_64& rng, int n = 20) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  Rig r;
  Eigen::Matrix3d K0, K1;
  K0 << 800, 0, 320, 0, 780, 240, 0, 0, 1;
  K1 << 650, 0, 330, 0, 660, 250, 0, 0, 1;
  r.P0 << K0, Eigen::Vector3d::Zero();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(-0.25, Eigen::Vector3d::UnitY()).toRotationMatrix();
  r.P1 << K1 * R, K1 * Eigen::Vector3d(-0.4, 0.02, 0.05);
  r.X.resize(3, n);
  r.x0.resize(2, n);
  r.x1.resize(2, n);
  for (int i = 0; i < n; ++i) {
    r.X.col(i) = Eigen::Vector3d(u(rng), u(rng), 2.0 + u(rng));
    r.x0.col(i) = (r.P0 * r.X.col(i).homogeneous()).hnormalized();
    r.x1.col(i) = (r.P1 * r.X.col(i).homogeneous()).hnormalized();
  }
  return r;
}

TEST(ProjectiveStereo, TriangulationReprojectsExactlyAndIsAProjectiveTransformOfTheTruth) {
  std::mt19937_64 rng(1);
  const Rig rig = makeRig(rng);
  const auto F = fundamentalMatrix(rig.x0, rig.x1);
  ASSERT_TRUE(F) << F.status().message;
  for (Eigen::Index i = 0; i < rig.X.cols(); ++i)
    EXPECT_NEAR(rig.x1.col(i).homogeneous().dot(*F * rig.x0.col(i).homogeneous()), 0.0, 1e-9);
  Matrix34 P, Pp;
  canonicalCameras(*F, P, Pp);
  EXPECT_LT((P.leftCols<3>() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  Eigen::Matrix4Xd M(4, rig.X.cols());
  for (Eigen::Index i = 0; i < rig.X.cols(); ++i) {
    M.col(i) = triangulate(P, Pp, rig.x0.col(i), rig.x1.col(i));
    Eigen::Vector2d a, b;
    ASSERT_TRUE(projectPoint(P, M.col(i), a));
    ASSERT_TRUE(projectPoint(Pp, M.col(i), b));
    EXPECT_LT((a - rig.x0.col(i)).norm(), 1e-8);
    EXPECT_LT((b - rig.x1.col(i)).norm(), 1e-8);
  }
  // One 4x4 homography maps the metric points onto the reconstruction: a projective transform.
  const Eigen::Matrix4Xd X = rig.X.colwise().homogeneous();
  const auto H = spaceHomography(M, X);
  ASSERT_TRUE(H);
  for (Eigen::Index i = 0; i < X.cols(); ++i) {
    const Vector4d y = (*H * X.col(i)).normalized(), m = M.col(i).normalized();
    EXPECT_LT(std::min((y - m).norm(), (y + m).norm()), 1e-7) << i;
  }
  const auto seven = fundamentalMatrix(rig.x0.leftCols(7), rig.x1.leftCols(7));
  EXPECT_FALSE(seven);
  EXPECT_EQ(seven.status().code, uvs::common::StatusCode::invalid_input);
}

TEST(SpaceHomography, ExactFromFivePointsAndFromMore) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Matrix4d H = Matrix4d::NullaryExpr([&] { return n(rng); });
    Eigen::Matrix4Xd B(4, 12), A(4, 12);
    for (int p = 0; p < 12; ++p) {
      B.col(p) = Vector4d(n(rng), n(rng), n(rng), 1.0 + 0.2 * n(rng));
      A.col(p) = (0.5 + std::abs(n(rng))) * (H * B.col(p));  // unknown scales
    }
    auto same = [&](const Matrix4d& G) {
      const Matrix4d a = G / G.norm(), b = H / H.norm();
      return std::min((a - b).norm(), (a + b).norm());
    };
    const auto five = spaceHomographyFivePoint(A.leftCols<5>(), B.leftCols<5>());
    ASSERT_TRUE(five);
    EXPECT_LT(same(*five), 1e-9) << trial;
    const auto lin5 = spaceHomography(A.leftCols(5), B.leftCols(5));
    ASSERT_TRUE(lin5);
    EXPECT_LT(same(*lin5), 1e-8) << trial;
    const auto many = spaceHomography(A, B);
    ASSERT_TRUE(many);
    EXPECT_LT(same(*many), 1e-9) << trial;
  }
  EXPECT_FALSE(spaceHomography(Eigen::Matrix4Xd::Random(4, 4), Eigen::Matrix4Xd::Random(4, 4)));
}

TEST(ProjectiveRotation, OperatorInvariantsAndTheRodriguesForm) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Matrix4d A = Matrix4d::NullaryExpr([&] { return n(rng); });
    const Matrix4d Hh = operatorFromFrame(A);
    EXPECT_LT((Hh * Hh * Hh + Hh).norm(), 1e-9 * (1 + Hh.norm() * Hh.norm() * Hh.norm())) << "H³ = -H";
    const Eigen::JacobiSVD<Matrix4d> svd(Hh);
    EXPECT_LT(svd.singularValues()(2), 1e-9 * svd.singularValues()(0)) << "rank 2";
    const double theta = 1.7 * n(rng);
    const Matrix4d expected = (theta * Hh).exp();  // the matrix exponential, independently
    EXPECT_LT((expRotation(Hh, theta) - expected).norm(), 1e-9 * expected.norm()) << trial;
  }
}

TEST(ProjectiveRotation, LogRecoversAngleAndOperatorFromAScaledGroupElement) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Matrix4d A = Matrix4d::Identity() + 0.3 * Matrix4d::NullaryExpr([&] { return n(rng); });
    const Matrix4d Hh = operatorFromFrame(A);
    const double theta = (trial % 2 ? -1.0 : 1.0) * (0.3 + 2.4 * std::abs(std::sin(trial + 1.0)));
    const double scale = (trial % 3 ? -1.0 : 1.0) * (0.2 + std::abs(n(rng)));
    const Matrix4d H = scale * expRotation(Hh, theta);
    const auto est = logRotation(H, theta > 0 ? 1.0 : -1.0);
    ASSERT_TRUE(est) << est.status().message;
    EXPECT_NEAR(est->theta, theta, 1e-8) << trial;
    EXPECT_LT((est->Hhat - Hh).norm(), 1e-7 * Hh.norm()) << trial;
    Matrix4d Hn = H / std::pow(std::abs(H.determinant()), 0.25);  // unit determinant ...
    if (Hn.trace() < 0) Hn = -Hn;                                    // ... and trace 2 + 2 cos(theta) >= 0
    EXPECT_LT((expRotation(est->Hhat, est->theta) - Hn).norm(), 1e-6)
        << trial;
  }
  const auto small = logRotation(expRotation(operatorFromFrame(Matrix4d::Identity()), 1e-3), 1.0);
  EXPECT_FALSE(small);
  EXPECT_NE(small.status().message.find("ill-conditioned"), std::string::npos);
}

TEST(ProjectiveRotation, JointTwistNeedsTheMinusSignOfMethodsMd) {
  // Eq. 6 prints [[w]x, [w]x c]; exp(theta T)X = c + R(X - c) needs [[w]x, -[w]x c].
  const Eigen::Vector3d w = Eigen::Vector3d(0.2, 1.0, -0.3).normalized(), c(0.3, -0.2, 1.1), X(0.5, 0.4, 0.9);
  const double theta = 0.8;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(theta, w).toRotationMatrix();
  auto act = [&](double sign) {
    Matrix4d T = Matrix4d::Zero();
    T.topLeftCorner<3, 3>() = skew(w);
    T.topRightCorner<3, 1>() = sign * skew(w) * c;
    return ((theta * T).exp() * X.homogeneous()).hnormalized().eval();
  };
  const Eigen::Vector3d expected = c + R * (X - c);
  EXPECT_LT((act(-1.0) - expected).norm(), 1e-12);
  EXPECT_GT((act(+1.0) - expected).norm(), 1e-2);
  // Conjugated to any projective frame, the twist is a projective rotation operator.
  Matrix4d T = Matrix4d::Zero();
  T.topLeftCorner<3, 3>() = skew(w);
  T.topRightCorner<3, 1>() = -skew(w) * c;
  Matrix4d Hpe = Matrix4d::Identity();
  Hpe.row(3) << 0.1, -0.2, 0.05, 1.0;
  Hpe.topLeftCorner<3, 3>() << 1.2, 0.1, 0, 0, 0.9, 0.2, 0, 0, 1.1;
  const Matrix4d Hh = Hpe.inverse() * T * Hpe;
  EXPECT_LT((Hh * Hh * Hh + Hh).norm(), 1e-12);
}

}  // namespace
