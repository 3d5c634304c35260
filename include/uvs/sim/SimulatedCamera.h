#pragma once
/// \file SimulatedCamera.h
/// The simulated side of an eye-in-hand loop: vpSimulatorCamera as the plant (the vpRobot seam) and the
/// geometric projection of the world's points, with pixel noise, as the measurement source (the PointSource
/// seam). The truth (noise-free pixels, the camera pose) stays here, for the run to score against.

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/robot/vpSimulatorCamera.h>

#include <Eigen/Core>

#include "uvs/camera/CentralCamera.h"
#include "uvs/camera/UnifiedCamera.h"
#include "uvs/servo/EyeInHandLoop.h"
#include "uvs/sim/Random.h"

namespace uvs::sim {

/// A free-flying camera at wMc with control period dt, without vpSimulatorCamera's default velocity
/// saturation (the controller's own limits apply).
void configureSimulatedCamera(vpSimulatorCamera& robot, double dt, const vpHomogeneousMatrix& wMc);

/// c_X = cMw w_X, the point of the world frame in the camera frame.
Eigen::Vector3d transformPoint(const vpHomogeneousMatrix& cMw, const Eigen::Vector3d& w_X);

/// Pixels of world points seen by a simulated camera, through the true camera model, with noise.
/// A point that the model cannot project, or that falls outside the image shrunk by margin_px, is lost.
class ProjectedPointSource final : public servo::PointSource {
 public:
  /// `camera`, `w_points` (3 x n, world frame), `robot` and `rng` must outlive the source.
  /// With report_ranges the measurement carries the true ranges |c_X| (the simulated depth sensor of the
  /// classical IBVS simulations); without, none.
  ProjectedPointSource(const camera::CentralCamera& camera, const Eigen::Matrix3Xd& w_points, const vpSimulatorCamera& robot,
                       PixelNoise noise, Random& rng, double margin_px = 0.0, bool report_ranges = false);
  bool measure(servo::PointMeasurement& out) override;
  /// Noise-free pixels of the last measurement (NaN where not projectable).
  const Eigen::Matrix2Xd& truth() const { return truth_; }
  /// Updates truth() to the robot's present pose without measuring (when another source measures).
  void updateTruth();

 private:
  camera::AnyCamera camera_;
  const Eigen::Matrix3Xd& points_;
  const vpSimulatorCamera& robot_;
  PixelNoise noise_;
  Random& rng_;
  double margin_px_;
  bool report_ranges_;
  Eigen::Matrix2Xd truth_;
};

}  // namespace uvs::sim
