#include "uvs/planning/PolynomialPath.h"
#include "uvs/common/Skew.h"

#include <Eigen/Geometry>

#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace uvs::planning {

Matrix3d lambda(const Vector4d& phi) {
  const Vector3d v = phi.head<3>();
  const double s = phi(3);
  return (s * s - v.squaredNorm()) * Matrix3d::Identity() + 2.0 * v * v.transpose() + 2.0 * s * common::skew(v);
}

Vector4d quaternionFromRotation(const Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return {q.x(), q.y(), q.z(), q.w()};
}

PolynomialPath::PolynomialPath(int sigma, int tau, const Matrix3d& R_goal, const Vector3d& d_goal)
    : sigma_(sigma), tau_(tau), phi_goal_(quaternionFromRotation(R_goal)), d_goal_(d_goal) {
  if (sigma < 1 || tau < 1)
    throw std::invalid_argument("PolynomialPath: degrees must be >= 1 (got sigma = " + std::to_string(sigma) +
                                ", tau = " + std::to_string(tau) + ")");
  Q_ = Eigen::VectorXd::Zero(parameterCount());
}

void PolynomialPath::setParameters(const Eigen::VectorXd& Q) {
  if (Q.size() != parameterCount())
    throw std::invalid_argument("PolynomialPath::setParameters: " + std::to_string(Q.size()) + " values for " +
                                std::to_string(parameterCount()) + " parameters");
  Q_ = Q;
}

PolynomialPath PolynomialPath::elevated(int sigma, int tau) const {
  assert(sigma >= sigma_ && tau >= tau_);
  PolynomialPath p(sigma, tau, Matrix3d::Identity(), d_goal_);
  p.phi_goal_ = phi_goal_;
  Eigen::VectorXd Q = Eigen::VectorXd::Zero(p.parameterCount());
  for (int r = 0; r < 4; ++r) {
    const poly::Poly c = phiPolynomial(r);
    for (int k = 1; k < sigma; ++k) Q(4 * (k - 1) + r) = k < c.size() ? c(k) : 0.0;
  }
  for (int r = 0; r < 3; ++r) {
    const poly::Poly c = dPolynomial(r);
    for (int k = 1; k < tau; ++k) Q(4 * (sigma - 1) + 3 * (k - 1) + r) = k < c.size() ? c(k) : 0.0;
  }
  p.Q_ = Q;
  return p;
}

poly::Poly PolynomialPath::phiPolynomial(int r) const {
  poly::Poly c = poly::Poly::Zero(sigma_ + 1);
  c(0) = r == 3 ? 1.0 : 0.0;
  double sum = 0.0;
  for (int k = 1; k < sigma_; ++k) {
    c(k) = Q_(4 * (k - 1) + r);
    sum += c(k);
  }
  c(sigma_) = phi_goal_(r) - c(0) - sum;
  return c;
}

poly::Poly PolynomialPath::dPolynomial(int r) const {
  poly::Poly c = poly::Poly::Zero(tau_ + 1);
  double sum = 0.0;
  const int off = 4 * (sigma_ - 1);
  for (int k = 1; k < tau_; ++k) {
    c(k) = Q_(off + 3 * (k - 1) + r);
    sum += c(k);
  }
  c(tau_) = d_goal_(r) - sum;
  return c;
}

Vector4d PolynomialPath::phi(double w) const {
  const double ws = std::pow(w, sigma_);
  Vector4d p = Vector4d(0, 0, 0, 1) + (phi_goal_ - Vector4d(0, 0, 0, 1)) * ws;
  double wk = 1.0;
  for (int k = 1; k < sigma_; ++k) {
    wk *= w;
    p += Q_.segment<4>(4 * (k - 1)) * (wk - ws);
  }
  return p;
}

Vector3d PolynomialPath::d(double w) const {
  const double wt = std::pow(w, tau_);
  Vector3d p = d_goal_ * wt;
  double wk = 1.0;
  const int off = 4 * (sigma_ - 1);
  for (int k = 1; k < tau_; ++k) {
    wk *= w;
    p += Q_.segment<3>(off + 3 * (k - 1)) * (wk - wt);
  }
  return p;
}

Matrix3d PolynomialPath::R(double w) const {
  const Vector4d p = phi(w);
  return lambda(p) / p.squaredNorm();
}

Vector3d PolynomialPath::centre(double w, Eigen::Ref<Eigen::MatrixXd>* d_d_d_Q) const {
  if (d_d_d_Q) {
    d_d_d_Q->setZero();
    const double wt = std::pow(w, tau_);
    double wk = 1.0;
    const int off = 4 * (sigma_ - 1);
    for (int k = 1; k < tau_; ++k) {
      wk *= w;
      d_d_d_Q->block<3, 3>(0, off + 3 * (k - 1)) = (wk - wt) * Matrix3d::Identity();
    }
  }
  return d(w);
}

void PolynomialPath::frame(double w, Frame& f) const {
  f.w = w;
  f.phi = phi(w);
  f.phi_norm2 = f.phi.squaredNorm();
  f.Lambda = lambda(f.phi);
  f.d = d(w);
  double ws = 1.0, wt = 1.0;
  for (int k = 0; k < sigma_; ++k) ws *= w;
  for (int k = 0; k < tau_; ++k) wt *= w;
  f.cu.resize(sigma_ - 1);
  f.cv.resize(tau_ - 1);
  double wk = 1.0;
  for (int k = 1; k < std::max(sigma_, tau_); ++k) {
    wk *= w;
    if (k < sigma_) f.cu(k - 1) = wk - ws;
    if (k < tau_) f.cv(k - 1) = wk - wt;
  }
}

bool PolynomialPath::pointInCamera(const Vector3d& b, double w, Vector3d& X, Eigen::Ref<Eigen::MatrixXd>* J) const {
  Frame f;
  frame(w, f);
  return pointInCamera(f, b, X, J);
}

bool PolynomialPath::pointInCamera(const Frame& f, const Vector3d& b, Vector3d& X, Eigen::Ref<Eigen::MatrixXd>* J) const {
  const double n = f.phi_norm2;
  if (!(n > 1e-12)) return false;
  const Vector3d a = b - f.d;
  const Vector3d Y = f.Lambda.transpose() * a;
  X = Y / n;
  if (!J) return true;
  // dY/dphi for Y = Lambda(phi)ᵀ a = (phi4² - |v|²) a + 2 v (vᵀa) - 2 phi4 v x a.
  const Vector3d v = f.phi.head<3>();
  const double s = f.phi(3);
  Eigen::Matrix<double, 3, 4> dY;
  dY.leftCols<3>() = -2.0 * a * v.transpose() + 2.0 * v.dot(a) * Matrix3d::Identity() + 2.0 * v * a.transpose() +
                     2.0 * s * common::skew(a);
  dY.col(3) = 2.0 * s * a - 2.0 * v.cross(a);
  const Eigen::Matrix<double, 3, 4> dX_dphi = dY / n - Y * (2.0 / (n * n)) * f.phi.transpose();
  const Matrix3d dX_dd = -f.Lambda.transpose() / n;
  for (int k = 1; k < sigma_; ++k) J->block<3, 4>(0, 4 * (k - 1)) = dX_dphi * f.cu(k - 1);
  const int off = 4 * (sigma_ - 1);
  for (int k = 1; k < tau_; ++k) J->block<3, 3>(0, off + 3 * (k - 1)) = dX_dd * f.cv(k - 1);
  return true;
}

void PolynomialPath::depthPolynomials(const Vector3d& b, poly::Poly& numerator, poly::Poly& denominator) const {
  using poly::add;
  using poly::multiply;
  poly::Poly f[4];
  for (int r = 0; r < 4; ++r) f[r] = phiPolynomial(r);
  // Third column of Lambda: (2(f1 f3 + f2 f4), 2(f2 f3 - f1 f4), f3² + f4² - f1² - f2²), 0-based f0..f3.
  const poly::Poly c0 = 2.0 * add(multiply(f[0], f[2]), multiply(f[1], f[3]));
  const poly::Poly c1 = 2.0 * add(multiply(f[1], f[2]), -multiply(f[0], f[3]));
  const poly::Poly c2 = add(add(multiply(f[2], f[2]), multiply(f[3], f[3])),
                            -add(multiply(f[0], f[0]), multiply(f[1], f[1])));
  poly::Poly a[3];
  for (int r = 0; r < 3; ++r) {
    a[r] = -dPolynomial(r);
    a[r](0) += b(r);
  }
  numerator = add(add(multiply(c0, a[0]), multiply(c1, a[1])), multiply(c2, a[2]));
  denominator = add(add(multiply(f[0], f[0]), multiply(f[1], f[1])), add(multiply(f[2], f[2]), multiply(f[3], f[3])));
}

poly::Poly PolynomialPath::distanceSquaredPolynomial(const Vector3d& o) const {
  poly::Poly s = poly::Poly::Zero(1);
  for (int r = 0; r < 3; ++r) {
    poly::Poly e = dPolynomial(r);
    e(0) -= o(r);
    s = poly::add(s, poly::multiply(e, e));
  }
  return s;
}

}  // namespace uvs::planning
