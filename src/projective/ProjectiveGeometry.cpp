#include "uvs/projective/ProjectiveGeometry.h"
#include "uvs/common/Skew.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <cmath>

namespace uvs::projective {

namespace {


Eigen::Matrix3d hartley2D(const Eigen::Matrix2Xd& p) {
  const Eigen::Vector2d c = p.rowwise().mean();
  const double d = (p.colwise() - c).colwise().norm().mean();
  const double s = d > 0 ? std::sqrt(2.0) / d : 1.0;
  Eigen::Matrix3d T;
  T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
  return T;
}

// Normalising transform of 4-vectors: whitening of the unit-norm points (T = S⁻¹ Uᵀ from their SVD),
// which works for finite and infinite points alike and spreads them evenly in every direction.
Matrix4d whitening(const Eigen::Matrix4Xd& P) {
  Eigen::Matrix4Xd Q = P;
  for (Eigen::Index i = 0; i < Q.cols(); ++i) Q.col(i).normalize();
  const Eigen::JacobiSVD<Eigen::Matrix4Xd> svd(Q, Eigen::ComputeFullU);
  const Vector4d s = svd.singularValues();
  if (!(s(3) > 1e-12 * s(0))) return Matrix4d::Identity();  // degenerate: let the caller detect it
  return s.cwiseInverse().asDiagonal() * svd.matrixU().transpose();
}

}  // namespace

common::Result<Eigen::Matrix3d> fundamentalMatrix(const Eigen::Matrix2Xd& x, const Eigen::Matrix2Xd& xp) {
  using common::Status;
  using common::StatusCode;
  const Eigen::Index n = x.cols();
  if (xp.cols() != n || n < 8)
    return Status::failure(StatusCode::invalid_input, "the 8-point fundamental matrix needs at least 8 correspondences (got " +
                                                          std::to_string(n) + ")");
  const Eigen::Matrix3d T = hartley2D(x), Tp = hartley2D(xp);
  Eigen::MatrixXd A(n, 9);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d a = T * x.col(i).homogeneous(), b = Tp * xp.col(i).homogeneous();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) A(i, 3 * r + c) = b(r) * a(c);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  if (!(svd.singularValues()(7) > 1e-12 * svd.singularValues()(0)))
    return Status::failure(StatusCode::degenerate, "the correspondences do not determine F (degenerate configuration)");
  const Eigen::VectorXd f = svd.matrixV().col(8);
  Eigen::Matrix3d F;
  F << f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7), f(8);
  Eigen::JacobiSVD<Eigen::Matrix3d> s2(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d sv = s2.singularValues();
  sv(2) = 0.0;
  F = Tp.transpose() * (s2.matrixU() * sv.asDiagonal() * s2.matrixV().transpose()) * T;
  return Eigen::Matrix3d(F / F.norm());
}

void canonicalCameras(const Eigen::Matrix3d& F, Matrix34& P, Matrix34& Pp) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullU);
  const Eigen::Vector3d ep = svd.matrixU().col(2);  // Fᵀ e' = 0
  P.setZero();
  P.leftCols<3>().setIdentity();
  Pp.leftCols<3>() = common::skew(ep) * F;
  Pp.col(3) = ep;
}

bool projectPoint(const Matrix34& P, const Vector4d& M, Eigen::Vector2d& x, Eigen::Matrix<double, 2, 4>* J) {
  const Eigen::Vector3d m = P * M;
  if (!(std::abs(m.z()) > 1e-12 * m.norm())) return false;
  x = m.head<2>() / m.z();
  if (J) {
    Eigen::Matrix<double, 2, 3> JG;
    JG << 1.0 / m.z(), 0.0, -m.x() / (m.z() * m.z()), 0.0, 1.0 / m.z(), -m.y() / (m.z() * m.z());
    *J = JG * P;
  }
  return true;
}

Vector4d triangulate(const Matrix34& P, const Matrix34& Pp, const Eigen::Vector2d& x, const Eigen::Vector2d& xp) {
  // DLT rows u P3 - P1, v P3 - P2 for each camera, on pixels scaled to O(1).
  const double s = 1.0 / std::max({1.0, x.cwiseAbs().maxCoeff(), xp.cwiseAbs().maxCoeff()});
  Eigen::Matrix4d A;
  A.row(0) = s * x.x() * P.row(2) - s * P.row(0);
  A.row(1) = s * x.y() * P.row(2) - s * P.row(1);
  A.row(2) = s * xp.x() * Pp.row(2) - s * Pp.row(0);
  A.row(3) = s * xp.y() * Pp.row(2) - s * Pp.row(1);
  for (int r = 0; r < 4; ++r) A.row(r).normalize();
  // Smallest eigenvector of AᵀA (the DLT null vector; the refinement below restores full accuracy).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(A.transpose() * A);
  Vector4d M = eig.eigenvectors().col(0);
  // Gauss-Newton on the reprojection error, in the 3-dimensional complement of M.
  for (int it = 0; it < 5; ++it) {
    Eigen::Vector2d a, b;
    Eigen::Matrix<double, 2, 4> Ja, Jb;
    if (!projectPoint(P, M, a, &Ja) || !projectPoint(Pp, M, b, &Jb)) break;
    Eigen::Matrix<double, 4, 1> r;
    r << a - x, b - xp;
    Eigen::Matrix4d J;
    J << Ja, Jb;
    // Orthonormal basis of M's complement: the last three columns of the Householder Q of M.
    const Eigen::HouseholderQR<Vector4d> qr(M);
    const Eigen::Matrix<double, 4, 3> U = Matrix4d(qr.householderQ()).rightCols<3>();
    const Eigen::Matrix<double, 4, 3> JU = J * U;
    const Eigen::Vector3d delta = (JU.transpose() * JU).ldlt().solve(-(JU.transpose() * r));
    M = (M + U * delta).normalized();
    if (delta.norm() < 1e-12) break;  // M has unit norm: a relative step; quadratic convergence gets here in 2-3
  }
  return M;
}

std::optional<Matrix4d> spaceHomography(const Eigen::Matrix4Xd& A0, const Eigen::Matrix4Xd& B0) {
  const Eigen::Index n = A0.cols();
  if (B0.cols() != n || n < 5) return std::nullopt;
  const Matrix4d TA = whitening(A0), TB = whitening(B0);
  const Eigen::Matrix4Xd A = TA * A0, B = TB * B0;
  Eigen::MatrixXd E(6 * n, 16);
  E.setZero();
  Eigen::Index row = 0;
  for (Eigen::Index p = 0; p < n; ++p) {
    const Vector4d a = A.col(p).normalized(), b = B.col(p).normalized();
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j, ++row)
        for (int k = 0; k < 4; ++k) {
          E(row, 4 * j + k) += a(i) * b(k);  // A_i (H B)_j
          E(row, 4 * i + k) -= a(j) * b(k);  // - A_j (H B)_i
        }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(E, Eigen::ComputeFullV);
  if (!(svd.singularValues()(14) > 1e-10 * svd.singularValues()(0))) return std::nullopt;
  const Eigen::VectorXd h = svd.matrixV().col(15);
  Matrix4d H;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) H(r, c) = h(4 * r + c);
  return Matrix4d(TA.inverse() * H * TB);
}

std::optional<Matrix4d> spaceHomographyFivePoint(const Eigen::Matrix<double, 4, 5>& A5, const Eigen::Matrix<double, 4, 5>& B5) {
  const Matrix4d A = A5.leftCols<4>(), B = B5.leftCols<4>();
  const Eigen::FullPivLU<Matrix4d> la(A), lb(B);
  if (!la.isInvertible() || !lb.isInvertible()) return std::nullopt;
  const Vector4d a = la.solve(A5.col(4)), b = lb.solve(B5.col(4));
  if (!(b.cwiseAbs().minCoeff() > 1e-12 * b.norm())) return std::nullopt;
  return Matrix4d(A * (a.array() / b.array()).matrix().asDiagonal() * lb.inverse());
}

Matrix4d expRotation(const Matrix4d& Hhat, double theta) {
  return Matrix4d::Identity() + std::sin(theta) * Hhat + (1.0 - std::cos(theta)) * Hhat * Hhat;
}

const Matrix4d& jordanGenerator() {
  static const Matrix4d J = [] {
    Matrix4d m = Matrix4d::Zero();
    m(0, 1) = -1.0;
    m(1, 0) = 1.0;
    return m;
  }();
  return J;
}

Matrix4d operatorFromFrame(const Matrix4d& A) { return A * jordanGenerator() * A.inverse(); }

common::Result<RotationEstimate> logRotation(const Matrix4d& H0, double theta_sign) {
  auto fail = [](const char* w) { return common::Status::failure(common::StatusCode::degenerate, w); };
  const double det = H0.determinant();
  if (!(std::abs(det) > 0) || !std::isfinite(det)) return fail("the measured homography is singular");
  Matrix4d H = H0 / std::pow(std::abs(det), 0.25);
  if (H.trace() < 0) H = -H;  // a projective rotation has trace 2 + 2 cos(theta) >= 0
  const double c = std::clamp(0.5 * (H.trace() - 2.0), -1.0, 1.0);
  const double theta = (theta_sign < 0 ? -1.0 : 1.0) * std::acos(c);
  if (std::abs(std::sin(theta)) < 0.05) return fail("trial motion too close to 0 or pi: the operator is ill-conditioned");
  const Matrix4d Hhat = (H - H.inverse()) / (2.0 * std::sin(theta));
  // Project onto A Ĵ A⁻¹: A = [Re v, -Im v, kernel] with v the eigenvector of the eigenvalue nearest +i.
  const Eigen::EigenSolver<Matrix4d> es(Hhat);
  int best = 0;
  for (int k = 1; k < 4; ++k)
    if (std::abs(es.eigenvalues()(k) - std::complex<double>(0, 1)) < std::abs(es.eigenvalues()(best) - std::complex<double>(0, 1)))
      best = k;
  const Eigen::Vector4cd v = es.eigenvectors().col(best);
  const Eigen::JacobiSVD<Matrix4d> svd(Hhat, Eigen::ComputeFullV);
  Matrix4d A;
  A.col(0) = v.real();
  A.col(1) = -v.imag();
  A.col(2) = svd.matrixV().col(2);
  A.col(3) = svd.matrixV().col(3);
  if (!(std::abs(A.determinant()) > 1e-12)) return fail("the recovered operator has no valid frame");
  return RotationEstimate{theta, operatorFromFrame(A), A};
}

}  // namespace uvs::projective
