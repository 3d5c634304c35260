#include "uvs/imaging/ImagePointSource.h"

#include <algorithm>
#include <string>
#include <utility>

#include "DetectionInternal.h"
#include "uvs/camera/UnifiedRadTanCamera.h"

namespace uvs::imaging {

using detail::kNaN;
using detail::pixelText;

bool controllerPixel(const camera::CentralCamera& camera, const Eigen::Vector2d& p, Eigen::Vector2d& out) {
  if (const auto* d = dynamic_cast<const camera::UnifiedRadTanCamera*>(&camera)) return d->toIdealPixel(p, out);
  Eigen::Vector3d s;
  if (!camera.lift(p, s)) return false;
  out = p;
  return true;
}

ImagePointSource::ImagePointSource(FrameSource& frames, FeatureDetector& detector, const camera::CentralCamera& camera,
                                   Eigen::Matrix2Xd expected)
    : frames_(frames), detector_(detector), camera_(camera), expected_(std::move(expected)) {
  detected_.setConstant(2, expected_.cols(), kNaN);
}

bool ImagePointSource::measure(servo::PointMeasurement& out) {
  const Eigen::Index n = expected_.cols();
  out.pixels.setConstant(2, n, kNaN);
  out.ranges.resize(0);
  out.lost.clear();
  problem_.clear();
  const int index = frame_;
  // The prediction first: a frame source that renders or reads only where the detector looks asks it.
  if (index > 0 && motion_ && motion_(index, displacement_)) detector_.predict(displacement_);
  if (!frames_.grab(image_)) {
    problem_ = "no frame " + std::to_string(index) + " (the recording ended or the camera failed)";
    for (Eigen::Index i = 0; i < n; ++i) out.lost.push_back(static_cast<int>(i));
    return false;
  }
  ++frame_;
  const common::Status found = index == 0 ? detector_.initialise(image_, expected_) : detector_.detect(image_, detected_);
  const bool ok = found.ok();
  detected_ = detector_.pixels();
  bool failed = !ok;
  if (!ok) {
    problem_ = "features lost: " + found.message;
    if (detector_.failedPoint()) out.lost.push_back(*detector_.failedPoint());
    else for (Eigen::Index i = 0; i < n; ++i) out.lost.push_back(static_cast<int>(i));  // which one is not known
  } else {
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Vector2d ideal;
      if (!detected_.col(i).allFinite()) {
        out.lost.push_back(static_cast<int>(i));  // not measured in this frame (a detector keeping identities)
      } else if (controllerPixel(*camera_, detected_.col(i), ideal)) {
        out.pixels.col(i) = ideal;
      } else {
        out.lost.push_back(static_cast<int>(i));
        failed = true;
        if (problem_.empty())
          problem_ = "features lost: point " + std::to_string(i) + " detected at " + pixelText(detected_.col(i)) +
                     " in frame " + std::to_string(index) + ", outside the calibration's domain";
      }
    }
  }
  if (observer_) observer_(FrameView{index, &image_, &detected_, out.lost.empty()});
  return !failed;
}

}  // namespace uvs::imaging
