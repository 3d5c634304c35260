#pragma once
/// \file FeatureDetector.h
/// The interface of the detectors that find the scenario's points in frames with the correspondence kept from
/// frame to frame (DotTracker.h, AprilTagCorners.h).
///
/// Pixel convention: ViSP's. The centre of column u, row v is (u, v); Eigen columns are (u, v), vpImagePoint
/// is (i = v, j = u).

#include <visp3/core/vpImage.h>

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "uvs/common/Status.h"
#include "uvs/imaging/PixelBox.h"

namespace uvs::imaging {

/// Finds n points in frames and keeps which is which from frame to frame. The calls return a common::Status:
/// ok, or not_found with a message naming the point (failedPoint()) lost, merged with another or missing.
/// A detector implements doInitialise and doDetect (false through fail(point, why)).
class FeatureDetector {
 public:
  virtual ~FeatureDetector() = default;
  /// Starts on the first frame, near the points' expected pixels (2 x n, real pixels): the projections at a
  /// known initial pose in a simulation, a user's clicks or a previous detection on a real cell.
  /// Fails (not_found, naming the point) when a point is not found or two are one.
  common::Status initialise(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& expected) {
    clearProblem();
    return doInitialise(I, expected) ? common::Status::success() : failed();
  }
  /// The points in the next frame (2 x n, real pixels). Fails when a point is lost or merged with another.
  common::Status detect(const vpImage<unsigned char>& I, Eigen::Matrix2Xd& pixels) {
    clearProblem();
    return doDetect(I, pixels) ? common::Status::success() : failed();
  }
  /// Centres found by the last initialise or detect (2 x n; NaN where none).
  virtual const Eigen::Matrix2Xd& pixels() const = 0;
  /// Each feature's image radius in the last frame (px; a blob's sqrt(area / pi)); empty for features of no
  /// size (corners).
  virtual Eigen::VectorXd radii() const { return {}; }
  /// Where each feature is expected to move by the next frame (2 x n real pixels, e.g. the planned image
  /// trajectory's step): a detector that predicts its features uses it for the next detect() alone; others
  /// ignore it.
  virtual void predict(const Eigen::Matrix2Xd& /*displacement*/) {}
  /// Where the next detect() looks, after predict() (its regions of interest, in real pixels): true with the
  /// boxes when it reads no pixel outside them, so that a frame source may render or read only those (the
  /// rest of the frame left flat); false (the default) when it needs the whole frame.
  virtual bool regions(std::vector<PixelBox>& /*boxes*/) const { return false; }
  /// The last call's status: why it failed ("point 3 lost", ...), ok after a success.
  const common::Status& status() const { return status_; }
  /// 0-based index of the point that made the last call fail; none after a success.
  std::optional<int> failedPoint() const { return failed_point_; }

 protected:
  virtual bool doInitialise(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& expected) = 0;
  virtual bool doDetect(const vpImage<unsigned char>& I, Eigen::Matrix2Xd& pixels) = 0;
  /// Records the failure of `point` (its message); false, for `return fail(...)`.
  bool fail(int point, const std::string& problem) {
    failed_point_ = point;
    status_ = common::Status::failure(common::StatusCode::not_found, problem);
    return false;
  }
  void clearProblem() {
    failed_point_.reset();
    status_ = common::Status::success();
  }

 private:
  // The failure recorded, or one said for a detector that failed without fail().
  const common::Status& failed() {
    if (status_.ok()) status_ = common::Status::failure(common::StatusCode::not_found, "the detector failed");
    return status_;
  }
  common::Status status_;
  std::optional<int> failed_point_;
};

}  // namespace uvs::imaging
