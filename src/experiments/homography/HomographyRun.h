#pragma once
/// \file HomographyRun.h
/// Closed loop of `uvs homography`: the HomographyController on vpSimulatorCamera, scored against the truth.

#include <Eigen/Core>

#include <optional>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <vector>

#include "uvs/homography/HomographyServo.h"
#include "experiments/homography/HomographyScenario.h"

namespace uvs::experiments {

struct HomographySample {
  int k = 0;
  homography::ServoStep step;
  homography::Solution truth;      ///< cMc* of the simulation, t in units of d*, the true normal
  int true_candidate = -1;         ///< which candidate (0 = a, 1 = b) is the truth, by the simulation
  /// |n - n*| + |t - t_true| of the false candidate minus that of the true one: near 0 the two candidates
  /// are the same pose and which is "true" is not a question.
  double candidate_separation = 0;
  double translation_error_m = 0;  ///< |camera position - reference position|
  double rotation_error_deg = 0;
};

struct HomographyOutcome {
  homography::Mode mode = homography::Mode::switching;
  bool converged = false;          ///< |e| < convergence
  int iterations = 0;
  std::optional<int> detection_iteration;        ///< the decision in force at the end (none: undecided)
  std::optional<int> first_detection_iteration;  ///< the first decision (differs when revised)
  int revisions = 0;
  double convergence_threshold = 0;    ///< the stop's threshold on |e| at the last iteration
  double noise_sigma_px = 0;           ///< the controller's noise (given or estimated) at the last iteration
  /// At the decision in force, the candidate believed true is the truth's, or the two are within 0.05 of each
  /// other in candidate_separation there (the same pose: no wrong choice to make).
  bool true_solution_identified = false;
  double final_translation_error_m = 0, final_rotation_error_deg = 0, final_task_norm = 0;
  std::string failure;
  std::vector<HomographySample> samples;
  ImagingOutcome imaging;  ///< the image pipeline's record (used = false for geometric runs)
  nlohmann::json faults;   ///< faultsJson: what the loop met (null without faults)
};

/// With `measurement.source: images` the target is rendered from the simulator's pose and detected (vpDot2
/// dots on the plane, or the AprilTag's corners); the reference image is taught (rendered and detected at
/// F*); `media` (may be null) receives the video and the recorded frames.
HomographyOutcome simulateHomography(const HomographyScenario& scenario, homography::Mode mode, std::uint64_t seed,
                                     MediaStaging* media = nullptr);

}  // namespace uvs::experiments
