#pragma once
// The servo tests' world: the simulated PUMA 560, its stereo rig and marker plate, and a projective model
// calibrated from noise-free trial motions (images and joint readings only).
#include <gtest/gtest.h>

#include "uvs/projective/Calibration.h"
#include "uvs/sim/ArmSimulation.h"

namespace uvs::test {

using Vector6 = Eigen::Matrix<double, 6, 1>;

struct Bench {
  sim::DhArm arm = sim::DhArm::puma560();
  camera::StereoRig rig;
  std::vector<Eigen::Vector3d> markers = sim::plateMarkers();
  projective::ProjectiveModel model;
  Bench() {
    rig = sim::rigFacingFlange(sim::forwardOf(arm));
    sim::Random rng(1);
    sim::TrialSpec spec;
    spec.sigma_px = 0.0;  // an exact model, from images and joint readings only
    const projective::CalibrationResult res = projective::calibrate(sim::simulateTrials(sim::forwardOf(arm), rig, markers, spec, rng));
    EXPECT_TRUE(res.ok()) << res.status.message;
    model = res.model;
  }
};

inline const Bench& bench() {
  static const Bench b;
  return b;
}


}  // namespace uvs::test
