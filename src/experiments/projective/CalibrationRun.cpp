#include "experiments/projective/CalibrationRun.h"

#include <Eigen/LU>

#include <cmath>

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {

// The spatial joint twists (dT/dq_i) T⁻¹ at q = 0, by central differences of the forward kinematics.
std::vector<Eigen::Matrix4d> jointTwistsAtZero(const ArmForward& arm) {
  const Eigen::Matrix<double, 6, 1> zero = Eigen::Matrix<double, 6, 1>::Zero();
  const Eigen::Matrix4d Tinv = arm(zero).inverse();
  std::vector<Eigen::Matrix4d> twists;
  const double h = 1e-6;
  for (int i = 0; i < 6; ++i) {
    Eigen::Matrix<double, 6, 1> dq = zero;
    dq(i) = h;
    twists.push_back((arm(dq) - arm(-dq)) / (2 * h) * Tinv);
  }
  return twists;
}

}  // namespace

ProjectiveCalibrationRun runProjectiveCalibration(const ProjectiveCalibrationScenario& sc, std::uint64_t seed) {
  const ArmForward arm = armOf(sc.arm);
  const camera::StereoRig rig = rigFacingFlange(arm);
  Random rng(seed);
  ProjectiveCalibrationRun run;
  run.data = simulateTrials(arm, rig, sc.markers, sc.trials, rng);
  // A camera measures only what it sees: every trial observation must be in front of and inside both images.
  for (const auto& t : run.data.trials)
    for (std::size_t k = 0; k < t.left.size(); ++k)
      for (Eigen::Index m = 0; m < t.left[k].cols(); ++m) {
        const Eigen::Vector2d a = t.left[k].col(m), b = t.right[k].col(m);
        if (a.allFinite() && b.allFinite() && rig.left.inImage(a) && rig.right.inImage(b)) continue;
        char msg[200];
        std::snprintf(msg, sizeof msg,
                      "trials: joint %d, position %zu: marker %ld is outside a camera's image (left %.0f %.0f, right "
                      "%.0f %.0f px of 640 x 480); change trials.base_q_deg or step_deg",
                      t.joint + 1, k + 1, static_cast<long>(m + 1), a.x(), a.y(), b.x(), b.y());
        throw common::InputError(msg);
      }
  run.result = projective::calibrate(run.data, sc.calibration);
  if (run.result.residual_coordinates > 0)
    run.noise_floor_px = sc.trials.sigma_px * std::sqrt(1.0 - static_cast<double>(run.result.free_parameters) /
                                                                   run.result.residual_coordinates);
  // The simulation knows its noise: a final RMS far above the floor is a failed calibration (a local minimum
  // of the bundle adjustment), not a model.
  if (run.result.ok() && !run.result.steps.empty() &&
      run.result.steps.back().final_rms_px > 3.0 * run.noise_floor_px + 0.1) {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "the final RMS %.3g px is far above the noise floor %.3g px: the bundle adjustment stopped in a "
                  "local minimum (try other trial motions)",
                  run.result.steps.back().final_rms_px, run.noise_floor_px);
    run.result.status = common::Status::failure(common::StatusCode::not_converged, msg);
  }
  if (!run.result.ok()) return run;
  // Held-out configurations: noise-free truth against the calibrated model's prediction. Their own stream,
  // so that the held-out set does not depend on how many training images were drawn.
  Random held(seed ^ 0x9E3779B97F4A7C15ULL);
  projective::ProjectiveData ws(run.result.model);
  double sum = 0.0;
  int count = 0;
  // Held-out configurations where every marker is in view (drawn until enough are, at most 100 tries each).
  for (int c = 0, tries = 0; c < sc.validation_configurations && tries < 100 * sc.validation_configurations; ++tries) {
    Eigen::Matrix<double, 6, 1> q;
    for (int i = 0; i < 6; ++i) q(i) = held.uniform(-1.0, 1.0) * sc.validation_range_deg * kDeg;
    Eigen::Matrix2Xd l, r;
    bool visible = false;
    {  // the noise-free pixels
      const auto pixels = markerPixels(arm, rig, sc.markers, q);
      l = pixels.left;
      r = pixels.right;
      visible = pixels.in_front;
    }
    for (Eigen::Index k = 0; visible && k < l.cols(); ++k) visible = rig.left.inImage(l.col(k)) && rig.right.inImage(r.col(k));
    if (!visible) continue;
    ++c;
    ++run.heldout_configurations;
    projective::forwardKinematics(run.result.model, ws, q);
    for (Eigen::Index k = 0; k < l.cols(); ++k) {
      Eigen::Vector2d pl, pr;
      if (!projective::predictMarker(run.result.model, ws, static_cast<int>(k), pl, pr)) continue;
      for (const double e : {(pl - l.col(k)).norm(), (pr - r.col(k)).norm()}) {
        sum += e * e / 2.0;
        run.heldout_max_px = std::max(run.heldout_max_px, e);
        ++count;
      }
    }
  }
  run.heldout_rms_px = std::sqrt(sum / std::max(1, count));
  run.upgrade = projective::metricUpgrade(run.result.model.operators);
  run.true_axes = projective::axesOfTwists(jointTwistsAtZero(arm));
  run.true_invariants = projective::axisInvariants(run.true_axes);
  return run;
}
}  // namespace uvs::experiments
