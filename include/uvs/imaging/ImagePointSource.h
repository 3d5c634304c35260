#pragma once
/// \file ImagePointSource.h
/// The measurement seam on images (PointSource of EyeInHandLoop.h): frames from a FrameSource (FrameSource.h),
/// the scenario's points found in them by a FeatureDetector (FeatureDetector.h), and the detected (real,
/// distorted) pixels mapped to the pixels the controllers work on (controllerPixel).

#include <visp3/core/vpImage.h>

#include <Eigen/Core>

#include <functional>
#include <string>
#include <utility>

#include "uvs/camera/CentralCamera.h"
#include "uvs/imaging/FeatureDetector.h"
#include "uvs/imaging/FrameSource.h"
#include "uvs/servo/EyeInHandLoop.h"

namespace uvs::imaging {

/// What the image source saw in one frame, for an observer (a recorder, a report).
struct FrameView {
  int index = 0;                          ///< frame index from 0
  const vpImage<unsigned char>* image = nullptr;
  const Eigen::Matrix2Xd* detected = nullptr;  ///< real pixels found (2 x n; NaN where not)
  bool ok = true;                         ///< all points found
};

/// The pixel a controller of `camera` works with for the detected pixel p: for the unified model with
/// distortion (UnifiedRadTanCamera) its ideal camera's pixel (toIdealPixel), for every other model p itself. False
/// (out untouched) where p is outside the model's domain (it does not lift).
bool controllerPixel(const camera::CentralCamera& camera, const Eigen::Vector2d& p, Eigen::Vector2d& out);

/// The measurement seam on images: a frame, the detector, the ideal pixels. On a failure the measurement's
/// `lost` names the point and problem() names the point and the frame. A detector that keeps identities may
/// succeed without some features (NaN): they are in `lost` and the measurement succeeds, partial.
class ImagePointSource final : public servo::PointSource {
 public:
  /// `frames` and `detector` must outlive the source. The detector finds pixels in `camera`'s image
  /// (`expected`, 2 x n, starts it on the first frame); the source reports them as controllerPixel gives
  /// them. A pixel that does not map is lost, and the measurement fails naming it.
  ImagePointSource(FrameSource& frames, FeatureDetector& detector, const camera::CentralCamera& camera,
                   Eigen::Matrix2Xd expected);
  bool measure(servo::PointMeasurement& out) override;
  /// Called for every frame, after detection.
  void setObserver(std::function<void(const FrameView&)> observer) { observer_ = std::move(observer); }
  /// The features' expected motion into frame k (2 x n real pixels, from frame k - 1; false: none known),
  /// handed to the detector before it looks (FeatureDetector::predict).
  void setMotion(std::function<bool(int frame, Eigen::Matrix2Xd& displacement)> motion) { motion_ = std::move(motion); }
  const std::string& problem() const { return problem_; }
  int frames() const { return frame_; }
  const vpImage<unsigned char>& lastFrame() const { return image_; }
  /// Real pixels detected in the last frame.
  const Eigen::Matrix2Xd& detected() const { return detected_; }

 private:
  FrameSource& frames_;
  FeatureDetector& detector_;
  camera::AnyCamera camera_;
  Eigen::Matrix2Xd expected_, detected_;
  vpImage<unsigned char> image_;
  std::function<void(const FrameView&)> observer_;
  std::function<bool(int, Eigen::Matrix2Xd&)> motion_;
  Eigen::Matrix2Xd displacement_;
  std::string problem_;
  int frame_ = 0;
};

}  // namespace uvs::imaging
