#include "uvs/homography/HomographyController.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "uvs/servo/TwistLimits.h"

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
  faults.validate();
  if (!(robust_threshold_px > 0.0) || !std::isfinite(robust_threshold_px))
    throw std::invalid_argument("HomographyControllerOptions: 'robust_threshold_px' must be finite and > 0");
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("HomographyControllerOptions: 'dt' must be finite and > 0");
  auto nonneg = [](double x, const char* name) {
    if (!(x >= 0.0) || !std::isfinite(x))
      throw std::invalid_argument(std::string("HomographyControllerOptions: '") + name + "' must be finite and >= 0");
  };
  nonneg(max_linear_speed, "max_linear_speed");
  nonneg(max_angular_speed, "max_angular_speed");
  nonneg(max_linear_acceleration, "max_linear_acceleration");
  nonneg(max_angular_acceleration, "max_angular_acceleration");
  if (!(plane_distance > 0.0) || !std::isfinite(plane_distance))
    throw std::invalid_argument("HomographyControllerOptions: 'plane_distance' must be finite and > 0");
}

HomographyController::HomographyController(const camera::CentralCamera& camera, Matrix2Xd m_star,
                                           const HomographyControllerOptions& options)
    : camera_(camera),
      m_star_(std::move(m_star)),
      m_(2, m_star_.cols()),
      options_(options),
      servo_(options.servo),
      seen_(static_cast<std::size_t>(m_star_.cols()), 1) {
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

servo::StepStatus HomographyController::update(double /*t*/, const servo::PointMeasurement& meas, common::Vector6d& v) {
  v.setZero();
  if (meas.pixels.cols() != m_star_.cols())
    throw std::invalid_argument("HomographyController::update: " + std::to_string(meas.pixels.cols()) +
                                " measured points for " + std::to_string(m_star_.cols()));
  std::vector<char>& seen = seen_;
  std::fill(seen.begin(), seen.end(), 1);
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
      return done({servo::Stop::outside_domain,
                   "measured point " + std::to_string(i + 1) + " is not in front of the camera (no virtual-plane point)"},
                  v);
    }
    m_.col(i) = m;
    ++count;
  }
  if (count < 4) {
    return done({servo::Stop::rank_lost, "the homography lost its points: " + std::to_string(count) + " of " +
                                             std::to_string(m_.cols()) + " measured (it needs 4)"},
                v);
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
  if (options_.faults.robust && ms.cols() >= 5) {  // four points fit any homography: the DLT on them
    std::vector<bool> inlier;
    const auto H = estimateHomographyRobust(ms, mm, options_.robust_threshold_px / camera_->intrinsics().fx, &inlier);
    if (!H && has_frame_) {  // no consensus in this frame: the last frame's task, predicted on, as for a dropped one
      ++unusable_frames_;
      return command(frame_task_, frame_period_, v);
    }
    if (!H) return done({servo::Stop::estimation_failed, H.status().message}, v);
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
  if (!step_.ok()) return done({servo::Stop::estimation_failed, step_.status.message}, v);
  const double w = options_.average_weight;
  e_average_ = has_average_ ? common::Vector6d((1 - w) * e_average_ + w * step_.e) : step_.e;
  has_average_ = true;
  threshold_ = std::max(options_.convergence, options_.convergence_sigmas * step_.task_sigma * std::sqrt(w / (2 - w)));
  // Switching: converged once switched, or where both candidates give the same task (the mean law's
  // path can end at the goal itself, where the false solution never shows).
  const bool settled = step_.switch_complete || step_.candidate_gap < threshold_;
  if (settled && e_average_.norm() < threshold_) return done({servo::Stop::converged, ""}, v);
  frame_task_ = step_.e;
  frame_period_ = commands_.period() - meas.age_periods;
  has_frame_ = true;
  return command(frame_task_, frame_period_, v);
}

servo::StepStatus HomographyController::command(const common::Vector6d& task, long frame_period, common::Vector6d& v) {
  // The commands that act between the frame's instant and this command's: those sent from D periods before
  // the frame on (as far as the ring reaches).
  common::Vector6d e = task;
  const servo::FaultHandlingOptions& faults = options_.faults;
  if (faults.compensate_delay)
    commands_.forEach(frame_period - faults.actuation_delay_periods, commands_.period(), [&](const common::Vector6d& c) {
      // d e / dt = L (v, w) with the paper's (v, w) = −(camera twist): L11 ≈ I / d* (the true solution's,
      // exact after the switch), L12 = −[t_m]×, L22 of the Gibbs vector r_m (I / 2 at the goal).
      const common::Vector6d now = e;
      e.head<3>() += options_.dt * (-c.head<3>() / options_.plane_distance - L12(now) * c.tail<3>());
      e.tail<3>() -= options_.dt * (L22(now) * c.tail<3>());
    });
  v = cameraTwist(e, options_.servo.lambda);
  servo::scaleToSpeed(v, options_.max_linear_speed, options_.max_angular_speed);
  servo::limitChange(v, last_command_, options_.max_linear_acceleration, options_.max_angular_acceleration, options_.dt);
  return done({}, v);
}

servo::StepStatus HomographyController::done(servo::StepStatus status, const common::Vector6d& v) {
  commands_.record(v);
  last_command_ = v;
  return status;
}

}  // namespace uvs::homography
