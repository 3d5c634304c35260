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

#include "uvs/common/Status.h"

#include <string>
#include <vector>

#include "uvs/camera/CameraModels.h"
#include "uvs/camera/CentralCamera.h"
#include "uvs/camera/UnifiedCamera.h"
#include "uvs/common/TangentBasis.h"
#include "uvs/geometry/TwoView.h"

namespace uvs::geometry {

/// A 3 x 2 orthonormal basis of the plane ⊥ s (s unit), the same for the same s (uvs/common/TangentBasis.h).
using uvs::common::tangentBasis;

struct BearingObservations {
  Eigen::Matrix3Xd s0, s1;                 ///< unit bearings, 3 x n each
  std::vector<Eigen::Matrix2d> W0, W1;     ///< square-root information of each tangent residual (identity if empty)
};

/// Bearings of pixels seen by two views of one camera model (any central camera: unified, with distortion,
/// Kannala-Brandt, Double Sphere, EUCM), each tangent residual's square-root information from isotropic pixel
/// noise of standard deviation sigma_px carried through the lifting (its analytic Jacobian,
/// CentralCamera::lift): W = (Bᵀ ds/dp)⁻¹ / sigma. The two-view bundle adjustment, its covariance and the
/// model adjustment then work on every model. A failed result (outside_domain) names a pixel the model
/// cannot lift. \throws std::invalid_argument for sizes that disagree or sigma_px <= 0.
common::Result<BearingObservations> bearingsFromPixels(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& p0,
                                                       const Eigen::Matrix2Xd& p1, double sigma_px);

struct TwoViewBundleOptions {
  int max_iterations = 100;
  bool compute_covariance = true;
  /// Points nearer than this (units of |d|) to camera 0 or 1, or behind either, make the result invalid.
  double min_range = 1e-3;
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

struct TwoViewBundleResult {
  common::Status status{common::StatusCode::not_converged, "not computed"};  ///< ok, or why there is no valid minimum (not_converged, invalid_input, degenerate)
  bool ok() const { return status.ok(); }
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

/// Two views of a known rigid object (the model: its points P_i in its own frame o, metric): the object's pose
/// in view 0, c0Mo = (Ro, to), and view 1's pose in view 0, c0Mc1 = (R, t), both metric, fitted to the bearings.
/// The points are the model moved, b_i = Ro P_i + to, seen at b_i and Rᵀ(b_i − t); the residuals and their
/// weights are those of refineTwoView. Against the free points of refineTwoView (5 + 3n unknowns), the model
/// leaves 12: where the object is known (a printed board, a CAD model), the pose is far better determined,
/// and a plane's two homography decompositions differ by the perspective the model predicts.
///
/// Covariance, 12 x 12, in the tangent space δ = (δθo, δto, δθ, δt): Ro = exp([δθo]×) R̂o, to = t̂o + δto,
/// R = exp([δθ]×) R̂, t = t̂ + δt (rotation vectors in view 0; metres), the inverse of the Gauss-Newton matrix.
struct ModelTwoViewResult {
  common::Status status{common::StatusCode::not_converged, "not computed"};  ///< ok, or why there is no valid minimum
  bool ok() const { return status.ok(); }
  Eigen::Matrix3d Ro = Eigen::Matrix3d::Identity();  ///< c0Ro
  Eigen::Vector3d to = Eigen::Vector3d::Zero();      ///< c0to (model units)
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();   ///< c0Rc1
  Eigen::Vector3d t = Eigen::Vector3d::UnitX();      ///< c0tc1: camera 1's centre in view 0 (model units)
  double initial_cost = 0, final_cost = 0;           ///< ½ Σ |W r|²
  int residuals = 0;                                 ///< 4 n
  bool covariance_ok = false;
  Eigen::Matrix<double, 12, 12> covariance = Eigen::Matrix<double, 12, 12>::Zero();  ///< (δθo, δto, δθ, δt)
  /// The model's points in view 0, Ro P + to.
  Eigen::Matrix3Xd pointsInView0(const Eigen::Matrix3Xd& model) const;
  /// The covariance of the relative pose as refineTwoView states it, (δθ, δd) with d = t/|t| and δd in
  /// tangentBasis(d) (first order), for reports and comparisons; zero without covariance_ok.
  Eigen::Matrix<double, 5, 5> relativePoseCovariance() const;
};

/// Refines the two poses from an initial guess (the model in its own frame, 3 x n, the same order as the
/// bearings). Fails (degenerate) when a point ends behind a camera or on its centre.
/// \throws std::invalid_argument on sizes that disagree.
ModelTwoViewResult refineTwoViewWithModel(const BearingObservations& obs, const Eigen::Matrix3Xd& model,
                                          const Eigen::Matrix3d& Ro0, const Eigen::Vector3d& to0,
                                          const Eigen::Matrix3d& R0, const Eigen::Vector3d& t0,
                                          const TwoViewBundleOptions& options = {});

/// The start of refineTwoViewWithModel from a free two-view reconstruction (d with |d| = 1, points in view
/// 0 in units of |d|): the similarity that best maps the model onto the points (Umeyama) gives c0Mo and the
/// metric scale of d. Fails (degenerate) when the points are degenerate for it (fewer than 3, or all on a line).
struct ModelPose {
  Eigen::Matrix3d Ro;  ///< the object's rotation in view 0 (c0Ro)
  Eigen::Vector3d to;  ///< and its position (m)
  Eigen::Vector3d t;   ///< the metric translation of view 1 (d times the scale)
};
common::Result<ModelPose> modelPoseFromReconstruction(const Eigen::Matrix3Xd& model, const Eigen::Vector3d& d,
                                                      const Eigen::Matrix3Xd& points);

/// A start of refineTwoViewWithModel that needs no two-view geometry: both poses of the object.
struct ModelPoseStart {
  Eigen::Matrix3d Ro, R;
  Eigen::Vector3d to, t;
};

/// Starts from each view's own resection of the model (OpenCV's solvePnPGeneric on the bearings more than
/// about 6 deg in front of the view's image plane: IPPE for a planar model, whose two solutions are both
/// returned, SQPnP otherwise), combined: c0Mo from view 0, c0Mc1 = c0Mo c1Moᵀ. For a plane, up to four
/// (each view's two-fold ambiguity). Empty when a view has fewer than 4 such bearings or the model is
/// degenerate.
std::vector<ModelPoseStart> modelResectionStarts(const BearingObservations& obs, const Eigen::Matrix3Xd& model);

/// The poses x̂ ⊞ δ in the covariance's tangent space (covariance and cost not carried).
ModelTwoViewResult retractModel(const ModelTwoViewResult& result, const Eigen::Matrix<double, 12, 1>& delta);

/// The problem of refineTwoView linearised at (R, d, points): the whitened residuals r (4n: point i's view-0
/// pair, then its view-1 pair) and their Jacobian J (4n x (5 + 3n)) in the covariance's tangent space (δθ, δd
/// in tangentBasis(d), then each point's 3 coordinates), so that ½|r|² is the cost and JᵀJ the Gauss-Newton
/// information. \throws std::invalid_argument on sizes that disagree.
struct TwoViewLinearisation {
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
};
TwoViewLinearisation lineariseTwoView(const BearingObservations& obs, const Eigen::Matrix3d& R, const Eigen::Vector3d& d,
                                      const Eigen::Matrix3Xd& points);

/// The pose x̂ ⊞ δ in the covariance's tangent space: R = exp([δθ]×) R̂, d = normalise(d̂ + basis(d̂) δd).
void retractPose(const TwoViewBundleResult& result, const Eigen::Matrix<double, 5, 1>& delta, Eigen::Matrix3d& R,
                 Eigen::Vector3d& d);

/// The cost ½ Σ |W r|² of the observations at a given pose (|d| = 1), the points re-optimised from points0
/// (written to `points`); infinity if that fails.
double costAtPose(const BearingObservations& obs, const Eigen::Matrix3d& R, const Eigen::Vector3d& d,
                  const Eigen::Matrix3Xd& points0, Eigen::Matrix3Xd& points);

/// The cost ½ Σ |W r|² of the observations at a given pose (|d| = 1) and points, none re-optimised.
double sceneCost(const BearingObservations& obs, const Eigen::Matrix3d& R, const Eigen::Vector3d& d,
                 const Eigen::Matrix3Xd& points);

/// The points (frame 0) kept in front of both cameras at the pose (R, d), |d| = 1. The tangent residual
/// vanishes at a bearing's antipode too, so a point re-optimised at a pose where its two rays diverge slides
/// through infinity to behind the cameras with a cost too small; in front of both, its best place is where
/// that constraint binds: at infinity, along the direction of least weighted residual in both views (with
/// equal weights about the bisector of its rays s0 and R s1), represented at `far` (baselines, > 0).
/// Returns how many points were moved.
int keepPointsInFront(const BearingObservations& obs, const Eigen::Matrix3d& R, const Eigen::Vector3d& d,
                      Eigen::Matrix3Xd& points, double far = 1e4);

/// A relative pose and scene the data allow: the bound of a profile along one principal direction.
struct PoseBound {
  Eigen::Matrix3d R;
  Eigen::Vector3d d;
  Eigen::Matrix3Xd points;  ///< re-optimised for this pose
  double cost_increase = 0; ///< over the minimum's cost
  int direction = 0;        ///< 0-based principal direction of the covariance (descending variance)
  int sign = 1;
};

/// The tuning of profileValley.
struct ValleyOptions {
  int directions = 2;        ///< the weakest principal directions walked (1 to 5)
  double step_sigmas = 1.5;  ///< step along a direction, in its own sigmas (> 0)
  int max_steps = 12;        ///< steps per direction and sign (>= 1)
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// The valley of the cost along the weakest principal directions: for each of the first `directions` principal
/// directions v_k (largest variance first) and each sign, the pose is moved along v_k in steps of
/// step_sigmas sqrt(λ_k) while the other four pose dofs and the points are re-optimised (the profile of the
/// cost), until the cost has risen by `delta_cost` (at most max_steps steps). Every pose visited is returned:
/// with a small, far scene the valley is long and curved, and the truth can lie tens of degrees from the
/// minimum with a cost rise below the confidence threshold, where the straight bounds never reach.
std::vector<PoseBound> profileValley(const BearingObservations& obs, const TwoViewBundleResult& result,
                                     double delta_cost, const ValleyOptions& options = {});

/// The point b (frame 0) closest to both rays s0 (from 0) and R s1 (from d): the midpoint of the common
/// perpendicular. Fails (degenerate) when the rays are parallel or the point is behind a camera.
common::Result<Eigen::Vector3d> triangulateBearings(const Eigen::Vector3d& s0, const Eigen::Vector3d& s1,
                                                    const Eigen::Matrix3d& R, const Eigen::Vector3d& d);

/// The epipolar eigenvalue cost of a rotation (Kneip and Lynen, "Direct optimization of frame-to-frame
/// rotation", ICCV 2013): with a_i = s0_i x R s1_i, every translation d satisfies a_iᵀ d = 0 without noise,
/// so lambda_min(Σ a_i a_iᵀ) measures how well R alone explains the bearings, and its eigenvector is the
/// best d for that R (up to sign). `d` receives it, signed so that more points triangulate in front of both
/// views.
double epipolarEigenCost(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1, const Eigen::Matrix3d& R,
                         Eigen::Vector3d& d);

/// The tuning of rotationSearchStarts.
struct RotationSearchOptions {
  int samples = 1024;           ///< rotations of the fixed quasi-uniform set (>= 1)
  int keep = 2;                 ///< starts returned at most (>= 0)
  double separation_deg = 20.0; ///< distinct starts are at least this far apart, and from the known ones
  double competitive = 3.0;     ///< a start's cost is at most this times the best known one's (> 0)
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// Starts for the bundle adjustment from a global search over rotations: the eigenvalue cost on a fixed
/// quasi-uniform set of `samples` rotations (the same set every call), the best distinct ones polished by a
/// pattern search, and of those the best `keep` that are at least `separation_deg` from each other and from
/// `known`, with a cost at most `competitive` x the best of `known` (each with its best d), in increasing
/// cost. The search does not depend on the minimal solver's luck with noisy points: it finds the basin of
/// the truth when RANSAC's candidates all lie in another one.
std::vector<RelativePose> rotationSearchStarts(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1,
                                               const std::vector<Eigen::Matrix3d>& known,
                                               const RotationSearchOptions& options = {});

}  // namespace uvs::geometry
