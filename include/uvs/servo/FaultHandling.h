#pragma once
/// \file FaultHandling.h
/// What the controllers do about the faults of real loops (docs/faults.md), written once for the three of
/// them (IbvsController, homography::HomographyController, arm::ArmServoController):
///
/// - FaultHandlingOptions: the options every controller's options hold (`faults`): the robot's actuation
///   delay, delay compensation, robust weighting;
/// - CommandRing: the values a controller recorded period by period (the commands it sent, the joint readings
///   it was given), which the delay compensation predicts over;
/// - RobustGate: Tukey weights of each measured point's distance from its prediction, a rejected point
///   compared also with the prediction from its own last measurement, swaps exchanged back.
///
/// Periods are counted by the controller's updates: period k is the k-th call of its update (from 0); a frame
/// `age` periods old was taken at period k − age. Nothing here allocates after construction.

#include <Eigen/Core>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

#include "uvs/common/Robust.h"
#include "uvs/common/Types.h"

namespace uvs::servo {

/// The fault handling of a controller (IbvsControllerOptions::faults, HomographyControllerOptions::faults,
/// arm::ArmServoSettings::faults). The defaults change nothing for a source that measures when it is asked
/// and a robot that follows at once.
struct FaultHandlingOptions {
  /// Periods between sending a command and the robot following it (the drive's own delay), in [0, 64].
  int actuation_delay_periods = 0;
  /// Delay compensation, a Smith predictor: what a frame `age` periods old shows is moved forward by the
  /// motion that acts between its instant and the instant the new command acts (age + actuation_delay_periods
  /// periods), and the reference is read at that instant. A dropped frame (fresh = false) is predicted the
  /// same way from the last one, never held still. Off: the law uses the measurement as it is.
  bool compensate_delay = true;
  /// Robust weighting against wrong detections: the IBVS and arm controllers weigh each point by the
  /// RobustGate below; the homography controller estimates its homography on the largest consensus
  /// (HomographyControllerOptions::robust_threshold_px).
  bool robust = false;
  /// The noise floor of the gate's scale σ (pixels, > 0).
  double robust_min_sigma_px = 0.5;
  /// \throws std::invalid_argument "FaultHandlingOptions: '<field>' ..." naming the field.
  void validate() const;
};

/// Values recorded period by period (the commands a controller sent, the joint readings it was given): the
/// last `capacity` of them, by absolute period. Periods before the first are zero.
class CommandRing {
 public:
  explicit CommandRing(int capacity = 256) : values_(static_cast<std::size_t>(capacity), common::Vector6d::Zero()) {}
  int capacity() const { return static_cast<int>(values_.size()); }
  /// The period the next record() takes (the number recorded so far).
  long period() const { return period_; }
  /// Records the value of period(), then advances.
  void record(const common::Vector6d& value) { values_[slot(period_++)] = value; }
  /// The value of period k, k in [period() − capacity, period()) and k >= 0.
  const common::Vector6d& at(long k) const {
    assert(k >= 0 && k < period_ && k >= period_ - capacity());
    return values_[slot(k)];
  }
  /// Whether every period from `from` on that has been recorded is still held.
  bool reaches(long from) const { return from >= period_ - capacity(); }
  /// Calls f(value) for the periods [from, to) that were recorded and are held, oldest first.
  template <typename F>
  void forEach(long from, long to, F&& f) const {
    for (long k = std::max({from, period_ - capacity(), 0L}); k < to && k < period_; ++k) f(values_[slot(k)]);
  }

 private:
  std::size_t slot(long k) const { return static_cast<std::size_t>(k % capacity()); }
  std::vector<common::Vector6d> values_;
  long period_ = 0;
};

/// The robust gate of the fault-handling controllers. Each period with a fresh frame, the controller gives the
/// measured points z (2 per point, stacked: point i in rows 2i, 2i + 1), which are measured, and the predictions
/// of the points it can predict (the last frame's estimate moved to this frame's instant; for a point rejected
/// in the last frame also the prediction from its own rejected measurement, the alternative). The gate weighs
/// each point by Tukey's biweight of its distance r from the nearer of its predictions,
/// w = (1 − (r / c)²)² (0 from c on), c = 4.685 max(min_sigma, median r / 1.1774) (common/Robust.h): a wrong
/// detection weighs 0 and leaves the task for that period; a wrong first frame, or a right detection rejected,
/// costs one more frame at most (the alternative). Two rejected points, each within c of the other's
/// prediction, are a swap: exchanged back in z and weighted by their distances after the exchange. Swaps are
/// looked for among points `stride` apart (1: any two; 2: the points of one image in a stereo frame whose
/// images alternate point by point).
///
/// A point that is measured but has no prediction weighs 1; a point not measured weighs 0. Distances are those
/// of the controller's metric (pixels): d(Δ) for the 2-vector Δ between two points in z's coordinates.
class RobustGate {
 public:
  RobustGate(int points, int stride)
      : n_(points), stride_(stride), pred_(2 * points), alt_(2 * points), has_pred_(points, 0), has_alt_(points, 0),
        residual_(points), scratch_(points), weights_(Eigen::VectorXd::Ones(points)) {
    assert(stride >= 1);
  }
  int points() const { return n_; }

  /// Forgets this period's predictions (call before setting them).
  void clearPredictions() {
    std::fill(has_pred_.begin(), has_pred_.end(), 0);
    std::fill(has_alt_.begin(), has_alt_.end(), 0);
  }
  void setPrediction(int i, const Eigen::Vector2d& p) {
    pred_.segment<2>(2 * i) = p;
    has_pred_[static_cast<std::size_t>(i)] = 1;
  }
  void setAlternative(int i, const Eigen::Vector2d& p) {
    alt_.segment<2>(2 * i) = p;
    has_alt_[static_cast<std::size_t>(i)] = 1;
  }
  bool hasPrediction(int i) const { return has_pred_[static_cast<std::size_t>(i)] != 0; }
  const Eigen::VectorXd& predictions() const { return pred_; }

  /// Weighs the measured points of z against their predictions (robust: Tukey; not robust: 1 for every
  /// measured point) and exchanges swapped points back in z. \returns the threshold c (infinite when no
  /// point had a prediction or not robust).
  template <typename Distance>
  double weigh(Eigen::VectorXd& z, const std::vector<char>& measured, bool robust, double min_sigma,
               const Distance& distance);

  /// The weights of the last weigh() (n; 1 measured and trusted, 0 rejected or not measured).
  const Eigen::VectorXd& weights() const { return weights_; }
  /// The distance of point i from its prediction in the last weigh() (< 0: none), and whether it was rejected.
  double residual(int i) const { return residual_(i); }
  bool rejected(int i) const { return residual_(i) >= 0 && !(weights_(i) > 0); }
  /// Over the gate's life: points rejected (point-frames) and swaps exchanged back.
  int rejectedCount() const { return rejected_; }
  int swapCount() const { return swaps_; }

 private:
  int n_, stride_;
  Eigen::VectorXd pred_, alt_;
  std::vector<char> has_pred_, has_alt_;
  Eigen::VectorXd residual_, scratch_, weights_;
  int rejected_ = 0, swaps_ = 0;
};

template <typename Distance>
double RobustGate::weigh(Eigen::VectorXd& z, const std::vector<char>& measured, bool robust, double min_sigma,
                         const Distance& distance) {
  assert(z.size() == 2 * n_ && static_cast<int>(measured.size()) == n_);
  int m = 0;
  for (int i = 0; i < n_; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    residual_(i) = -1.0;
    if (!measured[u] || !has_pred_[u]) continue;
    double r = distance(Eigen::Vector2d(z.segment<2>(2 * i) - pred_.segment<2>(2 * i)));
    if (has_alt_[u]) r = std::min(r, distance(Eigen::Vector2d(z.segment<2>(2 * i) - alt_.segment<2>(2 * i))));
    residual_(i) = r;
    scratch_(m++) = r;
  }
  const double c = robust && m > 0 ? common::tukeyThreshold(scratch_.data(), m, min_sigma, scratch_.data())
                                   : std::numeric_limits<double>::infinity();
  for (int i = 0; i < n_; ++i) {
    const bool in = measured[static_cast<std::size_t>(i)] != 0;
    weights_(i) = !in ? 0.0 : (!robust || residual_(i) < 0) ? 1.0 : common::tukeyWeight(residual_(i), c);
  }
  if (robust) {
    // A swap: two rejected points, each within reach of the other's prediction, exchanged back.
    for (int i = 0; i < n_; ++i) {
      if (!rejected(i)) continue;
      for (int j = i + stride_; j < n_; j += stride_) {
        if (!rejected(j)) continue;
        const double a = distance(Eigen::Vector2d(z.segment<2>(2 * i) - pred_.segment<2>(2 * j))),
                     b = distance(Eigen::Vector2d(z.segment<2>(2 * j) - pred_.segment<2>(2 * i)));
        if (a < c && b < c) {
          const Eigen::Vector2d tmp = z.segment<2>(2 * i);
          z.segment<2>(2 * i) = z.segment<2>(2 * j);
          z.segment<2>(2 * j) = tmp;
          weights_(i) = common::tukeyWeight(b, c);
          weights_(j) = common::tukeyWeight(a, c);
          ++swaps_;
          break;
        }
      }
    }
    for (int i = 0; i < n_; ++i) rejected_ += rejected(i);
  }
  return c;
}

}  // namespace uvs::servo
