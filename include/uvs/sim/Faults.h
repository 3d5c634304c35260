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
#include <functional>
#include <vector>

#include "uvs/arm/ArmInterfaces.h"
#include "uvs/common/Types.h"
#include "uvs/servo/EyeInHandLoop.h"
#include "uvs/servo/FaultHandling.h"
#include "uvs/sim/Random.h"

namespace uvs::servo {
struct IbvsControllerOptions;
}
namespace uvs::homography {
struct HomographyControllerOptions;
}
namespace uvs::arm {
struct ArmServoSettings;
}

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
  /// `inner` must outlive the source; dt is the loop's period (s), for the occlusions' times. With images > 1
  /// the points are that many images of the same features, one block after the other (a stereo rig's left
  /// and right): a swap stays within an image, and an occlusion hides its feature in every image.
  FaultyPointSource(servo::PointSource& inner, const MeasurementFaults& faults, double dt, std::uint64_t seed,
                    int images = 1);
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
  int images_ = 1;
  int period_ = 0, dropped_ = 0, outliers_ = 0, swaps_ = 0, occluded_ = 0;
};

/// The measurement faults on a stereo rig's StereoPointSource: both images of a frame are taken, delayed and
/// dropped together; wrong detections and swaps strike each image on its own; an occlusion hides its marker
/// (Occlusion::feature, 0-based) from both cameras. measureFrame() gives the frame's age and the markers hidden.
class FaultyStereoSource final : public arm::StereoPointSource {
 public:
  /// `inner` must outlive the source.
  FaultyStereoSource(arm::StereoPointSource& inner, const MeasurementFaults& faults, double dt, std::uint64_t seed);
  /// The faulty frame; false also when a marker is hidden (use measureFrame to go on without it).
  bool measure(Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right) override;
  bool measureFrame(arm::StereoMeasurement& out) override;
  const FaultyPointSource& faults() const { return faulty_; }

 private:
  struct Packed final : servo::PointSource {  // both images as one list of points, left then right
    arm::StereoPointSource& inner;
    Eigen::Matrix2Xd left, right;
    explicit Packed(arm::StereoPointSource& s) : inner(s) {}
    bool measure(servo::PointMeasurement& out) override;
  } packed_;
  FaultyPointSource faulty_;
  servo::PointMeasurement points_;
};

/// A robot's drive, for the simulated plants: its commands act `delay_periods` periods after they are sent,
/// and each axis's velocity is clipped to its speed limit and its change to its acceleration limit times dt,
/// each axis on its own as drives do (0: no limit). The camera plant's axes are the twist's (linear, angular);
/// the arm's are its joints.
struct ActuationFaults {
  int delay_periods = 0;                                             ///< [0, 100]
  double max_linear_speed = 0.0, max_angular_speed = 0.0;            ///< camera plant, per axis (m/s, rad/s)
  double max_linear_acceleration = 0.0, max_angular_acceleration = 0.0;  ///< camera plant, per axis (m/s², rad/s²)
  double max_joint_speed = 0.0, max_joint_acceleration = 0.0;        ///< arm, per joint (rad/s, rad/s²)
  bool any() const;
  /// \throws std::invalid_argument "ActuationFaults: '<field>' ..." naming the field.
  void validate() const;
};

/// The drive of ActuationFaults on six axes (per-axis limits; 0: none): the delay line and the clipping
/// both faulty plants share. apply() takes the command sent this period and returns the one acting.
class DelayedDrive {
 public:
  DelayedDrive(int delay_periods, const common::Vector6d& max_speed, const common::Vector6d& max_acceleration);
  /// The command that acts this period of dt seconds, given the one sent now.
  common::Vector6d apply(const common::Vector6d& sent, double dt);
  /// Periods in which an axis was clipped (its speed or its change).
  int clippedPeriods() const { return clipped_; }
  /// Nothing acting and nothing on its way: the last command acted was zero, and so is every one queued.
  bool atRest() const;

 private:
  int delay_;
  common::Vector6d max_speed_, max_acceleration_, applied_ = common::Vector6d::Zero();
  std::deque<common::Vector6d> queue_;
  int clipped_ = 0;
};

/// A simulated arm (q += dq dt each period) with a drive's faults (ActuationFaults: the delay, the joints'
/// speed and acceleration limits).
class FaultyArm final : public arm::JointVelocityArm {
 public:
  /// \throws std::invalid_argument for dt <= 0 or faults that do not validate.
  FaultyArm(const Eigen::Matrix<double, 6, 1>& q0, double dt, const ActuationFaults& faults);
  Eigen::Matrix<double, 6, 1> joints() override { return q_; }
  void setJointVelocity(const Eigen::Matrix<double, 6, 1>& dq) override;
  /// Periods in which a drive clipped the command (its speed or its change).
  int clippedPeriods() const { return drive_.clippedPeriods(); }
  /// The drive at rest (DelayedDrive::atRest): the joints no longer move.
  bool atRest() const { return drive_.atRest(); }

 private:
  Eigen::Matrix<double, 6, 1> q_;
  double dt_;
  DelayedDrive drive_;
};

/// The plant's faults: a vpSimulatorCamera whose commands act faults.delay_periods periods after they are
/// sent, whose twist changes by at most max_linear_acceleration dt, max_angular_acceleration dt a period, and
/// whose speeds are at most max_linear_speed, max_angular_speed, each axis clipped on its own as a drive's
/// limits do (0: no limit); dt is its sampling time.
class FaultySimulatorCamera final : public vpSimulatorCamera {
 public:
  /// \throws std::invalid_argument for faults that do not validate.
  explicit FaultySimulatorCamera(const ActuationFaults& faults = {});
  void setVelocity(const vpRobot::vpControlFrameType frame, const vpColVector& v) override;
  /// Periods in which the plant clipped the command (the controller asked for more than it can).
  int clippedPeriods() const { return drive_.clippedPeriods(); }
  /// The drive at rest (DelayedDrive::atRest): the camera no longer moves.
  bool atRest() const { return drive_.atRest(); }

 private:
  DelayedDrive drive_;
};

/// The stop simulated to its end, for a truth check that cannot miss the motion after a loop's last command:
/// `check(k)` is called on the state the loop left (k = 0), then zero twists are sent until the drive is at
/// rest (at most max_periods), check(k) after each (k = 1, 2, ...). Returns the periods sent.
int brakeToRest(FaultySimulatorCamera& robot, const std::function<void(int)>& check, int max_periods = 10000);
/// The same for the arm: zero joint velocities until its drive is at rest.
int brakeToRest(FaultyArm& arm, const std::function<void(int)>& check, int max_periods = 10000);

/// The faults of a simulated loop (a scenario's `faults` block): what the camera's measurement meets, what the
/// robot's drive does, and whether the controller handles them.
struct LoopFaults {
  MeasurementFaults measurement;
  ActuationFaults actuation;
  /// True: the controller is told the robot's delay and limits and handles the faults (delay compensation,
  /// robust weighting while the measurement has faults); false: the plain controller on the same faults.
  bool compensation = true;
  bool any() const { return measurement.any() || actuation.any(); }
};

/// What a controller is told of a loop's faults: with compensation the actuation delay, delay compensation,
/// and robust weighting when the measurement has faults; without it neither.
servo::FaultHandlingOptions faultHandlingFor(const LoopFaults& faults);
/// The controller's options for a loop with these faults: faultHandlingFor(faults) and, with compensation, the
/// robot's acceleration limits and its speed limits (the tighter of the controller's and the robot's).
void configureForFaults(const LoopFaults& faults, servo::IbvsControllerOptions& options);
void configureForFaults(const LoopFaults& faults, homography::HomographyControllerOptions& options);
void configureForFaults(const LoopFaults& faults, arm::ArmServoSettings& settings);

}  // namespace uvs::sim
