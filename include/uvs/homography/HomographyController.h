#pragma once
/// \file HomographyController.h
/// The homography servo (HomographyServo.h) as the controller of an eye-in-hand loop: measured pixels in,
/// camera twist out. The pixels are lifted with the controller's camera model (any central camera,
/// CentralCamera.h; its intrinsics an estimate: the method needs no exact calibration) and re-projected onto
/// its virtual plane Z = 1, where the homography lives (for a perspective camera, m = K⁻¹ p); the reference
/// image m* is the one measured at the goal.

#include <Eigen/Core>

#include <string>
#include <vector>

#include "uvs/camera/CentralCamera.h"
#include "uvs/camera/UnifiedCamera.h"
#include "uvs/servo/EyeInHandLoop.h"
#include "uvs/servo/FaultHandling.h"
#include "uvs/homography/HomographyServo.h"

namespace uvs::homography {

/// Convergence: |ē| below max(convergence, convergence_sigmas x sd(ē)), and in switching mode the switch
/// complete or the two candidates' tasks within that threshold of each other (ServoStep::candidate_gap: the
/// mean law can end at the goal itself, where the false solution never violates visibility). ē is e = (t_m, r_m) averaged over the last iterations (an exponential average of weight
/// `average_weight`, about the closed loop's decay per iteration, lambda dt), and sd(ē) the standard
/// deviation the noise the servo uses gives it: ServoStep::task_sigma x sqrt(w / (2 - w)). Each
/// iteration's e carries independent noise of the current image, which the loop itself averages (the
/// camera settles where the mean of e vanishes): the stop looks at the same average. Without noise the
/// threshold is `convergence` and ē = e (weight 1 is also allowed), as in the paper.
struct HomographyControllerOptions {
  HomographyServoOptions servo;
  double convergence = 1e-6;       ///< > 0
  double convergence_sigmas = 3.0; ///< >= 0; 0: the threshold is `convergence` alone
  double average_weight = 0.1;     ///< in (0, 1]
  /// The control period (s, > 0): the loop runs at it (period()), the prediction and the acceleration limits
  /// need it.
  double dt = 0.04;
  /// The actuation delay, delay compensation and robust estimation (servo/FaultHandling.h).
  /// - faults.robust: the homography is estimated on its largest consensus within robust_threshold_px
  ///   (pixels of the controller's focal length; estimateHomographyRobust) and the DLT on it, when 5 points or
  ///   more are measured (four fit any homography: the DLT on them); otherwise the DLT on every point. Either way
  ///   the points a measurement does not give (lost, NaN: hidden) leave the estimate for that period, which
  ///   needs four. (faults.robust_min_sigma_px is the other controllers' gate and unused here.)
  /// - faults.compensate_delay, a Smith predictor on the task: a frame `age` periods old (its
  ///   PointMeasurement::age_periods) gives the task of its instant; the command being computed acts
  ///   faults.actuation_delay_periods = D from now. The task is moved forward by the commands that act in
  ///   between (the last age + D sent), through the task's kinematics, d e / dt = L (v, w) with the paper's
  ///   (v, w) = −(camera twist): L11 taken as I / d* (the true solution's translation block; exact once
  ///   switched), L12 = −[t_m]× and L22 of the Gibbs vector r_m (eq. 21, 23), and the law runs on it.
  ///   plane_distance is d*, the reference plane's distance (m), the unit of t_m.
  servo::FaultHandlingOptions faults;
  double robust_threshold_px = 3.0;  ///< > 0
  double plane_distance = 1.0;     ///< > 0
  /// The robot's limits: the twist scaled as a whole to the speeds, its change to the accelerations times dt
  /// (servo/TwistLimits.h; 0: none).
  double max_linear_speed = 0.0, max_angular_speed = 0.0;
  double max_linear_acceleration = 0.0, max_angular_acceleration = 0.0;
  void validate() const;           ///< throws std::invalid_argument naming the field
};

class HomographyController final : public servo::EyeInHandController {
 public:
  /// camera: the controller's camera model (an estimate); m_star: the reference image on the virtual plane
  /// (2 x n). \throws std::invalid_argument for bad options.
  HomographyController(const camera::CentralCamera& camera, Matrix2Xd m_star, const HomographyControllerOptions& options);
  /// Teach by showing: the reference image as the pixels measured at the goal (2 x n, the same points in the
  /// same order as every later measurement), re-projected onto the virtual plane with the controller's camera.
  /// \throws std::invalid_argument naming a reference pixel whose ray is not in front of the camera.
  static HomographyController fromReferencePixels(const camera::CentralCamera& camera,
                                                  const Eigen::Matrix2Xd& reference_pixels,
                                                  const HomographyControllerOptions& options);
  /// Stops: converged, outside_domain (a measured point not in front of the camera), rank_lost (fewer than 4
  /// points measured), estimation_failed (no homography, or no decomposition, of the measured points).
  servo::StepStatus update(double t, const servo::PointMeasurement& measurement, common::Vector6d& v) override;
  double period() const override { return options_.dt; }
  /// The last iteration's candidates, weights and task.
  const ServoStep& lastStep() const { return step_; }
  const HomographyServo& servo() const { return servo_; }
  /// The convergence threshold of the last iteration, and the averaged task it was compared with.
  double threshold() const { return threshold_; }
  const common::Vector6d& averagedTask() const { return e_average_; }
  /// Points the robust estimate set aside over the run (with robust_threshold_px).
  int rejectedPoints() const { return rejected_; }
  /// Frames whose points no homography fitted (robust estimation found no consensus of 5): the last
  /// frame's task was predicted on instead.
  int unusableFrames() const { return unusable_frames_; }

 private:
  // Records the period's command (zero when stopping) for the prediction.
  servo::StepStatus done(servo::StepStatus status, const common::Vector6d& v);
  // The law on `task`, the task of the frame taken at frame_period, predicted to this command's instant,
  // within the robot's limits.
  servo::StepStatus command(const common::Vector6d& task, long frame_period, common::Vector6d& v);
  camera::AnyCamera camera_;
  Matrix2Xd m_star_, m_;
  HomographyControllerOptions options_;
  HomographyServo servo_;
  ServoStep step_;
  Matrix2Xd m_star_seen_, m_seen_;  // the points measured this period
  int rejected_ = 0;
  double threshold_ = 0;
  common::Vector6d e_average_ = common::Vector6d::Zero();
  bool has_average_ = false;
  // The commands sent, by period, for the prediction; the points measured this period.
  servo::CommandRing commands_;
  std::vector<char> seen_;
  long frame_period_ = 0;
  common::Vector6d last_command_ = common::Vector6d::Zero(), frame_task_ = common::Vector6d::Zero();
  bool has_frame_ = false;
  int unusable_frames_ = 0;
};

}  // namespace uvs::homography
