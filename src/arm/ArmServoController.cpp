#include "uvs/arm/ArmServoController.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "uvs/common/Progress.h"
#include "uvs/common/Robust.h"

namespace uvs::arm {

PlannedGoalPath::PlannedGoalPath(const projective::ProjectiveModel& model, const Vector6& q0, const Vector6& q_goal,
                                 double duration_s)
    : model_(model), ws_(model), q0_(q0), delta_(q_goal - q0), T_(duration_s) {
  if (!(duration_s > 0)) throw std::invalid_argument("PlannedGoalPath: the duration must be > 0");
}

bool PlannedGoalPath::at(double t, Eigen::VectorXd& s_ref, Eigen::VectorXd& dq_ff) {
  if (t >= T_) return false;
  const double u = t / T_, p = u * u * u * (10 - 15 * u + 6 * u * u), dp = 30 * u * u * (1 - u) * (1 - u) / T_;
  projective::forwardKinematics(model_, ws_, Eigen::VectorXd(q0_ + p * delta_));
  Eigen::Vector2d l, r;
  for (Eigen::Index k = 0; k < model_.markers.cols(); ++k) {
    if (!projective::predictMarker(model_, ws_, static_cast<int>(k), l, r)) return false;
    s_ref.segment<2>(4 * k) = l;
    s_ref.segment<2>(4 * k + 2) = r;
  }
  dq_ff = dp * delta_;
  return true;
}

double plannedPathDuration(const Vector6& q0, const Vector6& q_goal, double max_joint_speed, double requested_s) {
  if (requested_s > 0) return requested_s;
  const double v = max_joint_speed > 0 ? 0.5 * max_joint_speed : 0.5;
  return std::max(2.0, 1.875 * (q_goal - q0).lpNorm<Eigen::Infinity>() / v);
}

void JointLimits::validate() const {
  for (int j = 0; j < 6; ++j)
    if (!(min(j) < max(j)))
      throw std::invalid_argument("JointLimits: joint " + std::to_string(j + 1) + ": min must be < max");
}

void ArmServoSettings::validate() const {
  law.validate();
  if (!(dt > 0) || !std::isfinite(dt)) throw std::invalid_argument("ArmServoSettings::dt: must be finite and > 0");
  if (!(max_time_s > 0)) throw std::invalid_argument("ArmServoSettings::max_time_s: must be > 0");
  if (!(stop_px > 0)) throw std::invalid_argument("ArmServoSettings::stop_px: must be > 0");
  if (!(diverged_px > stop_px)) throw std::invalid_argument("ArmServoSettings::diverged_px: must be > stop_px");
  if (!(singular_condition > 1)) throw std::invalid_argument("ArmServoSettings::singular_condition: must be > 1");
  if (!(stall_decrease >= 0 && stall_decrease < 1))
    throw std::invalid_argument("ArmServoSettings::stall_decrease: must be in [0, 1)");
  faults.validate();
  if (!(max_joint_acceleration >= 0) || !std::isfinite(max_joint_acceleration))
    throw std::invalid_argument("ArmServoSettings::max_joint_acceleration: must be finite and >= 0");
  limits.validate();
}

ArmServoController::ArmServoController(ArmImageJacobian& jacobian, const ArmServoSettings& settings,
                                       const Eigen::Matrix2Xd& goal_left, const Eigen::Matrix2Xd& goal_right,
                                       ArmReference* reference)
    : jac_(jacobian),
      st_(settings),
      reference_(reference),
      q_min_(settings.limits.min),
      q_max_(settings.limits.max),
      gate_(static_cast<int>(2 * goal_left.cols()), 2) {
  st_.validate();
  if (goal_left.cols() != goal_right.cols() || goal_left.cols() == 0)
    throw std::invalid_argument("ArmServoController: the goal images must hold the same markers");
  stackFeatures(goal_left, goal_right, s_goal_);
  const Eigen::Index n = s_goal_.size();
  J_.resize(n, 6);
  e_.resize(n);
  s_ref_.resize(n);
  e_law_.resize(n);
  dq_ff_ = Eigen::VectorXd::Zero(6);
  const Eigen::Index m = goal_left.cols();
  s_track_.resize(n);
  s_alt_.resize(n);
  s_hat_.resize(n);
  s_pred_.resize(n);
  row_w_ = Eigen::VectorXd::Ones(n);
  w_ = Eigen::MatrixX2d::Ones(m, 2);
  measured_.assign(static_cast<std::size_t>(2 * m), 0);
  rejected_last_.assign(static_cast<std::size_t>(2 * m), 0);
  track_left_.resize(2, m);
  track_right_.resize(2, m);
  const double slowest = st_.law.adaptive ? st_.law.lambda_inf : st_.law.lambda;
  window_ = std::max(1, static_cast<int>(std::ceil(3.0 / (slowest * st_.dt))));
  errors_.reserve(static_cast<std::size_t>(st_.max_time_s / st_.dt) + 2);
}

bool ArmServoController::stalled(int k, double error_px) const {
  return k - window_ >= window_start_ &&
         error_px > (1.0 - st_.stall_decrease) * errors_[static_cast<std::size_t>(k - window_)];
}

void ArmServoController::applyLaw(const Vector6& q, ArmStep& step) {
  const projective::ServoCommand c =
      step.on_reference ? projective::projectiveServoLaw(st_.law, J_, e_law_, q, st_.dt, q_min_, q_max_, dq_ff_)
                        : projective::projectiveServoLaw(st_.law, J_, e_, q, st_.dt, q_min_, q_max_);
  step.dq = c.dq;
  last_rank_ = c.rank;
  last_scale_ = c.scale;
  step.condition = c.condition;
  step.limited = c.limited_by_joint;
  joint_limit_events_ += c.limited_by_joint;
  if (c.limited_by_joint && c.limiting_joint) last_limiting_joint_ = c.limiting_joint;
  singular_events_ += c.rank < 6 || c.condition > st_.singular_condition;
  max_condition_ = std::max(max_condition_, c.condition);
}

ArmStep ArmServoController::update(double t, const Vector6& q, const Eigen::Matrix2Xd& left,
                                   const Eigen::Matrix2Xd& right) {
  frame_.left = left;
  frame_.right = right;
  frame_.lost_left.clear();
  frame_.lost_right.clear();
  frame_.age_periods = 0;
  frame_.fresh = true;
  return update(t, q, frame_);
}

void ArmServoController::trackFrame(const StereoMeasurement& f, const Vector6& q_frame) {
  const Eigen::Index m = w_.rows();
  stackFeatures(f.left, f.right, s_);
  // A marker the source lists as lost is not measured, whatever its columns hold.
  for (int i : f.lost_left)
    if (i >= 0 && i < m) s_.segment<2>(4 * i).setConstant(std::numeric_limits<double>::quiet_NaN());
  for (int i : f.lost_right)
    if (i >= 0 && i < m) s_.segment<2>(4 * i + 2).setConstant(std::numeric_limits<double>::quiet_NaN());
  if (have_track_ && !f.fresh) return;  // the last frame again: its estimate stands
  // The predictions: the last estimate moved by the measured joint motion, and for a point rejected in the
  // last frame its own measurement moved the same way (a wrong estimate is not held against a point for
  // longer than a frame).
  const bool predict = have_track_ && have_J_frame_;
  if (predict) s_hat_.noalias() = s_track_ + J_frame_ * (q_frame - q_track_);
  gate_.clearPredictions();
  for (Eigen::Index p = 0; p < 2 * m; ++p) {
    const Eigen::Index r = 2 * p;  // rows (u, v) of image point p: marker p / 2, camera p % 2
    const int i = static_cast<int>(p);
    measured_[static_cast<std::size_t>(p)] = s_.segment<2>(r).allFinite();
    if (!predict || !measured_[static_cast<std::size_t>(p)]) continue;
    gate_.setPrediction(i, s_hat_.segment<2>(r));
    if (rejected_last_[static_cast<std::size_t>(p)])
      gate_.setAlternative(i, s_alt_.segment<2>(r) + J_frame_.middleRows<2>(r) * (q_frame - q_track_));
  }
  gate_.weigh(s_, measured_, st_.faults.robust, st_.faults.robust_min_sigma_px,
              [](const Eigen::Vector2d& d) { return d.norm(); });
  // The estimate: the measurement where it is trusted, the prediction elsewhere.
  for (Eigen::Index p = 0; p < 2 * m; ++p) {
    const Eigen::Index r = 2 * p;
    const bool measured = measured_[static_cast<std::size_t>(p)] != 0, kept = gate_.weights()(p) > 0;
    w_(p / 2, p % 2) = gate_.weights()(p);
    rejected_last_[static_cast<std::size_t>(p)] = measured && !kept;
    if (measured) s_alt_.segment<2>(r) = s_.segment<2>(r);
    if (kept) s_track_.segment<2>(r) = s_.segment<2>(r);
    else if (predict) s_track_.segment<2>(r) = s_hat_.segment<2>(r);
    else s_track_.segment<2>(r).setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  q_track_ = q_frame;
  have_track_ = true;
}

std::string ArmServoController::missingMarkers() const {
  std::string out;
  for (int c = 0; c < 2; ++c) {
    std::string list;
    for (Eigen::Index i = 0; i < w_.rows(); ++i)
      if (!(w_(i, c) > 0)) list += (list.empty() ? "" : ", ") + std::to_string(i + 1);
    if (!list.empty()) out += (out.empty() ? "" : "; ") + std::string(c ? "right: " : "left: ") + list;
  }
  return out.empty() ? "none" : out;
}

// The measured error: the frame's trusted points against the goal (RMS per 2D point, NaN when none).
double ArmServoController::measuredError() {
  for (Eigen::Index i = 0; i < w_.rows(); ++i) {
    row_w_.segment<2>(4 * i).setConstant(w_(i, 0));
    row_w_.segment<2>(4 * i + 2).setConstant(w_(i, 1));
  }
  double sq = 0;
  int kept = 0;
  for (Eigen::Index r = 0; r < s_goal_.size(); r += 2)
    if (row_w_(r) > 0) sq += (s_track_.segment<2>(r) - s_goal_.segment<2>(r)).squaredNorm(), ++kept;
  return kept ? std::sqrt(sq / kept) : std::numeric_limits<double>::quiet_NaN();
}

// The stop of this period, if any, in the order: diverged, converged, time limit, stalled, no Jacobian
// (the Jacobian J_ at the frame's joints is computed on the way).
servo::StepStatus ArmServoController::stopOf(double t, const Vector6& q_frame, const ArmStep& step, bool is_stalled,
                                             bool renewed, bool was_limited) {
  using servo::Stop;
  if (!std::isfinite(step.error_px) || step.error_px > st_.diverged_px)
    return {Stop::diverged, "diverged: image error above " + std::to_string(st_.diverged_px) + " px"};
  if (!step.on_reference && step.error_px < st_.stop_px) return {Stop::converged, "converged"};
  if (t >= st_.max_time_s) return {Stop::time_limit, "time limit"};
  if (is_stalled && !renewed) {
    if (last_limiting_joint_ && was_limited)
      return {Stop::stalled_at_limit, "stalled against the limit of joint " + std::to_string(*last_limiting_joint_ + 1) +
                                          " (the command pushes it beyond)"};
    return {Stop::stalled, "stalled away from the goal (a local minimum of the image error: J+ e = 0 with e != 0)"};
  }
  if (!jac_.jacobian(q_frame, track_left_, track_right_, J_))
    return {Stop::no_jacobian, "no Jacobian: a marker is at infinity or behind a camera of the controller's model"};
  return {};
}

// The command from J_: the features moved to the instant the command acts (q_act), weighted; a safe stop
// when the markers measured leave the task singular; the limits.
void ArmServoController::commandFromTask(const Vector6& q_frame, const Vector6& q_act, ArmStep& step) {
  J_frame_ = J_;
  have_J_frame_ = true;
  s_pred_ = s_track_;
  if (st_.faults.compensate_delay && !(q_act - q_frame).isZero(0.0)) s_pred_.noalias() += J_ * (q_act - q_frame);
  e_ = row_w_.cwiseProduct(s_pred_ - s_goal_);
  if (step.on_reference) e_law_ = row_w_.cwiseProduct(s_pred_ - s_ref_);
  const bool partial = (row_w_.array() <= 0).any();
  if (partial) J_ = row_w_.asDiagonal() * J_;
  applyLaw(q_act, step);
  if (partial && last_rank_ < 6) {
    step.dq.setZero();
    step.status = {servo::Stop::rank_lost, "rank lost: the markers measured leave the task rank " +
                                               std::to_string(last_rank_) + " < 6, stopped safely (not measured or rejected: " +
                                               missingMarkers() + ")"};
  } else {
    limitChange(q_act, step);
  }
}

ArmStep ArmServoController::update(double t, const Vector6& q, const StereoMeasurement& frame) {
  const int k = static_cast<int>(errors_.size());
  ArmStep step;
  if (frame.left.cols() != w_.rows() || frame.right.cols() != w_.rows())
    throw std::invalid_argument("ArmServoController::update: wrong number of markers");
  const servo::FaultHandlingOptions& faults = st_.faults;
  const bool compensate = faults.compensate_delay;
  joints_.record(q);
  const int age = std::clamp(frame.age_periods, 0, std::min(k, joints_.capacity() - 1));
  // The joints when the frame was taken, and when the command being computed acts.
  const Vector6 q_frame = compensate ? joints_.at(k - age) : q;
  // The joints when this command acts: the limits are checked there whether or not the features are
  // predicted (a plant's actuation delay is the plant's, told or not).
  Vector6 q_act = q;
  commands_.forEach(commands_.period() - faults.actuation_delay_periods, commands_.period(),
                    [&](const Vector6& c) { q_act += st_.dt * c; });
  trackFrame(frame, q_frame);
  step.error_px = measuredError();
  if (!s_track_.allFinite()) {  // a marker never measured yet has no estimate
    errors_.push_back(step.error_px);
    step.status = {servo::Stop::rank_lost,
                   "rank lost: markers not measured in the first frame, stopped safely (" + missingMarkers() + ")"};
    return step;
  }
  const double t_ref = tau_ + (compensate ? faults.actuation_delay_periods * st_.dt : 0.0);
  step.on_reference = reference_ && reference_->at(t_ref, s_ref_, dq_ff_);
  if (step.on_reference) {
    window_start_ = k;
    planned_ = true;
  }
  const bool is_stalled = !step.on_reference && stalled(k, step.error_px);
  bool renewed = false;
  if (is_stalled && step.error_px >= st_.stop_px && t < st_.max_time_s && (renewed = jac_.renew(q))) {
    window_start_ = k;
    ++renewals_;
  }
  const bool was_limited = last_limited_;
  errors_.push_back(step.error_px);
  unstackFeatures(s_track_, track_left_, track_right_);
  step.status = stopOf(t, q_frame, step, is_stalled, renewed, was_limited);
  if (step.status.running()) commandFromTask(q_frame, q_act, step);
  last_limited_ = step.limited;
  // The reference's clock runs at the rate the command kept.
  tau_ += st_.dt * (step.on_reference ? clock_scale_ : 1.0);
  commands_.record(step.dq);
  dq_last_ = step.dq;
  return step;
}

namespace {
// The speed at which a joint d away from its limit can still stop there braking at `a` (rad/s²): from
// v = n a dt it covers v dt + (v - a dt) dt + ... = a dt² n (n + 1) / 2, so v = a dt (sqrt(1 + 8 d / (a dt²)) - 1) / 2
// for whole n. Between them (n = m + f) the travel exceeds that curve by a dt² f (1 - f) / 2 <= a dt² / 8,
// which is taken off d: the speed is then safe for every n.
double brakingSpeed(double d, double a, double dt) {
  const double adt = a * dt;
  return 0.5 * adt * (std::sqrt(1.0 + 8.0 * std::max(0.0, d - adt * dt / 8.0) / (adt * dt)) - 1.0);
}
}  // namespace

void ArmServoController::limitChange(const Vector6& q, ArmStep& step) {
  clock_scale_ = last_scale_;
  const double a = st_.max_joint_acceleration;
  auto room = [&](int i) {  // the distance to the limit joint i moves towards
    return step.dq(i) > 0 ? q_max_(i) - q(i) : q(i) - q_min_(i);
  };
  if (a > 0) {
    // Room to brake, the whole command scaled to it: it slows down as a whole, its fastest joint at a, so
    // joint i brakes at a |dq_i| / |dq|∞ (80 % of it, the rest kept for the law's own changes).
    const double fastest = step.dq.lpNorm<Eigen::Infinity>();
    double g = 1.0;
    for (int i = 0; i < 6; ++i) {
      const double v = std::abs(step.dq(i)), d = room(i);
      if (v == 0 || !std::isfinite(d)) continue;
      const double allowed = brakingSpeed(d, 0.8 * a * v / fastest, st_.dt);
      if (v > allowed) g = std::min(g, allowed / v);
    }
    step.dq *= g;  // a joint limit's constraint, not a speed: the reference's clock keeps its rate
    // The change from the last command, scaled as a whole to a dt.
    const Vector6 change = step.dq - dq_last_;
    const double biggest = change.lpNorm<Eigen::Infinity>(), allowed = a * st_.dt;
    if (biggest > allowed) {
      const double f = allowed / biggest;
      step.dq = dq_last_ + f * change;  // a transient: the reference's clock keeps its rate
      ++accel_limited_;
    }
  }
  // Last, safety before direction: a joint still faster than it can stop at its limit (the change limit
  // kept it above the curve, or the law drives it onto the limit) is slowed alone, to its braking speed at
  // 0.8 a (within a dt of its last command when it followed the curve) and to what lands it on the limit.
  for (int i = 0; i < 6; ++i) {
    const double v = std::abs(step.dq(i)), d = room(i);
    if (v == 0 || !std::isfinite(d)) continue;
    double cap = std::max(0.0, d) / st_.dt;
    if (a > 0) cap = std::min(cap, brakingSpeed(d, 0.8 * a, st_.dt));
    if (v > cap) step.dq(i) = std::copysign(cap, step.dq(i));
  }
}

ArmLoopEnd runArmLoop(JointVelocityArm& arm, StereoPointSource& source, ArmServoController& controller,
                      const std::function<void(const ArmPeriod&)>& observer) {
  const double dt = controller.settings().dt;
  ArmLoopEnd end;
  StereoMeasurement frame;
  ArmPeriod period;
  for (int k = 0;; ++k) {
    common::reportProgress("periods", k);
    period.k = k;
    period.t = k * dt;
    period.q = arm.joints();
    if (!source.measureFrame(frame)) {
      period.step = ArmStep();
      period.step.status = {servo::Stop::features_lost, "features lost: a marker left a camera's image"};
      period.step.error_px = std::numeric_limits<double>::quiet_NaN();
    } else {
      period.step = controller.update(period.t, period.q, frame);
    }
    if (observer) observer(period);
    if (!period.step.status.running()) {
      end.status = period.step.status;
      end.periods = k + 1;
      break;
    }
    arm.setJointVelocity(period.step.dq);
  }
  arm.setJointVelocity(Vector6::Zero());
  return end;
}

}  // namespace uvs::arm
