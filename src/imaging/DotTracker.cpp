#include "uvs/imaging/DotTracker.h"

#include <visp3/blob/vpDot2.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpImagePoint.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "DetectionInternal.h"

namespace uvs::imaging {

using detail::kNaN;
using detail::pixelText;

void DotTrackerOptions::validate() const {
  if (!(merge_area_ratio > 1)) throw std::invalid_argument("DotTrackerOptions::merge_area_ratio: must be > 1");
  if (!(merge_distance_px >= 0)) throw std::invalid_argument("DotTrackerOptions::merge_distance_px: must be >= 0");
  if (!(size_precision >= 0 && size_precision <= 1))
    throw std::invalid_argument("DotTrackerOptions::size_precision: must be in [0, 1]");
}

DotTracker::DotTracker(DotTrackerOptions options) : options_(options) { options_.validate(); }
DotTracker::~DotTracker() = default;

bool DotTracker::doInitialise(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& expected) {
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
    if (!startDot(I, i, expected.col(i), why))
      return fail(i, "point " + std::to_string(i) + ": " + why + " in frame 0");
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
  for (std::size_t i = 0; i < previous_area_.size(); ++i)
    r(static_cast<Eigen::Index>(i)) = std::sqrt(previous_area_[i] / 3.14159265358979323846);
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

bool DotTracker::doDetect(const vpImage<unsigned char>& I, Eigen::Matrix2Xd& pixels) {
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
  setAsideClose(predicted, r, aside);
  int measured = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d guess = predicted.col(i);
    std::string why;
    const bool ok =
        findDot(I, i, guess, aside[static_cast<std::size_t>(i)] != 0, why) && acceptDot(i, guess, predicted, why);
    recordDot(i, ok, guess, why);
    if (ok) ++measured;
  }
  distrustShared(r, measured);
  if (measured == 0) return fail(0, "every point lost in frame " + std::to_string(frame_));
  return true;
}

void DotTracker::setAsideClose(const Eigen::Matrix2Xd& predicted, const Eigen::VectorXd& r, std::vector<char>& aside) {
  const int n = static_cast<int>(dots_.size());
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
}

bool DotTracker::findDot(const vpImage<unsigned char>& I, int i, const Eigen::Vector2d& guess, bool aside,
                         std::string& why) {
  const std::size_t iu = static_cast<std::size_t>(i);
  if (aside) {
    why = reasons_[iu];
    return false;
  }
  if (measured_[iu]) {
    try {
      // vpDot2 looks for the blob where its centre of gravity is: at the prediction, not where the dot was
      // (a dot that moves more than its radius a frame is otherwise found late, or not at all).
      dots_[iu].setCog(vpImagePoint(guess.y(), guess.x()));
      dots_[iu].track(I);
    } catch (const vpException&) {
      why = "point " + std::to_string(i) + " lost in frame " + std::to_string(frame_);
      return false;
    }
    return true;
  }
  const bool ok = startDot(I, i, guess, why);  // re-acquisition at the prediction
  if (!ok) why = "point " + std::to_string(i) + " not re-acquired in frame " + std::to_string(frame_) + ": " + why;
  return ok;
}

bool DotTracker::acceptDot(int i, const Eigen::Vector2d& guess, const Eigen::Matrix2Xd& predicted,
                           std::string& why) const {
  const int n = static_cast<int>(dots_.size());
  const std::size_t iu = static_cast<std::size_t>(i);
  const double area = dots_[iu].getArea(), previous = previous_area_[iu];
  const double jump = (cog(i) - guess).norm();
  if (area > options_.merge_area_ratio * previous && area > previous + 30.0) {
    why = "point " + std::to_string(i) + " merged with another blob in frame " + std::to_string(frame_);
    return false;
  }
  if (!measured_[iu] && area * options_.merge_area_ratio < previous) {
    why = "point " + std::to_string(i) + " not re-acquired in frame " + std::to_string(frame_) + " (a blob too small)";
    return false;  // a fragment, not the dot
  }
  if (jump > options_.gate_px) {
    why = "point " + std::to_string(i) + " found " + std::to_string(jump) + " px from its prediction in frame " +
          std::to_string(frame_);
    return false;
  }
  if (!measured_[iu]) {
    // Re-acquired: the blob must be nearer its own prediction than any other dot's, or it may be the other.
    for (int j = 0; j < n; ++j)
      if (j != i && (cog(i) - predicted.col(j)).norm() < jump) {
        why = "point " + std::to_string(i) + " not re-acquired in frame " + std::to_string(frame_) +
              ": the blob is nearer point " + std::to_string(j) + "'s prediction";
        return false;
      }
  }
  return true;
}

void DotTracker::recordDot(int i, bool ok, const Eigen::Vector2d& guess, const std::string& why) {
  const std::size_t iu = static_cast<std::size_t>(i);
  const Eigen::Vector2d before = position_.col(i);
  if (ok) {
    pixels_.col(i) = cog(i);
    velocity_.col(i) = measured_[iu] ? Eigen::Vector2d(pixels_.col(i) - before) : Eigen::Vector2d(guess - before);
    position_.col(i) = pixels_.col(i);
    previous_area_[iu] = dots_[iu].getArea();
  } else {
    pixels_.col(i).setConstant(kNaN);
    velocity_.col(i) = guess - before;
    position_.col(i) = guess;  // followed by prediction while not measured
    reasons_[iu] = why;
  }
  measured_[iu] = ok;
}

void DotTracker::distrustShared(const Eigen::VectorXd& r, int& measured) {
  const int n = static_cast<int>(dots_.size());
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
}

}  // namespace uvs::imaging
