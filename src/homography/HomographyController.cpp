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
  for (Eigen::Index i = 0; i < m_.cols(); ++i) {
    Eigen::Vector2d m;
    if (!camera_->toVirtualPlane(meas.pixels.col(i), m)) {
      failure_ = "measured point " + std::to_string(i + 1) + " is not in front of the camera (no virtual-plane point)";
      return servo::ControlStatus::failed;
    }
    m_.col(i) = m;
  }
  step_ = servo_.step(m_star_, m_);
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
