#pragma once
/// \file ProjectiveServoRun.h
/// Closed loop of `uvs projective servo`: the simulated arm integrates the
/// commanded joint velocities at a fixed period, the stereo rig observes the
/// markers with noise, and the controller sees only the images, the joint
/// readings and the calibrated projective model (teach-by-showing: the goal
/// is the markers' images at a goal configuration).
///
/// Schema (JSON or YAML, every key optional):
/// \code
/// name, description: string     seed: integer >= 0
/// arm: puma560 | viper850        markers: [[x, y, z], ...]   (as for calibrate)
/// start_deg, goal_deg: [6 numbers]
/// gains: [numbers]               one closed loop per gain
/// control: {dt, max_time_s, convergence_px, max_joint_speed, damping}
/// noise: {sigma_px}
/// \endcode

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "uvs/projective/ProjectiveServo.h"
#include "uvs/sim/ArmSimulation.h"
#include "uvs/sim/ScenarioReader.h"

namespace uvs::sim {

struct ProjectiveServoScenario {
  std::string name = "ruf-martin-lamiroy-horaud-1999-servo";
  std::string description =
      "Joint-velocity servoing of the PUMA 560 from an uncalibrated stereo rig with the calibrated projective "
      "model; the goal is given only by the markers' images at a goal configuration 9-14 deg per joint away.";
  std::uint64_t seed = 1;
  std::string arm = "puma560";
  std::vector<Eigen::Vector3d> markers = plateMarkers();
  Eigen::Matrix<double, 6, 1> start = (Eigen::Matrix<double, 6, 1>() << 0.3, -0.5, 0.4, 0.6, -0.4, 0.5).finished();
  Eigen::Matrix<double, 6, 1> goal = (Eigen::Matrix<double, 6, 1>() << 0.15, -0.4, 0.5, 0.4, -0.25, 0.3).finished();
  std::vector<double> gains = {0.1, 0.25, 0.5, 1.0};
  double dt = 0.02, max_time_s = 120.0, convergence_px = 0.05, max_joint_speed = 1.0, damping = 0.0;
  double sigma_px = 0.0;

  static ProjectiveServoScenario fromJson(const nlohmann::json& doc, const std::string& source);
  nlohmann::json toJson() const;
};

struct ServoSample {
  double t = 0;
  Eigen::Matrix<double, 6, 1> q, dq;
  Eigen::Matrix2Xd left, right;  ///< noise-free marker pixels
  double error_px = 0;           ///< RMS measured image error over both cameras
};

struct ServoLoop {
  double gain = 0;
  bool converged = false;
  double final_error_left_px = 0, final_error_right_px = 0, final_joint_error_rad = 0;
  double final_tool_error_m = 0, final_tool_error_deg = 0;
  double fitted_rate = 0;        ///< -d log(error)/dt fitted on the decay, 1/s
  int joint_limit_events = 0;
  std::vector<ServoSample> samples;
};

std::vector<ServoLoop> runProjectiveServo(const ProjectiveServoScenario& sc, const projective::ProjectiveModel& model,
                                          std::uint64_t seed);
nlohmann::json projectiveServoSummary(const ProjectiveServoScenario& sc, const std::vector<ServoLoop>& loops,
                                      const std::string& model_source);
void writeProjectiveServoRunFolder(const std::filesystem::path& out, const ProjectiveServoScenario& sc,
                                   const std::vector<ServoLoop>& loops, const projective::ProjectiveModel& model,
                                   const std::string& model_source);

}  // namespace uvs::sim
