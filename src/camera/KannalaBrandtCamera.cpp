#include "uvs/camera/KannalaBrandtCamera.h"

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

KannalaBrandtCamera::KannalaBrandtCamera(const Eigen::VectorXd& p, int width, int height)
    : KannalaBrandtCamera(requireParameters("KannalaBrandtCamera", p, 8)(0), p(1), p(2), p(3), p.tail<4>(), width, height) {}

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
  // θ_d(θ) = td by Newton, kept in [0, θ_max] where θ_d increases, from the series inverse
  // θ ≈ td (1 − k1 td²); Newton converges quadratically, so a step below 1e-12 leaves an error far below 1e-15:
  // the residual check below decides.
  double t = std::clamp(td * (1 - k_(0) * td * td), 0.0, theta_max_);
  bool converged = false;
  for (int it = 0; it < 50 && !converged; ++it) {
    const double step = (thetaD(k_, t) - td) / thetaDPrime(k_, t);
    t = std::clamp(t - step, 0.0, theta_max_);
    converged = std::abs(step) < 1e-12;
  }
  // A step that small is a root (a clamped start without one keeps a large step); otherwise check.
  if (!converged && !(std::abs(thetaD(k_, t) - td) < 1e-12 * (1 + td))) return false;
  s = Vector3(std::sin(t) * m.x() / td, std::sin(t) * m.y() / td, std::cos(t));
  return true;
}

}  // namespace uvs::camera
