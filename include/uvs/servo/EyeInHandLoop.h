#pragma once
/// \file EyeInHandLoop.h
/// The two seams of an eye-in-hand closed loop, and the one loop that joins them.
///
/// - Plant: an EyeInHandRobot, which applies a camera twist (v, w), expressed in the camera frame (ViSP's
///   convention), for one control period, and reports its odometry if it has any. VpRobotAdapter.h wraps any
///   `vpRobot` (a vpSimulatorCamera, vpRobotViper850, vpRobotAfma6, a user's vpRobotTemplate subclass); a
///   driver of your own implements the one method (in C++, or in Python through the module).
/// - Measurement: a PointSource gives the pixels of the tracked points at the current instant: a geometric
///   projection of a simulator's truth, a detector on camera frames, recorded frames. A real source also
///   paces the loop: measure() returns when the next frame has been processed.
/// - Controller: an EyeInHandController turns a measurement into a twist. It never sees the plant, the truth
///   or a file. It owns the control period (its options' `dt`): the loop runs at controller.period().
///
/// The loop (runEyeInHandLoop) measures, asks the controller, and sends the twist, period after period, until
/// the controller says it has converged or stopped, a point is lost, or a limit is reached. An observer sees
/// every period before the command is sent: a simulation records the truth there, a real cell logs.
///
/// \code
/// uvs::servo::IbvsController controller(camera, reference, options);  // IbvsController.h; options.dt: the period
/// MyDotTracker source(grabber);                                         // : uvs::servo::PointSource
/// MyRobot robot;                                                        // : uvs::servo::EyeInHandRobot
/// uvs::servo::EyeInHandLoopLimits limits;  limits.max_time_s = 30;
/// const uvs::servo::EyeInHandLoopEnd end = uvs::servo::runEyeInHandLoop(robot, source, controller, limits);
/// \endcode

#include <Eigen/Core>

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <optional>

#include "uvs/common/Types.h"
#include "uvs/servo/StepStatus.h"

namespace uvs::servo {

/// What a measurement source gives for one instant.
struct PointMeasurement {
  Eigen::Matrix2Xd pixels;  ///< 2 x n, pixels of the points in the scenario's order
  /// Ranges |X_i| (m) when the source knows them (a depth sensor, or a simulator's truth); empty otherwise.
  Eigen::VectorXd ranges;
  std::vector<int> lost;    ///< 0-based indices of the points not measured (not seen, or outside the image)
  /// Control periods between the instant the frame was taken and now: its latency (exposure, transfer,
  /// processing), plus the periods since when frames were dropped. A source that timestamps its frames knows
  /// it; 0 for one that measures at the instant it is asked.
  int age_periods = 0;
  /// False when no new frame came this period (a dropped frame): the pixels are the last frame's, with its
  /// age counted on.
  bool fresh = true;
};

/// Measurement seam of eye-in-hand loops.
class PointSource {
 public:
  virtual ~PointSource() = default;
  /// Measures the points now. False when a point could not be measured (its index in `out.lost`).
  virtual bool measure(PointMeasurement& out) = 0;
};

/// Plant seam of eye-in-hand loops: a robot that moves its camera by a twist.
class EyeInHandRobot {
 public:
  virtual ~EyeInHandRobot() = default;
  /// Applies the camera twist v = (v, w) (camera frame, m/s and rad/s, ViSP's convention) for one control
  /// period of dt seconds. A real driver sends it and returns (the measurement paces the loop); a simulated
  /// one integrates it over dt.
  virtual void applyTwist(const common::Vector6d& v, double dt) = 0;
  /// The camera's pose in the robot's world frame (wMc, metres) as the robot's own odometry measures it; none
  /// for a robot that does not know it.
  virtual std::optional<Eigen::Matrix4d> odometry() const { return std::nullopt; }
};

/// A controller of an eye-in-hand loop: a measurement in, a camera twist out (camera frame, ViSP's convention).
class EyeInHandController {
 public:
  virtual ~EyeInHandController() = default;
  /// One control period at time t (s, from the start of the loop): the twist to send (zero unless running).
  virtual StepStatus update(double t, const PointMeasurement& measurement, common::Vector6d& v) = 0;
  /// The control period (s, > 0) the controller's predictions and limits assume: the loop runs at it.
  virtual double period() const = 0;
};

/// How an eye-in-hand loop ended.
enum class LoopStop { converged, controller_failed, features_lost, iteration_limit, time_limit };
const char* toString(LoopStop stop);

/// The loop's limits. The period is the controller's (EyeInHandController::period()): t = k dt at period k.
struct EyeInHandLoopLimits {
  int max_iterations = std::numeric_limits<int>::max();           ///< stop at period k >= this
  double max_time_s = std::numeric_limits<double>::infinity();  ///< stop at t >= this
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// One period as the observer sees it, before the command is sent.
struct EyeInHandPeriod {
  int k = 0;
  double t = 0.0;
  const PointMeasurement* measurement = nullptr;
  common::Vector6d command = common::Vector6d::Zero();  ///< the twist sent this period (zero on the last one)
  bool last = false;
  LoopStop stop = LoopStop::converged;  ///< meaningful when last
};

struct EyeInHandLoopEnd {
  LoopStop stop = LoopStop::converged;
  StepStatus controller;  ///< the controller's last status (its stop and message when it stopped the loop)
  int iterations = 0;  ///< commands sent
  int last_period = 0;
  double t = 0.0;      ///< time of the last period
  std::vector<int> lost;
};

using EyeInHandObserver = std::function<void(const EyeInHandPeriod&)>;

/// Runs the loop at the controller's period. When the loop ends the robot is sent a zero twist.
/// The order of the checks in a period: the measurement (a lost point stops), the controller (converged or
/// stopped stops), then the limits; only then is the twist sent.
EyeInHandLoopEnd runEyeInHandLoop(EyeInHandRobot& robot, PointSource& source, EyeInHandController& controller,
                                  const EyeInHandLoopLimits& limits, const EyeInHandObserver& observer = {});

}  // namespace uvs::servo
