#pragma once
/// \file EyeInHandLoop.h
/// The two seams of an eye-in-hand closed loop, and the one loop that joins them.
///
/// - Plant: a `vpRobot&` driven in `vpRobot::CAMERA_FRAME` by a camera twist (v, w) expressed in the camera
///   frame (ViSP's convention). In a simulation it is a vpSimulatorCamera; on a cell a vpRobotViper850,
///   vpRobotAfma6 or a user's vpRobotTemplate subclass.
/// - Measurement: a PointSource gives the pixels of the tracked points at the current instant. Today a
///   geometric projection of the simulator's truth; tomorrow a detector on camera frames. A real source also
///   paces the loop: measure() returns when the next frame has been processed.
/// - Controller: an EyeInHandController turns a measurement into a twist. It never sees the plant, the truth
///   or a file.
///
/// The loop (runEyeInHandLoop) measures, asks the controller, and sends the twist, period after period, until
/// the controller says it has converged or failed, a point is lost, or a limit is reached. An observer sees
/// every period before the command is sent: a simulation records the truth there, a real cell logs.
///
/// \code
/// uvs::IbvsController controller(camera, reference, options);  // IbvsController.h
/// MyDotTracker source(grabber);                                  // : uvs::PointSource
/// vpRobotViper850 robot;                                         // or any vpRobot
/// uvs::EyeInHandLoopLimits limits;  limits.max_time_s = 30;
/// const uvs::EyeInHandLoopEnd end = uvs::runEyeInHandLoop(robot, source, controller, limits);
/// \endcode

#include <Eigen/Core>

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "uvs/servo/IbvsLaw.h"

class vpRobot;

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

/// Why a controller stopped, or that it did not.
enum class ControlStatus {
  running,       ///< the twist is to be sent
  converged,     ///< the task is done (the twist is zero)
  failed,        ///< no command could be computed (the controller's message says why)
};

/// A controller of an eye-in-hand loop: a measurement in, a camera twist out (camera frame, ViSP's convention).
class EyeInHandController {
 public:
  virtual ~EyeInHandController() = default;
  /// One control period at time t (s, from the start of the loop).
  virtual ControlStatus update(double t, const PointMeasurement& measurement, common::Vector6d& v) = 0;
  /// Why the last update failed (empty otherwise).
  virtual const std::string& failure() const = 0;
};

/// How an eye-in-hand loop ended.
enum class LoopStop { converged, controller_failed, features_lost, iteration_limit, time_limit };
const char* toString(LoopStop stop);

struct EyeInHandLoopLimits {
  double dt = 0.04;  ///< control period (s): t = k dt at period k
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
  int iterations = 0;  ///< commands sent
  int last_period = 0;
  double t = 0.0;      ///< time of the last period
  std::vector<int> lost;
};

using EyeInHandObserver = std::function<void(const EyeInHandPeriod&)>;

/// Runs the loop. The robot is put in velocity control; when the loop ends it is sent a zero twist.
/// The order of the checks in a period: the measurement (a lost point stops), the controller (converged or
/// failed stops), then the limits; only then is the twist sent.
EyeInHandLoopEnd runEyeInHandLoop(vpRobot& robot, PointSource& source, EyeInHandController& controller,
                                  const EyeInHandLoopLimits& limits, const EyeInHandObserver& observer = {});

}  // namespace uvs::servo
