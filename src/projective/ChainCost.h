#pragma once
/// \file ChainCost.h (private to uvs::projective; tests include it)
/// Eq. 26-28: one configuration q of a chain, every marker in both images (4 residuals per marker),
/// with analytic Jacobians. Parameter blocks: the joints' frames A_i (16, row-major), then in step 3 one
/// block per marker (4); in steps 1 (one joint, q its angle from the first position, the markers at their
/// reconstruction there) and 2 the markers are fixed.
///
/// X_m = H(q) M_m with H = R_1 ... R_n, R_i = I + sin(q_i) Ĥ_i + (1 - cos(q_i)) Ĥ_i², Ĥ_i = A_i Ĵ A_i⁻¹. For
/// dA = E_kl: dĤ = [E_kl A⁻¹, Ĥ] = e_k (A⁻¹Ĥ)_l,: - Ĥ_:,k (A⁻¹)_l,: and dR = s dĤ + (1 - c)(dĤ Ĥ + Ĥ dĤ),
/// so dX_m = L_i dR_i U_i M_m with L_i, U_i the products before and after joint i. The residuals are
/// s - π(P X), whose derivative is -J_π(P X) P. Checked against central differences in the tests
/// (ChainJacobianMatchesFiniteDifferences).

#include <ceres/cost_function.h>

#include <Eigen/Core>

#include <vector>

#include "uvs/projective/ProjectiveGeometry.h"

namespace uvs::projective {

class ChainCost final : public ceres::CostFunction {
 public:
  /// s, sp: each marker's pixels in the two images; q: the joint angles; fixed_markers: the markers (4 x m)
  /// when they are not parameters (nullptr: one 4-block per marker after the frames).
  ChainCost(const Matrix34& P, const Matrix34& Pp, std::vector<Eigen::Vector2d> s, std::vector<Eigen::Vector2d> sp,
            Eigen::VectorXd q, const Eigen::Matrix4Xd* fixed_markers);
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override;

 private:
  const Matrix34 P_, Pp_;
  const std::vector<Eigen::Vector2d> s_, sp_;
  const Eigen::VectorXd q_;
  const bool fixed_;
  Eigen::Matrix4Xd M_;
};

}  // namespace uvs::projective
