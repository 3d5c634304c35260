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

 private:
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
};

}  // namespace uvs::servo
