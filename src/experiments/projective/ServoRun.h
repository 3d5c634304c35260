#pragma once
/// \file ServoRun.h
/// The run of `uvs projective servo` (see ServoScenario.h): one loop per gain, an adaptive-gain loop, and the
/// baselines at one gain in the same run, each a controller of uvs::arm on the simulated arm (ServoLoop.h).

#include <vector>

#include "experiments/projective/ServoLoop.h"
#include "experiments/projective/ServoScenario.h"
#include "uvs/projective/ProjectiveServo.h"

namespace uvs::experiments {

struct ProjectiveServoResult {
  std::vector<ServoLoop> loops;     ///< projective: one per gain, then the adaptive loop
  std::vector<ServoLoop> baselines; ///< at baseline_gain: projective, metric-ibvs (level 1), broyden
  std::vector<ServoLoop> sweep;     ///< metric-ibvs at each sweep level
  double start_error_px = 0, start_tool_offset_m = 0, start_tool_offset_deg = 0;
  projective::ImageInverseResult planned_goal;  ///< goal_path planned: the estimated goal configuration
  double path_duration_s = 0;
  bool images = false;               ///< measured on rendered images
};

/// \throws InputError when the model does not match the scenario (joints, markers); Declined when the
/// planned goal path is refused before moving (no goal configuration for the goal images, or the model
/// predicts a marker leaving an image along it).
/// With `measurement.source: images` every loop measures on rendered images (StereoImaging.h), the goal images
/// are taught on images, and the first projective loop streams its left and right videos (and frames) into
/// `media` (may be null). Broyden's probe moves are measured on images too.
ProjectiveServoResult runProjectiveServo(const ProjectiveServoScenario& sc, const projective::ProjectiveModel& model,
                                         MediaStaging* media = nullptr);
}  // namespace uvs::experiments
