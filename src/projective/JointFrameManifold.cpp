#include "uvs/projective/JointFrameManifold.h"

#include <Eigen/Dense>

namespace uvs::projective {

namespace {
using RowMajor4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

Eigen::Matrix4d unit(int r, int c) {
  Eigen::Matrix4d E = Eigen::Matrix4d::Zero();
  E(r, c) = 1.0;
  return E;
}
}  // namespace

const std::array<Eigen::Matrix4d, 10>& JointFrameManifold::basis() {
  static const std::array<Eigen::Matrix4d, 10> B = [] {
    std::array<Eigen::Matrix4d, 10> b;
    b[0] = unit(0, 2), b[1] = unit(0, 3), b[2] = unit(1, 2), b[3] = unit(1, 3);
    b[4] = unit(2, 0), b[5] = unit(2, 1), b[6] = unit(3, 0), b[7] = unit(3, 1);
    b[8] = unit(0, 0) - unit(1, 1);
    b[9] = unit(0, 1) + unit(1, 0);
    return b;
  }();
  return B;
}

bool JointFrameManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Eigen::Map<const RowMajor4> A(x);
  Eigen::Matrix4d D = Eigen::Matrix4d::Zero();
  for (int k = 0; k < 10; ++k) D += delta[k] * basis()[static_cast<std::size_t>(k)];
  // First-order retraction A (I + D): smooth, Plus(A, 0) = A, the same Jacobian as A exp(D) at 0, and
  // no overflow for the large steps Ceres probes when it projects a gradient.
  Eigen::Map<RowMajor4> out(x_plus_delta);
  out = A * (Eigen::Matrix4d::Identity() + D);
  return true;
}

bool JointFrameManifold::PlusJacobian(const double* x, double* jacobian) const {
  const Eigen::Map<const RowMajor4> A(x);
  Eigen::Map<Eigen::Matrix<double, 16, 10, Eigen::RowMajor>> J(jacobian);
  for (int k = 0; k < 10; ++k) {
    const RowMajor4 AE = A * basis()[static_cast<std::size_t>(k)];
    J.col(k) = Eigen::Map<const Eigen::Matrix<double, 16, 1>>(AE.data());
  }
  return true;
}

bool JointFrameManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Eigen::Map<const RowMajor4> X(x), Y(y);
  // The exact inverse of the retraction: the coordinates of x⁻¹y - I on the basis.
  const Eigen::Matrix4d L = Eigen::Matrix4d(X).inverse() * Eigen::Matrix4d(Y) - Eigen::Matrix4d::Identity();
  for (int k = 0; k < 10; ++k) {
    const Eigen::Matrix4d& E = basis()[static_cast<std::size_t>(k)];
    y_minus_x[k] = (L.array() * E.array()).sum() / E.squaredNorm();  // the basis is Frobenius-orthogonal
  }
  return true;
}

bool JointFrameManifold::MinusJacobian(const double* x, double* jacobian) const {
  const Eigen::Map<const RowMajor4> X(x);
  const Eigen::Matrix4d Xinv_t = Eigen::Matrix4d(X).inverse().transpose();
  Eigen::Map<Eigen::Matrix<double, 10, 16, Eigen::RowMajor>> J(jacobian);
  for (int k = 0; k < 10; ++k) {
    const Eigen::Matrix4d& E = basis()[static_cast<std::size_t>(k)];
    const RowMajor4 G = Xinv_t * E / E.squaredNorm();
    J.row(k) = Eigen::Map<const Eigen::Matrix<double, 1, 16>>(G.data());
  }
  return true;
}

}  // namespace uvs::projective
