#pragma once
/// \file CalibrationRun.h
/// The run of `uvs projective calibrate`: trial motions of the simulated arm seen by the simulated rig, the
/// three-step calibration (uvs/projective/Calibration.h), and its prediction of held-out configurations.

#include <cstdint>

#include "experiments/projective/CalibrationScenario.h"
#include "uvs/projective/Calibration.h"

namespace uvs::exp {

struct ProjectiveCalibrationRun {
  projective::CalibrationData data;
  projective::CalibrationResult result;
  double noise_floor_px = 0.0;
  double heldout_rms_px = 0.0, heldout_max_px = 0.0;
  int heldout_configurations = 0;  ///< drawn until every marker is in view of both cameras
};

ProjectiveCalibrationRun runProjectiveCalibration(const ProjectiveCalibrationScenario& scenario, std::uint64_t seed);
}  // namespace uvs::exp
