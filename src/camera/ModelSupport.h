#pragma once
// What the model sources share (not installed): parameter checks and the projection with its Jacobian by
// forward-mode automatic differentiation of a model's equations.
#include <ceres/jet.h>

#include <Eigen/Core>

#include <cmath>
#include <stdexcept>

namespace uvs::camera::detail {


inline constexpr double kPi = 3.14159265358979323846;

inline void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

using Jet3 = ceres::Jet<double, 3>;

// The model's equations p = f(X) evaluated on doubles, or on jets for d p / d X (forward-mode automatic
// differentiation: exact derivatives of the same expressions).
template <typename Model>
inline bool projectWith(const Model& f, const Eigen::Vector3d& X, Eigen::Vector2d& p, Eigen::Matrix<double, 2, 3>* J) {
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

// The half-aperture coefficient of the DS and EUCM projectable cones (Usenko et al., eq. 44).
inline double coneW(double alpha) { return alpha > 0.5 ? (1 - alpha) / alpha : alpha / (1 - alpha); }


}  // namespace uvs::camera::detail
