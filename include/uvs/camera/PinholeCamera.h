#pragma once
/// \file PinholeCamera.h
/// A perspective camera with a 3x3 intrinsic matrix and its pose, and a stereo rig of two of them: the
/// cameras of the eye-to-hand (arm) experiments and of the metric baselines that believe in a calibration.

#include <Eigen/Core>

namespace uvs::camera {

struct PinholeCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix4d cMw = Eigen::Matrix4d::Identity();  ///< world to camera (ViSP: cMw)
  double width = 640, height = 480;                           ///< image size, pixels
  /// P = K [R | t] (3 x 4).
  Eigen::Matrix<double, 3, 4> projection() const;
  /// Pixel of a world point. False (pixel untouched) if the point is not in front of the camera.
  bool project(const Eigen::Vector3d& world_X, Eigen::Vector2d& pixel) const;
  bool inImage(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= 0 && pixel.y() >= 0 && pixel.x() <= width && pixel.y() <= height;
  }
};

/// Two cameras in one world frame (left, right).
struct StereoRig {
  PinholeCamera left, right;
};

}  // namespace uvs::camera
