#pragma once
/// \file PhotoPlan.h
/// The main job on two photographs of a real target (`uvs plan photos`): the current and the goal view, the
/// camera's calibration file and the target (its own size gives the metric scale). The target is detected in
/// both photos (uvs::imaging::Targets.h), its features matched by identity, the pose estimated with its
/// uncertainty (the target's geometry known), and a path planned and certified under that uncertainty or
/// declined with its reason. Obstacles are spheres in the current camera's frame (ViSP's: +Z along the
/// optical axis, metres). Nothing is simulated: what comes out is what a robot program would read.
#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <visp3/core/vpImage.h>

#include "uvs/imaging/Targets.h"
#include "uvs/planning/TwoViewPlanner.h"

namespace uvs::experiments {

struct PhotoPlanSetup {
  std::filesystem::path now_image, goal_image, calibration;
  std::string camera_entry = "cam0";  ///< the kalibr entry or ViSP camera name in the calibration file
  /// "chessboard:COLSxROWS:SQUARE_M" (inner corners), "dots:COLSxROWS:SPACING_M[:light]" or
  /// "apriltag:LAYOUT.yaml" (an AprilTag board's layout file, readAprilTagBoard).
  std::string target;
  std::vector<planning::Obstacle> obstacles;  ///< centre (m, the current camera's frame) and safe radius (m)
  double pixel_sigma_px = 0.5;     ///< the detections' noise (the calibration's RMS reprojection error)
  double duration_s = 10.0;        ///< the planned reference's duration
  double image_margin_px = 5.0;    ///< the planned pixels stay this far inside the image
  double focal_sigma_rel = 0.0;    ///< the calibration's prior (0: the intrinsics held as the file gives them)
  double principal_sigma_px = 0.0;
  /// The metric scale from the robot's measured motion between the two views: |d| (m) and the bound of its
  /// relative error (uniform in ±e, [0, 1)). Unset: the target's own size gives the scale.
  std::optional<double> baseline_m;
  double baseline_relative_error = 0.0;
};

struct PhotoPlanOutcome {
  explicit PhotoPlanOutcome(const camera::AnyCamera& model) : decision(model), camera(model) {}
  planning::TwoViewPlan decision;
  camera::AnyCamera camera;
  imaging::MatchedFeatures features;
  vpImage<unsigned char> now, goal;
  double detect_ms = 0, plan_ms = 0;
};

/// \throws uvs::common::InputError "<what>: <problem>" for a missing or unreadable file, a bad calibration,
///   a bad target string or a target not found in a photo (the photo named).
PhotoPlanOutcome planFromPhotos(const PhotoPlanSetup& setup);

/// The run folder: decision.json (the decision and its reason, the estimate with its uncertainty, the
/// features), reference.csv when planned (time, camera pose in the current frame, planned pixels),
/// tracks_now.png and tracks_goal.png (the photos with the detected features and the planned tracks drawn),
/// path.png (the camera path from above and from the side, with the obstacles). Written in a staging
/// folder moved into place at the end (nothing half-written).
void writePhotoPlanFolder(const std::filesystem::path& out, const PhotoPlanSetup& setup, const PhotoPlanOutcome& outcome);

/// "chessboard:9x6:0.025", "dots:4x4:0.03[:light]" or "apriltag:board.yaml" parsed (the layout file read);
/// \throws uvs::common::InputError naming it.
struct TargetSpec {
  enum class Kind { chessboard, dots, apriltag };
  Kind kind = Kind::chessboard;
  imaging::ChessboardTarget board;
  imaging::DotGridTarget dots;
  imaging::AprilTagBoard tags;
};
TargetSpec parseTarget(const std::string& text);

/// An AprilTag board's layout file (YAML or JSON), metres:
///
///     family: 36h11                       # optional; the only family read
///     tags:
///       - {id: 8, size: 0.053, centre: [0.0, 0.0]}   # the black square's side, its centre on the board
///       - {id: 9, size: 0.053, centre: [0.08, 0.0]}  # x right, y down as printed
///
/// \throws uvs::common::InputError "<file>: <key>: <problem>" (a missing file, a wrong key, type or range, a
///   repeated id, fewer than 2 tags).
imaging::AprilTagBoard readAprilTagBoard(const std::filesystem::path& file);

}  // namespace uvs::experiments
