#include "uvs/camera/PinholeCamera.h"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

namespace uvs::camera {

PinholeCamera::PinholeCamera(double fx, double fy, double cx, double cy, int width, int height)
    : CentralCamera(fx, fy, cx, cy, width, height) {
  checkIntrinsics("PinholeCamera", fx, fy, cx, cy);
  checkImage("PinholeCamera", width, height);
}

PinholeCamera::PinholeCamera(const Eigen::VectorXd& p, int width, int height)
    : PinholeCamera(requireParameters("PinholeCamera", p, 4)(0), p(1), p(2), p(3), width, height) {}

Eigen::VectorXd PinholeCamera::parameters() const {
  Eigen::VectorXd q(4);
  q << fx_, fy_, cx_, cy_;
  return q;
}

std::unique_ptr<CentralCamera> PinholeCamera::withIntrinsics(const Intrinsics& k) const {
  return std::make_unique<PinholeCamera>(k.fx, k.fy, k.cx, k.cy, width(), height());
}

bool PinholeCamera::project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X) const {
  if (!(X.z() > 0) || !X.allFinite()) return false;
  const double iz = 1.0 / X.z(), x = X.x() * iz, y = X.y() * iz;
  p << fx_ * x + cx_, fy_ * y + cy_;
  if (d_p_d_X) *d_p_d_X << fx_ * iz, 0.0, -fx_ * x * iz, 0.0, fy_ * iz, -fy_ * y * iz;
  return true;
}

double PinholeCamera::maxIncidence() const { return 0.5 * 3.14159265358979323846; }

bool PinholeCamera::liftBearing(const Vector2& p, Vector3& s) const {
  if (!p.allFinite()) return false;
  s = Vector3((p.x() - cx_) / fx_, (p.y() - cy_) / fy_, 1.0).normalized();
  return true;
}

Eigen::Matrix<double, 3, 4> PosedCamera::projection() const { return K * cMw.topRows<3>(); }

bool PosedCamera::project(const Eigen::Vector3d& X, Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d c = (cMw * X.homogeneous()).head<3>();
  if (!(c.z() > 0)) return false;
  pixel = (K * c).hnormalized();
  return true;
}

PinholeCamera PosedCamera::camera() const {
  if (K(0, 1) != 0.0 || K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0)
    throw std::invalid_argument("PosedCamera::camera: K has skew or is not [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
  return {K(0, 0), K(1, 1), K(0, 2), K(1, 2), static_cast<int>(std::lround(width)), static_cast<int>(std::lround(height))};
}

}  // namespace uvs::camera
