#pragma once
/// \file ArmServoController.h
/// The controller of an eye-to-hand arm servo, the reference trajectory of the planned goal path, and the
/// one loop that drives a JointVelocityArm from a StereoPointSource (ArmInterfaces.h).
///
/// Each period the controller takes the joint reading q and the measured marker pixels of both cameras,
/// and returns joint velocities dq = law(J, e) (projective::projectiveServoLaw: gain, damping, joint and
/// speed limits, optional feed-forward) with J from an ArmImageJacobian and e = s − s* the stacked image
/// error against the goal images (or against a moving reference while one is given). It stops:
/// - converged: the RMS measured image error (per 2D point) is below settings.stop_px;
/// - diverged: the error is not finite or above settings.diverged_px;
/// - time limit: t >= settings.max_time_s;
/// - stalled: the error fell by less than stall_decrease over 3 time constants (3 / the smallest gain)
///   while above stop_px and the Jacobian could not be renewed; named after the joint limit that blocks
///   the command when there is one;
/// - no Jacobian: the image Jacobian's model has a marker at infinity or behind a camera;
/// - rank lost: the markers measured (less those the robust weighting rejected) leave J rank-deficient,
///   a safe stop (zero command) whose message names the markers missing in each image; also when a marker
///   is missing from the first frame (it has no estimate yet).
///
/// Faults (docs/faults.md), from a StereoMeasurement:
/// - Delay compensation, a Smith predictor on the features from the joint readings. A frame taken `age`
///   periods ago shows the arm at the reading q_f of that instant, and the command being computed acts
///   D = actuation_delay_periods from now, when the joints are q_e = q + dt Σ (the last D commands). Each
///   feature is moved to that instant, s' = s + J(q_f, s) (q_e − q_f), and the reference is read at it.
///   The encoders are not late, so the prediction needs no velocity estimate: the measured joint motion
///   replaces the commanded one (a plant that did not follow its command is predicted as it moved).
/// - A dropped frame (fresh = false) is the last frame with its age grown: predicted the same way, never held.
/// - Robust weighting: each image point of a fresh frame is compared with its prediction, the last frame's
///   estimate moved by J (q_f − q_f,last). Tukey's biweight of the distance, with σ = max(robust_min_sigma_px,
///   median distance / 1.1774, common/Robust.h), weights its two rows; a rejected point is replaced by its prediction. A
///   point rejected twice in a row whose measurement agrees with its own last one (moved by J Δq) is taken
///   back (a wrong first estimate costs one frame). Two rejected points of one image, each within reach of
///   the other's prediction, are a swap: exchanged back.
/// - Markers not measured leave the task for the period (their rows weigh 0, their estimate is predicted),
///   while the rest keep J of rank 6.
/// - The command is scaled as a whole to the speed limit (law.max_joint_speed) and its change from the last
///   command to max_joint_acceleration dt: the direction of the command, and of its change, is kept.
///   A command scaled to the speed limit slows the reference's clock by the same factor (referenceTime()),
///   so the planned path's feed-forward is retimed rather than lost. The acceleration's transient scaling
///   and the braking before a joint limit do not: a reference held at a limit would never end, and the
///   stall guard could not stop the loop there.
///
/// \code
/// uvs::arm::ProjectiveImageJacobian jac(model);   // a calibrated projective model (model file)
/// uvs::arm::ArmServoController controller(jac, settings, goal_left, goal_right);
/// MyArm arm;  MyStereoTracker source;              // : JointVelocityArm, : StereoPointSource
/// const uvs::arm::ArmLoopEnd end = uvs::arm::runArmLoop(arm, source, controller);  // at settings.dt
/// \endcode

#include <Eigen/Core>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "uvs/arm/ArmInterfaces.h"
#include "uvs/arm/ImageJacobians.h"
#include "uvs/projective/ProjectiveServo.h"
#include "uvs/servo/FaultHandling.h"
#include "uvs/servo/StepStatus.h"

namespace uvs::arm {

/// A moving image target: the servo follows it, with a joint feed-forward, until it ends.
class ArmReference {
 public:
  virtual ~ArmReference() = default;
  /// For t before its end: the target s_ref(t) (stacked as the features) and the joint feed-forward dq_ff
  /// (rad/s), and true. False from its end on (the target is then the goal images).
  virtual bool at(double t, Eigen::VectorXd& s_ref, Eigen::VectorXd& dq_ff) = 0;
};

/// The planned goal path of the projective servo: the joints follow the quintic
/// q(t) = q0 + (10u³ − 15u⁴ + 6u⁵)(q_goal − q0), u = t/T, and the target is the model's predicted marker
/// images along it (eq. 18 and 2), with dq/dt as feed-forward.
class PlannedGoalPath final : public ArmReference {
 public:
  /// `model` must outlive the path; duration_s > 0.
  PlannedGoalPath(const projective::ProjectiveModel& model, const Vector6& q0, const Vector6& q_goal, double duration_s);
  PlannedGoalPath(const projective::ProjectiveModel&&, const Vector6&, const Vector6&, double) = delete;
  bool at(double t, Eigen::VectorXd& s_ref, Eigen::VectorXd& dq_ff) override;
  double duration() const { return T_; }

 private:
  const projective::ProjectiveModel& model_;
  projective::ProjectiveData ws_;
  Vector6 q0_, delta_;
  double T_;
};

/// The duration of a planned goal path from q0 to q_goal: 1.875 |Δq|∞ / v with v half the speed limit (room
/// left for the feedback; 0.5 rad/s without a limit), at least 2 s; or `requested_s` when it is > 0.
double plannedPathDuration(const Vector6& q0, const Vector6& q_goal, double max_joint_speed, double requested_s);

struct ArmServoSettings {
  projective::ProjectiveServoOptions law;
  double dt = 0.02;            ///< control period (s)
  double max_time_s = 120.0;
  double stop_px = 0.05;       ///< converged when the measured RMS error falls below this
  double diverged_px = 1e4;    ///< stopped as diverged above this
  double singular_condition = 1e3;  ///< periods with cond(J) above this (or rank < 6) count as singular
  double stall_decrease = 0.1;
  JointLimits limits;
  /// Faults (see the file comment): the actuation delay, the Smith predictor from the joint readings, the
  /// robust gate (servo/FaultHandling.h); the defaults change nothing for a source that measures when asked.
  servo::FaultHandlingOptions faults;
  double max_joint_acceleration = 0.0;  ///< rad/s², every joint, >= 0 (0: none); the command's change is scaled
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// One period's result. The stops (servo::Stop, StepStatus.h): converged, diverged, time_limit, stalled,
/// stalled_at_limit, no_jacobian, rank_lost; and features_lost from the loop, when the source gives no frame.
struct ArmStep {
  servo::StepStatus status;      ///< the stop (none: it goes on) and its reason in words
  Vector6 dq = Vector6::Zero();  ///< the command (zero when stopping)
  double error_px = 0;         ///< RMS over the markers of the measured 2D error to the goal, both cameras
  double condition = 0;        ///< of the Jacobian used
  bool limited = false;        ///< a joint limit shaped this period's command
  bool on_reference = false;   ///< servoed on the moving reference
};

class ArmServoController {
 public:
  /// `jacobian` and `reference` (optional) must outlive the controller. Goal images: 2 x m each.
  ArmServoController(ArmImageJacobian& jacobian, const ArmServoSettings& settings, const Eigen::Matrix2Xd& goal_left,
                     const Eigen::Matrix2Xd& goal_right, ArmReference* reference = nullptr);
  /// One period at time t with the joint reading q and the measured pixels (a complete frame taken now).
  ArmStep update(double t, const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right);
  /// One period at time t with the joint reading q (now) and a frame of any age, with markers missing.
  ArmStep update(double t, const Vector6& q, const StereoMeasurement& frame);

  const ArmServoSettings& settings() const { return st_; }
  int jointLimitEvents() const { return joint_limit_events_; }
  std::optional<int> lastLimitingJoint() const { return last_limiting_joint_; }  ///< 0-based
  int singularEvents() const { return singular_events_; }
  double maxCondition() const { return max_condition_; }
  int renewals() const { return renewals_; }
  bool followedReference() const { return planned_; }
  /// The reference's clock: t less the time scaled commands lost (s).
  double referenceTime() const { return tau_; }
  /// The robust weight of each image point in the last period (m x 2: left, right; 0 rejected or missing),
  /// and over the run the points rejected and the swaps exchanged back.
  const Eigen::MatrixX2d& weights() const { return w_; }
  int rejectedPoints() const { return gate_.rejectedCount(); }
  int swapsDetected() const { return gate_.swapCount(); }
  /// Periods whose command the acceleration limit scaled.
  int accelerationLimitedPeriods() const { return accel_limited_; }

 private:
  bool stalled(int k, double error_px) const;
  void applyLaw(const Vector6& q, ArmStep& step);
  // The frame's estimate s_track_ at its instant q_track_: robust weights, fills and swaps (fresh frames).
  void trackFrame(const StereoMeasurement& frame, const Vector6& q_frame);
  // The acceleration limit on the command's change, then the joint ranges at q (the joints when it acts).
  void limitChange(const Vector6& q, ArmStep& step);
  // The steps of update(): the measured error, the stop (if any), the command.
  double measuredError();
  servo::StepStatus stopOf(double t, const Vector6& q_frame, const ArmStep& step, bool is_stalled, bool renewed,
                           bool was_limited);
  void commandFromTask(const Vector6& q_frame, const Vector6& q_act, ArmStep& step);
  std::string missingMarkers() const;

  ArmImageJacobian& jac_;
  ArmServoSettings st_;
  ArmReference* reference_;
  Eigen::VectorXd s_goal_, s_, e_, s_ref_, e_law_, dq_ff_, q_min_, q_max_;
  Eigen::MatrixXd J_;
  std::vector<double> errors_;  ///< measured error of every period so far
  int window_ = 1, window_start_ = 0;
  bool last_limited_ = false, planned_ = false;
  int joint_limit_events_ = 0, singular_events_ = 0, renewals_ = 0;
  std::optional<int> last_limiting_joint_;
  double max_condition_ = 0;
  // Faults.
  servo::CommandRing joints_;    ///< the joint readings, by period
  servo::CommandRing commands_;  ///< the commands sent, by period
  servo::RobustGate gate_;       ///< over the image points: point p is marker p / 2 in camera p % 2
  Eigen::VectorXd s_track_, s_alt_, s_hat_, s_pred_, row_w_;
  Eigen::MatrixXd J_frame_;
  Eigen::MatrixX2d w_;
  std::vector<char> measured_, rejected_last_;
  Vector6 q_track_ = Vector6::Zero(), dq_last_ = Vector6::Zero();
  StereoMeasurement frame_;
  Eigen::Matrix2Xd track_left_, track_right_;
  bool have_track_ = false, have_J_frame_ = false;
  double tau_ = 0, clock_scale_ = 1, last_scale_ = 1;
  int accel_limited_ = 0, last_rank_ = 6;
};

/// One period as the observer sees it, after the controller and before the command is sent.
struct ArmPeriod {
  int k = 0;
  double t = 0;
  Vector6 q;
  ArmStep step;
};

struct ArmLoopEnd {
  servo::StepStatus status;  ///< the stop and its reason in words
  int periods = 0;
};

/// Runs the loop at the controller's period (its settings' dt): reads the joints, measures, asks the
/// controller, sends dq; a failed measurement stops it as features_lost. The arm is sent zero velocities when
/// it ends.
ArmLoopEnd runArmLoop(JointVelocityArm& arm, StereoPointSource& source, ArmServoController& controller,
                      const std::function<void(const ArmPeriod&)>& observer = {});

}  // namespace uvs::arm
