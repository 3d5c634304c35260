#include "uvs/camera/CentralCamera.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "uvs/camera/UnifiedCamera.h"
#include "uvs/common/Skew.h"
#include "uvs/common/TangentBasis.h"

namespace uvs::camera {

void CentralCamera::checkIntrinsics(const char* who, double fx, double fy, double cx, double cy) {
  if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0))
    throw std::invalid_argument(std::string(who) + ": fx and fy must be finite and > 0");
  if (!(std::isfinite(cx) && std::isfinite(cy))) throw std::invalid_argument(std::string(who) + ": cx and cy must be finite");
}

const Eigen::VectorXd& CentralCamera::requireParameters(const char* who, const Eigen::VectorXd& p, Eigen::Index n) {
  if (p.size() != n)
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(n) + " parameters expected, got " +
                                std::to_string(p.size()));
  return p;
}

void CentralCamera::checkImage(const char* who, int width, int height) {
  if (!(width >= 1 && height >= 1)) throw std::invalid_argument(std::string(who) + ": image size must be >= 1 x 1");
}

Eigen::Matrix3d CentralCamera::K() const {
  Eigen::Matrix3d K;
  K << fx_, 0.0, cx_, 0.0, fy_, cy_, 0.0, 0.0, 1.0;
  return K;
}

bool CentralCamera::lift(const Vector2& p, Vector3& s, Matrix32* d_s_d_p) const {
  Vector3 b;
  if (!p.allFinite() || !liftBearing(p, b)) return false;
  const double n2 = b.squaredNorm();  // not finite when a component is not
  if (!(n2 > 0) || !std::isfinite(n2)) return false;
  if (std::abs(n2 - 1.0) > 1e-15) b /= std::sqrt(n2);  // a model's unit bearing (to rounding) is kept as it is
  // The bearing must project back onto the pixel: a lift outside the projection's domain, or across a fold
  // of the model, is not a ray the camera sees there.
  if (!d_s_d_p && liftChecksItself()) {
    s = b;
    return true;
  }
  Vector2 q;
  Matrix23 J;
  if (!project(b, q, d_s_d_p ? &J : nullptr) || !((q - p).norm() <= 1e-6 * (1 + p.norm()))) return false;
  if (d_s_d_p) {
    const Matrix32 B = common::tangentBasis(b);
    const Eigen::Matrix2d A = J * B;  // d p / d (tangent coordinates)
    if (!(std::abs(A.determinant()) > 0)) return false;
    *d_s_d_p = B * A.inverse();
  }
  s = b;
  return true;
}

bool CentralCamera::toVirtualPlane(const Vector2& p, Vector2& m) const {
  Vector3 s;
  if (!lift(p, s) || !(s.z() > 0)) return false;
  m << s.x() / s.z(), s.y() / s.z();
  return true;
}

bool CentralCamera::interactionMatrix(const Vector2& n, double rho, Matrix26& L) const {
  Vector3 s;
  if (!(rho > 0.0) || !std::isfinite(rho) || !lift(normalizedToPixel(n), s)) return false;
  const Vector3 X = rho * s;
  Vector2 p;
  Matrix23 J;
  if (!project(X, p, &J)) return false;
  J.row(0) /= fx_;
  J.row(1) /= fy_;
  L.leftCols<3>() = -J;
  L.rightCols<3>() = J * common::skew(X);
  return true;
}

namespace {

// t: the unit vector normal to X and to the optical axis (x̂ on the axis, where every normal direction
// is the same for a model symmetric about its axis).
Eigen::Vector3d tangential(const Eigen::Vector3d& X) {
  const double r = std::hypot(X.x(), X.y());
  return r > 1e-12 * X.norm() ? Eigen::Vector3d(-X.y() / r, X.x() / r, 0.0) : Eigen::Vector3d::UnitX();
}

}  // namespace

Eigen::Matrix<double, 2, 4> CentralCamera::intrinsicsJacobian(const Vector2& p) const {
  const Vector2 m = pixelToNormalized(p);
  Eigen::Matrix<double, 2, 4> J;
  J << m.x(), 0, 1, 0, 0, m.y(), 0, 1;
  return J;
}

double CentralCamera::imageScale(const Vector3& X, Eigen::RowVector3d* d_scale_d_X) const {
  const auto scale = [this](const Vector3& Y) {
    Vector2 p;
    Matrix23 J;
    if (!project(Y, p, &J)) return 0.0;
    const Eigen::Vector2d d = J * tangential(Y);
    return 0.5 * (fx_ + fy_) * std::hypot(d.x() / fx_, d.y() / fy_);
  };
  const double value = scale(X);
  if (d_scale_d_X) {
    d_scale_d_X->setZero();
    if (value > 0) {
      const double h = 1e-6 * std::max(X.norm(), 1e-9);
      for (int k = 0; k < 3; ++k) {
        Vector3 a = X, b = X;
        a(k) += h;
        b(k) -= h;
        const double fa = scale(a), fb = scale(b);
        if (fa > 0 && fb > 0) (*d_scale_d_X)(k) = (fa - fb) / (2 * h);
      }
    }
  }
  return value;
}

double CentralCamera::imageMargin(const Vector2& p) const {
  return std::min({p.x(), width_ - p.x(), p.y(), height_ - p.y()});
}

bool CentralCamera::isVisible(const Vector3& X, double margin) const {
  Vector2 p;
  return project(X, p) && isInsideImage(p, margin);
}

CentralCamera::FieldOfView CentralCamera::fieldOfView() const {
  FieldOfView f;
  int lifted = 0, total = 0;
  auto visit = [&](double u, double v) {
    ++total;
    Vector3 s;
    if (!lift(Vector2(u, v), s)) return;
    ++lifted;
    f.max_incidence = std::max(f.max_incidence, std::acos(std::clamp(s.z(), -1.0, 1.0)));
  };
  for (int u = 0; u < width_; ++u) visit(u, 0), visit(u, height_ - 1);
  for (int v = 1; v + 1 < height_; ++v) visit(0, v), visit(width_ - 1, v);
  f.border_lifted = total > 0 ? double(lifted) / total : 0.0;
  return f;
}

AnyCamera::AnyCamera(const CentralCamera& camera) : camera_(camera.clone()) {}

AnyCamera::AnyCamera(std::shared_ptr<const CentralCamera> camera) : camera_(std::move(camera)) {
  if (!camera_) throw std::invalid_argument("AnyCamera: no camera");
}

const UnifiedCamera* AnyCamera::unified() const { return dynamic_cast<const UnifiedCamera*>(camera_.get()); }

}  // namespace uvs::camera
