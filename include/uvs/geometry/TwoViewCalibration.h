#pragma once
/// \file TwoViewCalibration.h
/// The camera's pinhole part estimated with the relative pose from two views, under the user's calibration as
/// a prior: what the certificate needs when the calibration is itself an estimate (Shen, Chesi, Hung's K̃,
/// eq. 33, is one).
///
/// Unknowns: the intrinsics q = (fx, fy, cx, cy) of the camera's model (its shape parameters, ξ, the
/// distortion, held), the relative pose (R = c0Rc1, d unit) and the points, as in TwoViewBundleAdjustment.h.
/// The cost is the two-view bundle adjustment's ½ Σ |W r|² on the bearings lifted with q, plus the prior
/// ½ |(q − q̃) / σ|² of the calibration the user has (q̃, σ: IntrinsicsPrior). Minimised by Gauss-Newton on q
/// with the pose and the points profiled out: at each q the bundle adjustment is solved, and the step is
///   δq = −(I_data + P)⁻¹ (g + P (q − q̃)),   P = diag(σ⁻²),
/// with the data's information about q and its gradient reduced by the pose and points (the Schur
/// complement of the Gauss-Newton matrix of J = [J_x J_q]):
///   I_data = J_qᵀ J_q − J_qᵀ J_x (J_xᵀ J_x)⁻¹ J_xᵀ J_q,   g = J_qᵀ r − J_qᵀ J_x (J_xᵀ J_x)⁻¹ J_xᵀ r.
/// The residual's sensitivity to q is the pixel's, whitened: a tangent residual is r = W Bᵀ u with
/// W = (Bᵀ ds/dp)⁻¹ / σ_px, and the observed bearing s moves with q as ds = −(ds/dp)(dp/dq) dq at a fixed ray,
/// so d r / d q = (dp/dq) / σ_px, with dp/dq = CentralCamera::intrinsicsJacobian (first order in the residual,
/// as Gauss-Newton is). The posterior covariance of q is (I_data + P)⁻¹ at the solution.
///
/// Two views determine little of a camera's pinhole part (for a perspective camera, at most two of its four
/// parameters; a wide-angle view more): the prior carries the rest, and I_data says what the images added.

#include <Eigen/Core>

#include "uvs/camera/CentralCamera.h"
#include "uvs/common/Status.h"
#include "uvs/geometry/TwoViewBundleAdjustment.h"

namespace uvs::geometry {

/// The calibration the user has, as a prior: the intrinsics (fx, fy, cx, cy; px) and their 1-sigma errors.
struct IntrinsicsPrior {
  Eigen::Vector4d mean = Eigen::Vector4d::Zero();
  Eigen::Vector4d sigma = Eigen::Vector4d::Zero();  ///< >= 0; 0 holds that intrinsic at its mean
  /// The camera's own intrinsics with sigmas focal_sigma_rel × (fx, fy) and principal_sigma_px.
  static IntrinsicsPrior of(const camera::CentralCamera& camera, double focal_sigma_rel, double principal_sigma_px);
  /// \throws std::invalid_argument naming the field: a non-finite value, a focal length <= 0, a sigma < 0.
  void validate() const;
};

struct TwoViewCalibrationOptions {
  int max_iterations = 10;   ///< Gauss-Newton steps on q (each one bundle adjustment)
  double tolerance = 1e-4;   ///< stop when every step is below this many of its prior sigmas
  TwoViewBundleOptions bundle;
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

struct TwoViewCalibration {
  common::Status status{common::StatusCode::not_converged, "not computed"};  ///< ok, or why not
  bool ok() const { return status.ok(); }
  Eigen::Vector4d intrinsics = Eigen::Vector4d::Zero();  ///< q̂, the maximum a posteriori (fx, fy, cx, cy)
  /// The posterior covariance of q̂ (the held intrinsics' rows and columns zero).
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
  /// What the two images alone say about q (the pose and points marginalised): I_data above.
  Eigen::Matrix4d data_information = Eigen::Matrix4d::Zero();
  double prior_cost = 0.0;  ///< ½ |(q̂ − q̃) / σ|² (the held intrinsics omitted)
  TwoViewBundleResult bundle;     ///< the bundle adjustment at q̂, with the pose's covariance given q̂
  BearingObservations bearings;   ///< the pixels lifted with q̂
  int iterations = 0;             ///< Gauss-Newton steps taken
  /// The squared Mahalanobis distance of the prior's mean from q̂ under the prior, 2 × prior_cost.
  double priorMahalanobis2() const { return 2.0 * prior_cost; }
};

/// Estimates q with the pose and the points from the matched pixels of two views of `camera` (its model; its
/// pinhole part replaced by q), starting from `start`, a bundle adjustment of the same pixels (its pose and
/// points; any q). A failed status: the pixels do not lift at the prior's mean (outside_domain), or the bundle
/// adjustment fails there (its status); a later step that fails is not taken.
/// \throws std::invalid_argument for sizes that disagree, sigma_px <= 0, or invalid prior or options.
TwoViewCalibration calibrateTwoView(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& pixels0,
                                    const Eigen::Matrix2Xd& pixels1, double sigma_px, const IntrinsicsPrior& prior,
                                    const TwoViewBundleResult& start, const TwoViewCalibrationOptions& options = {});

/// The whitened residuals' Jacobian with respect to q, J_q (4n x 4, the rows of lineariseTwoView):
/// (dp/dq) / sigma_px at each pixel, for `camera` with the intrinsics the bearings were lifted with.
Eigen::MatrixXd intrinsicsResidualJacobian(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& pixels0,
                                           const Eigen::Matrix2Xd& pixels1, double sigma_px);

}  // namespace uvs::geometry
