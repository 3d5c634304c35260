#pragma once
/// \file TwoViewBundleAdjustment.h
/// Two-view bundle adjustment on the unit sphere, and the covariance of the relative pose.
///
/// Observations are unit bearings s0_i, s1_i (a lifted unified pixel: any field of view, also beyond 90 deg).
/// Unknowns: R = c0Rc1 (orientation of camera 1 in frame 0), d = centre of camera 1 in frame 0 with |d| = 1
/// (two views fix the scene only up to scale), and the points b_i in frame 0, seen at b_i and Rᵀ(b_i − d).
/// Residuals: the predicted bearing's components in the tangent plane of the observed one,
/// r = B(s)ᵀ X/|X| (B(s): 3 x 2 orthonormal, ⊥ s), whitened by the observation's own 2 x 2 square-root
/// information W (from the pixel noise through the lifting Jacobian), so that the cost is
/// ½ Σ |W r|² and the inverse of the Gauss-Newton matrix is the covariance.
///
/// Pose covariance, 5 x 5, in the tangent space: δθ (rotation vector, R = exp([δθ]×) R̂) and δd (the two
/// coordinates of d in basis(d), d = normalise(d̂ + basis δd)); its square roots are the 1-sigma errors.

#include <Eigen/Core>

#include <string>
#include <vector>

namespace uvs::geometry {

/// A 3 x 2 orthonormal basis of the plane ⊥ s (s unit), the same for the same s.
Eigen::Matrix<double, 3, 2> tangentBasis(const Eigen::Vector3d& s);

struct BearingObservations {
  Eigen::Matrix3Xd s0, s1;                 ///< unit bearings, 3 x n each
  std::vector<Eigen::Matrix2d> W0, W1;     ///< square-root information of each tangent residual (identity if empty)
};

struct TwoViewBundleOptions {
  int max_iterations = 100;
  bool compute_covariance = true;
  /// Points nearer than this (units of |d|) to camera 0 or 1, or behind either, make the result invalid.
  double min_range = 1e-3;
};

struct TwoViewBundleResult {
  bool ok = false;
  std::string failure;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d d = Eigen::Vector3d::UnitX();
  Eigen::Matrix3Xd points;                 ///< frame 0, units of |d|
  double initial_cost = 0, final_cost = 0; ///< ½ Σ |W r|²
  int residuals = 0;                       ///< 4 n
  bool covariance_ok = false;
  Eigen::Matrix<double, 5, 5> covariance = Eigen::Matrix<double, 5, 5>::Zero();  ///< (δθ, δd)
  Eigen::Matrix<double, 3, 2> d_basis = Eigen::Matrix<double, 3, 2>::Zero();    ///< basis(d) of δd
  /// The 1-sigma rotation error bound (rad): sqrt of the largest eigenvalue of the 3 x 3 rotation block.
  double rotationSigma() const;
  /// The 1-sigma translation-direction error bound (rad).
  double directionSigma() const;
};

/// Refines (R, d, points) from an initial guess (R0, d0 with |d0| = 1, points0 in frame 0). The observations
/// need not all be in front of the cameras' image planes (fisheye), only in front of the cameras' centres
/// along their bearings. \throws std::invalid_argument on sizes that disagree.
TwoViewBundleResult refineTwoView(const BearingObservations& obs, const Eigen::Matrix3d& R0, const Eigen::Vector3d& d0,
                                  const Eigen::Matrix3Xd& points0, const TwoViewBundleOptions& options = {});

/// The point b (frame 0) closest to both rays s0 (from 0) and R s1 (from d): the midpoint of the common
/// perpendicular. False when the rays are parallel or the point is behind a camera.
bool triangulateBearings(const Eigen::Vector3d& s0, const Eigen::Vector3d& s1, const Eigen::Matrix3d& R,
                         const Eigen::Vector3d& d, Eigen::Vector3d& b);

}  // namespace uvs::geometry
