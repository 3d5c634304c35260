#pragma once
/// \file ProjectiveServoStudy.h
/// `uvs projective study`: a Monte Carlo study of the servo scenario. Random start and goal configurations
/// (start: the scenario's start ± spread/2 per joint, goal: the start ± spread per joint, both inside the
/// joint limits with every marker in view of both cameras), and per trial four controllers at the baseline
/// gain: the projective law (direct), the projective law with the planned goal path, the miscalibrated
/// metric IBVS (the scenario's miscalibration) and Broyden. Trial t's noise uses seed + 1009 t; the draws of
/// the configurations come from the seed.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/projective/ServoRun.h"

namespace uvs::exp {

struct ServoStudyOptions {
  int trials = 40;
  double spread = 40.0 * EIGEN_PI / 180;  ///< rad
  void validate() const;                  ///< throws InputError naming the option
};

struct ServoStudyOutcome {
  std::string controller;
  bool converged = false;
  std::string failure;  ///< "", "local minimum", "joint limit", "features lost", "time limit", "diverged", or a message
  double time_s = 0, final_tool_error_m = 0, final_tool_error_deg = 0;
};

struct ServoStudyTrial {
  Vector6 start, goal;
  double start_error_px = 0, tool_offset_m = 0, tool_offset_deg = 0;
  std::vector<ServoStudyOutcome> outcomes;  ///< in the order of ServoStudy::controllers
};

struct ServoStudy {
  std::vector<std::string> controllers = {"projective", "projective-planned", "metric-ibvs", "broyden"};
  std::vector<ServoStudyTrial> trials;
  int rejected_draws = 0;  ///< configurations drawn outside the limits or with a marker out of view
};

/// \throws InputError when no valid configuration pair is found for a trial after 1000 draws.
ServoStudy runServoStudy(const ProjectiveServoScenario& sc, const projective::ProjectiveModel& model,
                         const ServoStudyOptions& options);
nlohmann::json servoStudySummary(const ProjectiveServoScenario& sc, const ServoStudyOptions& options,
                                 const ServoStudy& study, const std::string& model_source);
void writeServoStudyRunFolder(const std::filesystem::path& out, const ProjectiveServoScenario& sc,
                              const ServoStudyOptions& options, const ServoStudy& study,
                              const std::string& model_source);

}  // namespace uvs::exp
