#pragma once
/// \file Types.h
/// Fixed-size Eigen types shared by every layer.

#include <Eigen/Core>

namespace uvs::common {

/// A twist (v, w) or any other 6-vector: v first (m/s), then w (rad/s), as ViSP's vpColVector of a velocity.
using Vector6d = Eigen::Matrix<double, 6, 1>;

}  // namespace uvs::common
