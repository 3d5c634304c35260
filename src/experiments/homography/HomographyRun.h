#pragma once
/// \file HomographySimulation.h
/// Closed loop of `uvs homography`: the HomographyController on vpSimulatorCamera, scored against the truth.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <vector>

#include "uvs/homography/HomographyServo.h"
#include "experiments/homography/HomographyScenario.h"

namespace uvs::exp {

struct HomographySample {
  int k = 0;
  homography::ServoStep step;
  homography::Solution truth;      ///< cMc* of the simulation, t in units of d*, the true normal
  int true_candidate = -1;         ///< which candidate (0 = a, 1 = b) is the truth, by the simulation
  double translation_error_m = 0;  ///< |camera position - reference position|
  double rotation_error_deg = 0;
};

struct HomographyOutcome {
  homography::Mode mode = homography::Mode::switching;
  bool converged = false;          ///< |e| < convergence
  int iterations = 0;
  int detection_iteration = -1;
  bool true_solution_identified = false;  ///< the believed true candidate is the simulation's truth
  double final_translation_error_m = 0, final_rotation_error_deg = 0, final_task_norm = 0;
  std::string failure;
  std::vector<HomographySample> samples;
};

HomographyOutcome simulateHomography(const HomographyScenario& scenario, homography::Mode mode, std::uint64_t seed);

}  // namespace uvs::exp
