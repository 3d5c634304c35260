#pragma once
/// \file JointFrameManifold.h
/// The 10-dimensional manifold of projective rotation operators Ĥ = A Ĵ A⁻¹,
/// parametrised by the frame A (16 ambient coordinates, row-major):
/// Plus(A, delta) = A (I + sum_k delta_k E_k), the first-order form of docs/notes.md's
/// A exp(sum_k delta_k E_k) (the same tangent space and Jacobian at delta = 0;
/// the exponential overflowed on the large steps Ceres probes when it projects
/// gradients), with E_k spanning a complement of
/// Ĵ's commutant (E13, E14, E23, E24, E31, E32, E41, E42, diag(1, -1, 0, 0),
/// E12 + E21; docs/notes.md §4). Moving A along the commutant leaves Ĥ
/// unchanged; these 10 directions change it.

#include <ceres/manifold.h>

#include <Eigen/Core>

#include <array>

namespace uvs::projective {

class JointFrameManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 16; }
  int TangentSize() const override { return 10; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  /// The coordinates of x⁻¹y - I on the basis: Minus(Plus(x, delta), x) = delta exactly.
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
  /// The basis E_k.
  static const std::array<Eigen::Matrix4d, 10>& basis();
};

}  // namespace uvs::projective
