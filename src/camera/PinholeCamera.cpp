#include "uvs/camera/PinholeCamera.h"

#include <Eigen/Geometry>

namespace uvs::camera {

Eigen::Matrix<double, 3, 4> PinholeCamera::projection() const { return K * cMw.topRows<3>(); }

bool PinholeCamera::project(const Eigen::Vector3d& X, Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d c = (cMw * X.homogeneous()).head<3>();
  if (!(c.z() > 0)) return false;
  pixel = (K * c).hnormalized();
  return true;
}

}  // namespace uvs::camera
