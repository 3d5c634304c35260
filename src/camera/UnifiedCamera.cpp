#include "uvs/camera/UnifiedCamera.h"

#include <visp3/core/vpCameraParameters.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

namespace uvs::camera {

namespace {

[[noreturn]] void badParameter(const char* name, double value, const char* requirement) {
  std::ostringstream os;
  os << "UnifiedCamera: parameter '" << name << "' " << requirement << " (got " << value << ")";
  throw std::invalid_argument(os.str());
}

void requireFinite(const char* name, double value) {
  if (!std::isfinite(value)) badParameter(name, value, "must be finite");
}

}  // namespace

UnifiedCamera::UnifiedCamera(double fx, double fy, double cx, double cy, double xi, int width, int height)
    : CentralCamera(fx, fy, cx, cy, width, height), xi_(xi) {
  requireFinite("fx", fx);
  requireFinite("fy", fy);
  requireFinite("cx", cx);
  requireFinite("cy", cy);
  requireFinite("xi", xi);
  if (!(fx > 0.0)) badParameter("fx", fx, "must be > 0");
  if (!(fy > 0.0)) badParameter("fy", fy, "must be > 0");
  if (!(xi >= 0.0)) badParameter("xi", xi, "must be >= 0");
  if (width <= 0) badParameter("width", width, "must be > 0");
  if (height <= 0) badParameter("height", height, "must be > 0");
}

UnifiedCamera::UnifiedCamera(const Eigen::VectorXd& p, int width, int height)
    : UnifiedCamera(requireParameters("UnifiedCamera", p, 5)(0), p(1), p(2), p(3), p(4), width, height) {}

UnifiedCamera UnifiedCamera::fromVisp(const vpCameraParameters& cam, double xi, int width, int height) {
  return {cam.get_px(), cam.get_py(), cam.get_u0(), cam.get_v0(), xi, width, height};
}

vpCameraParameters UnifiedCamera::toVisp() const { return vpCameraParameters(fx_, fy_, cx_, cy_); }

Eigen::VectorXd UnifiedCamera::parameters() const {
  Eigen::VectorXd q(5);
  q << fx_, fy_, cx_, cy_, xi_;
  return q;
}

std::unique_ptr<CentralCamera> UnifiedCamera::withIntrinsics(const Intrinsics& k) const {
  return std::make_unique<UnifiedCamera>(k.fx, k.fy, k.cx, k.cy, xi_, width(), height());
}

double UnifiedCamera::maxIncidence() const { return std::acos(-unified::coneCoefficient(xi_)); }

double UnifiedCamera::imageScale(const Vector3& X, Eigen::RowVector3d* d_scale_d_X) const {
  const double rho = X.norm(), den = X.z() + xi_ * rho, focal = 0.5 * (fx_ + fy_);
  if (!(den > 0) || !(rho > 0)) {
    if (d_scale_d_X) d_scale_d_X->setZero();
    return 0.0;
  }
  if (d_scale_d_X)
    *d_scale_d_X = (-focal / (den * den)) * (Eigen::RowVector3d(0, 0, 1) + xi_ * X.transpose() / rho);
  return focal / den;
}

bool UnifiedCamera::project(const Vector3& c_X, Vector2& p, Matrix23* d_p_d_X) const {
  Vector2 m;
  if (!unified::project(xi_, c_X, m, d_p_d_X)) return false;
  p = normalizedToPixel(m);
  if (d_p_d_X) {
    d_p_d_X->row(0) *= fx_;
    d_p_d_X->row(1) *= fy_;
  }
  return true;
}

bool UnifiedCamera::isLiftableNormalized(const Vector2& m) const {
  double gamma;
  return unified::liftGamma(xi_, m.squaredNorm(), gamma);
}

bool UnifiedCamera::pixelToVirtualPixel(const Vector2& p_bar, Vector2& p) const {
  Vector2 m;
  if (!normalizedToVirtualPlane(pixelToNormalized(p_bar), m)) return false;
  p = normalizedToPixel(m);
  return true;
}

UnifiedCamera::Vector2 UnifiedCamera::virtualPixelToPixel(const Vector2& p) const {
  return normalizedToPixel(virtualPlaneToNormalized(pixelToNormalized(p)));
}

bool UnifiedCamera::interactionMatrix(const Vector2& mbar, double rho, Matrix26& L) const {
  const double x = mbar.x(), y = mbar.y();
  const double xx = x * x, yy = y * y, xy = x * y;
  double gamma;
  if (!(rho > 0.0) || !std::isfinite(rho) || !unified::liftGamma(xi_, xx + yy, gamma)) return false;
  const double gx = gamma + xi_;  // > 0 on the liftable domain
  const double inv_rho = 1.0 / rho;
  const double a = 1.0 - xi_ * gx;
  L(0, 0) = -(1.0 + xx * a + yy) / (rho * gx);
  L(0, 1) = xi_ * xy * inv_rho;
  L(0, 2) = x * gamma * inv_rho;
  L(0, 3) = xy;
  L(0, 4) = -((1.0 + xx) * gamma - xi_ * yy) / gx;
  L(0, 5) = y;
  L(1, 0) = xi_ * xy * inv_rho;
  L(1, 1) = -(1.0 + yy * a + xx) / (rho * gx);
  L(1, 2) = y * gamma * inv_rho;
  L(1, 3) = ((1.0 + yy) * gamma - xi_ * xx) / gx;
  L(1, 4) = -xy;
  L(1, 5) = -x;
  return true;
}

int UnifiedCamera::projectBatch(const Eigen::Ref<const Eigen::Matrix3Xd>& c_X, Eigen::Matrix2Xd& pixels,
                                Eigen::Array<bool, 1, Eigen::Dynamic>& valid) const {
  const Eigen::Index n = c_X.cols();
  if (pixels.cols() != n) pixels.resize(2, n);
  if (valid.size() != n) valid.resize(n);
  const double c = unified::coneCoefficient(xi_);
  int count = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double X = c_X(0, i), Y = c_X(1, i), Z = c_X(2, i);
    const double rho = std::sqrt(X * X + Y * Y + Z * Z);
    const bool ok = rho > 0.0 && Z > -c * rho;
    valid(i) = ok;
    if (!ok) continue;
    const double D = Z + xi_ * rho;
    pixels(0, i) = fx_ * (X / D) + cx_;
    pixels(1, i) = fy_ * (Y / D) + cy_;
    ++count;
  }
  return count;
}

int UnifiedCamera::liftBatch(const Eigen::Ref<const Eigen::Matrix2Xd>& pixels, Eigen::Matrix3Xd& Xs,
                             Eigen::Array<bool, 1, Eigen::Dynamic>& valid) const {
  const Eigen::Index n = pixels.cols();
  if (Xs.cols() != n) Xs.resize(3, n);
  if (valid.size() != n) valid.resize(n);
  int count = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    Vector3 s;
    const bool ok = unified::lift(xi_, pixelToNormalized(pixels.col(i)), s);
    valid(i) = ok;
    if (!ok) continue;
    Xs.col(i) = s;
    ++count;
  }
  return count;
}

}  // namespace uvs::camera
