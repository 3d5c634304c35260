#pragma once
/// \file HomographyRun.h
/// Closed loop of `uvs homography`: the HomographyController on vpSimulatorCamera, scored against the truth.

#include <Eigen/Core>

#include <limits>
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
  /// The truth, never the (faulty) source: the min over every period, the stop's braking included, and every
  /// point of its true pixel's distance inside the image (-inf: a point behind the camera or not projectable).
  double min_image_margin_px = std::numeric_limits<double>::infinity();
  /// The first period in which the truth had a point out of view, and the point (0-based; none: always in view).
  /// Read from the true pose whatever the source reported: a frame dropped or late does not hide it.
  std::optional<int> out_of_view_iteration, out_of_view_point;
  int braking_periods = 0;  ///< zero-twist periods after the loop until the drive was at rest, each checked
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
