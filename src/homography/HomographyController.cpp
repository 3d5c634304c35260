#include "uvs/homography/HomographyController.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace uvs::homography {

void HomographyControllerOptions::validate() const {
  servo.validate();
  if (!(convergence > 0.0))
    throw std::invalid_argument("HomographyControllerOptions: 'convergence' must be > 0 (got " +
                                std::to_string(convergence) + ")");
  if (!(average_weight > 0.0 && average_weight <= 1.0))
    throw std::invalid_argument("HomographyControllerOptions: 'average_weight' must be in (0, 1]");
  if (!(convergence_sigmas >= 0.0) || !std::isfinite(convergence_sigmas))
    throw std::invalid_argument("HomographyControllerOptions: 'convergence_sigmas' must be >= 0");
  if (!(robust_threshold_px >= 0.0) || !std::isfinite(robust_threshold_px))
    throw std::invalid_argument("HomographyControllerOptions: 'robust_threshold_px' must be finite and >= 0 (0: none)");
}

HomographyController::HomographyController(const camera::CentralCamera& camera, Matrix2Xd m_star,
                                           const HomographyControllerOptions& options)
    : camera_(camera), m_star_(std::move(m_star)), m_(2, m_star_.cols()), options_(options), servo_(options.servo) {
  options_.validate();
}

HomographyController HomographyController::fromReferencePixels(const camera::CentralCamera& camera,
                                                             const Eigen::Matrix2Xd& reference_pixels,
                                                             const HomographyControllerOptions& options) {
  Matrix2Xd m_star(2, reference_pixels.cols());
  for (Eigen::Index i = 0; i < reference_pixels.cols(); ++i) {
    Eigen::Vector2d m;
    if (!camera.toVirtualPlane(reference_pixels.col(i), m))
      throw std::invalid_argument("HomographyController: reference point " + std::to_string(i + 1) +
                                  " is not in front of the camera (no virtual-plane point)");
    m_star.col(i) = m;
  }
  return HomographyController(camera, std::move(m_star), options);
}

servo::ControlStatus HomographyController::update(double /*t*/, const servo::PointMeasurement& meas, common::Vector6d& v) {
  v.setZero();
  failure_.clear();
  if (meas.pixels.cols() != m_star_.cols())
    throw std::invalid_argument("HomographyController::update: " + std::to_string(meas.pixels.cols()) +
                                " measured points for " + std::to_string(m_star_.cols()));
  std::vector<char> seen(static_cast<std::size_t>(m_.cols()), 1);
  for (int i : meas.lost)
    if (i >= 0 && i < m_.cols()) seen[static_cast<std::size_t>(i)] = 0;
  Eigen::Index count = 0;
  for (Eigen::Index i = 0; i < m_.cols(); ++i) {
    if (!seen[static_cast<std::size_t>(i)] || !meas.pixels.col(i).allFinite()) {
      seen[static_cast<std::size_t>(i)] = 0;
      continue;
    }
    Eigen::Vector2d m;
    if (!camera_->toVirtualPlane(meas.pixels.col(i), m)) {
      failure_ = "measured point " + std::to_string(i + 1) + " is not in front of the camera (no virtual-plane point)";
      return servo::ControlStatus::failed;
    }
    m_.col(i) = m;
    ++count;
  }
  if (count < 4) {
    failure_ = "the homography lost its points: " + std::to_string(count) + " of " + std::to_string(m_.cols()) +
               " measured (it needs 4)";
    return servo::ControlStatus::failed;
  }
  const bool all = count == m_.cols();
  if (!all) {  // the points measured this period
    m_star_seen_.resize(2, count);
    m_seen_.resize(2, count);
    for (Eigen::Index i = 0, j = 0; i < m_.cols(); ++i)
      if (seen[static_cast<std::size_t>(i)]) {
        m_star_seen_.col(j) = m_star_.col(i);
        m_seen_.col(j++) = m_.col(i);
      }
  }
  const Matrix2Xd& ms = all ? m_star_ : m_star_seen_;
  const Matrix2Xd& mm = all ? m_ : m_seen_;
  if (options_.robust_threshold_px > 0) {
    std::vector<bool> inlier;
    const auto H = estimateHomographyRobust(ms, mm, options_.robust_threshold_px / camera_->intrinsics().fx, &inlier);
    if (!H) {
      failure_ = H.status().message;
      return servo::ControlStatus::failed;
    }
    // The step (its noise estimate and visibility evidence) on the inliers alone.
    const Eigen::Index kept = std::count(inlier.begin(), inlier.end(), true);
    rejected_ += static_cast<int>(ms.cols() - kept);
    if (kept == ms.cols()) {
      step_ = servo_.stepFromHomography(*H, ms, mm);
    } else {
      Matrix2Xd a(2, kept), b(2, kept);
      for (Eigen::Index i = 0, j = 0; i < ms.cols(); ++i)
        if (inlier[static_cast<std::size_t>(i)]) {
          a.col(j) = ms.col(i);
          b.col(j++) = mm.col(i);
        }
      step_ = servo_.stepFromHomography(*H, a, b);
    }
  } else {
    step_ = servo_.step(ms, mm);
  }
  if (!step_.ok()) {
    failure_ = step_.status.message;
    return servo::ControlStatus::failed;
  }
  const double w = options_.average_weight;
  e_average_ = has_average_ ? common::Vector6d((1 - w) * e_average_ + w * step_.e) : step_.e;
  has_average_ = true;
  threshold_ = std::max(options_.convergence, options_.convergence_sigmas * step_.task_sigma * std::sqrt(w / (2 - w)));
  // Switching: converged once switched, or where both candidates give the same task (the mean law's
  // path can end at the goal itself, where the false solution never shows).
  const bool settled = step_.switch_complete || step_.candidate_gap < threshold_;
  if (settled && e_average_.norm() < threshold_) return servo::ControlStatus::converged;
  v = step_.v;
  return servo::ControlStatus::running;
}

}  // namespace uvs::homography
