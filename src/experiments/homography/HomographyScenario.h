#pragma once
/// \file HomographyScenario.h
/// Scenario of `uvs homography`: a perspective camera servoed with respect to
/// an unknown plane by the method of Vargas and Malis (CDC-ECC 2005).
///
/// The world frame is the reference (desired) camera frame F*. Schema (JSON
/// or YAML, every key optional):
/// \code
/// name, description: string     seed: integer >= 0
/// camera:           {px, py, u0, v0, xi (must be 0), width, height}   true intrinsics
/// estimated_camera: {px, py, u0, v0}          the controller's intrinsics (calibration error)
/// points:  [[x, y, z], ...]   planar target in F* (metres), at least 4, no 3 collinear
/// initial: {position, axis, angle_deg}        pose of the current camera in F* at the start
/// control: {mode: mean|switching|oracle, gain, lambda_f, dt}
/// simulation: {max_iterations, convergence}   convergence: norm of the task e
/// noise:   {model, amplitude_px}
/// \endcode

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "uvs/homography/HomographyServo.h"
#include "experiments/common/Config.h"

namespace uvs::exp {

struct HomographyScenario {
  std::string name, description;
  std::uint64_t seed = 1;
  CameraConfig camera;
  IntrinsicsConfig estimated{400, 400, 320, 240};
  std::vector<Eigen::Vector3d> points;
  PoseConfig initial;
  homography::Mode mode = homography::Mode::switching;
  double gain = 1.0, lambda_f = 0.25, dt = 0.1;
  int max_iterations = 400;
  double convergence = 1e-6;
  NoiseConfig noise{sim::PixelNoise::Model::uniform, 0.0};

  /// The paper's simulations: a 3x3 grid on the plane z = 1 of F* (n* = e3,
  /// d* = 1), initial orientation error 36 deg, lambda = 1, lambda_f = 0.25.
  static HomographyScenario defaults();
  static HomographyScenario fromJson(const nlohmann::json& doc, const std::string& source);
  nlohmann::json toJson() const;
  /// Planar within 1e-6 of the target's size, at least 4 points, no three collinear in either image,
  /// every point in front of both cameras and inside both images. \throws InputError.
  void checkGeometry(const std::string& source) const;
  /// The target's plane in F*: unit normal n* (towards the camera's side, nᵀX = d* > 0) and d*.
  void plane(Eigen::Vector3d& n, double& d) const;
};

}  // namespace uvs::exp
