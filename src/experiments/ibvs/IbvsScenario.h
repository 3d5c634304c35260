#pragma once
/// \file IbvsScenario.h
/// Scenario of `uvs ibvs`: eye-in-hand IBVS of a unified-model camera on
/// vpSimulatorCamera.
///
/// File schema (JSON or YAML; every key optional, defaults from
/// IbvsScenario::defaults(); units m, rad, px, s unless the key says _deg):
/// \code
/// name: string            description: string        seed: integer >= 0
/// camera:   {px, py, u0, v0, xi, width, height}
/// points:   [[x, y, z], ...]   (world frame, at least 4)
/// initial:  {position, axis, angle_deg}   (wMc at the start)
/// desired:  {position, axis, angle_deg}   (wMc at the goal; the desired image is taken there)
/// control:  {gain, interaction: current|desired|mean, max_linear_speed, max_angular_speed}
/// simulation: {dt, max_iterations, convergence_px, image_margin_px}
/// noise:    {model: uniform|gaussian, amplitude_px}
/// measurement: {source: geometric|images, ...}   (experiments/common/Imaging.h; images: noise is unused,
///               the desired image is taught: rendered at the desired pose and detected)
/// perspective_baseline: bool   (also run the same loop with xi = 0)
/// \endcode

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "uvs/servo/IbvsController.h"
#include "experiments/common/Config.h"
#include "experiments/common/Imaging.h"

namespace uvs::experiments {

struct IbvsControlConfig {
  double gain = 0.5;                   ///< lambda (1/s)
  servo::Interaction interaction = servo::Interaction::current; ///< L at the current features (true range), the desired ones, or their mean
  double max_linear_speed = 0.0;       ///< m/s, 0 = no limit
  double max_angular_speed = 0.0;      ///< rad/s, 0 = no limit
};

struct IbvsSimulationConfig {
  double dt = 0.04;              ///< control period (s)
  int max_iterations = 1500;
  double convergence_px = 0.1;   ///< stop when the RMS measured image error is below this
  double image_margin_px = 0.0;  ///< a point closer than this to the border counts as lost
};

struct IbvsScenario {
  std::string name;
  std::string description;
  CameraConfig camera;
  std::vector<Eigen::Vector3d> points;  ///< world frame
  PoseConfig initial, desired;          ///< wMc
  IbvsControlConfig control;
  IbvsSimulationConfig simulation;
  NoiseConfig noise;
  MeasurementConfig measurement;  ///< geometric projections, or rendered images through vpDot2
  FaultsConfig faults;            ///< what a real loop meets (Config.h); none by default
  bool perspective_baseline = true;
  std::uint64_t seed = 1;

  /// The embedded default: the seed paper's K (eq. 32), 800x600, xi = 1, and
  /// an initial view that a perspective camera with the same K cannot hold.
  static IbvsScenario defaults();
  /// Defaults overridden by the document's keys. \throws InputError.
  static IbvsScenario fromJson(const nlohmann::json& doc, const std::string& source);
  nlohmann::json toJson() const;
  /// Geometry checks that need the whole scenario: every point projectable
  /// and inside the image at the initial and at the desired pose.
  /// \throws InputError naming the point and the pose.
  void checkGeometry(const std::string& source) const;
};

}  // namespace uvs::experiments
