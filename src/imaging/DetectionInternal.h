#pragma once
// What the detection sources (DotTracker.cpp, AprilTagCorners.cpp, ImagePointSource.cpp) share (not
// installed): the NaN of a point not found and a pixel as the messages print it.
#include <Eigen/Core>

#include <limits>
#include <sstream>
#include <string>

namespace uvs::imaging::detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline std::string pixelText(const Eigen::Vector2d& p) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << "(" << p.x() << ", " << p.y() << ")";
  return s.str();
}

}  // namespace uvs::imaging::detail
