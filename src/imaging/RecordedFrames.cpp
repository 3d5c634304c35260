#include "uvs/imaging/RecordedFrames.h"

#include <visp3/core/vpException.h>
#include <visp3/io/vpVideoReader.h>

#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cctype>
#include <exception>
#include <filesystem>
#include <string>
#include <system_error>

#include "uvs/common/Error.h"

namespace uvs::imaging {

namespace {
bool isImageSequence(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* e : {".pgm", ".ppm", ".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pbm", ".pnm"})
    if (ext == e) return true;
  return false;
}

// A video file is checked with FFmpeg alone before vpVideoReader opens it. vpVideoReader asks
// cv::VideoCapture for any backend, and when no file backend can read the file, OpenCV falls through
// to the camera backends: gphoto2 then enumerates the USB bus (and leaks doing so) for a file name.
void checkVideoFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw common::InputError(path + ": cannot read frames (no such file)");
  cv::VideoCapture probe(path, cv::CAP_FFMPEG);
  if (!probe.isOpened()) throw common::InputError(path + ": cannot read frames (not a video FFmpeg can decode)");
}
}  // namespace

RecordedFrames::RecordedFrames(const std::string& path) : reader_(std::make_unique<vpVideoReader>()) {
  vpImage<unsigned char> first;
  if (!isImageSequence(path)) checkVideoFile(path);
  try {
    reader_->setFileName(path);
    reader_->open(first);
  } catch (const vpException& e) {
    throw common::InputError(path + ": cannot read frames (" + std::string(e.getStringMessage()) + ")");
  } catch (const std::exception& e) {
    throw common::InputError(path + ": cannot read frames (" + std::string(e.what()) + ")");
  }
  width_ = static_cast<int>(first.getWidth());
  height_ = static_cast<int>(first.getHeight());
  if (width_ <= 0 || height_ <= 0) throw common::InputError(path + ": cannot read frames (empty first frame)");
}

RecordedFrames::~RecordedFrames() = default;

bool RecordedFrames::grab(vpImage<unsigned char>& I) {
  // open() reads the first frame to learn the size but leaves the reader on it: acquire() returns it again.
  if (!first_pending_ && reader_->end()) return false;
  first_pending_ = false;
  try {
    reader_->acquire(I);
  } catch (const vpException&) {
    return false;
  }
  return I.getWidth() == static_cast<unsigned>(width_) && I.getHeight() == static_cast<unsigned>(height_);
}

}  // namespace uvs::imaging
