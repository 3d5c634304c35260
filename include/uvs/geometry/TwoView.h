#pragma once
/// \file TwoView.h
/// Relative pose and reconstruction from two perspective views, as the seed
/// paper does on the virtual plane (Shen, Chesi, Hung, eq. 9).
///
/// Inputs are normalised perspective coordinates m = (X/Z, Y/Z) of the same
/// points in view 0 and view 1 (e.g. unified pixels re-projected onto the
/// virtual plane). Output, in the paper's convention: R = c0Rc1 (orientation
/// of camera 1 in frame 0) and d = centre of camera 1 in frame 0, so that
/// a point b in frame 0 is seen at Rᵀ(b - d) in view 1. d has unit norm: two
/// views fix the scene only up to scale.

#include <Eigen/Core>

#include <string>
#include <vector>

#include "uvs/common/Status.h"

namespace uvs::geometry {

/// Which linear route estimateRelativePose takes.
enum class PoseMethod {
  automatic,   ///< the homography when one transfers every point within planar_threshold_px, else essential
  essential,   ///< essential-matrix RANSAC (5-point) and a least-squares refit on its inliers
  homography,  ///< the homography's decomposition (a planar scene)
};
const char* toString(PoseMethod method);

/// Where a relative pose came from.
enum class PoseSource { essential, homography, rotation_search };
const char* toString(PoseSource source);

struct TwoViewOptions {
  PoseMethod method = PoseMethod::automatic;
  /// automatic: the scene is taken as planar when one homography transfers
  /// every point to within this RMS distance (pixels, with `focal_px`).
  double planar_threshold_px = 4.0;
  double focal_px = 400.0;          ///< converts normalised residuals to pixels
  double ransac_threshold_px = 3.0; ///< inlier threshold of the essential-matrix RANSAC
  /// A plane seen in two views has two valid decompositions (Malis-Vargas):
  /// of those that put every point in front of both cameras, the one whose
  /// plane normal (view 0, pointing away from the camera) is closest to this
  /// prior is kept. Default: a plane facing camera 0.
  Eigen::Vector3d plane_normal_prior = Eigen::Vector3d::UnitZ();
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

struct RelativePose {
  Eigen::Matrix3d R;
  Eigen::Vector3d d;                 ///< unit norm
  PoseSource source = PoseSource::essential;
  double homography_rms_px = 0.0;    ///< RMS transfer error of the least-squares homography
  int inliers = 0;
};

/// Relative pose from n >= 5 (essential; 8 or more recommended) or n >= 4
/// (homography) correspondences. A failed result says why: invalid_input (too few points, sizes that
/// disagree, non-finite values) or degenerate (all points collinear in an image, no solution with the points
/// in front of both cameras). \throws std::invalid_argument for invalid options.
common::Result<RelativePose> estimateRelativePose(const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1,
                                                  const TwoViewOptions& options = {});

/// Every pose the essential-matrix route proposes, as starts for a nonlinear refinement: each solution of
/// OpenCV's 5-point RANSAC (findEssentialMat may return several), decomposed with the points in front
/// (recoverPose), and the linear refit on the inliers. Empty when none puts 5 points in front.
std::vector<RelativePose> essentialCandidates(const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1,
                                              const TwoViewOptions& options = {});

/// One decomposition of the homography of two views of a plane (Malis-Vargas; OpenCV's decomposeHomographyMat),
/// as a relative pose in this file's convention, with its plane normal in view 0 (unit, as OpenCV gives it:
/// n ᵀ X = dist for the plane's points X, dist > 0 when the plane is in front of camera 0) and how many
/// points it puts in front of both cameras.
struct PlaneDecomposition {
  RelativePose pose;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  int in_front = 0;
  /// RMS transfer error of the homography as the angle between H m0 and m1 (rad; the same for all): unlike
  /// the virtual plane's coordinates it stays bounded off the axis (a wide-angle view's corners).
  double transfer_rms = 0.0;
};

/// Every decomposition with a baseline (a pure rotation has none) of the least-squares homography, whatever
/// its visibility: two of the four put a plane in front of camera 0, and with noise either, both or neither
/// may put every point in front of both cameras. Empty for fewer than 4 points or no homography.
std::vector<PlaneDecomposition> homographyDecompositions(const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1);

// --- From unit bearings: every direction a central camera sees, beyond 90 deg from its axis included --------
// The same linear step with the points as unit bearings s (3 x n, camera frame; from CentralCamera::lift)
// instead of virtual-plane coordinates, which exist only for points in front of the image plane (Z > 0): the
// plane's homography by the DLT of s1 × H s0 = 0, decomposed as above, and the essential matrix E = [d]× R
// (s0ᵀ E s1 = 0) by the linear 8-point method on the bearings, "in front" meaning a positive range along both
// rays (triangulateBearings), not Z > 0. No RANSAC: matched target features (ids, grid indices) are assumed;
// the bundle adjustment (TwoViewBundleAdjustment.h) refines the result on the sphere.

/// Relative pose from unit bearings, as estimateRelativePose: planar when the homography transfers every
/// bearing within planar_threshold_px (its RMS angle times focal_px), else the essential matrix (n >= 8;
/// fewer: degenerate, for a caller to start a rotation search instead). invalid_input for sizes that disagree,
/// non-finite or non-unit bearings, n < 4; degenerate for collinear points or no solution with every point
/// (planar) or at least 5 (essential) in front.
common::Result<RelativePose> estimateRelativePoseFromBearings(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1,
                                                              const TwoViewOptions& options = {});

/// homographyDecompositions from unit bearings (in_front counted along the rays). Empty for fewer than 4
/// points, invalid bearings or no homography.
std::vector<PlaneDecomposition> homographyDecompositionsFromBearings(const Eigen::Matrix3Xd& s0,
                                                                     const Eigen::Matrix3Xd& s1);

/// The essential matrix's decompositions from unit bearings that put at least 5 points in front, most first.
/// Empty for fewer than 8 points or invalid bearings.
std::vector<RelativePose> essentialCandidatesFromBearings(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1);

/// Linear least-squares triangulation of eq. 9: b_i with m0_i ∝ b_i and
/// m1_i ∝ Rᵀ(b_i - d) (cross-product form, 4 equations, 3 unknowns).
Eigen::Matrix3Xd triangulate(const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1, const Eigen::Matrix3d& R,
                             const Eigen::Vector3d& d);

}  // namespace uvs::geometry
