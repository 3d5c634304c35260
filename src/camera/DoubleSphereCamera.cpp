#include "uvs/camera/DoubleSphereCamera.h"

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


}  // namespace

// --- Double Sphere -------------------------------------------------------------------------------------

DoubleSphereCamera::DoubleSphereCamera(double fx, double fy, double cx, double cy, double xi, double alpha,
                                       int width, int height)
    : CentralCamera(fx, fy, cx, cy, width, height), xi_(xi), alpha_(alpha) {
  checkIntrinsics("DoubleSphereCamera", fx, fy, cx, cy);
  checkImage("DoubleSphereCamera", width, height);
  require(std::isfinite(xi) && xi > -1 && xi <= 1, "DoubleSphereCamera: xi must be in (-1, 1]");
  require(std::isfinite(alpha) && alpha >= 0 && alpha < 1, "DoubleSphereCamera: alpha must be in [0, 1)");
}

DoubleSphereCamera::DoubleSphereCamera(const Eigen::VectorXd& p, int width, int height)
    : DoubleSphereCamera(requireParameters("DoubleSphereCamera", p, 6)(0), p(1), p(2), p(3), p(4), p(5), width, height) {}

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

}  // namespace uvs::camera
