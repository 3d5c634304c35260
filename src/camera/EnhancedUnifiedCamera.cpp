#include "uvs/camera/EnhancedUnifiedCamera.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ModelSupport.h"

namespace uvs::camera {

using detail::kPi;
using detail::projectWith;
using detail::require;

namespace {

using detail::coneW;

struct EucmEquations {
  double fx, fy, cx, cy, alpha, beta;
  double w() const { return coneW(alpha); }
  bool inDomain(const Eigen::Vector3d& X) const {
    const double rho = std::sqrt(beta * (X.x() * X.x() + X.y() * X.y()) + X.z() * X.z());
    return X.norm() > 0 && X.z() > -w() * rho;
  }
  template <typename T>
  void operator()(const T& x, const T& y, const T& z, T& u, T& v) const {
    using std::sqrt;
    const T rho = sqrt(T(beta) * (x * x + y * y) + z * z);
    const T den = T(alpha) * rho + T(1 - alpha) * z;
    u = T(fx) * x / den + T(cx);
    v = T(fy) * y / den + T(cy);
  }
};


}  // namespace

// --- Enhanced Unified ----------------------------------------------------------------------------------

EnhancedUnifiedCamera::EnhancedUnifiedCamera(double fx, double fy, double cx, double cy, double alpha, double beta,
                                             int width, int height)
    : CentralCamera(fx, fy, cx, cy, width, height), alpha_(alpha), beta_(beta) {
  checkIntrinsics("EnhancedUnifiedCamera", fx, fy, cx, cy);
  checkImage("EnhancedUnifiedCamera", width, height);
  require(std::isfinite(alpha) && alpha >= 0 && alpha < 1, "EnhancedUnifiedCamera: alpha must be in [0, 1)");
  require(std::isfinite(beta) && beta > 0, "EnhancedUnifiedCamera: beta must be finite and > 0");
}

EnhancedUnifiedCamera::EnhancedUnifiedCamera(const Eigen::VectorXd& p, int width, int height)
    : EnhancedUnifiedCamera(requireParameters("EnhancedUnifiedCamera", p, 6)(0), p(1), p(2), p(3), p(4), p(5), width,
                            height) {}

std::unique_ptr<CentralCamera> EnhancedUnifiedCamera::withIntrinsics(const Intrinsics& q) const {
  return std::make_unique<EnhancedUnifiedCamera>(q.fx, q.fy, q.cx, q.cy, alpha_, beta_, width(), height());
}

std::vector<std::string> EnhancedUnifiedCamera::parameterNames() const {
  return {"fx", "fy", "cx", "cy", "alpha", "beta"};
}

Eigen::VectorXd EnhancedUnifiedCamera::parameters() const {
  Eigen::VectorXd q(6);
  q << fx_, fy_, cx_, cy_, alpha_, beta_;
  return q;
}

bool EnhancedUnifiedCamera::project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X) const {
  return projectWith(EucmEquations{fx_, fy_, cx_, cy_, alpha_, beta_}, X, p, d_p_d_X);
}

double EnhancedUnifiedCamera::maxIncidence() const {
  // z = −w ρ with ρ² = β sin²θ + cos²θ on the unit sphere: |cot θ| = w sqrt(β / (1 − w²)) beyond π/2.
  const double w = EucmEquations{fx_, fy_, cx_, cy_, alpha_, beta_}.w();
  if (w >= 1) return kPi;
  if (w <= 0) return kPi / 2;
  return kPi - std::atan2(std::sqrt(1 - w * w), w * std::sqrt(beta_));
}

bool EnhancedUnifiedCamera::liftBearing(const Vector2& p, Vector3& s) const {
  const double mx = (p.x() - cx_) / fx_, my = (p.y() - cy_) / fy_, r2 = mx * mx + my * my;
  // Khomutenko et al., the inverse of the projection: m_z = (1 − β α² r²) / (α sqrt(1 − (2α − 1) β r²) + 1 − α).
  const double disc = 1 - (2 * alpha_ - 1) * beta_ * r2;
  if (!(disc > 0)) return false;
  const double mz = (1 - beta_ * alpha_ * alpha_ * r2) / (alpha_ * std::sqrt(disc) + 1 - alpha_);
  s = Vector3(mx, my, mz);
  return true;
}

}  // namespace uvs::camera
