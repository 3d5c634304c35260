#pragma once
/// \file IbvsLaw.h
/// Image-based control law with a feed-forward term for a moving desired
/// feature, and the same term for a ViSP vpServo task.
///
/// Convention: the twist v = (v, w) is the camera's linear and angular
/// velocity expressed in the camera frame, as vpSimulatorCamera::setVelocity
/// (vpRobot::CAMERA_FRAME, v) takes it; e = s - s*, d s/dt = L v.
/// Imposing d e/dt = -lambda e for a desired feature s*(t) gives
///   v = -lambda L⁺ e + L⁺ d s*/dt.
/// vpServo has only the first term; feedForwardTerm() supplies the second.

#include <Eigen/Core>

#include "uvs/common/Types.h"

class vpServo;
class vpColVector;

namespace uvs::servo {

/// Options of IbvsLaw. validate() throws std::invalid_argument naming the field.
struct IbvsLawOptions {
  double lambda = 0.5;            ///< gain lambda (1/s), > 0
  double damping = 0.0;           ///< mu >= 0: L⁺ = (LᵀL + mu² I)⁻¹ Lᵀ (damped least squares)
  double rank_tolerance = 1e-8;   ///< directions with sigma < tol sigma_max are dropped (relative, in (0, 1))
  double max_linear_speed = 0.0;  ///< m/s; 0 = no limit; the whole twist is scaled to respect it
  double max_angular_speed = 0.0; ///< rad/s; 0 = no limit; the whole twist is scaled to respect it
  void validate() const;
};

/// What IbvsLaw::compute observed.
struct IbvsLawStatus {
  int rank = 0;              ///< numerical rank of L (6 = full)
  double condition = 0.0;    ///< sigma_max / sigma_min of L (infinity if rank < 6)
  double scale = 1.0;        ///< speed-limit scaling applied to the twist (1 = none)
  bool fullRank() const { return rank == 6; }
};

/// v = -lambda L⁺ e + L⁺ s*_dot, with a pseudo-inverse that handles rank
/// deficiency (truncated or damped) and optional speed limits. Works on the
/// 6x6 normal matrix, so an iteration allocates nothing for any number of
/// features.
class IbvsLaw {
 public:
  explicit IbvsLaw(const IbvsLawOptions& options = {});
  const IbvsLawOptions& options() const { return options_; }

  /// \param L interaction matrix (m x 6), \param e error s - s* (m),
  /// \param sdot_star optional derivative of the desired feature (m), or nullptr.
  /// \param v output camera twist (camera frame).
  /// Precondition (asserted): rows agree.
  IbvsLawStatus compute(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 6>>& L,
                        const Eigen::Ref<const Eigen::VectorXd>& e, const Eigen::VectorXd* sdot_star,
                        common::Vector6d& v) const;

 private:
  IbvsLawOptions options_;
};

/// Feed-forward term L⁺ ds*/dt of an eye-in-hand vpServo task, to be added to
/// the twist returned by task.computeControlLaw() (call that first: it
/// computes the pseudo-inverse used here). ds*/dt has the task's dimension.
/// \throws std::invalid_argument if the dimensions disagree.
vpColVector feedForwardTerm(const vpServo& task, const vpColVector& sdot_star);

}  // namespace uvs::servo
