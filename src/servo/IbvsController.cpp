#include "uvs/servo/IbvsController.h"

#include "uvs/common/Robust.h"
#include "uvs/servo/TwistLimits.h"

#include <algorithm>
#include <cstdio>

#include <cmath>
#include <stdexcept>
#include <string>

namespace uvs::servo {

FixedImageReference::FixedImageReference(const camera::CentralCamera& model, const Eigen::Matrix2Xd& desired_pixels,
                                         const Eigen::VectorXd& rho)
    : s_(2 * desired_pixels.cols()), rho_(rho), pixels_(desired_pixels) {
  if (rho.size() != desired_pixels.cols())
    throw std::invalid_argument("FixedImageReference: " + std::to_string(rho.size()) + " ranges for " +
                                std::to_string(desired_pixels.cols()) + " points");
  for (Eigen::Index i = 0; i < desired_pixels.cols(); ++i) {
    Eigen::Vector3d bearing;
    if (!model.lift(desired_pixels.col(i), bearing))
      throw std::invalid_argument("FixedImageReference: desired point " + std::to_string(i + 1) +
                                  " is outside the model's liftable domain");
    s_.segment<2>(2 * i) = model.pixelToNormalized(desired_pixels.col(i));
  }
}

FixedImageReference::FixedImageReference(const Eigen::VectorXd& s_star, const Eigen::Matrix2Xd& desired_pixels,
                                         const Eigen::VectorXd& rho)
    : s_(s_star), rho_(rho), pixels_(desired_pixels) {
  if (s_star.size() != 2 * desired_pixels.cols() || rho.size() != desired_pixels.cols())
    throw std::invalid_argument("FixedImageReference: sizes of s*, pixels and ranges disagree");
}

void FixedImageReference::at(double /*t*/, ImageReferenceSample& out) const {
  out.s = s_;
  out.s_dot.setZero();
  out.rho = rho_;
  out.pixels = pixels_;
  out.w = 1.0;
}

void IbvsControllerOptions::validate() const {
  law.validate();
  faults.validate();
  if (!(convergence_px > 0.0) || !std::isfinite(convergence_px))
    throw std::invalid_argument("IbvsControllerOptions: 'convergence_px' must be finite and > 0 (got " +
                                std::to_string(convergence_px) + ")");
  if (min_points < 3) throw std::invalid_argument("IbvsControllerOptions: 'min_points' must be >= 3 (6 dof need 3 points at least)");
  if (!(max_condition > 1.0)) throw std::invalid_argument("IbvsControllerOptions: 'max_condition' must be > 1");
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("IbvsControllerOptions: 'dt' must be finite and > 0");
  if (!(max_linear_acceleration >= 0.0) || !std::isfinite(max_linear_acceleration))
    throw std::invalid_argument("IbvsControllerOptions: 'max_linear_acceleration' must be finite and >= 0 (0 = no limit)");
  if (!(max_angular_acceleration >= 0.0) || !std::isfinite(max_angular_acceleration))
    throw std::invalid_argument("IbvsControllerOptions: 'max_angular_acceleration' must be finite and >= 0 (0 = no limit)");
}

IbvsController::IbvsController(const camera::CentralCamera& model, const ImageReference& reference,
                               const IbvsControllerOptions& options)
    : model_(model),
      reference_(reference),
      options_(options),
      law_(options.law),
      n_(reference.points()),
      gate_(reference.points(), 1) {
  options_.validate();
  const Eigen::Index n = n_;
  ref_.s.setZero(2 * n);
  ref_.s_dot.setZero(2 * n);
  ref_.rho.setZero(n);
  ref_.pixels.setZero(2, n);
  L_.setZero(2 * n, 6);
  Ld_.setZero(2 * n, 6);
  e_.setZero(2 * n);
  s_dot_.setZero(2 * n);
  measured_.assign(static_cast<std::size_t>(n), 1);
  frame_s_.setZero(2 * n);
  weights_.setOnes(n);
  frame_known_.assign(static_cast<std::size_t>(n), 0);
  frame_raw_.setZero(2 * n);
  frame_raw_known_.assign(static_cast<std::size_t>(n), 0);
}

bool IbvsController::motionBetween(long from, long to, common::Vector6d& c) const {
  c.setZero();
  if (to - from > commands_.capacity()) return false;
  commands_.forEach(from, to, [&c](const common::Vector6d& command) { c += command; });
  c *= options_.dt;
  return true;
}

bool IbvsController::predict(const Eigen::Vector2d& s, double rho, const common::Vector6d& motion,
                             Eigen::Vector2d& out) const {
  if (motion.isZero(0.0)) {
    out = s;
    return true;
  }
  camera::CentralCamera::Matrix26 Li;
  if (!model_->interactionMatrix(s, rho, Li)) return false;
  out = s + Li * motion;
  return true;
}

std::string IbvsController::notMeasured() const {  // "3, 7" (1-based)
  std::string s;
  for (int i = 0; i < n_; ++i)
    if (!measured(i)) s += (s.empty() ? "" : ", ") + std::to_string(i + 1);
  return s;
}

// Every exit records the command it returns (zero unless running), for the predictions of later periods.
StepStatus IbvsController::done(StepStatus status, const common::Vector6d& v) {
  commands_.record(v);
  last_command_ = v;
  return status;
}

// The reference's clock, held back while the commands were scaled (retiming).
void IbvsController::advanceClock(double t) {
  if (started_) lag_ += (1.0 - last_scale_) * (t - last_t_);
  started_ = true;
  last_t_ = t;
  last_scale_ = 1.0;
  t_ref_ = t - lag_;
}

// The features measured in this period, in e_ as normalised coordinates.
void IbvsController::readMeasurement(const PointMeasurement& meas) {
  std::fill(measured_.begin(), measured_.end(), 1);
  for (int i : meas.lost)
    if (i >= 0 && i < n_) measured_[static_cast<std::size_t>(i)] = 0;
  for (int i = 0; i < n_; ++i)
    if (!meas.pixels.col(i).allFinite()) measured_[static_cast<std::size_t>(i)] = 0;
  for (int i = 0; i < n_; ++i)
    if (measured(i)) e_.segment<2>(2 * i) = model_->pixelToNormalized(meas.pixels.col(i));
}

// The robust weights of the fresh features in e_ (their frame taken at frame_instant), swaps exchanged back:
// each is compared with the last frame's estimate, and a feature rejected there also with its own rejected
// measurement, both moved by the commands that acted in between.
void IbvsController::weighFresh(long frame_instant, const PointMeasurement& meas) {
  gate_.clearPredictions();
  const int D = options_.faults.actuation_delay_periods;
  common::Vector6d motion;
  if (have_frame_ && motionBetween(frame_period_ - D, frame_instant - D, motion)) {
    for (int i = 0; i < n_; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      Eigen::Vector2d p, q;
      if (!measured(i) || !frame_known_[u] || !predict(frame_s_.segment<2>(2 * i), range(meas, i), motion, p)) continue;
      gate_.setPrediction(i, p);
      if (frame_raw_known_[u] && predict(frame_raw_.segment<2>(2 * i), range(meas, i), motion, q)) gate_.setAlternative(i, q);
    }
  }
  const camera::CentralCamera::Intrinsics K = model_->intrinsics();
  gate_.weigh(e_, measured_, true, options_.faults.robust_min_sigma_px,
              [&K](const Eigen::Vector2d& d) { return std::hypot(d.x() * K.fx, d.y() * K.fy); });
  weights_ = gate_.weights();
}

// The frame the next one is predicted from: a rejected feature's prediction in its place.
void IbvsController::rememberFrame(long frame_instant) {
  for (int i = 0; i < n_; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    frame_raw_known_[u] = measured_[u] && weights_(i) <= 0 ? 1 : 0;
    if (frame_raw_known_[u]) frame_raw_.segment<2>(2 * i) = e_.segment<2>(2 * i);
    if (measured_[u] && weights_(i) > 0) {
      frame_s_.segment<2>(2 * i) = e_.segment<2>(2 * i);
      frame_known_[u] = 1;
    } else if (measured_[u] && frame_known_[u]) {
      frame_s_.segment<2>(2 * i) = gate_.predictions().segment<2>(2 * i);
    } else {
      frame_known_[u] = 0;
    }
  }
  frame_period_ = frame_instant;
  have_frame_ = true;
}

// The measured features moved to the instant the command acts (when predicting), and their RMS pixel error.
StepStatus IbvsController::predictedError(const PointMeasurement& meas, const common::Vector6d& ahead, bool predicting) {
  measured_count_ = 0;
  double sq = 0.0;
  for (int i = 0; i < n_; ++i) {
    if (!measured(i)) continue;
    ++measured_count_;
    if (predicting) {
      Eigen::Vector2d m;
      if (!predict(e_.segment<2>(2 * i), range(meas, i), ahead, m)) {
        failed_point_ = i;
        return {Stop::outside_domain, "measured point " + std::to_string(i + 1) + " left the model's liftable domain"};
      }
      e_.segment<2>(2 * i) = m;
      sq += (model_->normalizedToPixel(m) - ref_.pixels.col(i)).squaredNorm();
    } else {
      sq += (meas.pixels.col(i) - ref_.pixels.col(i)).squaredNorm();
    }
  }
  if (measured_count_ < options_.min_points) {
    for (int i = 0; i < n_ && !failed_point_; ++i)
      if (!measured(i)) failed_point_ = i;
    return {Stop::rank_lost, "the task lost its rank: " + std::to_string(measured_count_) + " of " + std::to_string(n_) +
                                 " points measured (fewer than " + std::to_string(options_.min_points) +
                                 "; not measured: points " + notMeasured() + ")"};
  }
  error_px_ = std::sqrt(sq / measured_count_);
  return {};
}

// The error e = s - s* and the interaction matrix of the measured features, the others out of the task for
// this period; down-weighted features' rows scaled by sqrt(w) (weighted least squares).
StepStatus IbvsController::buildTask(const PointMeasurement& meas) {
  camera::CentralCamera::Matrix26 Li;
  for (int i = 0; i < n_; ++i) {
    if (!measured(i)) {
      e_.segment<2>(2 * i).setZero();
      L_.middleRows<2>(2 * i).setZero();
      Ld_.middleRows<2>(2 * i).setZero();
      continue;
    }
    const Eigen::Vector2d m = e_.segment<2>(2 * i);
    e_.segment<2>(2 * i) = m - ref_.s.segment<2>(2 * i);
    if (options_.interaction != Interaction::current) {
      if (!model_->interactionMatrix(ref_.s.segment<2>(2 * i), ref_.rho(i), Li)) {
        failed_point_ = i;
        return {Stop::outside_domain, "desired point " + std::to_string(i + 1) + " is outside the model's liftable domain"};
      }
      Ld_.middleRows<2>(2 * i) = Li;
      if (options_.interaction == Interaction::desired) continue;
    }
    if (!model_->interactionMatrix(m, range(meas, i), Li)) {
      failed_point_ = i;
      return {Stop::outside_domain, "measured point " + std::to_string(i + 1) + " left the model's liftable domain"};
    }
    L_.middleRows<2>(2 * i) = Li;
  }
  if (options_.interaction == Interaction::desired)
    L_ = Ld_;
  else if (options_.interaction == Interaction::mean)
    L_ = 0.5 * (L_ + Ld_);
  s_dot_ = ref_.s_dot;
  for (int i = 0; i < n_; ++i) {
    if (!measured(i)) {
      s_dot_.segment<2>(2 * i).setZero();
    } else if (weights_(i) < 1.0) {
      const double r = std::sqrt(weights_(i));
      L_.middleRows<2>(2 * i) *= r;
      e_.segment<2>(2 * i) *= r;
      s_dot_.segment<2>(2 * i) *= r;
    }
  }
  return {};
}

// The law on the task, a safe stop when a partial task is singular, the acceleration limits.
StepStatus IbvsController::command(common::Vector6d& v) {
  status_ = law_.compute(L_, e_, &s_dot_, v);
  min_rank_ = std::min(min_rank_, status_.rank);
  max_condition_ = std::max(max_condition_, status_.condition);
  const bool partial = measured_count_ < n_;
  if (partial && (!status_.fullRank() || !(status_.condition <= options_.max_condition))) {
    v.setZero();
    for (int i = 0; i < n_ && !failed_point_; ++i)
      if (!measured(i)) failed_point_ = i;
    char c[40];
    std::snprintf(c, sizeof c, "%.3g", status_.condition);
    return {Stop::rank_lost, "the task lost its rank: " + std::to_string(measured_count_) + " of " + std::to_string(n_) +
                                 " points measured, rank " + std::to_string(status_.rank) + ", condition " + c +
                                 " (limit " + std::to_string(static_cast<int>(options_.max_condition)) +
                                 "; not measured: points " + notMeasured() + ")"};
  }
  // The acceleration limits: the change from the last command scaled as a whole.
  const double accel_scale = limitChange(v, last_command_, options_.max_linear_acceleration,
                                         options_.max_angular_acceleration, options_.dt);
  last_scale_ = status_.scale * accel_scale;
  return {};
}

StepStatus IbvsController::update(double t, const PointMeasurement& meas, common::Vector6d& v) {
  v.setZero();
  failed_point_.reset();
  if (meas.pixels.cols() != n_)
    throw std::invalid_argument("IbvsController::update: " + std::to_string(meas.pixels.cols()) +
                                " measured points for " + std::to_string(n_));
  advanceClock(t);
  const FaultHandlingOptions& faults = options_.faults;
  const int D = faults.actuation_delay_periods;
  const int age = std::max(meas.age_periods, 0);
  const bool compensate = faults.compensate_delay;
  // The commands acting from the frame's instant to the instant this command acts: the prediction's motion.
  const long k = commands_.period(), frame_instant = k - age;
  common::Vector6d ahead = common::Vector6d::Zero();
  if (compensate && age + D > 0 && !motionBetween(frame_instant - D, k, ahead))
    return done({Stop::stale_measurement, "the measurement is " + std::to_string(age) +
                                              " periods old: older than the command history (" +
                                              std::to_string(commands_.capacity()) + ")"},
                v);
  reference_.at(compensate ? t_ref_ + D * options_.dt : t_ref_, ref_);
  readMeasurement(meas);
  if (faults.robust && meas.fresh) weighFresh(frame_instant, meas);
  if (!faults.robust) weights_.setOnes();
  if (meas.fresh) rememberFrame(frame_instant);
  for (int i = 0; i < n_; ++i)
    if (measured(i) && !(weights_(i) > 0)) measured_[static_cast<std::size_t>(i)] = 0;
  StepStatus status = predictedError(meas, ahead, compensate && !ahead.isZero(0.0));
  if (!status.running()) return done(std::move(status), v);
  if (t_ref_ >= reference_.endTime() && error_px_ < options_.convergence_px) return done({Stop::converged, ""}, v);
  status = buildTask(meas);
  if (status.running()) status = command(v);
  return done(std::move(status), v);
}

}  // namespace uvs::servo
