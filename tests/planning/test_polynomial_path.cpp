// Polynomial paths (seed eq. 14-17, 22-25, 31): boundary conditions, the
// homogeneous rotation form, the depth polynomial (settling eq. 23), the
// planned image (settling eq. 31), Jacobians, exact minima.
#include "uvs/planning/PolynomialPath.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

#include "uvs/camera/UnifiedCamera.h"
#include "uvs/planning/Planner.h"
#include "uvs/planning/Polynomial.h"

namespace {

using namespace uvs::planning;
namespace poly = uvs::planning::poly;

Eigen::Matrix3d randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

PolynomialPath randomPath(std::mt19937_64& rng, int sigma, int tau, double spread = 0.5) {
  std::normal_distribution<double> n(0.0, 1.0);
  PolynomialPath p(sigma, tau, randomRotation(rng), Eigen::Vector3d(n(rng), n(rng), n(rng)));
  Eigen::VectorXd Q(p.parameterCount());
  for (int k = 0; k < Q.size(); ++k) Q(k) = spread * n(rng);
  p.setParameters(Q);
  return p;
}

TEST(PolynomialPath, BoundaryConditionsHoldForAnyDegreesAndParameters) {
  std::mt19937_64 rng(1);
  for (int sigma = 1; sigma <= 6; ++sigma)
    for (int tau = 1; tau <= 6; ++tau)
      for (int trial = 0; trial < 5; ++trial) {
        const PolynomialPath p = randomPath(rng, sigma, tau, 2.0);
        EXPECT_LT((p.phi(0.0) - Eigen::Vector4d(0, 0, 0, 1)).norm(), 1e-15);
        EXPECT_LT((p.phi(1.0) - p.phiGoal()).norm(), 1e-13);
        EXPECT_LT(p.d(0.0).norm(), 1e-15);
        EXPECT_LT((p.d(1.0) - p.dGoal()).norm(), 1e-13);
        EXPECT_LT((p.R(0.0) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
      }
}

TEST(PolynomialPath, GoalRotationIsReached) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Matrix3d R = randomRotation(rng);
    PolynomialPath p(3, 2, R, Eigen::Vector3d(1, 2, 3));
    EXPECT_LT((p.R(1.0) - R).norm(), 1e-12);
    EXPECT_GE(p.phiGoal()(3), 0.0);  // theta in [0, pi]
  }
}

TEST(PolynomialPath, LambdaIsTheScaledRotationOfTheNormalisedQuaternion) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector4d phi(n(rng), n(rng), n(rng), n(rng));
    const Eigen::Quaterniond q(phi(3), phi(0), phi(1), phi(2));  // Eigen: (w, x, y, z)
    const Eigen::Matrix3d expected = phi.squaredNorm() * q.normalized().toRotationMatrix();
    EXPECT_LT((lambda(phi) - expected).norm(), 1e-12 * phi.squaredNorm());
  }
}

TEST(PolynomialPath, ElevatedPathIsTheSamePath) {
  std::mt19937_64 rng(4);
  const PolynomialPath p = randomPath(rng, 2, 3);
  const PolynomialPath q = p.elevated(5, 4);
  for (double w = 0; w <= 1.0; w += 0.05) {
    EXPECT_LT((p.phi(w) - q.phi(w)).norm(), 1e-13);
    EXPECT_LT((p.d(w) - q.d(w)).norm(), 1e-13);
  }
}

// The seed's eq. 23 as printed, coefficients in descending powers; `erratum` flips the sign of ũ1ᵀũ1.
poly::Poly depthSeedEq23(const PolynomialPath& p, const Eigen::Vector3d& b, bool corrected) {
  // ũ_r: row r of Ũ (descending powers), r_i: column i of [V·1 - d, -V, b]ᵀ (descending), i.e. the
  // descending coefficients of (b - d(w)).
  const int s = p.sigma(), t = p.tau();
  Eigen::MatrixXd U(4, s + 1);
  for (int r = 0; r < 4; ++r) U.row(r) = p.phiPolynomial(r).reverse().transpose();
  Eigen::MatrixXd Rm(t + 1, 3);
  for (int c = 0; c < 3; ++c) {
    poly::Poly a = -p.dPolynomial(c);
    a(0) += b(c);
    Rm.col(c) = a.reverse();
  }
  auto oslash = [&](const Eigen::MatrixXd& H) {  // sums of anti-diagonals, descending
    Eigen::RowVectorXd v = Eigen::RowVectorXd::Zero(2 * s + 1);
    for (int i = 0; i <= s; ++i)
      for (int j = 0; j <= s; ++j) v(i + j) += H(i, j);
    return v;
  };
  auto uu = [&](int a, int c) { return Eigen::MatrixXd(U.row(a).transpose() * U.row(c)); };
  const double sign = corrected ? -1.0 : 1.0;
  const Eigen::MatrixXd M = 2.0 * Rm.col(0) * oslash(uu(2, 0) + uu(3, 1)) + 2.0 * Rm.col(1) * oslash(uu(2, 1) - uu(3, 0)) +
                            Rm.col(2) * oslash(sign * uu(0, 0) - uu(1, 1) + uu(2, 2) + uu(3, 3));
  // Z(w) = [w^t .. 1] M [w^2s .. 1]ᵀ: collect ascending coefficients.
  poly::Poly c = poly::Poly::Zero(2 * s + t + 1);
  for (int i = 0; i <= t; ++i)
    for (int j = 0; j <= 2 * s; ++j) c((t - i) + (2 * s - j)) += M(i, j);
  return c;
}

TEST(PolynomialPath, DepthPolynomialMatchesDirectEvaluationAndSettlesEq23) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  int printed_wrong = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const PolynomialPath p = randomPath(rng, 1 + trial % 4, 1 + trial % 3);
    const Eigen::Vector3d b(n(rng), n(rng), 2.0 + n(rng));
    poly::Poly num, den;
    p.depthPolynomials(b, num, den);
    EXPECT_EQ(num.size(), 2 * p.sigma() + p.tau() + 1);
    const poly::Poly corrected = depthSeedEq23(p, b, true), printed = depthSeedEq23(p, b, false);
    double printed_err = 0.0;
    for (double w = 0.0; w <= 1.0; w += 0.1) {
      const Eigen::Vector4d phi = p.phi(w);
      const double direct = (lambda(phi).transpose() * (b - p.d(w))).z();
      EXPECT_NEAR(poly::evaluate(num, w), direct, 1e-10 * (1 + std::abs(direct)));
      EXPECT_NEAR(poly::evaluate(den, w), phi.squaredNorm(), 1e-12 * phi.squaredNorm());
      EXPECT_NEAR(poly::evaluate(corrected, w), direct, 1e-10 * (1 + std::abs(direct)));
      Eigen::Vector3d X;
      ASSERT_TRUE(p.pointInCamera(b, w, X));
      EXPECT_NEAR(poly::evaluate(num, w) / poly::evaluate(den, w), X.z(), 1e-10 * (1 + std::abs(X.z())));
      printed_err = std::max(printed_err, std::abs(poly::evaluate(printed, w) - direct));
    }
    if (printed_err > 1e-6) ++printed_wrong;
  }
  EXPECT_EQ(printed_wrong, 30) << "eq. 23 as printed (+ũ1ᵀũ1) should disagree with the direct depth";
}

TEST(PolynomialPath, PlannedImageNeedsThePhiNormOnTheXiTerm) {
  // Eq. 31 as printed: K Lambdaᵀ(b - d) / (e3ᵀ Lambdaᵀ(b - d) + xi |b - d|). With a non-unit phi the
  // xi-term must carry |phi|²; with it the formula equals the unified projection of X = Rᵀ(b - d).
  std::mt19937_64 rng(6);
  const uvs::camera::UnifiedCamera cam(400, 400, 400, 300, 1.0, 800, 600);
  PlanningProblem pb(cam);
  pb.points = Eigen::Matrix3Xd(3, 1);
  pb.points.col(0) << 0.1, -0.05, 0.5;
  double printed_err = 0.0, corrected_err = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    PolynomialPath p = randomPath(rng, 3, 2, 0.4);
    p = PolynomialPath(3, 2, Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d(0.1, 0, 0.1));
    Eigen::VectorXd Q = Eigen::VectorXd::Constant(p.parameterCount(), 0.3);
    p.setParameters(Q);
    for (double w = 0.1; w < 1.0; w += 0.2) {
      const Eigen::Vector3d a = pb.points.col(0) - p.d(w);
      const Eigen::Vector4d phi = p.phi(w);
      const Eigen::Vector3d Y = lambda(phi).transpose() * a;
      const Eigen::Vector2d printed = cam.normalizedToPixel(Y.head<2>() / (Y.z() + cam.xi() * a.norm()));
      const Eigen::Vector2d corrected =
          cam.normalizedToPixel(Y.head<2>() / (Y.z() + cam.xi() * phi.squaredNorm() * a.norm()));
      Eigen::Vector2d planned;
      ASSERT_TRUE(plannedPixel(pb, p, 0, w, planned));
      printed_err = std::max(printed_err, (printed - planned).norm());
      corrected_err = std::max(corrected_err, (corrected - planned).norm());
    }
  }
  EXPECT_LT(corrected_err, 1e-9);
  EXPECT_GT(printed_err, 1.0);  // pixels
}

TEST(PolynomialPath, PointJacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    PolynomialPath p = randomPath(rng, 1 + trial % 4, 1 + trial % 5);
    if (p.parameterCount() == 0) continue;
    const Eigen::Vector3d b(0.2, -0.1, 1.5);
    for (double w : {0.13, 0.5, 0.87}) {
      Eigen::Vector3d X;
      Eigen::MatrixXd J(3, p.parameterCount());
      Eigen::Ref<Eigen::MatrixXd> Jr(J);
      ASSERT_TRUE(p.pointInCamera(b, w, X, &Jr));
      const Eigen::VectorXd Q = p.parameters();
      Eigen::MatrixXd N(3, Q.size());
      const double h = 1e-6;
      for (int k = 0; k < Q.size(); ++k) {
        Eigen::VectorXd Qp = Q, Qm = Q;
        Qp(k) += h;
        Qm(k) -= h;
        Eigen::Vector3d Xp, Xm;
        p.setParameters(Qp);
        p.pointInCamera(b, w, Xp);
        p.setParameters(Qm);
        p.pointInCamera(b, w, Xm);
        N.col(k) = (Xp - Xm) / (2 * h);
      }
      p.setParameters(Q);
      EXPECT_LT((J - N).norm(), 1e-6 * std::max(1.0, J.norm()));
    }
  }
}

TEST(Polynomial, ExactMinimaAgreeWithBruteForce) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    poly::Poly p(2 + trial % 8);
    for (int k = 0; k < p.size(); ++k) p(k) = n(rng);
    poly::Poly d(3);
    d << 1.0 + std::abs(n(rng)), n(rng) * 0.3, 0.5;  // positive on [0, 1]
    double brute = 1e300, brute_r = 1e300;
    for (int j = 0; j <= 100000; ++j) {
      const double w = j / 100000.0;
      brute = std::min(brute, poly::evaluate(p, w));
      brute_r = std::min(brute_r, poly::evaluate(p, w) / poly::evaluate(d, w));
    }
    EXPECT_LE(poly::minimum(p).value, brute + 1e-12);
    EXPECT_NEAR(poly::minimum(p).value, brute, 1e-6 * (1 + std::abs(brute)));
    EXPECT_LE(poly::minimumRational(p, d).value, brute_r + 1e-12);
    EXPECT_NEAR(poly::minimumRational(p, d).value, brute_r, 1e-6 * (1 + std::abs(brute_r)));
  }
}

}  // namespace
