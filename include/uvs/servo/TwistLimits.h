#pragma once
/// \file TwistLimits.h
/// A robot's limits on a camera twist (camera frame, ViSP's (v, w)), applied so that the direction is kept:
/// the speeds scale the twist as a whole, the accelerations scale its change from the last command as a
/// whole. A drive that clips each axis on its own would turn the twist instead.

#include <algorithm>

#include "uvs/common/Types.h"

namespace uvs::servo {

/// Scales v so that |v_lin| <= max_linear and |w| <= max_angular (0: no limit); returns the scale (<= 1).
inline double scaleToSpeed(common::Vector6d& v, double max_linear, double max_angular) {
  double s = 1.0;
  const double nv = v.head<3>().norm(), nw = v.tail<3>().norm();
  if (max_linear > 0 && nv > max_linear) s = std::min(s, max_linear / nv);
  if (max_angular > 0 && nw > max_angular) s = std::min(s, max_angular / nw);
  v *= s;
  return s;
}

/// Replaces v by last + s (v - last), s the largest in (0, 1] with the linear and angular parts of the
/// change within max_linear_acceleration dt and max_angular_acceleration dt (0: no limit); returns s.
inline double limitChange(common::Vector6d& v, const common::Vector6d& last, double max_linear_acceleration,
                          double max_angular_acceleration, double dt) {
  const common::Vector6d change = v - last;
  double s = 1.0;
  const double lv = max_linear_acceleration * dt, lw = max_angular_acceleration * dt;
  if (lv > 0 && change.head<3>().norm() > lv) s = std::min(s, lv / change.head<3>().norm());
  if (lw > 0 && change.tail<3>().norm() > lw) s = std::min(s, lw / change.tail<3>().norm());
  if (s < 1.0) v = last + s * change;
  return s;
}

}  // namespace uvs::servo
