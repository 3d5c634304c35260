#pragma once
/// \file PinholeCamera.h
/// The perspective (pinhole) camera behind the camera interface of CentralCamera.h, and a pinhole camera
/// placed in a world frame (the cameras of the arm's stereo rig).
///
/// Frames and units: the camera frame has +Z along the optical axis, +X right, +Y down (ViSP's); pixels are
/// u right, v down. The model (`pinhole`, parameters fx fy cx cy): p = (fx X/Z + cx, fy Y/Z + cy), defined for
/// points in front (Z > 0; incidence below π/2); every pixel lifts, to s = (x, y, 1)/|(x, y, 1)| with
/// (x, y) = ((u − cx)/fx, (v − cy)/fy), the exact inverse. It is the unified model with xi = 0
/// (UnifiedCamera.h) without its sphere: the same pixels, a closed-form Jacobian d p / d X =
/// [[fx/Z, 0, −fx X/Z²], [0, fy/Z, −fy Y/Z²]].

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "uvs/camera/CentralCamera.h"

namespace uvs::camera {

class PinholeCamera final : public CentralCamera {
 public:
  /// \throws std::invalid_argument for a non-positive or non-finite focal length, a non-finite principal
  ///   point or an image smaller than 1 x 1.
  PinholeCamera(double fx, double fy, double cx, double cy, int width, int height);
  /// From the parameter vector (fx fy cx cy).
  PinholeCamera(const Eigen::VectorXd& parameters, int width, int height);
  std::string model() const override { return "pinhole"; }
  std::vector<std::string> parameterNames() const override { return {"fx", "fy", "cx", "cy"}; }
  Eigen::VectorXd parameters() const override;
  std::unique_ptr<CentralCamera> clone() const override { return std::make_unique<PinholeCamera>(*this); }
  std::unique_ptr<CentralCamera> withIntrinsics(const Intrinsics& k) const override;
  bool project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X = nullptr) const override;
  /// π/2: the points in front (an open half-space).
  double maxIncidence() const override;

 private:
  bool liftBearing(const Vector2& p, Vector3& s) const override;
  bool liftChecksItself() const override { return true; }
};

/// A linear pinhole camera placed in a world frame, as the projective methods see it: its 3 x 4 projection
/// matrix P = K [R | t]. The cameras of the arm's stereo rig (sim/ArmSimulation.h).
struct PosedCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix4d cMw = Eigen::Matrix4d::Identity();  ///< world to camera (ViSP: cMw)
  double width = 640, height = 480;                    ///< image size, pixels
  /// P = K [R | t] (3 x 4).
  Eigen::Matrix<double, 3, 4> projection() const;
  /// Pixel of a world point. False (pixel untouched) if the point is not in front of the camera.
  bool project(const Eigen::Vector3d& world_X, Eigen::Vector2d& pixel) const;
  bool inImage(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= 0 && pixel.y() >= 0 && pixel.x() <= width && pixel.y() <= height;
  }
  /// Its intrinsics as a camera model. \throws std::invalid_argument when K has skew or is not upper
  /// triangular with K(2, 2) = 1 (no pinhole model holds it).
  PinholeCamera camera() const;
};

/// Two cameras in one world frame (left, right).
struct StereoRig {
  PosedCamera left, right;
};

}  // namespace uvs::camera
