#include "uvs/servo/IbvsController.h"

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
  if (!(convergence_px > 0.0) || !std::isfinite(convergence_px))
    throw std::invalid_argument("IbvsControllerOptions: 'convergence_px' must be finite and > 0 (got " +
                                std::to_string(convergence_px) + ")");
  if (min_points < 3) throw std::invalid_argument("IbvsControllerOptions: 'min_points' must be >= 3 (6 dof need 3 points at least)");
  if (!(max_condition > 1.0)) throw std::invalid_argument("IbvsControllerOptions: 'max_condition' must be > 1");
}

IbvsController::IbvsController(const camera::CentralCamera& model, const ImageReference& reference,
                               const IbvsControllerOptions& options)
    : model_(model), reference_(reference), options_(options), law_(options.law), n_(reference.points()) {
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
}

namespace {

// "points 3, 7" (1-based) of the features not measured.
std::string missingPoints(const std::vector<char>& measured) {
  std::string s;
  for (std::size_t i = 0; i < measured.size(); ++i)
    if (!measured[i]) s += (s.empty() ? "" : ", ") + std::to_string(i + 1);
  return s;
}

}  // namespace

ControlStatus IbvsController::update(double t, const PointMeasurement& meas, common::Vector6d& v) {
  v.setZero();
  failure_.clear();
  failed_point_ = -1;
  if (meas.pixels.cols() != n_)
    throw std::invalid_argument("IbvsController::update: " + std::to_string(meas.pixels.cols()) +
                                " measured points for " + std::to_string(n_));
  reference_.at(t, ref_);
  // The features measured in this period.
  std::fill(measured_.begin(), measured_.end(), 1);
  for (int i : meas.lost)
    if (i >= 0 && i < n_) measured_[static_cast<std::size_t>(i)] = 0;
  measured_count_ = 0;
  double sq = 0.0;
  for (int i = 0; i < n_; ++i) {
    if (!meas.pixels.col(i).allFinite()) measured_[static_cast<std::size_t>(i)] = 0;
    if (!measured_[static_cast<std::size_t>(i)]) continue;
    ++measured_count_;
    sq += (meas.pixels.col(i) - ref_.pixels.col(i)).squaredNorm();
  }
  const bool partial = measured_count_ < n_;
  if (measured_count_ < options_.min_points) {
    for (int i = 0; i < n_ && failed_point_ < 0; ++i)
      if (!measured_[static_cast<std::size_t>(i)]) failed_point_ = i;
    failure_ = "the task lost its rank: " + std::to_string(measured_count_) + " of " + std::to_string(n_) +
               " points measured (fewer than " + std::to_string(options_.min_points) + "; not measured: points " +
               missingPoints(measured_) + ")";
    return ControlStatus::failed;
  }
  error_px_ = std::sqrt(sq / measured_count_);
  if (t >= reference_.endTime() && error_px_ < options_.convergence_px) return ControlStatus::converged;

  const bool has_ranges = meas.ranges.size() == n_;
  camera::CentralCamera::Matrix26 Li;
  for (int i = 0; i < n_; ++i) {
    if (!measured_[static_cast<std::size_t>(i)]) {  // out of the task for this period
      e_.segment<2>(2 * i).setZero();
      L_.middleRows<2>(2 * i).setZero();
      Ld_.middleRows<2>(2 * i).setZero();
      continue;
    }
    const Eigen::Vector2d m = model_->pixelToNormalized(meas.pixels.col(i));
    e_.segment<2>(2 * i) = m - ref_.s.segment<2>(2 * i);
    if (options_.interaction != Interaction::current) {
      if (!model_->interactionMatrix(ref_.s.segment<2>(2 * i), ref_.rho(i), Li)) {
        failed_point_ = i;
        failure_ = "desired point " + std::to_string(i + 1) + " is outside the model's liftable domain";
        return ControlStatus::failed;
      }
      Ld_.middleRows<2>(2 * i) = Li;
      if (options_.interaction == Interaction::desired) continue;
    }
    if (!model_->interactionMatrix(m, has_ranges ? meas.ranges(i) : ref_.rho(i), Li)) {
      failed_point_ = i;
      failure_ = "measured point " + std::to_string(i + 1) + " left the model's liftable domain";
      return ControlStatus::failed;
    }
    L_.middleRows<2>(2 * i) = Li;
  }
  if (options_.interaction == Interaction::desired)
    L_ = Ld_;
  else if (options_.interaction == Interaction::mean)
    L_ = 0.5 * (L_ + Ld_);
  s_dot_ = ref_.s_dot;
  for (int i = 0; i < n_; ++i)
    if (!measured_[static_cast<std::size_t>(i)]) s_dot_.segment<2>(2 * i).setZero();
  status_ = law_.compute(L_, e_, &s_dot_, v);
  min_rank_ = std::min(min_rank_, status_.rank);
  max_condition_ = std::max(max_condition_, status_.condition);
  if (partial && (!status_.fullRank() || !(status_.condition <= options_.max_condition))) {
    v.setZero();
    for (int i = 0; i < n_ && failed_point_ < 0; ++i)
      if (!measured_[static_cast<std::size_t>(i)]) failed_point_ = i;
    char c[40];
    std::snprintf(c, sizeof c, "%.3g", status_.condition);
    failure_ = "the task lost its rank: " + std::to_string(measured_count_) + " of " + std::to_string(n_) +
               " points measured, rank " + std::to_string(status_.rank) + ", condition " + c + " (limit " +
               std::to_string(static_cast<int>(options_.max_condition)) + "; not measured: points " +
               missingPoints(measured_) + ")";
    return ControlStatus::failed;
  }
  return ControlStatus::running;
}

}  // namespace uvs::servo
