#pragma once
/// \file ProjectiveKinematics.h
/// Projective kinematics of a serial arm (Ruf et al., eq. 9-10, 16-18): joint
/// operators Ĥ_i at the zero configuration, acting on projective points of
/// the stereo rig's reconstruction. A constant model and a per-configuration
/// workspace, as in Pinocchio.
///
/// H(q) = prod_i exp(q_i Ĥ_i) maps a point attached to the end effector,
/// reconstructed at q = 0 (M_0), to its reconstruction at q: M(q) ∝ H(q) M_0.
/// The operators at a configuration Q: Ĥ_i(Q) = 𝓗_{i-1} Ĥ_i 𝓗_{i-1}⁻¹ with
/// 𝓗_{i-1} = prod_{j<i} exp(Q_j Ĥ_j) (eq. 16-17).

#include <Eigen/Core>

#include <vector>

#include "uvs/projective/ProjectiveGeometry.h"

namespace uvs::projective {

/// The constant model: operators at zero, the rig's canonical cameras, and
/// the end-effector markers reconstructed at zero (columns, 4 x m).
struct ProjectiveModel {
  std::vector<Matrix4d> operators;
  Matrix34 P = Matrix34::Zero(), Pp = Matrix34::Zero();
  Eigen::Matrix4Xd markers;
  int joints() const { return static_cast<int>(operators.size()); }
};

/// Per-configuration workspace (no allocation once sized by the model).
struct ProjectiveData {
  explicit ProjectiveData(const ProjectiveModel& model);
  std::vector<Matrix4d> exps;           ///< exp(q_i Ĥ_i)
  std::vector<Matrix4d> prefix;         ///< 𝓗_i = prod_{j<=i} exp(q_j Ĥ_j); prefix.back() = H(q)
  std::vector<Matrix4d> operators_at_q; ///< Ĥ_i(q) (eq. 16)
  Eigen::VectorXd q;
};

/// Fills exps, prefix, operators_at_q for configuration q (size = joints).
void forwardKinematics(const ProjectiveModel& model, ProjectiveData& data, const Eigen::VectorXd& q);
/// H(q) after forwardKinematics.
inline const Matrix4d& displacement(const ProjectiveData& data) { return data.prefix.back(); }
/// Predicted left and right pixels of marker k after forwardKinematics; false if at infinity.
bool predictMarker(const ProjectiveModel& model, const ProjectiveData& data, int k, Eigen::Vector2d& left,
                   Eigen::Vector2d& right);

}  // namespace uvs::projective
