#pragma once
/// \file ProjectiveServo.h
/// Visual control with projective kinematics (Ruf et al., §4, eq. 19-25):
/// the motor-image Jacobian of a point for both cameras of the rig, and the
/// joint-velocity law dq/dt = -lambda J⁺ (s - s*) stacked over both images and
/// all markers (the seed prints it transposed; eq. 24 should read dtheta_i/dt).

#include <Eigen/Core>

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
  void validate() const;         ///< throws std::invalid_argument naming the field
};

/// dq = -lambda(|e|) J⁺ e (plus the optional null-space task), then scaled to the speed limit and so
/// that q + dq dt stays inside [q_min, q_max] (pass empty vectors for no limits). The law only needs an
/// image Jacobian: the metric and Broyden baselines of `uvs projective servo` call it with theirs.
/// Units: e in pixels, J in pixels per radian, dq in rad/s, |e| of the adaptive gain = max |e_i| (px).
struct ServoCommand {
  Eigen::VectorXd dq;
  double gain = 0.0;
  double scale = 1.0;          ///< <1 when a speed or joint limit scaled the command
  double condition = 0.0;      ///< of J (infinite when rank deficient)
  int rank = 0;                ///< directions of J kept (singular value > 1e-7 of the largest)
  bool limited_by_joint = false;
  int limiting_joint = -1;     ///< the joint whose limit scaled the command most (0-based), -1 if none
};
ServoCommand projectiveServoLaw(const ProjectiveServoOptions& options, const Eigen::MatrixXd& J, const Eigen::VectorXd& e,
                                const Eigen::VectorXd& q, double dt, const Eigen::VectorXd& q_min,
                                const Eigen::VectorXd& q_max);

}  // namespace uvs::projective
