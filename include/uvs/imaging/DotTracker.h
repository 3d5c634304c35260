#pragma once
/// \file DotTracker.h
/// Bright or dark dots tracked by ViSP's vpDot2, a FeatureDetector (FeatureDetector.h), with its options.

#include <visp3/core/vpImage.h>

#include <Eigen/Core>

#include <string>
#include <vector>

#include "uvs/imaging/FeatureDetector.h"
#include "uvs/imaging/PixelBox.h"

class vpDot2;

namespace uvs::imaging {

/// Options of DotTracker.
struct DotTrackerOptions {
  /// A dot whose area grows by more than this factor (and 30 px) from one frame to the next is two dots merged.
  double merge_area_ratio = 1.8;
  /// Two dots closer than this (px) are one blob.
  double merge_distance_px = 1.5;
  /// Accept any shape: a dot seen through a fisheye is not an ellipse (vpDot2's ellipse test off).
  bool any_shape = true;
  /// vpDot2's size precision in [0, 1] (its default 0.65; 0 = no size test between frames).
  double size_precision = 0.2;
  /// Identity keeping, for runs where dots approach each other. Each dot is predicted (its last position moved
  /// by predict()'s displacement, else at its last velocity); two dots whose predicted discs come within
  /// apart_px are both set aside, too close to tell apart; a blob that grew beyond merge_area_ratio or lies
  /// farther than gate_px from its prediction is not taken; a dot not measured is searched for again at its
  /// prediction in the next frames (its position follows the prediction meanwhile). detect() then succeeds
  /// with NaN for the dots not measured (why: notMeasured()), and fails only when every dot is lost.
  bool keep_identities = false;
  double gate_px = 4.0;
  double apart_px = 2.0;
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// Bright or dark dots tracked by ViSP's vpDot2 (centroid of the connected blob of the dot's gray levels).
/// Each point's dot starts at its expected pixel, with the threshold halfway between the dot's level there
/// and the background's around it.
class DotTracker final : public FeatureDetector {
 public:
  explicit DotTracker(DotTrackerOptions options = {});
  ~DotTracker() override;
  using FeatureDetector::detect;
  using FeatureDetector::initialise;
  const Eigen::Matrix2Xd& pixels() const override { return pixels_; }
  Eigen::VectorXd radii() const override;
  void predict(const Eigen::Matrix2Xd& displacement) override;
  /// A box about each dot's prediction (its last position moved by the hint or its last step), 3 radii of the
  /// largest dot plus the step and the gate on each side: the dot's blob and any blob it could merge with.
  bool regions(std::vector<PixelBox>& boxes) const override;
  /// With keep_identities: why each dot was not measured in the last frame (empty where it was).
  const std::vector<std::string>& notMeasured() const { return reasons_; }

 protected:
  bool doInitialise(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& expected) override;
  bool doDetect(const vpImage<unsigned char>& I, Eigen::Matrix2Xd& pixels) override;

 private:
  bool checkSeparate(int frame);
  bool detectKeeping(const vpImage<unsigned char>& I);
  // detectKeeping's steps, in their order.
  /// Sets aside (with their reasons) the dots whose predicted discs (radii r) nearly touch.
  void setAsideClose(const Eigen::Matrix2Xd& predicted, const Eigen::VectorXd& r, std::vector<char>& aside);
  /// Dot i's blob near its prediction `guess`: tracked there, or re-acquired there when it was not measured in
  /// the frame before. False (`why`) when it is set aside or no blob is found.
  bool findDot(const vpImage<unsigned char>& I, int i, const Eigen::Vector2d& guess, bool aside, std::string& why);
  /// Whether the blob found for dot i is the dot: not merged, not a fragment, within the gate of its prediction
  /// `guess` and, re-acquired, nearer it than any other dot's prediction. False (`why`) otherwise.
  bool acceptDot(int i, const Eigen::Vector2d& guess, const Eigen::Matrix2Xd& predicted, std::string& why) const;
  /// Dot i's pixel, step, position and area after this frame: measured (`ok`) or followed by its prediction.
  void recordDot(int i, bool ok, const Eigen::Vector2d& guess, const std::string& why);
  /// Two measured dots on one blob (radii r): neither is trusted; `measured` counts them off.
  void distrustShared(const Eigen::VectorXd& r, int& measured);
  /// Starts dot i's vpDot2 at the blob nearest `expected` (the germ, the background, the threshold).
  bool startDot(const vpImage<unsigned char>& I, int i, const Eigen::Vector2d& expected, std::string& why);
  Eigen::Vector2d cog(int i) const;
  DotTrackerOptions options_;
  std::vector<vpDot2> dots_;
  std::vector<double> previous_area_;  // each dot's area when last measured
  Eigen::Matrix2Xd pixels_, expected_;
  Eigen::Matrix2Xd position_, velocity_, hint_;  // identity keeping: last position (or prediction), step, hint
  std::vector<char> measured_;
  std::vector<std::string> reasons_;
  int frame_ = 0;
};

}  // namespace uvs::imaging
