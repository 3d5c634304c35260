#include "uvs/homography/HomographyController.h"

#include <cmath>
#include <stdexcept>

namespace uvs::homography {

void HomographyControllerOptions::validate() const {
  servo.validate();
  if (!(convergence > 0.0))
    throw std::invalid_argument("HomographyControllerOptions: 'convergence' must be > 0 (got " +
                                std::to_string(convergence) + ")");
}

HomographyController::HomographyController(const UnifiedCamera& intrinsics, Matrix2Xd m_star,
                                           const HomographyControllerOptions& options)
    : intrinsics_(intrinsics), m_star_(std::move(m_star)), m_(2, m_star_.cols()), options_(options),
      servo_(options.servo) {
  options_.validate();
  if (intrinsics.xi() != 0.0) throw std::invalid_argument("HomographyController: the camera must be perspective (xi = 0)");
}

ControlStatus HomographyController::update(double /*t*/, const PointMeasurement& meas, Vector6d& v) {
  v.setZero();
  failure_.clear();
  if (meas.pixels.cols() != m_star_.cols())
    throw std::invalid_argument("HomographyController::update: " + std::to_string(meas.pixels.cols()) +
                                " measured points for " + std::to_string(m_star_.cols()));
  for (Eigen::Index i = 0; i < m_.cols(); ++i) m_.col(i) = intrinsics_.pixelToNormalized(meas.pixels.col(i));
  step_ = servo_.step(m_star_, m_);
  if (!step_.ok) {
    failure_ = step_.failure;
    return ControlStatus::failed;
  }
  if (step_.e.norm() < options_.convergence) return ControlStatus::converged;
  v = step_.v;
  return ControlStatus::running;
}

}  // namespace uvs::homography
