#pragma once
/// \file Replay.h
/// `uvs replay`: recorded frames (a folder of numbered images or a video, e.g. a real camera's) through the
/// detector of the image loops, as the loops would measure them; what a run on images writes as replay.json.
///
/// Schema (JSON or YAML):
/// \code
/// name, description: string
/// frames: path                 a pattern such as frames/%06d.png, or a video (relative to this file)
/// camera: {...}                the camera of the other scenarios (px, ..., xi, skew, distortion, or calibration)
/// detector: dots | apriltag    (apriltag: tag 0 of 36h11, its 4 corners)
/// start_pixels: [[u, v], ...]  where each point is in the first frame (real pixels); the detector starts there
/// max_frames: integer >= 1     (default: all)
/// \endcode

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/common/Config.h"
#include "experiments/common/Imaging.h"
#include "uvs/imaging/FrameRecorder.h"

namespace uvs::experiments {

struct ReplayScenario {
  std::string name = "replay", description;
  std::string frames;  ///< resolved
  CameraConfig camera;
  MeasurementConfig::Detector detector = MeasurementConfig::Detector::dots;
  Eigen::Matrix2Xd start_pixels;
  int max_frames = 0;  ///< 0: all
  /// \throws InputError (a wrong key, type or range; a start pixel outside the image; no frames key).
  static ReplayScenario fromJson(const nlohmann::json& doc, const std::string& source);
  nlohmann::json toJson() const;
};

struct ReplayOutcome {
  int frames = 0;                           ///< frames read
  bool complete = false;                    ///< every frame read was measured, to the end of the recording
  std::string problem;                      ///< why not (the detector's words: the point and the frame)
  std::vector<Eigen::Matrix2Xd> detections; ///< real pixels per frame
  std::vector<imaging::FrameSnapshot> snapshots;  ///< first, middle, last
  double seconds_per_frame = 0.0;           ///< detection and undistortion, wall clock
};

/// \throws InputError if the frames cannot be read.
ReplayOutcome replayFrames(const ReplayScenario& scenario);
/// summary.json, scenario.json, features.csv (featuresCsv), frames.png.
void writeReplayRunFolder(const std::filesystem::path& out, const ReplayScenario& scenario, const ReplayOutcome& outcome);

}  // namespace uvs::experiments
