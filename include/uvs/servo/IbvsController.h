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

#include <string>
#include <vector>

#include "uvs/camera/CentralCamera.h"
#include "uvs/camera/UnifiedCamera.h"
#include "uvs/servo/EyeInHandLoop.h"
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
  /// The control period (s) the loop runs at: the prediction and the acceleration limits need it. > 0.
  double dt = 0.04;
  /// Periods between sending a command and the robot following it (the drive's own delay), >= 0.
  int actuation_delay_periods = 0;
  /// Delay compensation, a Smith predictor on the features: each measured feature is moved forward by the
  /// commands that act between its frame's instant and the instant the new command acts
  /// (measurement.age_periods + actuation_delay_periods of them), through the interaction matrix at the
  /// measurement, and the reference is read at the instant the command acts. A dropped frame (fresh = false)
  /// is predicted the same way from the last one, never held still. Off: the law uses the features as measured.
  bool compensate_delay = true;
  /// Robust weighting: each fresh feature's distance r (px) from its prediction (the previous frame moved by
  /// the commands since) weights its rows by Tukey's biweight, w = (1 − (r / 4.685 σ)²)² (0 beyond), σ the
  /// larger of robust_min_sigma_px and the median distance / 1.1774 (common/Robust.h): a wrong detection leaves the task
  /// for that period (and is predicted on). A feature rejected in the last frame is also compared with the
  /// prediction from its own rejected measurement, so that a wrong first frame, or a right detection
  /// rejected, costs one more frame at most. Two rejected features each within reach of the other's
  /// prediction are a swap: exchanged back (swapsDetected()).
  bool robust = false;
  double robust_min_sigma_px = 0.5;  ///< > 0: the noise floor of σ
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
  ControlStatus update(double t, const PointMeasurement& measurement, common::Vector6d& v) override;
  const std::string& failure() const override { return failure_; }

  /// The reference and the RMS measured pixel error of the last update.
  const ImageReferenceSample& reference() const { return ref_; }
  double errorPx() const { return error_px_; }
  /// The law's status at the last command, and over the whole run.
  const IbvsLawStatus& lawStatus() const { return status_; }
  int minRank() const { return min_rank_; }
  double maxCondition() const { return max_condition_; }
  /// The point whose measurement left the model's liftable domain (failed update), -1 otherwise.
  int failedPoint() const { return failed_point_; }
  /// Points measured in the last update (n when none was missing).
  int measuredPoints() const { return measured_count_; }
  /// The robust weights of the last update (1 without robust weighting; 0: rejected), and over the run the
  /// features rejected and the swaps detected.
  const Eigen::VectorXd& weights() const { return weights_; }
  int rejectedFeatures() const { return rejected_; }
  int swapsDetected() const { return swaps_; }
  /// The reference's clock (s): t less the time the saturated commands held it back.
  double referenceTime() const { return t_ref_; }

 private:
  // The sum of the commands acting in the periods [from, to) (absolute period indices) times dt; false when
  // the history does not reach back that far.
  bool motionBetween(long from, long to, common::Vector6d& c) const;
  bool predict(const Eigen::Vector2d& s, double rho, const common::Vector6d& motion, Eigen::Vector2d& out) const;
  // The robust weights of the fresh features in e_ (their frame taken at frame_instant), swaps exchanged back.
  template <typename Range>
  void robustWeights(long frame_instant, const Range& range);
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
  std::string failure_;
  double error_px_ = 0.0;
  IbvsLawStatus status_;
  int min_rank_ = 6, failed_point_ = -1;
  double max_condition_ = 0.0;
  // Faults: the commands sent (a ring of kHistory, by absolute period), the last frame's features (as
  // accepted: a rejected feature's prediction) and the period its frame was taken, the weights.
  static constexpr int kHistory = 256;
  std::vector<common::Vector6d> history_;
  long period_ = 0;
  Eigen::VectorXd frame_s_, frame_raw_, weights_;  // frame_raw_: a rejected feature's own measurement
  std::vector<char> frame_known_, frame_raw_known_;
  long frame_period_ = 0;
  bool have_frame_ = false;
  int rejected_ = 0, swaps_ = 0;
  Eigen::VectorXd residual_px_, scratch_, predicted_;
  common::Vector6d last_command_ = common::Vector6d::Zero();
  double t_ref_ = 0.0, lag_ = 0.0, last_t_ = 0.0, last_scale_ = 1.0;
  bool started_ = false;
};

}  // namespace uvs::servo
