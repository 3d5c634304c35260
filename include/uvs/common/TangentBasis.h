#pragma once
/// \file TangentBasis.h
/// An orthonormal basis of the plane orthogonal to a unit vector, the same for the same vector.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace uvs::common {

/// B (3 x 2) with Bᵀ B = I and Bᵀ s = 0, s unit: the axis least aligned with s made orthogonal to it (a
/// deterministic, well-conditioned choice), then s x that.
inline Eigen::Matrix<double, 3, 2> tangentBasis(const Eigen::Vector3d& s) {
  Eigen::Index k;
  s.cwiseAbs().minCoeff(&k);
  const Eigen::Vector3d a = Eigen::Vector3d::Unit(k);
  const Eigen::Vector3d e1 = (a - a.dot(s) * s).normalized();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = e1;
  B.col(1) = s.cross(e1);
  return B;
}

}  // namespace uvs::common
