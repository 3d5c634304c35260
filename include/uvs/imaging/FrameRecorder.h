#pragma once
/// \file FrameRecorder.h
/// What the camera saw, kept for people to look at and for replay:
/// - FrameRecorder: every frame into an MJPG AVI (with the detected features, green circles, and the desired
///   ones, red crosses, drawn over it) and, on request, as numbered PNG files (lossless, to replay through
///   RecordedFrames); a few frames kept in memory for the first/middle/last picture.
/// - writeFramesFigure: frames.png, the first, middle and last frame side by side with the same overlay.

#include <visp3/core/vpImage.h>

#include <Eigen/Core>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace cv {
class VideoWriter;
}

namespace uvs::imaging {

/// A frame kept with what was found in it.
struct FrameSnapshot {
  int index = 0;
  vpImage<unsigned char> image;
  Eigen::Matrix2Xd detected;  ///< real pixels (NaN where none)
};

class FrameRecorder {
 public:
  /// `video`: the AVI to write (empty: none). `png_folder`: where to write frames/%06d.png (empty: none).
  /// `desired`: the desired features in real pixels (2 x n, may be empty), drawn on every frame.
  /// \throws std::runtime_error when a file cannot be opened for writing.
  FrameRecorder(const std::filesystem::path& video, const std::filesystem::path& png_folder, int width, int height,
                double fps, Eigen::Matrix2Xd desired);
  ~FrameRecorder();
  FrameRecorder(const FrameRecorder&) = delete;
  FrameRecorder& operator=(const FrameRecorder&) = delete;

  void add(int index, const vpImage<unsigned char>& image, const Eigen::Matrix2Xd& detected);
  /// Closes the video. Called by the destructor too.
  void close();

  int frames() const { return frames_; }
  /// The first, the middle and the last frame added (fewer if fewer were).
  std::vector<const FrameSnapshot*> firstMiddleLast() const;
  const Eigen::Matrix2Xd& desired() const { return desired_; }
  /// The desired features drawn from the next frame on.
  void setDesired(Eigen::Matrix2Xd desired) { desired_ = std::move(desired); }

 private:
  std::unique_ptr<cv::VideoWriter> video_;
  std::filesystem::path png_folder_;
  Eigen::Matrix2Xd desired_;
  // In memory: the first frame, then every stride-th (the stride doubles to keep at most kKeep), and the last.
  static constexpr int kKeep = 33;
  std::vector<FrameSnapshot> kept_;
  FrameSnapshot last_;
  int stride_ = 1;
  int frames_ = 0;
};

/// frames.png: the snapshots side by side, each with its index, detected features (green circles) and the
/// desired ones (red crosses). \throws std::runtime_error if the file cannot be written.
void writeFramesFigure(const std::filesystem::path& png, const std::vector<const FrameSnapshot*>& frames,
                       const Eigen::Matrix2Xd& desired, const std::string& title);

/// Writes an 8-bit image as PNG (lossless). \throws std::runtime_error.
void writePng(const std::filesystem::path& png, const vpImage<unsigned char>& image);

}  // namespace uvs::imaging
