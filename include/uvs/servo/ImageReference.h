#pragma once
/// \file ImageReference.h
/// What an image-based controller servoes to: a fixed desired image (regulation) or an image trajectory
/// (tracking of a planned path, with its derivative for the feed-forward). Header-only, so that a planner
/// can provide a reference without linking the controller.

#include <Eigen/Core>

namespace uvs::servo {

/// The reference at one instant. Sizes: s, s_dot 2n; rho n; pixels 2 x n.
struct ImageReferenceSample {
  Eigen::VectorXd s;       ///< s*(t), normalised unified coordinates (x̄1, ȳ1, x̄2, ...)
  Eigen::VectorXd s_dot;   ///< ds*/dt (1/s); zero for regulation
  Eigen::VectorXd rho;     ///< ranges |X_i| (m) at s*(t), for the interaction matrix when none are measured
  Eigen::Matrix2Xd pixels; ///< p*(t) in pixels, the image the reported error is measured against
  double w = 1.0;          ///< path parameter of a planned trajectory (1 for regulation)
};

/// What an IBVS controller servoes to.
class ImageReference {
 public:
  virtual ~ImageReference() = default;
  virtual int points() const = 0;
  /// Fills `out` (already sized by the controller) at time t.
  virtual void at(double t, ImageReferenceSample& out) const = 0;
  /// End of the tracking phase (s): convergence is only declared from there. 0 for regulation.
  virtual double endTime() const { return 0.0; }
};

}  // namespace uvs::servo
