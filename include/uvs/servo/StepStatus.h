#pragma once
/// \file StepStatus.h
/// How a controller's period ended, in one vocabulary for every controller of uvs: the eye-in-hand ones
/// (IbvsController, homography::HomographyController) and the arm servo (arm::ArmServoController). A
/// controller that stops returns a zero command: every stop but `converged` is a safe stop, and its message
/// names what caused it (the features, markers or joint concerned).

#include <string>

namespace uvs::servo {

/// Why a controller stopped, or `none` while it runs.
enum class Stop {
  none,               ///< running: the command is to be sent
  converged,          ///< the task is done
  rank_lost,          ///< the features measured (less those rejected) no longer determine the command
  outside_domain,     ///< a feature left the domain of the controller's camera model (not liftable, not in front)
  stale_measurement,  ///< the measurement is older than the controller's command history reaches
  estimation_failed,  ///< the controller's own estimate failed (the homography of the measured points)
  no_jacobian,        ///< the image Jacobian's model has a marker at infinity or behind a camera (arm)
  features_lost,      ///< the source gave no frame (a marker left a camera's image)
  diverged,           ///< the error is not finite or above the divergence threshold (arm)
  time_limit,         ///< the controller's time limit (arm)
  stalled,            ///< the error stopped decreasing away from the goal (arm)
  stalled_at_limit,   ///< stalled against a joint limit that blocks the command (arm)
};

/// The stop's name, e.g. "rank lost".
const char* toString(Stop stop);

/// A period's outcome: the stop (none while running) and, for a stop, one line saying why. `StepStatus{}`
/// runs; `StepStatus{Stop::rank_lost, "..."}` stops.
struct StepStatus {
  Stop stop = Stop::none;
  std::string message;
  bool running() const { return stop == Stop::none; }
  bool converged() const { return stop == Stop::converged; }
  /// A stop other than convergence (a safe stop).
  bool failed() const { return stop != Stop::none && stop != Stop::converged; }
};

inline const char* toString(Stop stop) {
  switch (stop) {
    case Stop::none: return "none";
    case Stop::converged: return "converged";
    case Stop::rank_lost: return "rank lost";
    case Stop::outside_domain: return "outside the model's domain";
    case Stop::stale_measurement: return "stale measurement";
    case Stop::estimation_failed: return "estimation failed";
    case Stop::no_jacobian: return "no Jacobian";
    case Stop::features_lost: return "features lost";
    case Stop::diverged: return "diverged";
    case Stop::time_limit: return "time limit";
    case Stop::stalled: return "stalled";
    case Stop::stalled_at_limit: return "stalled at a joint limit";
  }
  return "unknown";
}

}  // namespace uvs::servo
