#pragma once
/// \file IbvsController.h
/// Image-based visual servoing of any central camera (the unified model: perspective xi = 0, fisheye,
/// catadioptric; Kannala-Brandt, Double Sphere, EUCM, CentralCamera.h), for both regulation to a fixed desired
/// image and tracking of a planned image trajectory with feed-forward (Shen, Chesi, Hung 2010, §V;
/// docs/notes.md §2):
///
///   e = s - s*(t),   v = -lambda L⁺ e + L⁺ ds*/dt,
///
/// s the measured normalised coordinates n = K⁻¹ p of the points (for the unified model the paper's m̄), L
/// their interaction matrix (CentralCamera::interactionMatrix, in closed form for the unified model) for the
/// camera twist (v, w) in the camera frame.
/// The controller converges when t >= reference.endTime() and the RMS pixel error |p - p*(t)| is below the
/// threshold. It needs the camera's intrinsics (its model, possibly an estimate) and the reference; never
/// the plant or the truth.

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "uvs/camera/CentralCamera.h"
#include "uvs/camera/UnifiedCamera.h"
#include "uvs/servo/EyeInHandLoop.h"
#include "uvs/servo/FaultHandling.h"
#include "uvs/servo/ImageReference.h"
#include "uvs/servo/IbvsLaw.h"

namespace uvs::servo {

/// Regulation to one desired image (teach by showing): pixels p*, their normalised coordinates through the
/// controller's camera model, and the ranges at the desired pose (for L at s*).
class FixedImageReference final : public ImageReference {
 public:
  /// \throws std::invalid_argument if a desired pixel cannot be lifted or the sizes disagree.
  FixedImageReference(const camera::CentralCamera& model, const Eigen::Matrix2Xd& desired_pixels, const Eigen::VectorXd& rho);
  /// From normalised coordinates directly (p* = K m̄*).
  FixedImageReference(const Eigen::VectorXd& s_star, const Eigen::Matrix2Xd& desired_pixels, const Eigen::VectorXd& rho);
  int points() const override { return static_cast<int>(rho_.size()); }
  void at(double t, ImageReferenceSample& out) const override;

 private:
  Eigen::VectorXd s_, rho_;
  Eigen::Matrix2Xd pixels_;
};

/// Which interaction matrix the law uses.
enum class Interaction {
  current,  ///< L(s, rho): at the measured features, with the measured ranges (the reference's if none)
  desired,  ///< L(s*(t), rho*(t)): at the reference
  mean,     ///< (L(s, rho) + L(s*, rho*)) / 2
};

struct IbvsControllerOptions {
  IbvsLawOptions law;
  Interaction interaction = Interaction::current;
  double convergence_px = 0.1;  ///< converged when the RMS |p - p*| (measured pixels) falls below this, px > 0
  /// Features not measured in a period (PointMeasurement::lost, or a NaN pixel: hidden, merged, not yet
  /// re-acquired) leave the task for that period: the law runs on the others while at least min_points are
  /// measured and their task keeps rank 6 with a condition number below max_condition. Otherwise the update
  /// fails, naming the features not measured: a safe stop (the command is zero).
  int min_points = 4;
  double max_condition = 1e3;

  // --- what real loops meet (docs/faults.md) -------------------------------------------------------------
  /// The control period (s) the loop runs at (the loop takes it from the controller: period()); the
  /// prediction and the acceleration limits need it. > 0.
  double dt = 0.04;
  /// The actuation delay, delay compensation and robust weighting (FaultHandling.h). The delay compensation
  /// is a Smith predictor on the features: each measured feature is moved forward by the commands that act
  /// between its frame's instant and the instant the new command acts (measurement.age_periods +
  /// faults.actuation_delay_periods of them), through the interaction matrix at the measurement, and the
  /// reference is read at the instant the command acts. The robust weighting is the RobustGate on each fresh
  /// feature's distance (px) from its prediction (the previous frame moved by the commands since): a wrong
  /// detection leaves the task for that period (and is predicted on); two rejected features each within
  /// reach of the other's prediction are a swap, exchanged back (swapsDetected()).
  FaultHandlingOptions faults;
  /// Acceleration limits of the command (m/s², rad/s²; 0: none): the change of the twist from the last one
  /// is scaled as a whole (its direction kept) to respect both, as the speed limits of IbvsLawOptions scale
  /// the twist. A scaled command slows the reference's clock by the same factor, so that a planned
  /// trajectory's feed-forward is retimed rather than lost.
  double max_linear_acceleration = 0.0;
  double max_angular_acceleration = 0.0;
  void validate() const;        ///< throws std::invalid_argument naming the field
};

/// The IBVS controller. Work space is allocated at construction: update() does not allocate.
class IbvsController final : public EyeInHandController {
 public:
  /// The camera model is copied; `reference` must outlive the controller (a temporary is refused at compile
  /// time). \throws std::invalid_argument for bad options.
  IbvsController(const camera::CentralCamera& model, const ImageReference& reference, const IbvsControllerOptions& options);
  IbvsController(const camera::CentralCamera&, const ImageReference&&, const IbvsControllerOptions&) = delete;
  /// Stops: converged (t past the reference's end and the RMS error below convergence_px), rank_lost (fewer
  /// than min_points measured, or the measured ones leave the task singular), outside_domain (a feature
  /// left the model's liftable domain), stale_measurement (older than the command history).
  StepStatus update(double t, const PointMeasurement& measurement, common::Vector6d& v) override;
  double period() const override { return options_.dt; }

  /// The reference and the RMS measured pixel error of the last update.
  const ImageReferenceSample& reference() const { return ref_; }
  double errorPx() const { return error_px_; }
  /// The law's status at the last command, and over the whole run.
  const IbvsLawStatus& lawStatus() const { return status_; }
  int minRank() const { return min_rank_; }
  double maxCondition() const { return max_condition_; }
  /// The point (0-based) that stopped the last update: the one that left the model's liftable domain, or the
  /// first not measured when the task lost its rank; none otherwise.
  std::optional<int> failedPoint() const { return failed_point_; }
  /// Points measured in the last update (n when none was missing).
  int measuredPoints() const { return measured_count_; }
  /// The robust weights of the last fresh frame (1 without robust weighting; 0: rejected or not measured),
  /// and over the run the features rejected and the swaps detected.
  const Eigen::VectorXd& weights() const { return weights_; }
  int rejectedFeatures() const { return gate_.rejectedCount(); }
  int swapsDetected() const { return gate_.swapCount(); }
  /// The reference's clock (s): t less the time the saturated commands held it back.
  double referenceTime() const { return t_ref_; }

 private:
  // The steps of update(), in order.
  void advanceClock(double t);
  void readMeasurement(const PointMeasurement& meas);
  void weighFresh(long frame_instant, const PointMeasurement& meas);
  void rememberFrame(long frame_instant);
  StepStatus predictedError(const PointMeasurement& meas, const common::Vector6d& ahead, bool predicting);
  StepStatus buildTask(const PointMeasurement& meas);
  StepStatus command(common::Vector6d& v);
  StepStatus done(StepStatus status, const common::Vector6d& v);
  // The sum of the commands acting in the periods [from, to) (absolute period indices) times dt; false when
  // the history does not reach back that far.
  bool motionBetween(long from, long to, common::Vector6d& c) const;
  bool predict(const Eigen::Vector2d& s, double rho, const common::Vector6d& motion, Eigen::Vector2d& out) const;
  double range(const PointMeasurement& meas, int i) const {
    return meas.ranges.size() == n_ ? meas.ranges(i) : ref_.rho(i);
  }
  bool measured(int i) const { return measured_[static_cast<std::size_t>(i)] != 0; }
  std::string notMeasured() const;

  camera::AnyCamera model_;
  const ImageReference& reference_;
  IbvsControllerOptions options_;
  IbvsLaw law_;
  int n_;
  ImageReferenceSample ref_;
  Eigen::Matrix<double, Eigen::Dynamic, 6> L_, Ld_;
  Eigen::VectorXd e_, s_dot_;
  std::vector<char> measured_;
  int measured_count_ = 0;
  double error_px_ = 0.0;
  IbvsLawStatus status_;
  int min_rank_ = 6;
  std::optional<int> failed_point_;
  double max_condition_ = 0.0;
  // Faults: the commands sent, the last frame's features (as accepted: a rejected feature's prediction) and
  // the period its frame was taken, the robust gate and its weights.
  CommandRing commands_;
  RobustGate gate_;
  Eigen::VectorXd frame_s_, frame_raw_, weights_;  // frame_raw_: a rejected feature's own measurement
  std::vector<char> frame_known_, frame_raw_known_;
  long frame_period_ = 0;
  bool have_frame_ = false;
  common::Vector6d last_command_ = common::Vector6d::Zero();
  double t_ref_ = 0.0, lag_ = 0.0, last_t_ = 0.0, last_scale_ = 1.0;
  bool started_ = false;
};

}  // namespace uvs::servo
