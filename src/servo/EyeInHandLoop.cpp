#include "uvs/servo/EyeInHandLoop.h"

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/robot/vpRobot.h>
#include <visp3/robot/vpSimulatorCamera.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "uvs/common/Progress.h"
#include "uvs/servo/VpRobotAdapter.h"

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
  if (max_iterations < 1) throw std::invalid_argument("EyeInHandLoopLimits::max_iterations: must be >= 1");
  if (!(max_time_s > 0)) throw std::invalid_argument("EyeInHandLoopLimits::max_time_s: must be > 0");
}

VpRobotAdapter::VpRobotAdapter(vpRobot& robot) : robot_(robot) {
  robot_.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
}

void VpRobotAdapter::applyTwist(const common::Vector6d& v, double /*dt*/) {
  vpColVector v_visp(6);
  for (unsigned j = 0; j < 6; ++j) v_visp[j] = v(static_cast<Eigen::Index>(j));
  robot_.setVelocity(vpRobot::CAMERA_FRAME, v_visp);
}

std::optional<Eigen::Matrix4d> VpRobotAdapter::odometry() const {
  auto* simulator = dynamic_cast<vpSimulatorCamera*>(&robot_);
  if (!simulator) return std::nullopt;
  const vpHomogeneousMatrix wMc = simulator->getPosition();
  Eigen::Matrix4d T;
  for (unsigned i = 0; i < 4; ++i)
    for (unsigned j = 0; j < 4; ++j) T(i, j) = wMc[i][j];
  return T;
}

EyeInHandLoopEnd runEyeInHandLoop(EyeInHandRobot& robot, PointSource& source, EyeInHandController& controller,
                                  const EyeInHandLoopLimits& limits, const EyeInHandObserver& observer) {
  limits.validate();
  const double dt = controller.period();
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("runEyeInHandLoop: the controller's period must be finite and > 0");
  EyeInHandLoopEnd end;
  PointMeasurement measurement;
  EyeInHandPeriod period;
  period.measurement = &measurement;
  common::Vector6d v;
  const double periods_in_time = std::floor(limits.max_time_s / dt) + 1;
  const long bound = periods_in_time < limits.max_iterations ? static_cast<long>(periods_in_time) : limits.max_iterations;
  for (int k = 0;; ++k) {
    common::reportProgress("periods", k, bound == std::numeric_limits<int>::max() ? 0 : bound + 1);
    period.k = k;
    period.t = k * dt;
    period.command.setZero();
    measurement.lost.clear();
    bool stop = true;
    if (!source.measure(measurement)) {
      period.stop = LoopStop::features_lost;
      end.lost = measurement.lost;
    } else {
      end.controller = controller.update(period.t, measurement, v);
      if (end.controller.converged())
        period.stop = LoopStop::converged;
      else if (end.controller.failed())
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
    robot.applyTwist(v, dt);
    end.iterations = k + 1;
  }
  robot.applyTwist(common::Vector6d::Zero(), dt);
  return end;
}

}  // namespace uvs::servo
