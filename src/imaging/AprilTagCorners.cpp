#include "uvs/imaging/AprilTagCorners.h"

#include <visp3/core/vpImagePoint.h>
#include <visp3/detection/vpDetectorAprilTag.h>

#include <opencv2/aruco.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "DetectionInternal.h"

namespace uvs::imaging {

using detail::kNaN;

namespace {
// The detector's corner index of each printed corner (0 top-left, 1 top-right, 2 bottom-right, 3 bottom-left)
// of a tag: found once by detecting a printed tag upright. The AprilTag library's decoded orientation numbers
// the corners the same way for every id and every view (it is what makes the tag's pose unambiguous).
std::array<int, 4> printedCorners() {
  constexpr int kCell = 12, kPad = 24;
  const vpImage<unsigned char> tag = aprilTag36h11Image(0, kCell);
  vpImage<unsigned char> I(tag.getHeight() + 2 * kPad, tag.getWidth() + 2 * kPad, 255);
  for (unsigned v = 0; v < tag.getHeight(); ++v)
    for (unsigned u = 0; u < tag.getWidth(); ++u) I[v + kPad][u + kPad] = tag[v][u];
  vpDetectorAprilTag detector(vpDetectorAprilTag::TAG_36h11);
  detector.setAprilTagNbThreads(1);
  detector.detect(I);
  if (detector.getNbObjects() != 1 || detector.getPolygon(0).size() != 4)
    throw std::logic_error("AprilTagCorners: the printed tag 0 is not detected upright");
  // The black square's corners in the padded image, in ViSP's convention (pixel centres at integers).
  const double lo = kPad + kCell - 0.5, hi = kPad + 9 * kCell - 0.5;
  const Eigen::Vector2d printed[4] = {{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
  const std::vector<vpImagePoint> poly = detector.getPolygon(0);
  std::array<int, 4> out{};
  for (int c = 0; c < 4; ++c) {
    double best = std::numeric_limits<double>::infinity();
    for (int d = 0; d < 4; ++d) {
      const double e =
          (Eigen::Vector2d(poly[std::size_t(d)].get_u() - 0.5, poly[std::size_t(d)].get_v() - 0.5) - printed[c]).norm();
      if (e < best) {
        best = e;
        out[std::size_t(c)] = d;
      }
    }
    if (!(best < kCell)) throw std::logic_error("AprilTagCorners: the printed tag's corners are not found");
  }
  return out;
}
}  // namespace

AprilTagCorners::AprilTagCorners(std::vector<int> ids, Assignment assignment, bool partial)
    : ids_(std::move(ids)), assignment_(assignment), partial_(partial),
      detector_(std::make_unique<vpDetectorAprilTag>(vpDetectorAprilTag::TAG_36h11)) {
  if (ids_.empty()) throw std::invalid_argument("AprilTagCorners: no tag ids");
  for (std::size_t k = 0; k < ids_.size(); ++k)
    for (std::size_t j = 0; j < k; ++j)
      if (ids_[k] == ids_[j])
        throw std::invalid_argument("AprilTagCorners: tag id " + std::to_string(ids_[k]) + " listed twice");
  static const std::array<int, 4> printed = printedCorners();
  printed_ = printed;
  detector_->setAprilTagNbThreads(1);  // results must not depend on the threads
  // Quads are found at half resolution and their edges refined at full: the AprilTag homography example's
  // frames took 23 ms each instead of 58 ms at decimation 1, with the same corner scatter on rendered tags
  // (0.015-0.06 px sd; the bias of a fronto-parallel tag 0.15-0.2 px at both).
  detector_->setAprilTagQuadDecimate(2.0f);
}

AprilTagCorners::~AprilTagCorners() = default;

bool AprilTagCorners::detectIn(const vpImage<unsigned char>& I, const PixelBox* crop, std::size_t only,
                               std::vector<char>& found) {
  const vpImage<unsigned char>* J = &I;
  double du = 0.0, dv = 0.0;
  if (crop) {
    crop_image_.resize(static_cast<unsigned>(crop->v1 - crop->v0 + 1), static_cast<unsigned>(crop->u1 - crop->u0 + 1));
    for (int v = crop->v0; v <= crop->v1; ++v)
      std::copy(I[v] + crop->u0, I[v] + crop->u1 + 1, crop_image_[v - crop->v0]);
    J = &crop_image_;
    du = crop->u0;
    dv = crop->v0;
  }
  detector_->detect(*J);
  for (std::size_t t = 0; t < detector_->getNbObjects(); ++t) {
    const std::string message = detector_->getMessage(t);
    const std::string prefix = "36h11 id: ";
    if (message.compare(0, prefix.size(), prefix) != 0) continue;
    const int id = std::atoi(message.c_str() + prefix.size());
    const auto it = std::find(ids_.begin(), ids_.end(), id);
    if (it == ids_.end()) continue;  // a tag the scene does not list
    const std::size_t k = static_cast<std::size_t>(it - ids_.begin());
    if (crop && only < ids_.size() && k != only) continue;
    const std::string points = "(points " + std::to_string(4 * k) + "-" + std::to_string(4 * k + 3) + ")";
    if (found[k])
      return fail(static_cast<int>(4 * k), "tag " + std::to_string(id) + " " + points + " seen twice in frame " +
                                               std::to_string(frame_));
    found[k] = 1;
    const std::vector<vpImagePoint> poly = detector_->getPolygon(t);
    if (poly.size() != 4) return fail(static_cast<int>(4 * k), "tag " + std::to_string(id) + " without 4 corners");
    // The AprilTag library puts a pixel's centre at +1/2; ViSP (and uvs) at the integer coordinates.
    for (std::size_t c = 0; c < 4; ++c)
      raw_.col(static_cast<Eigen::Index>(4 * k + c)) =
          Eigen::Vector2d(poly[c].get_u() - 0.5 + du, poly[c].get_v() - 0.5 + dv);
  }
  return true;
}

PixelBox AprilTagCorners::tagBox(std::size_t k) const {
  const Eigen::Matrix<double, 2, 4> c = track_.middleCols<4>(4 * static_cast<Eigen::Index>(k));
  if (!c.allFinite()) return {};
  const Eigen::Vector2d lo = c.rowwise().minCoeff(), hi = c.rowwise().maxCoeff();
  const double margin = std::max(0.3 * (hi - lo).maxCoeff(), 10.0);
  const auto clampTo = [](double x, int n) { return static_cast<int>(std::min(std::max(x, -1.0), double(n))); };
  return PixelBox{clampTo(std::floor(lo.x() - margin), width_), clampTo(std::floor(lo.y() - margin), height_),
                  clampTo(std::ceil(hi.x() + margin), width_), clampTo(std::ceil(hi.y() + margin), height_)}
      .intersection(PixelBox{0, 0, width_ - 1, height_ - 1});
}

bool AprilTagCorners::regions(std::vector<PixelBox>& boxes) const {
  if (!crop_ || track_.cols() != 4 * static_cast<Eigen::Index>(ids_.size())) return false;
  boxes.clear();
  for (std::size_t k = 0; k < ids_.size(); ++k) {
    const PixelBox b = tagBox(k);
    if (!b.empty()) boxes.push_back(b);
  }
  return true;
}

void AprilTagCorners::predict(const Eigen::Matrix2Xd& displacement) {
  if (displacement.cols() == track_.cols() && displacement.allFinite()) track_ += displacement;
}

bool AprilTagCorners::detectCorners(const vpImage<unsigned char>& I) {
  clearProblem();
  const Eigen::Index n = 4 * static_cast<Eigen::Index>(ids_.size());
  raw_.setConstant(2, n, kNaN);
  pixels_.setConstant(2, n, kNaN);
  width_ = static_cast<int>(I.getWidth());
  height_ = static_cast<int>(I.getHeight());
  std::vector<char> found(ids_.size(), 0);
  if (crop_ && frame_ > 0 && track_.cols() == n) {
    crops_.resize(ids_.size());
    PixelBox all{width_, height_, -1, -1};  // the boxes' hull
    long sum = 0;
    for (std::size_t k = 0; k < ids_.size(); ++k) {
      crops_[k] = tagBox(k);
      sum += crops_[k].area();
      if (crops_[k].area() == 0) continue;
      all = {std::min(all.u0, crops_[k].u0), std::min(all.v0, crops_[k].v0), std::max(all.u1, crops_[k].u1),
             std::max(all.v1, crops_[k].v1)};
    }
    // One detection over the hull when it is not much more than the boxes (each call has its own cost), else
    // one a box. Either way only the boxes were rendered or are read.
    if (all.area() > 0 && all.area() <= 2 * sum) {
      if (!detectIn(I, &all, ids_.size(), found)) return false;
    } else {
      for (std::size_t k = 0; k < ids_.size(); ++k)
        if (crops_[k].area() > 0 && !detectIn(I, &crops_[k], k, found)) return false;
    }
  } else if (!detectIn(I, nullptr, ids_.size(), found)) {
    return false;
  }
  const auto lostText = [&](std::size_t k) {
    return "tag " + std::to_string(ids_[k]) + " (points " + std::to_string(4 * k) + "-" + std::to_string(4 * k + 3) +
           ") lost in frame " + std::to_string(frame_);
  };
  const bool any = std::find(found.begin(), found.end(), 1) != found.end();
  for (std::size_t k = 0; k < ids_.size(); ++k)
    if (!found[k] && (!partial_ || (frame_ == 0 && !partial_first_) || !any)) return fail(static_cast<int>(4 * k), lostText(k));
  return true;
}

void AprilTagCorners::assign() {
  for (Eigen::Index i = 0; i < pixels_.cols(); ++i) pixels_.col(i) = raw_.col(order_[static_cast<std::size_t>(i)]);
  if (track_.cols() != pixels_.cols()) track_ = pixels_;
  for (Eigen::Index i = 0; i < pixels_.cols(); ++i)
    if (pixels_.col(i).allFinite()) track_.col(i) = pixels_.col(i);
}

void AprilTagCorners::setPartialOnFirstFrame(bool on) {
  if (on && assignment_ != Assignment::by_id)
    throw std::invalid_argument("AprilTagCorners::setPartialOnFirstFrame: only with Assignment::by_id");
  partial_first_ = on;
}

bool AprilTagCorners::doInitialise(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& expected) {
  frame_ = 0;
  track_.resize(2, 0);
  const Eigen::Index n = 4 * static_cast<Eigen::Index>(ids_.size());
  order_.assign(static_cast<std::size_t>(n), 0);
  if (expected.cols() != n)
    return fail(0, "AprilTag corners: " + std::to_string(ids_.size()) + " tags need " + std::to_string(n) +
                       " points, got " + std::to_string(expected.cols()));
  if (!detectCorners(I)) return false;
  if (assignment_ == Assignment::by_id) {
    for (Eigen::Index k = 0; k < n / 4; ++k)
      for (int c = 0; c < 4; ++c)
        order_[static_cast<std::size_t>(4 * k + c)] = static_cast<int>(4 * k + printed_[std::size_t(c)]);
    assign();
    return true;
  }
  // The square's 8 symmetries: corner c of the points is raw corner (s + d c) mod 4, d = +1 or -1.
  for (Eigen::Index k = 0; k < n / 4; ++k) {
    double best = std::numeric_limits<double>::infinity(), size = 0.0;
    for (int c = 1; c < 4; ++c) size = std::max(size, (expected.col(4 * k + c) - expected.col(4 * k)).norm());
    for (int d : {1, -1})
      for (int s = 0; s < 4; ++s) {
        double worst = 0.0;
        for (int c = 0; c < 4; ++c)
          worst = std::max(worst, (raw_.col(4 * k + ((s + d * c) % 4 + 4) % 4) - expected.col(4 * k + c)).norm());
        if (!(worst < best)) continue;
        best = worst;
        for (int c = 0; c < 4; ++c)
          order_[static_cast<std::size_t>(4 * k + c)] = static_cast<int>(4 * k + ((s + d * c) % 4 + 4) % 4);
      }
    if (!(best <= 0.25 * size))
      return fail(static_cast<int>(4 * k), "tag " + std::to_string(ids_[static_cast<std::size_t>(k)]) +
                                               ": its corners are " + std::to_string(best) +
                                               " px from the expected ones in frame 0 (another target?)");
  }
  assign();
  return true;
}

bool AprilTagCorners::doDetect(const vpImage<unsigned char>& I, Eigen::Matrix2Xd& pixels) {
  ++frame_;
  if (!detectCorners(I)) return false;
  assign();
  pixels = pixels_;
  return true;
}

vpImage<unsigned char> aprilTag36h11Image(int id, int cell_px) {
  if (cell_px < 1) throw std::invalid_argument("aprilTag36h11Image: cell_px must be >= 1");
  const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  if (id < 0 || id >= dict->bytesList.rows)
    throw std::invalid_argument("aprilTag36h11Image: id " + std::to_string(id) + " outside 0.." +
                                std::to_string(dict->bytesList.rows - 1));
  cv::Mat marker;
  cv::aruco::drawMarker(dict, id, 8, marker, 1);  // one cell a pixel: the black border and the 6 x 6 code
  vpImage<unsigned char> I(static_cast<unsigned>(10 * cell_px), static_cast<unsigned>(10 * cell_px), 255);
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 8; ++c)
      for (int y = 0; y < cell_px; ++y)
        for (int x = 0; x < cell_px; ++x)
          I[static_cast<unsigned>((r + 1) * cell_px + y)][static_cast<unsigned>((c + 1) * cell_px + x)] =
              marker.at<unsigned char>(r, c);
  return I;
}

}  // namespace uvs::imaging
