#pragma once
/// \file ProjectiveServo.h
/// Visual control with projective kinematics (Ruf et al., §4, eq. 19-25):
/// the motor-image Jacobian of a point for both cameras of the rig, and the
/// joint-velocity law dq/dt = -lambda J⁺ (s - s*) stacked over both images and
/// all markers (the seed prints it transposed; eq. 24 should read dtheta_i/dt).

#include <Eigen/Core>

#include <optional>

#include "uvs/common/Status.h"

#include <cstdint>
#include <string>

#include "uvs/projective/ProjectiveKinematics.h"

namespace uvs::projective {

/// J (left) and J' (right), 2 x joints each, of the projective point M (the
/// current reconstruction) at the configuration of `data` (after
/// forwardKinematics): J_H = [Ĥ_1(Q) M ... Ĥ_n(Q) M] (eq. 21), J = J_G(P M) P J_H
/// (eq. 22-23). Independent of the free scale of M. False if M projects to infinity.
bool motorImageJacobian(const ProjectiveModel& model, const ProjectiveData& data, const Vector4d& M,
                        Eigen::Matrix<double, 2, Eigen::Dynamic>& J, Eigen::Matrix<double, 2, Eigen::Dynamic>& Jp);

struct ProjectiveServoOptions {
  double lambda = 0.5;           ///< gain (1/s); with adaptive, the gain at zero error
  bool adaptive = false;         ///< vpAdaptiveGain-like: lambda(x) = (l0 - linf) exp(-slope x / (l0 - linf)) + linf
  double lambda_inf = 0.1;       ///< adaptive: gain at large error
  double slope = 5.0;            ///< adaptive: slope of the gain at zero error
  double damping = 0.0;          ///< mu: (JᵀJ + mu² I)⁻¹ Jᵀ near singularities
  double max_joint_speed = 0.0;  ///< rad/s, 0 = none: the whole dq is scaled to respect it
  /// Secondary task when J has spare directions (rank < joints: fewer markers, a redundant arm):
  /// dq += -k P ∇h with h = ½ Σ ((q_i - c_i) / (q_max_i - q_min_i))², c the middle of the range and
  /// P the projector onto J's null space, so that it moves the joints away from their limits
  /// without changing the image velocities to first order. 0 = off; needs q_min, q_max.
  double limit_avoidance = 0.0;
  /// With q_min, q_max: clamp drives a joint that would cross its limit onto it and solves the other joints
  /// again for the image motion it no longer gives (the error keeps decreasing through them); scale shrinks
  /// the whole command instead (the direction is kept, and the loop stops at the limit).
  enum class JointLimitMode { clamp, scale } joint_limits = JointLimitMode::clamp;
  void validate() const;         ///< throws std::invalid_argument naming the field
};

/// dq = -lambda(|e|) J⁺ e (plus the optional null-space task and feed-forward), with the joint limits
/// handled as options.joint_limits says so that q + dq dt stays inside [q_min, q_max] (pass empty vectors
/// for no limits), then scaled to the speed limit. The law only needs an
/// image Jacobian: the metric and Broyden baselines of `uvs projective servo` call it with theirs.
/// Units: e in pixels, J in pixels per radian, dq in rad/s, |e| of the adaptive gain = max |e_i| (px).
/// Up to 12 joints; the only heap allocation is the returned dq. \throws std::invalid_argument on sizes
/// that do not match (e and J's rows, q and J's columns).
struct ServoCommand {
  Eigen::VectorXd dq;
  double gain = 0.0;
  double scale = 1.0;          ///< <1 when the speed limit (or, in scale mode, a joint limit) scaled the command
  double condition = 0.0;      ///< of J (infinite when rank deficient)
  int rank = 0;                ///< directions of J kept (singular value > 1e-7 of the largest)
  bool limited_by_joint = false;
  std::optional<int> limiting_joint;  ///< a joint held at its limit this period (0-based; the first)
};
/// dq_ff (optional, joint velocities) is added before the limits: the feed-forward of a moving target
/// s*(t) = s(q*(t)), where J⁺ ds*/dt = dq*/dt.
ServoCommand projectiveServoLaw(const ProjectiveServoOptions& options, const Eigen::MatrixXd& J, const Eigen::VectorXd& e,
                                const Eigen::VectorXd& q, double dt, const Eigen::VectorXd& q_min,
                                const Eigen::VectorXd& q_max, const Eigen::VectorXd& dq_ff = Eigen::VectorXd());

/// Inverse kinematics from images: the configuration whose predicted marker images (the model's forward
/// kinematics, eq. 18 and 2) best match `left`, `right` (2 x markers each) in least squares over both
/// cameras. Levenberg-Marquardt from q0 and from `random_starts` seeded draws (alternately within 1 rad
/// per joint of q0 and anywhere in [q_min, q_max]), each clamped to the limits. An arm reaches one tool pose with several configurations (the same images): of
/// the minima within `ambiguity_px` RMS of the best, the one closest to q0 is returned.
struct ImageInverseOptions {
  int random_starts = 48;
  int max_iterations = 100;
  double ambiguity_px = 0.5;
  double max_rms_px = 2.0;     ///< above this the images are called unreachable by the model
  std::uint64_t seed = 1;
  void validate() const;       ///< throws std::invalid_argument naming the field
};
struct ImageInverseResult {
  common::Status status{common::StatusCode::not_converged, "not computed"};  ///< ok, or why no configuration shows the images
  bool ok() const { return status.ok(); }
  Eigen::VectorXd q;
  double rms_px = 0.0;         ///< RMS over the markers of the 2D reprojection error, both cameras
  int solutions = 0;           ///< distinct minima within ambiguity_px of the best
};
/// \throws std::invalid_argument on sizes that do not match the model or limits with min >= max.
ImageInverseResult imageInverseKinematics(const ProjectiveModel& model, const Eigen::Matrix2Xd& left,
                                          const Eigen::Matrix2Xd& right, const Eigen::VectorXd& q0,
                                          const Eigen::VectorXd& q_min, const Eigen::VectorXd& q_max,
                                          const ImageInverseOptions& options = {});

}  // namespace uvs::projective
