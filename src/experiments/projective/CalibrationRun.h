#pragma once
/// \file CalibrationRun.h
/// The run of `uvs projective calibrate`: trial motions of the simulated arm seen by the simulated rig, the
/// three-step calibration (uvs/projective/Calibration.h), its prediction of held-out configurations, and its
/// metric upgrade (uvs/projective/MetricUpgrade.h) beside the simulated arm's truth.

#include <cstdint>

#include "experiments/projective/CalibrationScenario.h"
#include "uvs/projective/Calibration.h"
#include "uvs/projective/MetricUpgrade.h"

namespace uvs::experiments {

struct ProjectiveCalibrationRun {
  projective::CalibrationData data;
  projective::CalibrationResult result;
  double noise_floor_px = 0.0;
  double heldout_rms_px = 0.0, heldout_max_px = 0.0;
  int heldout_configurations = 0;  ///< drawn until every marker is in view of both cameras
  /// The metric upgrade of the calibrated operators, and the simulated arm's true axes at q = 0 (its spatial
  /// joint twists, by central differences of its forward kinematics) with their invariants.
  projective::MetricUpgrade upgrade;
  std::vector<projective::JointAxis> true_axes;
  projective::AxisInvariants true_invariants;
};

ProjectiveCalibrationRun runProjectiveCalibration(const ProjectiveCalibrationScenario& scenario, std::uint64_t seed);
}  // namespace uvs::experiments
