#pragma once
/// \file MetricUpgrade.h
/// The metric upgrade of a projective kinematic model (Ruf et al., Table 1, lower half): the arm's joint
/// axes and the Denavit-Hartenberg-like quantities that a similarity leaves unchanged, from the calibrated
/// joint operators alone, without calibrating the cameras.
///
/// ## Method
/// Each operator is conjugate to a Euclidean rotation generator: Ĥ_i = H T_i H⁻¹ with
/// T_i = [[ [w_i]x, v_i ], [0, 0]] (|w_i| = 1, since Ĥ³ = -Ĥ) and H the unknown projective-to-Euclidean
/// frame change (X_P = H X_E). Every Euclidean motion keeps the absolute dual quadric Ω* = diag(1, 1, 1, 0),
/// so its generators satisfy T Ω* + Ω* Tᵀ = 0, and in the projective frame Ĥ_i Q + Q Ĥ_iᵀ = 0 for
/// Q = H Ω* Hᵀ. That is 10 linear equations per joint in the 10 entries of the symmetric Q; the joints of
/// an arm whose axes are not all parallel leave a one-dimensional solution, found as the smallest right
/// singular vector of the stacked system (each joint's equations weighted alike: the operators are unit
/// speed). The rank-3 form is then imposed (Q's eigen-decomposition with its smallest eigenvalue set to
/// zero, the sign that makes the other three positive), and H = [v1 √λ1, v2 √λ2, v3 √λ3, v4] gives
/// H Ω* Hᵀ = Q: it is the upgrade up to a similarity (a rotation, a translation and a scale of E that Ω*
/// cannot see). In E each T_i = H⁻¹ Ĥ_i H gives the axis direction w_i (the antisymmetric part of its
/// rotation block) and the point p_i = w_i x v_i of the axis nearest the origin.
///
/// The similarity-invariant quantities: the angle between consecutive axes, and the distance between
/// consecutive axes (the length of their common normal; for axes within 5 deg of parallel, where the common
/// normal is ill-conditioned, the distance between the lines across their mean direction)
/// divided by the largest of these distances.
///
/// ## Frame normalisation
/// With exact operators the solution is covariant: in another projective frame X_P' = G X_P the operators
/// are G Ĥ_i G⁻¹ and the quadric G Q Gᵀ. With noisy ones the least-squares solution minimises an algebraic
/// residual whose weighting is the frame's: the same operators in two frames give two answers. So the
/// solve is repeated in the frame it found, normalised: metric (Q = diag(1, 1, 1, 0)), its origin the point
/// nearest every axis (least squares), its unit their RMS distance from it, the unknowns and equations
/// weighted so that the residual's norm is its Frobenius norm (unchanged by the frame's remaining
/// rotation). The passes stop when the invariants move by less than 1e-10 (about 1e-3 per pass: 5-6
/// passes; at most 30); the answer is then that of a frame the operators define, not the one they came in:
/// tests/projective/test_metric_upgrade.cpp gives the same noisy operators in six random frames and gets
/// the same invariants to 1e-7 deg.
///
/// ## Refusal
/// The system is solved with each joint's rows divided by its operator's norm. Its null space is taken as
/// one-dimensional only when the second smallest singular value is above `null_floor` times the largest
/// and `min_gap` times the smallest, at every pass, the first (in the operators' own frame) included: for a
/// set that leaves more than one quadric the passes would drift to frames as arbitrary as the quadric they
/// pick, so the test cannot wait for the last. With exact operators this refuses every joint set that
/// leaves more than one quadric, in any projective frame. With noisy operators of a nearly undetermined set
/// the refusal still depends on the frame they come in (an independent check: no such set at 1e-3 relative
/// noise, 10 of 60 at 3e-2 accepted in some frames and refused in others); the answers it accepts agree.

#include <Eigen/Core>

#include "uvs/common/Status.h"

#include <string>
#include <vector>

namespace uvs::projective {

struct JointAxis {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  ///< unit, the joint's positive sense
  Eigen::Vector3d point = Eigen::Vector3d::Zero();       ///< the point of the axis nearest the origin of E
};

/// The similarity invariants of a chain of axes.
struct AxisInvariants {
  std::vector<double> angle_deg;       ///< between axes i and i+1, in [0, 180]
  std::vector<double> distance;        ///< between axes i and i+1, in E's units
  std::vector<double> distance_ratio;  ///< distance / the largest distance
};
AxisInvariants axisInvariants(const std::vector<JointAxis>& axes);

struct MetricUpgrade {
  common::Status status{common::StatusCode::not_converged, "not computed"};  ///< ok, or why the operators do not determine the upgrade
  bool ok() const { return status.ok(); }
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();  ///< X_P = H X_E, up to a similarity of E
  std::vector<JointAxis> axes;         ///< in E
  AxisInvariants invariants;
  double conic_residual = 0;           ///< RMS of Ĥ_i Q + Q Ĥ_iᵀ at the solution, |Q| = 1, each Ĥ_i of unit norm, in the last frame solved in
  double null_space_gap = 0;           ///< second smallest over smallest singular value (large: well determined)
  int normalisation_passes = 0;        ///< solves until the normalised frame stopped moving (see Frame normalisation)
  std::vector<double> non_euclidean;   ///< per joint: |the parts of H⁻¹ Ĥ_i H a rotation generator cannot have|
};

struct MetricUpgradeOptions {
  /// The null space is one-dimensional only when the second smallest singular value is at least this
  /// fraction of the largest (each joint's equations normalised): two values at round-off (1e-14, 1e-16) have
  /// any ratio, so their gap alone says nothing. > 0.
  double null_floor = 1e-8;
  double min_gap = 5.0;  ///< and at least this many times the smallest (noise leaves both small), > 1
  /// Solve again in the normalised metric frame until it stops moving (see Frame normalisation); false: the
  /// single solve in the operators' own frame, whose answer with noisy operators depends on that frame.
  bool normalise_frame = true;
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// The upgrade from the joint operators at the zero configuration (at least 2, with Ĥ³ = -Ĥ).
/// Not ok (with the reason) when the operators leave more than one invariant quadric (one joint; parallel
/// axes only; two intersecting or parallel axes; a spherical wrist alone: its three axes meet in a point and
/// leave two) or when the quadric is not of rank 3.
MetricUpgrade metricUpgrade(const std::vector<Eigen::Matrix4d>& operators, const MetricUpgradeOptions& options = {});

/// The axes of a Euclidean chain from twist matrices ξ̂_i = [[ [w]x, v ], [0, 0]] (e.g. (dT/dq_i) T⁻¹ of a
/// simulated arm at q = 0): the reference the upgrade is compared with.
std::vector<JointAxis> axesOfTwists(const std::vector<Eigen::Matrix4d>& twists);

}  // namespace uvs::projective
