#pragma once
/// \file HomographyController.h
/// The homography servo (HomographyServo.h) as the controller of an eye-in-hand loop: measured pixels in,
/// camera twist out. The pixels are normalised with the controller's perspective intrinsics (an estimate:
/// the method needs no exact calibration), and the reference image m* is the one measured at the goal.

#include <Eigen/Core>

#include <string>

#include "uvs/camera/UnifiedCamera.h"
#include "uvs/control/EyeInHandLoop.h"
#include "uvs/homography/HomographyServo.h"

namespace uvs::homography {

struct HomographyControllerOptions {
  HomographyServoOptions servo;
  double convergence = 1e-6;  ///< converged when |e| = |(t_m, r_m)| falls below this (> 0)
  void validate() const;      ///< throws std::invalid_argument naming the field
};

class HomographyController final : public EyeInHandController {
 public:
  /// intrinsics: the controller's perspective camera (xi = 0; an estimate); m_star: the reference image in
  /// normalised coordinates (2 x n). \throws std::invalid_argument for xi != 0 or bad options.
  HomographyController(const UnifiedCamera& intrinsics, Matrix2Xd m_star, const HomographyControllerOptions& options);
  ControlStatus update(double t, const PointMeasurement& measurement, Vector6d& v) override;
  const std::string& failure() const override { return failure_; }
  /// The last iteration's candidates, weights and task.
  const ServoStep& lastStep() const { return step_; }
  const HomographyServo& servo() const { return servo_; }

 private:
  UnifiedCamera intrinsics_;
  Matrix2Xd m_star_, m_;
  HomographyControllerOptions options_;
  HomographyServo servo_;
  ServoStep step_;
  std::string failure_;
};

}  // namespace uvs::homography
