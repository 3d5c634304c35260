#pragma once
/// \file FrameSource.h
/// Where the frames of the measurement seam on images (ImagePointSource.h) come from: rendered live, or
/// recorded (RecordedFrames.h).

#include <visp3/core/vpImage.h>

namespace uvs::imaging {

/// A source of 8-bit frames.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame. False when there is none (the end of a recording, or a camera that failed).
  virtual bool grab(vpImage<unsigned char>& I) = 0;
};

}  // namespace uvs::imaging
