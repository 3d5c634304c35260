#pragma once
/// \file Targets.h
/// Real targets in photographs: detection of a planar calibration target in one image, each feature with
/// its identity and its point on the target, and the matching of two detections by identity (the current
/// and goal views the main job plans between). What a C++ user calls to get matched pixels from photos
/// without writing a detector.
///
/// Targets:
/// - chessboards (`ChessboardTarget`): OpenCV's detector (cv::findChessboardCorners, adaptive threshold and
///   normalisation, then cv::cornerSubPix, 11 x 11 window, to 1e-3 px), fisheye photos included;
/// - symmetric dot grids (`DotGridTarget`): OpenCV's circle-grid detector (cv::findCirclesGrid, dark dots on
///   light, or light on dark with `light_dots`);
/// - AprilTag sets on one plane (`AprilTagBoard`, family 36h11): ViSP's vpDetectorAprilTag through
///   AprilTagCorners (by id), each tag's four corners; the ids are physical, so no grid symmetry to resolve.
///
/// Frames and conventions: pixels in ViSP's (and OpenCV's) convention, the centre of column u, row v at
/// (u, v). A feature's id is row · columns + column of its grid; its target point is
/// (column · spacing, row · spacing, 0) in the target's frame (metres; +Z into the target, so that a camera
/// facing its printed side sees Z > 0 for its points in front). A grid of a chessboard or of dots has a
/// two-fold ambiguity (rotated by 180 deg it is the same grid; a square one, four-fold): the detection is
/// numbered so that the grid's row axis (from the mean pixel of its first column to that of its last) points
/// to the image's right (u increasing; for a square grid, of the four turns the one pointing most to the
/// right, ties broken by the column axis pointing down). That rule is per image: two views whose grids run
/// near the image's vertical may be numbered differently (OpenCV's stereo pair 02 is), so number the second
/// view like the first with numberedLike (by the views' resected poses) before matchById. Views turned by
/// more than 90 deg about the target's normal relative to each other are matched wrongly even so: a physical
/// marker (or an AprilTag set, AprilTagCorners.h) is needed then.

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

#include <visp3/core/vpImage.h>

#include "uvs/camera/CentralCamera.h"
#include "uvs/common/Status.h"

namespace uvs::imaging {

/// A chessboard of columns x rows inner corners, squares of square_m metres.
struct ChessboardTarget {
  int columns = 9, rows = 6;
  double square_m = 0.025;
  /// \throws std::invalid_argument "ChessboardTarget.<field>: ..." for fewer than 3 corners a side or a
  ///   non-positive, non-finite square.
  void validate() const;
};

/// A symmetric grid of columns x rows dots, centres spacing_m metres apart.
struct DotGridTarget {
  int columns = 4, rows = 4;
  double spacing_m = 0.03;
  bool light_dots = false;  ///< white dots on a dark background (else dark on light)
  /// \throws std::invalid_argument "DotGridTarget.<field>: ..." for fewer than 2 dots a side or a bad spacing.
  void validate() const;
};

/// AprilTags of family 36h11 on one plane: each tag's id, the side of its black square (metres, as
/// vpDetectorAprilTag's tag size) and its centre on the plane (metres), its edges along the plane's x (right)
/// and y (down) axes as printed.
struct AprilTagBoard {
  struct Tag {
    int id = 0;
    double size_m = 0.05;
    Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  };
  std::vector<Tag> tags;
  /// \throws std::invalid_argument "AprilTagBoard.tags[k]...: ..." for fewer than 2 tags, an id outside
  ///   0..586 or repeated, a non-positive or non-finite size, a non-finite centre.
  void validate() const;
};

/// The features of one target found in one image.
struct TargetDetection {
  Eigen::Matrix2Xd pixels;         ///< 2 x n, the features' pixels
  Eigen::Matrix3Xd target_points;  ///< 3 x n, their points in the target's frame (metres)
  std::vector<int> ids;            ///< n, each feature's id (row · columns + column)
  int columns = 0, rows = 0;       ///< the grid (0 x 0: a target without one)
  double spacing = 0;              ///< the grid's spacing (metres)
  /// The same features numbered as if the grid were turned by quarter · 90 deg about its centre (quarter
  /// 2 for any grid; 1 and 3 for a square one). \throws std::invalid_argument for another quarter.
  TargetDetection turned(int quarter) const;
};

/// The features two detections share, in the same order: what estimateTwoView and the planner take.
struct MatchedFeatures {
  Eigen::Matrix2Xd first, second;  ///< 2 x n pixels in the first and the second image
  Eigen::Matrix3Xd target_points;  ///< 3 x n
  std::vector<int> ids;
};

/// A grey image from a file (any format OpenCV reads; colour converted to grey).
/// \throws uvs::common::InputError "<file>: cannot be read as an image" for a missing or unreadable file.
vpImage<unsigned char> readGrayImage(const std::filesystem::path& file);

/// The chessboard in a grey image: every corner or a failure (not_found: the board is not seen whole;
/// invalid_input: an empty image). \throws std::invalid_argument for a bad target.
common::Result<TargetDetection> detectChessboard(const vpImage<unsigned char>& gray, const ChessboardTarget& target);

/// The dot grid in a grey image: every dot or a failure, as detectChessboard.
common::Result<TargetDetection> detectDotGrid(const vpImage<unsigned char>& gray, const DotGridTarget& target);

/// The tags of `board` found in a grey image (vpDetectorAprilTag through AprilTagCorners, by id): each found
/// tag's four corners, corner c (0 top-left, 1 top-right, 2 bottom-right, 3 bottom-left as printed) with id
/// 4 · tag id + c and target point (centre_x ∓ size/2, centre_y ∓ size/2, 0). No grid (columns = rows = 0):
/// two views match by matchById as they are. Fails (not_found) when fewer than two of the board's tags are
/// found, (invalid_input) for an empty image. \throws std::invalid_argument for a bad board.
common::Result<TargetDetection> detectAprilTags(const vpImage<unsigned char>& gray, const AprilTagBoard& board);

/// `other` numbered like `reference`, two views of the same grid target: of its numberings (as detected and
/// turned by 180 deg; a square grid also by ±90 deg), the one whose resected target pose (OpenCV's planar
/// IPPE on the camera's virtual plane) is nearest in rotation to the reference's. The grid's symmetry makes
/// every numbering fit the images equally well; this one assumes the camera turned by less than 90 deg about
/// the target's normal between the views (for a square grid, less than 45 deg), whatever the grids' direction
/// in the images (the image rule alone may number two views differently when a grid's rows run near the
/// image's vertical). Fails (outside_domain) when a feature does not lift in front of the camera, (degenerate)
/// when a resection fails; invalid_input for detections of different grids. `other_camera`: the camera of
/// `other` when it is another one (a stereo rig's second camera); null: the same camera.
common::Result<TargetDetection> numberedLike(const camera::CentralCamera& camera, const TargetDetection& reference,
                                             const TargetDetection& other,
                                             const camera::CentralCamera* other_camera = nullptr);

/// The features of two detections with the same id, in increasing id order. Fails (not_found) when fewer
/// than min_common are shared, or (invalid_input) when the two give one id different target points.
common::Result<MatchedFeatures> matchById(const TargetDetection& first, const TargetDetection& second,
                                          int min_common = 4);

}  // namespace uvs::imaging
