#include "uvs/arm/ArmServoController.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "uvs/common/Progress.h"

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
  limits.validate();
}

ArmServoController::ArmServoController(ArmImageJacobian& jacobian, const ArmServoSettings& settings,
                                       const Eigen::Matrix2Xd& goal_left, const Eigen::Matrix2Xd& goal_right,
                                       ArmReference* reference)
    : jac_(jacobian), st_(settings), reference_(reference), q_min_(settings.limits.min), q_max_(settings.limits.max) {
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
  step.condition = c.condition;
  step.limited = c.limited_by_joint;
  joint_limit_events_ += c.limited_by_joint;
  if (c.limited_by_joint) last_limiting_joint_ = c.limiting_joint;
  singular_events_ += c.rank < 6 || c.condition > st_.singular_condition;
  max_condition_ = std::max(max_condition_, c.condition);
}

ArmStep ArmServoController::update(double t, const Vector6& q, const Eigen::Matrix2Xd& left,
                                   const Eigen::Matrix2Xd& right) {
  const int k = static_cast<int>(errors_.size());
  ArmStep step;
  stackFeatures(left, right, s_);
  if (s_.size() != s_goal_.size()) throw std::invalid_argument("ArmServoController::update: wrong number of markers");
  e_ = s_ - s_goal_;
  step.error_px = std::sqrt(e_.squaredNorm() / double(s_.size() / 2));
  step.on_reference = reference_ && reference_->at(t, s_ref_, dq_ff_);
  if (step.on_reference) {
    e_law_ = s_ - s_ref_;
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
  if (!std::isfinite(step.error_px) || step.error_px > st_.diverged_px) {
    step.stop = ArmStop::diverged;
    step.message = "diverged: image error above " + std::to_string(st_.diverged_px) + " px";
  } else if (!step.on_reference && step.error_px < st_.stop_px) {
    step.stop = ArmStop::converged;
    step.message = "converged";
  } else if (t >= st_.max_time_s) {
    step.stop = ArmStop::time_limit;
    step.message = "time limit";
  } else if (is_stalled && !renewed) {
    const bool at_limit = last_limiting_joint_ >= 0 && was_limited;
    step.stop = at_limit ? ArmStop::stalled_at_limit : ArmStop::stalled;
    step.message = at_limit ? "stalled against the limit of joint " + std::to_string(last_limiting_joint_ + 1) +
                                  " (the command pushes it beyond)"
                            : "stalled away from the goal (a local minimum of the image error: J+ e = 0 with e != 0)";
  } else if (!jac_.jacobian(q, left, right, J_)) {
    step.stop = ArmStop::no_jacobian;
    step.message = "no Jacobian: a marker is at infinity or behind a camera of the controller's model";
  } else {
    applyLaw(q, step);
  }
  last_limited_ = step.limited;
  return step;
}

ArmLoopEnd runArmLoop(JointVelocityArm& arm, StereoPointSource& source, ArmServoController& controller, double dt,
                      const std::function<void(const ArmPeriod&)>& observer) {
  ArmLoopEnd end;
  Eigen::Matrix2Xd left, right;
  ArmPeriod period;
  for (int k = 0;; ++k) {
    common::reportProgress("periods", k);
    period.k = k;
    period.t = k * dt;
    period.q = arm.joints();
    if (!source.measure(left, right)) {
      period.step = ArmStep();
      period.step.stop = ArmStop::features_lost;
      period.step.error_px = std::numeric_limits<double>::quiet_NaN();
      period.step.message = "features lost: a marker left a camera's image";
    } else {
      period.step = controller.update(period.t, period.q, left, right);
    }
    if (observer) observer(period);
    if (period.step.stop != ArmStop::none) {
      end.stop = period.step.stop;
      end.message = period.step.message;
      end.periods = k + 1;
      break;
    }
    arm.setJointVelocity(period.step.dq);
  }
  arm.setJointVelocity(Vector6::Zero());
  return end;
}

}  // namespace uvs::arm
