#pragma once
/// \file Skew.h
/// [a]x, the cross-product matrix: skew(a) * b = a x b.

#include <Eigen/Core>

namespace uvs::common {

inline Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

}  // namespace uvs::common
