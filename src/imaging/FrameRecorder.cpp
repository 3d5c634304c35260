#include "uvs/imaging/FrameRecorder.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace uvs::imaging {

namespace {

cv::Mat wrap(const vpImage<unsigned char>& I) {
  return cv::Mat(static_cast<int>(I.getHeight()), static_cast<int>(I.getWidth()), CV_8UC1,
                 const_cast<unsigned char*>(I.bitmap));
}

void overlay(cv::Mat& bgr, const Eigen::Matrix2Xd& detected, const Eigen::Matrix2Xd& desired, int thickness) {
  const double scale = std::max(1.0, bgr.cols / 800.0);
  for (Eigen::Index i = 0; i < desired.cols(); ++i) {
    if (!desired.col(i).allFinite()) continue;
    const cv::Point2d p(desired(0, i), desired(1, i));
    const double s = 6.0 * scale;
    cv::line(bgr, p - cv::Point2d(s, s), p + cv::Point2d(s, s), cv::Scalar(0, 0, 255), thickness, cv::LINE_AA);
    cv::line(bgr, p - cv::Point2d(s, -s), p + cv::Point2d(s, -s), cv::Scalar(0, 0, 255), thickness, cv::LINE_AA);
  }
  for (Eigen::Index i = 0; i < detected.cols(); ++i) {
    if (!detected.col(i).allFinite()) continue;
    const cv::Point p(static_cast<int>(std::lround(detected(0, i))), static_cast<int>(std::lround(detected(1, i))));
    cv::circle(bgr, p, static_cast<int>(7 * scale), cv::Scalar(0, 200, 0), thickness, cv::LINE_AA);
  }
}

cv::Mat annotated(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& detected, const Eigen::Matrix2Xd& desired) {
  cv::Mat bgr;
  cv::cvtColor(wrap(I), bgr, cv::COLOR_GRAY2BGR);
  overlay(bgr, detected, desired, 1);
  return bgr;
}

}  // namespace

FrameRecorder::FrameRecorder(const std::filesystem::path& video, const std::filesystem::path& png_folder, int width,
                             int height, double fps, Eigen::Matrix2Xd desired)
    : png_folder_(png_folder), desired_(std::move(desired)) {
  if (!video.empty()) {
    video_ = std::make_unique<cv::VideoWriter>(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                                               cv::Size(width, height), true);
    if (!video_->isOpened()) throw std::runtime_error(video.string() + ": cannot open the video for writing");
  }
  if (!png_folder_.empty()) std::filesystem::create_directories(png_folder_);
}

FrameRecorder::~FrameRecorder() { close(); }

void FrameRecorder::close() {
  if (video_) video_->release();
}

void FrameRecorder::add(int index, const vpImage<unsigned char>& image, const Eigen::Matrix2Xd& detected) {
  if (video_) video_->write(annotated(image, detected, desired_));
  if (!png_folder_.empty()) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", index);
    writePng(png_folder_ / name, image);
  }
  if (frames_ % stride_ == 0) {
    kept_.push_back(FrameSnapshot{index, image, detected});
    if (static_cast<int>(kept_.size()) > kKeep) {  // keep every other one, from the first
      std::vector<FrameSnapshot> thinned;
      for (std::size_t k = 0; k < kept_.size(); k += 2) thinned.push_back(std::move(kept_[k]));
      kept_ = std::move(thinned);
      stride_ *= 2;
    }
  }
  last_.index = index;
  last_.image = image;
  last_.detected = detected;
  ++frames_;
}

std::vector<const FrameSnapshot*> FrameRecorder::firstMiddleLast() const {
  std::vector<const FrameSnapshot*> out;
  if (frames_ == 0) return out;
  out.push_back(&kept_.front());
  if (frames_ >= 3) {
    const int middle = last_.index / 2;
    const FrameSnapshot* best = &kept_.front();
    for (const FrameSnapshot& s : kept_)
      if (std::abs(s.index - middle) < std::abs(best->index - middle)) best = &s;
    out.push_back(best);
  }
  if (frames_ >= 2) out.push_back(&last_);
  return out;
}

void writeFramesFigure(const std::filesystem::path& png, const std::vector<const FrameSnapshot*>& frames,
                       const Eigen::Matrix2Xd& desired, const std::string& title) {
  if (frames.empty()) throw std::runtime_error(png.string() + ": no frame to draw");
  std::vector<cv::Mat> tiles;
  for (const FrameSnapshot* f : frames) {
    cv::Mat bgr;
    cv::cvtColor(wrap(f->image), bgr, cv::COLOR_GRAY2BGR);
    overlay(bgr, f->detected, desired, 2);
    const std::string label = "frame " + std::to_string(f->index);
    cv::putText(bgr, label, cv::Point(12, 32), cv::FONT_HERSHEY_SIMPLEX, 0.9, cv::Scalar(255, 255, 255), 2,
                cv::LINE_AA);
    cv::copyMakeBorder(bgr, bgr, 0, 0, 0, 6, cv::BORDER_CONSTANT, cv::Scalar(255, 255, 255));
    tiles.push_back(bgr);
  }
  cv::Mat row;
  cv::hconcat(tiles, row);
  cv::Mat header(48, row.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(header, title + "   (green circles: detected; red crosses: desired)", cv::Point(12, 32),
              cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  cv::Mat figure;
  cv::vconcat(header, row, figure);
  if (!cv::imwrite(png.string(), figure)) throw std::runtime_error(png.string() + ": cannot write the figure");
}

void writePng(const std::filesystem::path& png, const vpImage<unsigned char>& image) {
  if (!cv::imwrite(png.string(), wrap(image))) throw std::runtime_error(png.string() + ": cannot write the frame");
}

}  // namespace uvs::imaging
