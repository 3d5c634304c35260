#pragma once
/// \file BiasStudy.h
/// `uvs bias`: the centroid bias of dots seen through the scenario's camera, and what it does to a loop.
///
/// A round dot seen through a fisheye is not round: the centroid of its image (what a blob detector measures)
/// is not the projection of its centre. The study puts a grid of dots across the whole image, at the range of
/// the scene's points at the desired pose, each facing the camera, at the scene's dot radius and at 2 and 4
/// times it. It renders them without sensor noise (the systematic part) and with it (the noise of one frame),
/// detects them with vpDot2, and compares three pixels per dot: the projection of its centre, the detected
/// centroid, and the centroid of its projected outline (diskImageCentroid: the bias a perfect detector would
/// show). Then it runs the scenario's IBVS loop on images four times (sensor noise off and on; desired image
/// taught or projected): a taught desired image carries the same bias as the current one, a projected one
/// does not, and the final pose errors say what the bias costs.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/ibvs/IbvsScenario.h"

namespace uvs::experiments {

struct BiasDot {
  double radius_m = 0;
  Eigen::Vector2d projected, detected, area_centroid;  ///< real pixels (detected: noise-free frame)
  double noise_sd_px = 0;  ///< sd of the detected centroid over noisy frames (per coordinate, pooled)
};

struct BiasLoop {
  std::string label;
  bool noise = false, projected_desired = false;
  bool converged = false;
  double translation_error_m = 0, rotation_error_deg = 0, detection_rms_px = 0;
  std::string failure;
};

/// The dots of one radius (those vpDot2 found), in pixels.
struct BiasRadius {
  double radius_m = 0;
  int dots = 0;
  double max_bias = 0, mean_bias = 0;  ///< |detected - projected|
  double max_area_bias = 0;            ///< |outline centroid - projected|
  double max_detector_error = 0;       ///< |detected - outline centroid|
  double mean_noise_sd = 0;
};

struct BiasStudyResult {
  double range_m = 0, scene_dot_radius_m = 0;
  std::vector<double> radii_m;
  std::vector<BiasRadius> per_radius;  ///< one per radii_m
  std::vector<BiasDot> dots;
  int lost = 0;  ///< grid dots vpDot2 did not find (named in `problems`)
  std::vector<std::string> problems;
  std::vector<BiasLoop> loops;
};

/// \throws InputError (the scenario must measure nothing special: its measurement keys give the sensor).
BiasStudyResult runBiasStudy(const IbvsScenario& scenario, int noisy_frames = 16);
/// summary.json, bias.csv, bias.png (the field of biases and their size against the distance from the
/// principal point), loops.csv.
void writeBiasStudyFolder(const std::filesystem::path& out, const IbvsScenario& scenario, const BiasStudyResult& result);

}  // namespace uvs::experiments
