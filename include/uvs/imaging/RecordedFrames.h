#pragma once
/// \file RecordedFrames.h
/// Recorded frames as a FrameSource (FrameSource.h): a video file or a numbered image sequence.

#include <visp3/core/vpImage.h>

#include <memory>
#include <string>

#include "uvs/imaging/FrameSource.h"

class vpVideoReader;

namespace uvs::imaging {

/// Frames read by vpVideoReader: a video file (e.g. .avi, .mp4) or a numbered image sequence given as a
/// printf pattern ("frames/%06d.png").
class RecordedFrames final : public FrameSource {
 public:
  /// \throws uvs::common::InputError "<path>: ..." when it cannot be opened or read.
  explicit RecordedFrames(const std::string& path);
  ~RecordedFrames() override;
  bool grab(vpImage<unsigned char>& I) override;
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  std::unique_ptr<vpVideoReader> reader_;
  bool first_pending_ = true;
  int width_ = 0, height_ = 0;
};

}  // namespace uvs::imaging
