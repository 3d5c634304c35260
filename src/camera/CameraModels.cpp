#include "uvs/camera/CameraModels.h"

#include <ceres/jet.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>


namespace uvs::camera {

namespace {

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

using Jet3 = ceres::Jet<double, 3>;

// The model's equations p = f(X) evaluated on doubles, or on jets for d p / d X (forward-mode automatic
// differentiation: exact derivatives of the same expressions).
template <typename Model>
bool projectWith(const Model& f, const Eigen::Vector3d& X, Eigen::Vector2d& p, Eigen::Matrix<double, 2, 3>* J) {
  if (!f.inDomain(X)) return false;
  if (!J) {
    double u, v;
    f(X.x(), X.y(), X.z(), u, v);
    if (!std::isfinite(u) || !std::isfinite(v)) return false;
    p << u, v;
    return true;
  }
  const Jet3 x(X.x(), 0), y(X.y(), 1), z(X.z(), 2);
  Jet3 u, v;
  f(x, y, z, u, v);
  if (!std::isfinite(u.a) || !std::isfinite(v.a) || !u.v.allFinite() || !v.v.allFinite()) return false;
  p << u.a, v.a;
  J->row(0) = u.v.transpose();
  J->row(1) = v.v.transpose();
  return true;
}

// Kannala-Brandt: θ_d(θ) and its derivative.
double thetaD(const Eigen::Vector4d& k, double t) {
  const double t2 = t * t;
  return t * (1 + t2 * (k(0) + t2 * (k(1) + t2 * (k(2) + t2 * k(3)))));
}
double thetaDPrime(const Eigen::Vector4d& k, double t) {
  const double t2 = t * t;
  return 1 + t2 * (3 * k(0) + t2 * (5 * k(1) + t2 * (7 * k(2) + t2 * 9 * k(3))));
}

struct KannalaBrandtEquations {
  double fx, fy, cx, cy;
  Eigen::Vector4d k;
  double theta_max;
  bool inDomain(const Eigen::Vector3d& X) const {
    const double r2 = X.x() * X.x() + X.y() * X.y(), n2 = r2 + X.z() * X.z();
    // Straight behind (r = 0, z < 0) the image is a circle, not a point: outside.
    if (!(n2 > 0) || (r2 <= 1e-30 * n2 && X.z() < 0)) return false;
    return theta_max >= kPi || std::atan2(std::sqrt(r2), X.z()) <= theta_max;
  }
  template <typename T>
  void operator()(const T& x, const T& y, const T& z, T& u, T& v) const {
    using std::atan2;
    using std::sqrt;
    const T r2 = x * x + y * y;
    if (r2 < T(1e-30)) {  // on the axis: θ_d / r → 1 / z (θ ≈ r / z, θ_d ≈ θ)
      u = T(fx) * x / z + T(cx);
      v = T(fy) * y / z + T(cy);
      return;
    }
    const T r = sqrt(r2);
    const T t = atan2(r, z), t2 = t * t;
    const T td = t * (T(1) + t2 * (T(k(0)) + t2 * (T(k(1)) + t2 * (T(k(2)) + t2 * T(k(3))))));
    u = T(fx) * td * x / r + T(cx);
    v = T(fy) * td * y / r + T(cy);
  }
};

// The half-aperture coefficient of the DS and EUCM projectable cones (Usenko et al., eq. 44).
double coneW(double alpha) { return alpha > 0.5 ? (1 - alpha) / alpha : alpha / (1 - alpha); }

struct DoubleSphereEquations {
  double fx, fy, cx, cy, xi, alpha;
  // The cone z > −w2 d1 (Usenko et al., eq. 43-45).
  double w2() const {
    const double w1 = coneW(alpha);
    return (w1 + xi) / std::sqrt(2 * w1 * xi + xi * xi + 1);
  }
  bool inDomain(const Eigen::Vector3d& X) const { return X.norm() > 0 && X.z() > -w2() * X.norm(); }
  template <typename T>
  void operator()(const T& x, const T& y, const T& z, T& u, T& v) const {
    using std::sqrt;
    const T d1 = sqrt(x * x + y * y + z * z);
    const T zs = T(xi) * d1 + z;
    const T d2 = sqrt(x * x + y * y + zs * zs);
    const T den = T(alpha) * d2 + T(1 - alpha) * zs;
    u = T(fx) * x / den + T(cx);
    v = T(fy) * y / den + T(cy);
  }
};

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

// --- Kannala-Brandt ------------------------------------------------------------------------------------

KannalaBrandtCamera::KannalaBrandtCamera(double fx, double fy, double cx, double cy, const Eigen::Vector4d& k,
                                         int width, int height)
    : CentralCamera(fx, fy, cx, cy, width, height), k_(k) {
  checkIntrinsics("KannalaBrandtCamera", fx, fy, cx, cy);
  checkImage("KannalaBrandtCamera", width, height);
  require(k.allFinite(), "KannalaBrandtCamera: k1..k4 must be finite");
  // The domain: θ from 0 up to where θ_d stops increasing (the model folds beyond), at most π.
  theta_max_ = kPi;
  const int steps = 20000;
  for (int i = 1; i <= steps; ++i) {
    const double t = kPi * i / steps;
    if (!(thetaDPrime(k_, t) > 0)) {
      theta_max_ = kPi * (i - 1) / steps;
      break;
    }
  }
  require(theta_max_ > 0, "KannalaBrandtCamera: the model folds at the optical axis");
  theta_d_max_ = thetaD(k_, theta_max_);
}

std::unique_ptr<CentralCamera> KannalaBrandtCamera::withIntrinsics(const Intrinsics& q) const {
  return std::make_unique<KannalaBrandtCamera>(q.fx, q.fy, q.cx, q.cy, k_, width(), height());
}

std::vector<std::string> KannalaBrandtCamera::parameterNames() const {
  return {"fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"};
}

Eigen::VectorXd KannalaBrandtCamera::parameters() const {
  Eigen::VectorXd q(8);
  q << fx_, fy_, cx_, cy_, k_;
  return q;
}

bool KannalaBrandtCamera::project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X) const {
  return projectWith(KannalaBrandtEquations{fx_, fy_, cx_, cy_, k_, theta_max_}, X, p, d_p_d_X);
}

bool KannalaBrandtCamera::liftBearing(const Vector2& p, Vector3& s) const {
  const Vector2 m((p.x() - cx_) / fx_, (p.y() - cy_) / fy_);
  const double td = m.norm();
  if (!(td <= theta_d_max_)) return false;
  if (td < 1e-15) {
    s = Vector3(m.x(), m.y(), 1.0);
    return true;
  }
  // θ_d(θ) = td by Newton from θ = td, kept in [0, θ_max] where θ_d increases.
  double t = std::min(td, theta_max_);
  for (int it = 0; it < 50; ++it) {
    const double step = (thetaD(k_, t) - td) / thetaDPrime(k_, t);
    t = std::clamp(t - step, 0.0, theta_max_);
    if (std::abs(step) < 1e-15) break;
  }
  if (!(std::abs(thetaD(k_, t) - td) < 1e-12 * (1 + td))) return false;
  s = Vector3(std::sin(t) * m.x() / td, std::sin(t) * m.y() / td, std::cos(t));
  return true;
}

// --- Double Sphere -------------------------------------------------------------------------------------

DoubleSphereCamera::DoubleSphereCamera(double fx, double fy, double cx, double cy, double xi, double alpha,
                                       int width, int height)
    : CentralCamera(fx, fy, cx, cy, width, height), xi_(xi), alpha_(alpha) {
  checkIntrinsics("DoubleSphereCamera", fx, fy, cx, cy);
  checkImage("DoubleSphereCamera", width, height);
  require(std::isfinite(xi) && xi > -1 && xi <= 1, "DoubleSphereCamera: xi must be in (-1, 1]");
  require(std::isfinite(alpha) && alpha >= 0 && alpha < 1, "DoubleSphereCamera: alpha must be in [0, 1)");
}

std::unique_ptr<CentralCamera> DoubleSphereCamera::withIntrinsics(const Intrinsics& q) const {
  return std::make_unique<DoubleSphereCamera>(q.fx, q.fy, q.cx, q.cy, xi_, alpha_, width(), height());
}

std::vector<std::string> DoubleSphereCamera::parameterNames() const { return {"fx", "fy", "cx", "cy", "xi", "alpha"}; }

Eigen::VectorXd DoubleSphereCamera::parameters() const {
  Eigen::VectorXd q(6);
  q << fx_, fy_, cx_, cy_, xi_, alpha_;
  return q;
}

bool DoubleSphereCamera::project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X) const {
  return projectWith(DoubleSphereEquations{fx_, fy_, cx_, cy_, xi_, alpha_}, X, p, d_p_d_X);
}

double DoubleSphereCamera::maxIncidence() const {
  return std::acos(std::clamp(-DoubleSphereEquations{fx_, fy_, cx_, cy_, xi_, alpha_}.w2(), -1.0, 1.0));
}

bool DoubleSphereCamera::liftBearing(const Vector2& p, Vector3& s) const {
  const double mx = (p.x() - cx_) / fx_, my = (p.y() - cy_) / fy_, r2 = mx * mx + my * my;
  // Usenko et al., eq. 47-50: m_z, then the bearing on the first sphere shifted by xi.
  const double disc = 1 - (2 * alpha_ - 1) * r2;
  if (!(disc >= 0)) return false;
  const double mz = (1 - alpha_ * alpha_ * r2) / (alpha_ * std::sqrt(disc) + 1 - alpha_);
  const double disc2 = mz * mz + (1 - xi_ * xi_) * r2;
  if (!(disc2 >= 0) || !(mz * mz + r2 > 0)) return false;
  const double k = (mz * xi_ + std::sqrt(disc2)) / (mz * mz + r2);
  s = Vector3(k * mx, k * my, k * mz - xi_);
  return true;
}

// --- Enhanced Unified ----------------------------------------------------------------------------------

EnhancedUnifiedCamera::EnhancedUnifiedCamera(double fx, double fy, double cx, double cy, double alpha, double beta,
                                             int width, int height)
    : CentralCamera(fx, fy, cx, cy, width, height), alpha_(alpha), beta_(beta) {
  checkIntrinsics("EnhancedUnifiedCamera", fx, fy, cx, cy);
  checkImage("EnhancedUnifiedCamera", width, height);
  require(std::isfinite(alpha) && alpha >= 0 && alpha < 1, "EnhancedUnifiedCamera: alpha must be in [0, 1)");
  require(std::isfinite(beta) && beta > 0, "EnhancedUnifiedCamera: beta must be finite and > 0");
}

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
