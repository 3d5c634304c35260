#include "ChainCost.h"

#include <Eigen/LU>

#include <cmath>

namespace uvs::projective {

namespace {

using RowMajor4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

// s - π(P X) in both images; false at infinity.
bool pixelResiduals(const Matrix34& P, const Matrix34& Pp, const Vector4d& X, const Eigen::Vector2d& s,
                    const Eigen::Vector2d& sp, double* r) {
  const Eigen::Vector3d m = P * X, mp = Pp * X;
  if (!(std::abs(m(2)) > 1e-12 * m.norm()) || !(std::abs(mp(2)) > 1e-12 * mp.norm())) return false;
  r[0] = s.x() - m(0) / m(2);
  r[1] = s.y() - m(1) / m(2);
  r[2] = sp.x() - mp(0) / mp(2);
  r[3] = sp.y() - mp(1) / mp(2);
  return true;
}

}  // namespace

ChainCost::ChainCost(const Matrix34& P, const Matrix34& Pp, std::vector<Eigen::Vector2d> s, std::vector<Eigen::Vector2d> sp,
          Eigen::VectorXd q, const Eigen::Matrix4Xd* fixed_markers)
    : P_(P), Pp_(Pp), s_(std::move(s)), sp_(std::move(sp)), q_(std::move(q)), fixed_(fixed_markers != nullptr) {
  const int joints = static_cast<int>(q_.size()), markers = static_cast<int>(s_.size());
  if (fixed_) M_ = *fixed_markers;
  set_num_residuals(4 * markers);
  for (int j = 0; j < joints; ++j) mutable_parameter_block_sizes()->push_back(16);
  if (!fixed_)
    for (int m = 0; m < markers; ++m) mutable_parameter_block_sizes()->push_back(4);
}

bool ChainCost::Evaluate(double const* const* params, double* residuals, double** jacobians) const {
  const int n = static_cast<int>(q_.size()), markers = static_cast<int>(s_.size());
  std::vector<Matrix4d> Hh(static_cast<std::size_t>(n)), Ainv(static_cast<std::size_t>(n)), R(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Matrix4d A = Eigen::Map<const RowMajor4>(params[i]);
    Ainv[i] = A.inverse();
    Hh[i] = A * jordanGenerator() * Ainv[i];
    R[i] = Matrix4d::Identity() + std::sin(q_(i)) * Hh[i] + (1.0 - std::cos(q_(i))) * Hh[i] * Hh[i];
  }
  std::vector<Matrix4d> L(static_cast<std::size_t>(n) + 1), U(static_cast<std::size_t>(n) + 1);  // before i, after i
  L[0] = Matrix4d::Identity();
  for (int i = 0; i < n; ++i) L[i + 1] = L[i] * R[i];
  U[n] = Matrix4d::Identity();
  for (int i = n - 1; i >= 0; --i) U[i] = R[i] * U[i + 1];
  const Matrix4d& H = L[n];
  std::vector<Eigen::Matrix<double, 4, 4>> dr_dX(static_cast<std::size_t>(markers));  // rows: 4 residuals
  std::vector<Vector4d> M(static_cast<std::size_t>(markers));
  for (int m = 0; m < markers; ++m) {
    M[m] = fixed_ ? Vector4d(M_.col(m)) : Vector4d(Eigen::Map<const Vector4d>(params[n + m]));
    const Vector4d X = H * M[m];
    if (!pixelResiduals(P_, Pp_, X, s_[m], sp_[m], residuals + 4 * m)) return false;
    if (jacobians) {
      for (int cam = 0; cam < 2; ++cam) {
        const Matrix34& Pc = cam == 0 ? P_ : Pp_;
        const Eigen::Vector3d x = Pc * X;
        Eigen::Matrix<double, 2, 3> Jpi;
        Jpi << 1 / x(2), 0, -x(0) / (x(2) * x(2)), 0, 1 / x(2), -x(1) / (x(2) * x(2));
        dr_dX[m].block<2, 4>(2 * cam, 0) = -Jpi * Pc;
      }
    }
  }
  if (!jacobians) return true;
  for (int i = 0; i < n; ++i) {
    if (!jacobians[i]) continue;
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 16, Eigen::RowMajor>> J(jacobians[i], 4 * markers, 16);
    const double sn = std::sin(q_(i)), cs = 1.0 - std::cos(q_(i));
    const Matrix4d G = Ainv[i] * Hh[i];
    std::vector<Vector4d> u(static_cast<std::size_t>(markers));
    for (int m = 0; m < markers; ++m) u[m] = U[i + 1] * M[m];
    for (int k = 0; k < 4; ++k)
      for (int l = 0; l < 4; ++l) {
        Matrix4d dH = -Hh[i].col(k) * Ainv[i].row(l);
        dH.row(k) += G.row(l);
        const Matrix4d dR = sn * dH + cs * (dH * Hh[i] + Hh[i] * dH);
        const Matrix4d D = L[i] * dR;
        for (int m = 0; m < markers; ++m) J.block<4, 1>(4 * m, 4 * k + l) = dr_dX[m] * (D * u[m]);
      }
  }
  if (!fixed_)
    for (int m = 0; m < markers; ++m) {
      if (!jacobians[n + m]) continue;
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>> J(jacobians[n + m], 4 * markers, 4);
      J.setZero();
      J.block<4, 4>(4 * m, 0) = dr_dX[m] * H;
    }
  return true;
}

}  // namespace uvs::projective
