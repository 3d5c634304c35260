#pragma once
/// \file IbvsRun.h
/// Closed-loop eye-in-hand IBVS of a unified-model camera on vpSimulatorCamera.

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "uvs/camera/UnifiedCamera.h"
#include "uvs/servo/IbvsLaw.h"
#include "experiments/ibvs/IbvsScenario.h"

namespace uvs::experiments {

/// One control iteration, logged before the twist is applied.
struct IbvsSample {
  double t = 0.0;
  Eigen::Vector3d position, theta_u;  ///< wMc: translation (m) and rotation theta-u (rad)
  common::Vector6d velocity = common::Vector6d::Zero();  ///< commanded camera twist (camera frame); zero on the last sample
  Eigen::Matrix2Xd pixels;            ///< noise-free pixels of every point (NaN where not projectable)
  double error_px = 0.0;              ///< RMS over points of |measured - desired| (px)
};

struct IbvsOutcome {
  bool converged = false;
  bool features_lost = false;
  int iterations = 0;           ///< control steps applied
  std::optional<int> lost_iteration;  ///< first iteration with a lost point, none if none
  std::vector<int> lost_points; ///< 0-based indices of the points lost then
  double final_image_error_px = 0.0;  ///< RMS noise-free |p - p*| at the end
  double final_translation_error_m = 0.0;
  double final_rotation_error_deg = 0.0;
  double time_per_iteration_us = 0.0; ///< measure, features, interaction, law (wall clock; not reproducible)
  int min_rank = 6;                   ///< smallest numerical rank of L seen
  double max_condition = 0.0;         ///< largest condition number of L seen
  std::string failure;                ///< why it did not converge, empty if it did
  Eigen::Matrix2Xd desired_pixels;
  std::vector<IbvsSample> samples;
  ImagingOutcome imaging;             ///< the image pipeline's record (used = false for geometric runs)
  /// The smallest distance (px) of a point's true projection from the image border over the run.
  double min_image_margin_px = std::numeric_limits<double>::infinity();
  nlohmann::json faults;              ///< faultsJson: what the loop met
};

/// Runs the loop of the scenario with `camera` (the scenario's camera, or a
/// variant such as its xi = 0 baseline) and the seed for the pixel noise.
/// The controller sees only the measured pixels (with noise), the camera's
/// intrinsics and the ranges the interaction option asks for; the loop stops
/// on convergence, on a lost point (not projectable or outside the image
/// margin) or at max_iterations.
///
/// With `measurement.source: images` the points are dots rendered from the simulator's pose, tracked by
/// vpDot2 and undistorted with the scenario's lens; the desired image is taught (rendered and detected at the
/// desired pose); `media` (may be null) receives the video and the recorded frames.
IbvsOutcome simulateIbvs(const IbvsScenario& scenario, const camera::CentralCamera& camera, std::uint64_t seed,
                         MediaStaging* media = nullptr);

}  // namespace uvs::experiments
