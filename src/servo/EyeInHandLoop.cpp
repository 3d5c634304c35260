#include "uvs/servo/EyeInHandLoop.h"

#include <visp3/core/vpColVector.h>
#include <visp3/robot/vpRobot.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "uvs/common/Progress.h"

namespace uvs::servo {

const char* toString(LoopStop stop) {
  switch (stop) {
    case LoopStop::converged: return "converged";
    case LoopStop::controller_failed: return "controller failed";
    case LoopStop::features_lost: return "features lost";
    case LoopStop::iteration_limit: return "iteration limit";
    case LoopStop::time_limit: return "time limit";
  }
  return "unknown";
}

void EyeInHandLoopLimits::validate() const {
  if (!(dt > 0) || !std::isfinite(dt)) throw std::invalid_argument("EyeInHandLoopLimits::dt: must be finite and > 0");
  if (max_iterations < 1) throw std::invalid_argument("EyeInHandLoopLimits::max_iterations: must be >= 1");
  if (!(max_time_s > 0)) throw std::invalid_argument("EyeInHandLoopLimits::max_time_s: must be > 0");
}

EyeInHandLoopEnd runEyeInHandLoop(vpRobot& robot, PointSource& source, EyeInHandController& controller,
                                  const EyeInHandLoopLimits& limits, const EyeInHandObserver& observer) {
  limits.validate();
  robot.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
  EyeInHandLoopEnd end;
  PointMeasurement measurement;
  EyeInHandPeriod period;
  period.measurement = &measurement;
  vpColVector v_visp(6);
  common::Vector6d v;
  const double periods_in_time = std::floor(limits.max_time_s / limits.dt) + 1;
  const long bound = periods_in_time < limits.max_iterations ? static_cast<long>(periods_in_time) : limits.max_iterations;
  for (int k = 0;; ++k) {
    common::reportProgress("periods", k, bound == std::numeric_limits<int>::max() ? 0 : bound + 1);
    period.k = k;
    period.t = k * limits.dt;
    period.command.setZero();
    measurement.lost.clear();
    bool stop = true;
    if (!source.measure(measurement)) {
      period.stop = LoopStop::features_lost;
      end.lost = measurement.lost;
    } else {
      const ControlStatus status = controller.update(period.t, measurement, v);
      if (status == ControlStatus::converged)
        period.stop = LoopStop::converged;
      else if (status == ControlStatus::failed)
        period.stop = LoopStop::controller_failed;
      else if (k >= limits.max_iterations)
        period.stop = LoopStop::iteration_limit;
      else if (period.t >= limits.max_time_s)
        period.stop = LoopStop::time_limit;
      else
        stop = false;
    }
    period.last = stop;
    if (!stop) period.command = v;
    if (observer) observer(period);
    if (stop) {
      end.stop = period.stop;
      end.last_period = k;
      end.t = period.t;
      break;
    }
    for (unsigned j = 0; j < 6; ++j) v_visp[j] = v(static_cast<Eigen::Index>(j));
    robot.setVelocity(vpRobot::CAMERA_FRAME, v_visp);
    end.iterations = k + 1;
  }
  robot.setVelocity(vpRobot::CAMERA_FRAME, vpColVector(6, 0.0));
  return end;
}

}  // namespace uvs::servo
