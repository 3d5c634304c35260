#pragma once
/// \file CalibrationScenario.h
/// Scenario of `uvs projective calibrate`.
///
/// Schema (JSON or YAML, every key optional):
/// \code
/// name, description: string      seed: integer >= 0
/// arm:     puma560 | viper850     the simulated arm (DH table of docs/notes.md §4, or ViSP's vpViper850)
/// markers: [[x, y, z], ...]      on the end effector (flange frame, metres), at least 3
/// trials:  {base_q_deg: [6 numbers], positions, step_deg}
/// noise:   {sigma_px}            Gaussian pixel noise of the marker measurements
/// validation: {configurations, range_deg}   held-out random configurations
/// calibration: {max_iterations}
/// \endcode
/// The stereo rig looks at the arm's flange at q = 0 from 1.6 m with two
/// different cameras. Neither arm nor rig is visible to the estimator.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "experiments/common/Config.h"
#include "uvs/io/ScenarioReader.h"
#include "uvs/projective/Calibration.h"
#include "uvs/sim/ArmSimulation.h"

namespace uvs::experiments {

struct ProjectiveCalibrationScenario {
  std::string name = "ruf-martin-lamiroy-horaud-1999-calibration";
  std::string description =
      "Projective calibration of a six-axis arm (PUMA 560 kinematics) from an uncalibrated stereo rig, as in "
      "Ruf et al. (ISRR 1999): four markers on a plate tilted 45 deg on the flange, each joint moved alone "
      "through 8 angles 8.6 deg apart, Gaussian pixel noise of 0.1 px.";
  std::uint64_t seed = 1;
  sim::ArmKind arm = sim::ArmKind::puma560;
  std::vector<Eigen::Vector3d> markers = sim::plateMarkers();
  sim::TrialSpec trials;
  int validation_configurations = 30;
  double validation_range_deg = 30.0;
  projective::CalibrationOptions calibration;

  static ProjectiveCalibrationScenario fromJson(const nlohmann::json& doc, const std::string& source);
  nlohmann::json toJson() const;
};

}  // namespace uvs::experiments
