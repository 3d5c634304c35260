#include "uvs/imaging/Detection.h"

#include <visp3/blob/vpDot2.h>
#include <visp3/core/vpException.h>
#include <visp3/detection/vpDetectorAprilTag.h>
#include <visp3/io/vpVideoReader.h>

#include <opencv2/aruco.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "uvs/common/Error.h"

namespace uvs::imaging {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string pixelText(const Eigen::Vector2d& p) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << "(" << p.x() << ", " << p.y() << ")";
  return s.str();
}

bool isImageSequence(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* e : {".pgm", ".ppm", ".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pbm", ".pnm"})
    if (ext == e) return true;
  return false;
}

// A video file is checked with FFmpeg alone before vpVideoReader opens it. vpVideoReader asks
// cv::VideoCapture for any backend, and when no file backend can read the file, OpenCV falls through
// to the camera backends: gphoto2 then enumerates the USB bus (and leaks doing so) for a file name.
void checkVideoFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw common::InputError(path + ": cannot read frames (no such file)");
  cv::VideoCapture probe(path, cv::CAP_FFMPEG);
  if (!probe.isOpened()) throw common::InputError(path + ": cannot read frames (not a video FFmpeg can decode)");
}
}  // namespace

// --- recorded frames ---------------------------------------------------------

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

// --- vpDot2 tracking ----------------------------------------------------------

void DotTrackerOptions::validate() const {
  if (!(merge_area_ratio > 1)) throw std::invalid_argument("DotTrackerOptions::merge_area_ratio: must be > 1");
  if (!(merge_distance_px >= 0)) throw std::invalid_argument("DotTrackerOptions::merge_distance_px: must be >= 0");
  if (!(size_precision >= 0 && size_precision <= 1))
    throw std::invalid_argument("DotTrackerOptions::size_precision: must be in [0, 1]");
}

DotTracker::DotTracker(DotTrackerOptions options) : options_(options) { options_.validate(); }
DotTracker::~DotTracker() = default;

bool DotTracker::initialise(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& expected) {
  clearProblem();
  frame_ = 0;
  const int n = static_cast<int>(expected.cols());
  dots_.assign(static_cast<std::size_t>(n), vpDot2());
  previous_area_.assign(static_cast<std::size_t>(n), 0.0);
  pixels_.setConstant(2, n, kNaN);
  expected_ = expected;
  position_ = expected;
  velocity_.setZero(2, n);
  hint_.resize(2, 0);
  measured_.assign(static_cast<std::size_t>(n), 1);
  reasons_.assign(static_cast<std::size_t>(n), std::string());
  for (int i = 0; i < n; ++i) {
    std::string why;
    if (!startDot(I, i, expected.col(i), why)) return fail(i, "point " + std::to_string(i) + ": " + why + " in frame 0");
    previous_area_[static_cast<std::size_t>(i)] = dots_[static_cast<std::size_t>(i)].getArea();
    pixels_.col(i) = cog(i);
  }
  position_ = pixels_;
  return checkSeparate(0);
}

Eigen::Vector2d DotTracker::cog(int i) const {
  const vpDot2& d = dots_[static_cast<std::size_t>(i)];
  return Eigen::Vector2d(d.getCog().get_u(), d.getCog().get_v());
}

bool DotTracker::startDot(const vpImage<unsigned char>& I, int i, const Eigen::Vector2d& e, std::string& why) {
  const int w = static_cast<int>(I.getWidth()), h = static_cast<int>(I.getHeight());
  if (!e.allFinite() || std::abs(e.x()) > 1e6 || std::abs(e.y()) > 1e6) {
    why = "no expected pixel (not projectable)";
    return false;
  }
  const int u = static_cast<int>(std::lround(e.x())), v = static_cast<int>(std::lround(e.y()));
  if (!(u >= 2 && v >= 2 && u < w - 2 && v < h - 2)) {
    why = "expected at " + pixelText(e) + ", outside the image";
    return false;
  }
  // The germ: the extreme pixel within 3 px of the expected one (a small dot's centre pixel may be dimmer
  // than its neighbour after blur and quantisation).
  int lo = 255, hi = 0, lo_u = u, lo_v = v, hi_u = u, hi_v = v;
  for (int dv = -3; dv <= 3; ++dv)
    for (int du = -3; du <= 3; ++du) {
      const int gu = std::clamp(u + du, 0, w - 1), gv = std::clamp(v + dv, 0, h - 1);
      if (I[gv][gu] < lo) lo = I[gv][gu], lo_u = gu, lo_v = gv;
      if (I[gv][gu] > hi) hi = I[gv][gu], hi_u = gu, hi_v = gv;
    }
  // The background: the median of a ring around the germ. Rings of growing radius, until one lies outside
  // the dot: the one whose median differs most from the germ's level. The dot is bright or dark against it.
  int background = (lo + hi) / 2, best = -1;
  for (double radius : {6.0, 12.0, 24.0, 48.0, 96.0, 192.0}) {
    std::vector<int> ring;
    for (int k = 0; k < 32; ++k) {
      const double a = 2.0 * EIGEN_PI * k / 32.0;
      const int ru = std::clamp(static_cast<int>(std::lround(u + radius * std::cos(a))), 0, w - 1);
      const int rv = std::clamp(static_cast<int>(std::lround(v + radius * std::sin(a))), 0, h - 1);
      ring.push_back(I[rv][ru]);
    }
    std::nth_element(ring.begin(), ring.begin() + 16, ring.end());
    const int contrast = std::max(std::abs(ring[16] - lo), std::abs(ring[16] - hi));
    if (contrast > best) {
      best = contrast;
      background = ring[16];
    }
  }
  const bool bright = hi - background >= background - lo;
  const int level = bright ? hi : lo;
  if (std::abs(level - background) < 20) {
    why = "no dot at " + pixelText(e) + " (contrast " + std::to_string(std::abs(level - background)) + " gray levels)";
    return false;
  }
  const unsigned threshold = static_cast<unsigned>((level + background) / 2);
  vpDot2& d = dots_[static_cast<std::size_t>(i)];
  d = vpDot2();
  d.setGraphics(false);
  if (options_.any_shape) d.setEllipsoidShapePrecision(0.0);
  // A dot of a few pixels changes its area by quantisation from frame to frame, and a dot seen through a
  // fisheye grows or shrinks fast near the border: the size test only rejects gross changes.
  d.setSizePrecision(options_.size_precision);
  try {
    d.initTracking(I, bright ? vpImagePoint(hi_v, hi_u) : vpImagePoint(lo_v, lo_u), bright ? threshold : 0u,
                   bright ? 255u : threshold);
  } catch (const vpException& ex) {
    why = "no dot at " + pixelText(e) + " (" + ex.getStringMessage() + ")";
    return false;
  }
  return true;
}

void DotTracker::predict(const Eigen::Matrix2Xd& displacement) {
  if (displacement.cols() == position_.cols() && displacement.allFinite()) hint_ = displacement;
}

Eigen::VectorXd DotTracker::radii() const {
  Eigen::VectorXd r(static_cast<Eigen::Index>(previous_area_.size()));
  for (std::size_t i = 0; i < previous_area_.size(); ++i) r(static_cast<Eigen::Index>(i)) = std::sqrt(previous_area_[i] / 3.14159265358979323846);
  return r;
}

bool DotTracker::checkSeparate(int frame) {
  const int n = static_cast<int>(pixels_.cols());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if ((pixels_.col(i) - pixels_.col(j)).norm() < options_.merge_distance_px)
        return fail(j, "points " + std::to_string(i) + " and " + std::to_string(j) + " merged into one blob at " +
                           pixelText(pixels_.col(i)) + " in frame " + std::to_string(frame) +
                           (frame == 0 ? " (expected at " + pixelText(expected_.col(i)) + " and " +
                                             pixelText(expected_.col(j)) + ")"
                                       : std::string()));
  return true;
}

bool DotTracker::detect(const vpImage<unsigned char>& I, Eigen::Matrix2Xd& pixels) {
  clearProblem();
  ++frame_;
  if (options_.keep_identities) {
    const bool any = detectKeeping(I);
    pixels = pixels_;
    return any;
  }
  const int n = static_cast<int>(dots_.size());
  for (int i = 0; i < n; ++i) {
    vpDot2& d = dots_[static_cast<std::size_t>(i)];
    try {
      d.track(I);
    } catch (const vpException&) {
      const std::string last = pixelText(pixels_.col(i));
      pixels_.col(i).setConstant(kNaN);
      return fail(i, "point " + std::to_string(i) + " lost in frame " + std::to_string(frame_) + " (last seen at " +
                         last + ")");
    }
    pixels_.col(i) = Eigen::Vector2d(d.getCog().get_u(), d.getCog().get_v());
    double& previous = previous_area_[static_cast<std::size_t>(i)];
    if (d.getArea() > options_.merge_area_ratio * previous && d.getArea() > previous + 30.0)
      return fail(i, "point " + std::to_string(i) + " merged with another blob in frame " + std::to_string(frame_) +
                         " (area " + std::to_string(static_cast<int>(d.getArea())) + " px from " +
                         std::to_string(static_cast<int>(previous)) + " in the frame before)");
    previous = d.getArea();
  }
  if (!checkSeparate(frame_)) return false;
  pixels = pixels_;
  velocity_ = pixels_ - position_;
  position_ = pixels_;
  return true;
}

bool DotTracker::regions(std::vector<PixelBox>& boxes) const {
  const Eigen::Index n = position_.cols();
  if (n == 0 || !position_.allFinite()) return false;
  const Eigen::Matrix2Xd& step = hint_.cols() == n ? hint_ : velocity_;
  const Eigen::VectorXd r = radii();
  const double r_max = r.size() > 0 ? r.maxCoeff() : 0.0;
  boxes.clear();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d c = position_.col(i) + step.col(i);
    const double half = 3.0 * r_max + step.col(i).norm() + options_.gate_px + 2.0;
    if (!c.allFinite() || !std::isfinite(half)) return false;
    boxes.push_back({static_cast<int>(std::floor(c.x() - half)), static_cast<int>(std::floor(c.y() - half)),
                     static_cast<int>(std::ceil(c.x() + half)), static_cast<int>(std::ceil(c.y() + half))});
  }
  return true;
}

bool DotTracker::detectKeeping(const vpImage<unsigned char>& I) {
  const int n = static_cast<int>(dots_.size());
  // Where each dot should be now: its last position moved by the hint (the planned motion) or its velocity.
  const Eigen::Matrix2Xd predicted = position_ + (hint_.cols() == n ? hint_ : velocity_);
  hint_.resize(2, 0);
  const Eigen::VectorXd r = radii();
  std::vector<char> aside(static_cast<std::size_t>(n), 0);
  for (std::string& why : reasons_) why.clear();
  // Two dots whose predicted discs nearly touch cannot be told apart: both are set aside until they part.
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if ((predicted.col(i) - predicted.col(j)).norm() < r(i) + r(j) + options_.apart_px) {
        for (int k : {i, j}) {
          aside[static_cast<std::size_t>(k)] = 1;
          reasons_[static_cast<std::size_t>(k)] = "points " + std::to_string(i) + " and " + std::to_string(j) +
                                                  " too close to tell apart in frame " + std::to_string(frame_);
        }
      }
  int measured = 0;
  for (int i = 0; i < n; ++i) {
    const std::size_t iu = static_cast<std::size_t>(i);
    const Eigen::Vector2d guess = predicted.col(i);
    bool ok = false;
    std::string why;
    if (aside[iu]) {
      why = reasons_[iu];
    } else if (measured_[iu]) {
      try {
        // vpDot2 looks for the blob where its centre of gravity is: at the prediction, not where the dot was
        // (a dot that moves more than its radius a frame is otherwise found late, or not at all).
        dots_[iu].setCog(vpImagePoint(guess.y(), guess.x()));
        dots_[iu].track(I);
        ok = true;
      } catch (const vpException&) {
        why = "point " + std::to_string(i) + " lost in frame " + std::to_string(frame_);
      }
    } else {
      ok = startDot(I, i, guess, why);  // re-acquisition at the prediction
      if (!ok) why = "point " + std::to_string(i) + " not re-acquired in frame " + std::to_string(frame_) + ": " + why;
    }
    if (ok) {
      const double area = dots_[iu].getArea(), previous = previous_area_[iu];
      const double jump = (cog(i) - guess).norm();
      if (area > options_.merge_area_ratio * previous && area > previous + 30.0) {
        ok = false;
        why = "point " + std::to_string(i) + " merged with another blob in frame " + std::to_string(frame_);
      } else if (!measured_[iu] && area * options_.merge_area_ratio < previous) {
        ok = false;  // a fragment, not the dot
        why = "point " + std::to_string(i) + " not re-acquired in frame " + std::to_string(frame_) + " (a blob too small)";
      } else if (jump > options_.gate_px) {
        ok = false;
        why = "point " + std::to_string(i) + " found " + std::to_string(jump) + " px from its prediction in frame " +
              std::to_string(frame_);
      } else if (!measured_[iu]) {
        // Re-acquired: the blob must be nearer its own prediction than any other dot's, or it may be the other.
        for (int j = 0; j < n && ok; ++j)
          if (j != i && (cog(i) - predicted.col(j)).norm() < jump) {
            ok = false;
            why = "point " + std::to_string(i) + " not re-acquired in frame " + std::to_string(frame_) +
                  ": the blob is nearer point " + std::to_string(j) + "'s prediction";
          }
      }
    }
    const Eigen::Vector2d before = position_.col(i);
    if (ok) {
      pixels_.col(i) = cog(i);
      velocity_.col(i) = measured_[iu] ? Eigen::Vector2d(pixels_.col(i) - before) : Eigen::Vector2d(guess - before);
      position_.col(i) = pixels_.col(i);
      previous_area_[iu] = dots_[iu].getArea();
      ++measured;
    } else {
      pixels_.col(i).setConstant(kNaN);
      velocity_.col(i) = guess - before;
      position_.col(i) = guess;  // followed by prediction while not measured
      reasons_[iu] = why;
    }
    measured_[iu] = ok;
  }
  // Two measured dots on one blob: neither is trusted.
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (measured_[static_cast<std::size_t>(i)] && measured_[static_cast<std::size_t>(j)] &&
          (pixels_.col(i) - pixels_.col(j)).norm() < std::max(options_.merge_distance_px, 0.5 * (r(i) + r(j)))) {
        for (int k : {i, j}) {
          measured_[static_cast<std::size_t>(k)] = 0;
          pixels_.col(k).setConstant(kNaN);
          reasons_[static_cast<std::size_t>(k)] = "points " + std::to_string(i) + " and " + std::to_string(j) +
                                                  " on one blob in frame " + std::to_string(frame_);
          --measured;
        }
      }
  if (measured == 0) return fail(0, "every point lost in frame " + std::to_string(frame_));
  return true;
}

// --- AprilTag corners ---------------------------------------------------------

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
      const double e = (Eigen::Vector2d(poly[std::size_t(d)].get_u() - 0.5, poly[std::size_t(d)].get_v() - 0.5) - printed[c]).norm();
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
      if (ids_[k] == ids_[j]) throw std::invalid_argument("AprilTagCorners: tag id " + std::to_string(ids_[k]) + " listed twice");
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
    if (!found[k] && (!partial_ || frame_ == 0 || !any)) return fail(static_cast<int>(4 * k), lostText(k));
  return true;
}

void AprilTagCorners::assign() {
  for (Eigen::Index i = 0; i < pixels_.cols(); ++i) pixels_.col(i) = raw_.col(order_[static_cast<std::size_t>(i)]);
  if (track_.cols() != pixels_.cols()) track_ = pixels_;
  for (Eigen::Index i = 0; i < pixels_.cols(); ++i)
    if (pixels_.col(i).allFinite()) track_.col(i) = pixels_.col(i);
}

bool AprilTagCorners::initialise(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& expected) {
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
      for (int c = 0; c < 4; ++c) order_[static_cast<std::size_t>(4 * k + c)] = static_cast<int>(4 * k + printed_[std::size_t(c)]);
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

bool AprilTagCorners::detect(const vpImage<unsigned char>& I, Eigen::Matrix2Xd& pixels) {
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
          I[static_cast<unsigned>((r + 1) * cell_px + y)][static_cast<unsigned>((c + 1) * cell_px + x)] = marker.at<unsigned char>(r, c);
  return I;
}

// --- the measurement seam on images --------------------------------------------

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
  const bool ok = index == 0 ? detector_.initialise(image_, expected_) : detector_.detect(image_, detected_);
  detected_ = detector_.pixels();
  bool failed = !ok;
  if (!ok) {
    problem_ = "features lost: " + detector_.problem();
    out.lost.push_back(std::max(detector_.failedPoint(), 0));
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
