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
/// control: {mode: mean|switching|oracle, gain, lambda_f, dt,
///           detection: {noise_px: auto | number >= 0, threshold, drift, revise}}
///           noise_px: the controller's pixel noise (standard deviation per coordinate) for the detection
///           and the stop; auto (default): estimated from the homography's residuals (HomographyServo.h)
/// simulation: {max_iterations, convergence, convergence_sigmas, average_weight}
///           converged when the averaged |e| < max(convergence, convergence_sigmas x its sd) (HomographyController.h)
/// noise:   {model, amplitude_px}                (the geometric source's pixel noise)
/// measurement: {source: geometric | images, detector: dots | apriltag, ...}   (experiments/common/Imaging.h)
///           images: the points are rendered (dots on the plane, or with apriltag one 36h11 tag whose corners
///           replace the points: aprilTagCorners) and detected; the reference image is taught at F*
/// study:   {rotation_deg: [lo, hi], lateral_m, depth_m: [lo, hi], noise_levels_px: [...],
///           modes: [switching, mean, oracle], reach_tolerance_m, reach_tolerance_deg}   `uvs homography study`
/// \endcode

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include <array>

#include "uvs/homography/HomographyController.h"
#include "uvs/homography/HomographyServo.h"
#include "experiments/common/Config.h"
#include "experiments/common/Imaging.h"

namespace uvs::experiments {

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
  double convergence = 1e-6, convergence_sigmas = 3.0, average_weight = 0.1;
  double detection_noise_px = -1;  ///< < 0: auto
  double detection_threshold = 5.0, detection_drift = 0.5;
  bool detection_revise = true;
  NoiseConfig noise{sim::PixelNoise::Model::uniform, 0.0};
  MeasurementConfig measurement;
  /// What a real loop meets (Config.h). With compensation the controller predicts its task over the delay
  /// (the reference plane's distance from the points), scales its twist to the robot's limits, and estimates
  /// the homography on the largest consensus (3 px) when the measurement has faults.
  FaultsConfig faults;
  /// `uvs homography study`: starts drawn around the reference camera (rotation about a random axis, a
  /// lateral offset in a random direction, a depth offset along the optical axis), every point in view.
  struct StudyRanges {
    std::array<double, 2> rotation_deg{10.0, 50.0};
    double lateral_m = 0.15;
    std::array<double, 2> depth_m{-0.3, 0.1};
    std::vector<double> noise_levels_px{0.0, 0.25, 0.5, 1.0};  ///< amplitudes of the scenario's noise model
    bool noise_levels_given = false;  ///< the scenario set noise_levels_px (refused on images: the sensor's noise)
    std::vector<homography::Mode> modes{homography::Mode::switching, homography::Mode::mean, homography::Mode::oracle};
    double reach_tolerance_m = 0.1, reach_tolerance_deg = 10.0;
  } study;
  /// The controller's options for `mode`.
  homography::HomographyControllerOptions controllerOptions(homography::Mode mode) const;
  /// The controller's camera: the camera's model with the estimated intrinsics (the unified camera's: a
  /// perspective one).
  camera::AnyCamera estimatedCamera() const;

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

}  // namespace uvs::experiments
