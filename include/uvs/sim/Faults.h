#pragma once
/// \file Faults.h
/// What real loops meet, for the simulated ones: a measurement that comes late, frames dropped, wrong
/// detections (outliers, two features swapped), features hidden for a while, and a robot whose commands act
/// late and whose accelerations are limited. The faults sit at the two seams (the PointSource and the
/// vpRobot), so the controllers see them as they would on a cell, and the truth still decides.
///
/// Every draw comes from the seed given; the same seed gives the same faults whatever else the run does.

#include <visp3/robot/vpSimulatorCamera.h>

#include <Eigen/Core>

#include <cstdint>
#include <deque>
#include <vector>

#include "uvs/servo/EyeInHandLoop.h"
#include "uvs/sim/Random.h"

namespace uvs::sim {

/// A feature hidden from from_s to to_s (s, loop time; to_s exclusive).
struct Occlusion {
  int feature = 0;  ///< 0-based
  double from_s = 0.0, to_s = 0.0;
};

struct MeasurementFaults {
  int latency_periods = 0;       ///< the frame delivered at period k was taken at k - latency (>= 0)
  double drop_rate = 0.0;        ///< per period, the chance that no new frame comes (the last one again), [0, 1)
  double outlier_rate = 0.0;     ///< per feature and frame, the chance of a wrong detection, [0, 1]
  double outlier_min_px = 20.0;  ///< a wrong detection is this far from the feature at least (px, > 0)
  double outlier_max_px = 50.0;  ///< and at most (px, >= outlier_min_px); uniform between, in a uniform direction
  double swap_rate = 0.0;        ///< per frame, the chance that a feature and its nearest neighbour swap, [0, 1]
  std::vector<Occlusion> occlusions;
  bool any() const;
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// The measurement faults on any PointSource: it measures every period (a camera takes a frame each period)
/// and delivers what the faults make of it, with PointMeasurement::age_periods and fresh telling the frame's
/// age, as a source with timestamped frames would.
class FaultyPointSource final : public servo::PointSource {
 public:
  /// `inner` must outlive the source; dt is the loop's period (s), for the occlusions' times.
  FaultyPointSource(servo::PointSource& inner, const MeasurementFaults& faults, double dt, std::uint64_t seed);
  bool measure(servo::PointMeasurement& out) override;
  int dropped() const { return dropped_; }
  int outliers() const { return outliers_; }
  int swaps() const { return swaps_; }
  int occluded() const { return occluded_; }  ///< feature-periods hidden

 private:
  struct Frame {
    servo::PointMeasurement m;
    bool ok = true;
    int taken = 0;  // period
  };
  servo::PointSource& inner_;
  MeasurementFaults faults_;
  double dt_;
  Random rng_;
  std::deque<Frame> frames_;
  Frame last_;
  bool have_last_ = false;
  int period_ = 0, dropped_ = 0, outliers_ = 0, swaps_ = 0, occluded_ = 0;
};

/// The plant's faults: a vpSimulatorCamera whose commands act `delay_periods` periods after they are sent,
/// and whose twist changes by at most max_linear_acceleration dt, max_angular_acceleration dt a period, each
/// axis clipped on its own as a drive's limits do (0: no limit).
class FaultySimulatorCamera final : public vpSimulatorCamera {
 public:
  FaultySimulatorCamera(int delay_periods, double max_linear_acceleration, double max_angular_acceleration);
  void setVelocity(const vpRobot::vpControlFrameType frame, const vpColVector& v) override;
  /// Periods in which the plant clipped the command's change (the controller asked for more than it can).
  int clippedPeriods() const { return clipped_; }

 private:
  int delay_;
  double max_linear_acceleration_, max_angular_acceleration_;
  std::deque<vpColVector> queue_;
  vpColVector applied_;
  int clipped_ = 0;
};

}  // namespace uvs::sim
