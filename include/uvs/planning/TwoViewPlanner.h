#pragma once
/// \file TwoViewPlanner.h
/// The main job as one library call (Shen, Chesi, Hung, CCA 2010, §III-IV): two measured images of the same
/// points in, a certified camera path and its planned image trajectory out, or a decline that says why.
///
/// Only what a real set-up has goes in: the matched pixels of the current and of the goal image (column i is
/// point i in both), the estimated camera, where the metric scale comes from, the obstacles and the
/// constraints. No ground truth enters; the steps are
/// 1. lift the pixels to the unit sphere with the estimated camera and re-project them onto the virtual plane
///    (eq. 6-8);
/// 2. relative pose on the virtual plane (essential-matrix RANSAC, or the homography for a planar scene);
/// 3. the two-view bundle adjustment on the sphere from every candidate pose (RANSAC's, the linear refits and
///    a global rotation search), the lowest cost kept, with its 5-dof covariance and the rival minima the data
///    cannot rule out;
/// 4. the metric scale (the robot's measured motion, a known object, or none) and the planning problem, with
///    the noise terms of eq. 13;
/// 5. the max-min path (Planner.h); then, under the estimate's uncertainty, the plan is certified for every
///    truth the joint uncertainty region of pose, scale and intrinsics allows (each margin's linearised worst
///    case over the region and the margin at that worst point, the rival minima, the cost valley);
///    while it is not safe, planned again with the failing obstacle grown; still unsafe: declined.
///
/// Frames and units: c0 is the current camera (where the first image was taken); R = c0Rc1 and d (the centre
/// of the goal camera in c0) as in TwoView.h; obstacles in c0, in metres (in units of |d| when the scale
/// source is none). The camera twist convention of the tracker is ViSP's (servo/IbvsLaw.h).
///
/// \code
/// uvs::planning::TwoViewPlanConstraints constraints;
/// constraints.obstacles.push_back({Eigen::Vector3d(-0.11, 0.0, 0.30), 0.05});
/// uvs::planning::TwoViewPlannerOptions options;
/// options.pixel_sigma_px = 0.58;
/// const uvs::planning::TwoViewPlan plan = uvs::planning::planFromImages(
///     camera, pixels_now, pixels_goal, uvs::planning::ScaleSource::robotMotion(0.62, 0.02), constraints, options);
/// if (!plan.planned()) return fail(plan.status.message);   // declined, infeasible, or no estimate
/// const uvs::planning::PlannedImageReference reference = plan.reference(10.0);   // what IBVS tracks
/// \endcode

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "uvs/camera/UnifiedCamera.h"
#include "uvs/common/Statistics.h"
#include "uvs/common/Status.h"
#include "uvs/geometry/TwoView.h"
#include "uvs/geometry/TwoViewBundleAdjustment.h"
#include "uvs/geometry/TwoViewCalibration.h"
#include "uvs/planning/PlannedTrajectory.h"
#include "uvs/planning/Planner.h"
#include "uvs/planning/RobustCertificate.h"

namespace uvs::planning {

/// Where the metric scale of the two-view reconstruction comes from (two views fix it only up to |d|).
struct ScaleSource {
  enum class Kind {
    none,          ///< no scale: the plan is in units of |d|, and so must the obstacles be
    robot_motion,  ///< |d| measured by the robot between the two views (it took the goal image there)
    known_object,  ///< the points' geometry is known: the reconstruction is scaled to the model's RMS spread
  };
  Kind kind = Kind::none;
  double baseline_m = 0.0;         ///< robot_motion: the measured |d| (m), > 0
  double relative_error = 0.0;     ///< robot_motion: bound e of its relative error (uniform in ±e), in [0, 1)
  Eigen::Matrix3Xd object_points;  ///< known_object: the points in any metric frame, same order as the pixels

  static ScaleSource none() { return {}; }
  static ScaleSource robotMotion(double baseline_m, double relative_error = 0.0);
  static ScaleSource knownObject(Eigen::Matrix3Xd points);
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};
const char* toString(ScaleSource::Kind kind);

/// What the path must respect besides visibility.
struct TwoViewPlanConstraints {
  std::vector<Obstacle> obstacles;  ///< spheres in c0 (metres; units of |d| without a scale)
  std::optional<DeadZone> dead_zone;  ///< a catadioptric blind spot in the image
  double image_margin_px = 5.0;     ///< the planned pixels stay this far inside the image
  double min_depth = 0.0;           ///< every point's depth stays above this (planning units)
  /// The feature images stay apart along the path, so that a detector keeps telling them apart: every pair's
  /// discs keep this gap (px; 0: no separation constraint). See Planner.h, "Separation".
  double min_separation_px = 0.0;
  /// Each feature's image radius in the current (first) image, px (e.g. a blob's sqrt(area / pi)); one per
  /// point, or empty for features of no size. The planner turns it into the feature's radius with the
  /// reconstructed depth, and follows its image radius along the path.
  std::vector<double> feature_radius_px;
  /// A pair whose discs the measured images show closer than min_separation_px (the detector told them
  /// apart there, or the images would not have been measured) keeps along the path the smaller of its two
  /// measured gaps less 0.5 px, instead of declining a plan whose own ends break the constraint: the path is
  /// then no harder to track than the images the user gave (PlanningProblem::pair_separation_px). False: every
  /// pair keeps min_separation_px, and such ends make the problem infeasible.
  bool separation_from_images = true;
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// Planning under the estimate's uncertainty: the certificate and the decision to decline.
struct UncertaintyOptions {
  bool enabled = true;             ///< false: the nominal plan is kept without the check
  /// The confidence, as the two-sided level of a c-sigma bound, p = erf(c / sqrt 2): the region is the joint
  /// k-dof ellipsoid at p (radius sqrt(χ²_k(p))), the rivals and the valley reach a cost rise of ½χ²₅(p).
  double confidence_sigma = 3.0;
  int rounds = 3;                  ///< re-plans with the failing obstacle grown, before declining (>= 0)
  /// The clearance every hypothesis must keep (planning units: metres with a scale), which covers the gaps
  /// between the sampled hypotheses and w, and the step by which a failing obstacle is grown.
  double clearance_margin = 0.01;
  /// The calibration's uncertainty, the prior of the camera's pinhole part: 1-sigma relative error of fx, fy
  /// and error of cx, cy (px) of the camera given (0: that part exact). It must describe the calibration
  /// honestly: the region holds the truth at the stated confidence only if the camera's error is a draw
  /// from it (the paper's K̃, eq. 33, is 3 % and 5 px off).
  double focal_sigma_rel = 0.01;
  double principal_sigma_px = 2.0;
  /// The intrinsics estimated with the pose under that prior (geometry/TwoViewCalibration.h): the estimate's
  /// camera, its region and the goodness of fit then carry the calibration jointly with the pose. False: held
  /// at the camera's, their prior alone in the region. (Not with the model bundle adjustment of a known object,
  /// whose intrinsics stay held.)
  bool estimate_intrinsics = true;
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

struct TwoViewPlannerOptions {
  /// The linear step (method, planar threshold, RANSAC threshold, plane prior); its focal_px is taken from
  /// the camera.
  geometry::TwoViewOptions two_view;
  /// The two-view bundle adjustment on the sphere after the linear estimate (its covariance is the
  /// uncertainty the certificate needs); false: the linear estimate alone, and no certificate.
  bool bundle_adjustment = true;
  /// The plane's normal is known to be two_view.plane_normal_prior: for a planar scene, of the minima the
  /// data allow, the one whose normal is nearest it is kept and the others removed. False (the default):
  /// the prior only orders the linear route's choice, and every decomposition the data and visibility allow
  /// is kept as a hypothesis the plan must be safe for.
  bool plane_normal_known = false;
  /// With a known object (ScaleSource::known_object): refine with the object's geometry, the model bundle
  /// adjustment of geometry::refineTwoViewWithModel (the object's pose in c0 and the goal camera's, 12 dofs,
  /// started from every free minimum), whose minima, covariance and region replace the free points'. False:
  /// the object only scales the free reconstruction.
  bool model_adjustment = true;
  /// Standard deviation of the pixel noise that weights the bearings (px, > 0); with noise-free pixels any
  /// value only scales the cost.
  double pixel_sigma_px = 0.5;
  PlannerOptions planner;
  UncertaintyOptions uncertainty;
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// The camera's pinhole part as the estimate has it (UncertaintyOptions::estimate_intrinsics).
struct CalibrationEstimate {
  geometry::IntrinsicsPrior prior;          ///< the camera given, with the stated sigmas
  Eigen::Vector4d intrinsics = Eigen::Vector4d::Zero();      ///< fx, fy, cx, cy estimated (the problem's camera has them)
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();      ///< their posterior covariance
  Eigen::Matrix4d data_information = Eigen::Matrix4d::Zero();  ///< what the two images alone say of them
  /// The squared Mahalanobis distance of the given camera from the estimate under the prior: ½ of it enters
  /// the goodness of fit.
  double prior_mahalanobis2 = 0.0;
  int iterations = 0;
};

/// Steps 1-4: the relative pose, the scene and the planning problem (without the constraints).
struct TwoViewEstimate {
  common::Status status;                     ///< ok, or why the two images give no estimate
  geometry::RelativePose linear;             ///< the linear estimate (virtual plane), before the refinement
  geometry::RelativePose pose;               ///< the final estimate: R = c0Rc1, d unit (refined if asked)
  geometry::BearingObservations bearings;    ///< the lifted bearings the refinement used, with their weights
  geometry::TwoViewBundleResult bundle;      ///< the bundle adjustment, with the pose covariance
  /// Other minima as plausible as the best (cost within ½χ²₅(p) of it: the likelihood-ratio test at the
  /// stated confidence), each with its own covariance: for a plane, the other decomposition when the data
  /// and visibility allow it. The certificate covers each one's region as it covers the best's.
  std::vector<geometry::TwoViewBundleResult> rival_minima;
  /// The scene is taken as planar: one homography transfers every point within two_view.planar_threshold_px
  /// (as an angle times the focal length), or the refined points lie on a plane (RMS distance under 1 % of
  /// their median range). Every decomposition of the homography that puts every point in front starts the
  /// bundle adjustment in any case; for a planar scene, or when the linear route failed, every one with a
  /// point in front does.
  bool planar = false;
  /// For a planar scene, the plane normal (view 0, unit, away from camera 0) of the best minimum and of each
  /// rival, fitted to their points: the two-fold ambiguity, in words and angles.
  std::vector<Eigen::Vector3d> plane_normals;
  /// Why each other minimum or start was not kept: its cost above the best's beyond the test, no point in
  /// front, the stated plane normal (TwoViewPlannerOptions::plane_normal_known).
  std::vector<std::string> removed;
  /// The model bundle adjustment (TwoViewPlannerOptions::model_adjustment with a known object): the best fit,
  /// and one per rival minimum (model_rivals[k] is rival_minima[k]). `bundle` and `rival_minima` then
  /// summarise them as the free adjustment states its results (R, d, points in units of |d|, the relative
  /// pose's 5 x 5 covariance); the region, the rivals' test and the scenes come from the 12-dof fits.
  std::optional<geometry::ModelTwoViewResult> model;
  std::vector<geometry::ModelTwoViewResult> model_rivals;
  /// The intrinsics estimated with the pose (UncertaintyOptions::estimate_intrinsics); nullopt: held at the
  /// camera's (not asked, no prior, the model bundle adjustment, or the estimation failed: `removed` says why).
  std::optional<CalibrationEstimate> calibration;
  /// Metres per unit of |d| from the scale source (1 for none): the reconstruction was multiplied by it.
  double scale = 1.0;
  ScaleSource scale_source;                  ///< the inputs, kept for the hypotheses (scale, intrinsics)
  Eigen::Matrix2Xd pixels_now, pixels_goal;
  /// The planning problem of the estimate: camera, reconstructed points, goal, noise terms, scales; the
  /// constraints are added by planFromEstimate (problemOf).
  PlanningProblem problem;
  /// An estimate of the camera `camera` (the planner's), not made yet.
  explicit TwoViewEstimate(camera::AnyCamera camera) : problem(std::move(camera)) {}
  bool ok() const { return status.ok(); }
};

/// The decision.
struct TwoViewPlan {
  /// ok: planned and certified; declined: no plan is safe under the uncertainty (the message names the
  /// hypothesis and the margin); infeasible: no path satisfies the constraints even for the estimate; other
  /// codes: no estimate (the estimate's status).
  common::Status status;
  TwoViewEstimate estimate;
  PlanningProblem problem;  ///< the estimate's problem with the constraints
  PlanResult plan;          ///< the path and its nominal certificate (the replanned one if obstacles grew)
  std::string uncertainty;  ///< the estimate's uncertainty at the stated confidence, in words (empty: unchecked)
  std::vector<SceneHypothesis> hypotheses;  ///< the truths the certificate checked (first: the estimate)
  RobustMargin certificate;                 ///< the plan's margins under them
  int replans = 0;                          ///< re-plans with grown obstacles before it was safe (or declined)
  int region_dimensions = 0;                ///< k: pose (5), scale (1, robot motion), intrinsics (4)
  double region_radius = 0.0;               ///< c = sqrt(χ²_k(p)) of the joint region the certificate covers
  /// What the controller takes a planning unit to be, in metres (1: the plan is metric, or no scale).
  double metres_per_unit = 1.0;

  /// A plan of the camera `camera` (the planner's), not made yet.
  explicit TwoViewPlan(const camera::AnyCamera& camera) : estimate(camera), problem(camera) {}
  bool planned() const { return status.ok(); }
  bool declined() const { return status.code == common::StatusCode::declined; }
  /// The camera the plan was made with, and the one its controller should use: the given one, with its
  /// intrinsics as the estimate has them (estimate.calibration).
  const camera::CentralCamera& camera() const { return *problem.camera; }
  /// The estimate exists (planned, declined or infeasible).
  bool estimated() const { return estimate.ok(); }
  /// The planned image trajectory as the reference an IBVS controller tracks, over duration_s > 0 (quintic
  /// time law). It refers to this plan's problem and path: the plan must outlive it.
  PlannedImageReference reference(double duration_s) const&;
  PlannedImageReference reference(double duration_s) const&& = delete;
};

/// Steps 1-4. Never throws for geometry the images do not determine (a failed status says why).
/// \throws std::invalid_argument for sizes that disagree, fewer than 4 points, or invalid options.
TwoViewEstimate estimateTwoView(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& pixels_now,
                                const Eigen::Matrix2Xd& pixels_goal, const ScaleSource& scale,
                                const TwoViewPlannerOptions& options = {});

/// The estimate's planning problem with the constraints.
PlanningProblem problemOf(const TwoViewEstimate& estimate, const TwoViewPlanConstraints& constraints);

/// Step 5 on an estimate (its status must be ok).
TwoViewPlan planFromEstimate(TwoViewEstimate estimate, const TwoViewPlanConstraints& constraints,
                             const TwoViewPlannerOptions& options = {});

/// Steps 1-5: see the file comment.
TwoViewPlan planFromImages(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& pixels_now,
                           const Eigen::Matrix2Xd& pixels_goal, const ScaleSource& scale,
                           const TwoViewPlanConstraints& constraints, const TwoViewPlannerOptions& options = {});

/// The nonlinear hypotheses of the truth that planFromEstimate certifies against in the estimate's region,
/// before the worst-case points it adds per path (exposed for reports and tests): the estimate itself; ±1
/// sigma along each whitened dimension of the joint region (pose, scale, intrinsics: the central differences
/// of the linearisation); the rival minima without a covariance (each one with a covariance is certified
/// over its own region, rivalEstimate); and the cost valley along the two weakest pose directions.
std::vector<SceneHypothesis> hypothesesOf(const TwoViewEstimate& estimate, const TwoViewPlannerOptions& options);

/// The dimension k of the estimate's joint uncertainty region: the pose (5; 12 for the model bundle adjustment:
/// the object's pose and the goal's), the scale (1, with a robot motion of nonzero error), the intrinsics (4,
/// with a calibration uncertainty).
int regionDimensionsOf(const TwoViewEstimate& estimate, const TwoViewPlannerOptions& options);
/// The scene at the whitened point z of that region (the certificate's own construction): z(0..4) (z(0..11)
/// for the model) along the pose covariance's principal axes in units of their sigmas, then the scale, then
/// px, py, u0, v0; the intrinsics moved (pixels lifted again, bundle adjustment redone), the pose moved from
/// there, the points re-fitted to that pose (the model: moved with the object), the scale applied. The region at the stated confidence is |z| <= region_radius.
/// nullopt when the data cannot be fitted there. For a Monte Carlo of one's own over the region.
/// \throws std::invalid_argument without the bundle adjustment's covariance or for z of another size.
std::optional<SceneHypothesis> sceneInRegion(const TwoViewEstimate& estimate, const TwoViewPlannerOptions& options,
                                             const Eigen::VectorXd& z);

/// What a simulation knows of the truth, to place it in the estimate's region: the goal camera's pose in c0
/// (R = c0Rc1, d its centre, planning units: metres with a scale) and the camera's true intrinsics (fx, fy,
/// cx, cy).
struct TrueGeometry {
  Eigen::Matrix3d R_goal = Eigen::Matrix3d::Identity();
  Eigen::Vector3d d_goal = Eigen::Vector3d::Zero();
  Eigen::Vector4d intrinsics = Eigen::Vector4d::Zero();
};
/// The whitened point z of the estimate's region (sceneInRegion's coordinates) whose pose, scale and
/// intrinsics are the truth's: the intrinsics' coordinates from their covariance, the bundle adjustment redone
/// at the true intrinsics, the pose's coordinates of the truth from there, the scale's from |d|. The truth lies
/// in the region when |z| <= region_radius; each z(j) is a normalised error (a standard normal when the
/// region is right). nullopt for the model bundle adjustment (its object pose is not given) or when the data
/// cannot be fitted at the true intrinsics. For coverage studies.
/// \throws std::invalid_argument without the bundle adjustment's covariance.
std::optional<Eigen::VectorXd> regionCoordinatesOf(const TwoViewEstimate& estimate, const TwoViewPlannerOptions& options,
                                                   const TrueGeometry& truth);

/// The likelihood-ratio statistic of the truth: twice the rise of the estimate's cost from its minimum to the
/// truth, Λ = 2 [J(truth) − J(estimate)] (+ the scale's z² with a robot motion of nonzero error), where J is the
/// bundle adjustment's ½ Σ |W r|² on the pixels lifted with the intrinsics, the points re-optimised for the pose
/// (each started at its triangulation there), plus the calibration prior's ½ |(q − q̃) / σ|² when the region
/// has the intrinsics. Λ = |z|² of regionCoordinatesOf when the cost is quadratic in the region's coordinates;
/// where it is not (the long, curved valley of a small or distant scene), Λ <= region_radius² is the region the
/// data support, the likelihood-ratio region, which the ellipsoid only approximates. The reference is the
/// estimate's cost (the best minimum found), so a truth near a rival minimum is measured from the best one,
/// and Λ < 0 says the estimate missed a better minimum. The intrinsics' estimate is a Gauss-Newton solution
/// whose Jacobian leaves out terms of the order of the residual over the focal length: its cost is above the
/// exact minimum by about 0.01-0.05 in Λ. The scale's term is bounded (z² <= 3 for an error uniform in ±e), so
/// with the radius of χ²_k the level is slightly conservative (99.78 % for the stated 99.73 %, k = 10).
/// Infinite for a held intrinsic (sigma 0) the truth does not share; nullopt for the model bundle adjustment,
/// for a region with the intrinsics but an estimate without their estimate (held at the camera's: it is not
/// the joint minimum), or when the data cannot be fitted at the truth with every point in front of both
/// cameras. For coverage studies; pass the options the estimate was made with.
/// \throws std::invalid_argument without the bundle adjustment.
std::optional<double> likelihoodRatioOf(const TwoViewEstimate& estimate, const TwoViewPlannerOptions& options,
                                        const TrueGeometry& truth);

/// Rival minimum k of the estimate as an estimate of its own (its pose, points, covariance and scale; no
/// rivals): the region planFromEstimate certifies around it.
TwoViewEstimate rivalEstimate(const TwoViewEstimate& estimate, std::size_t k);

/// The probability that a normal variable lies within ±sigmas of its mean, erf(sigmas / sqrt 2), and the
/// p-quantile of the chi-square distribution with k degrees of freedom (Wilson-Hilferty: within 0.6 % of the
/// exact value for k >= 3 and p in [0.9, 0.99]; above, it overestimates (the region errs large), by at most
/// 1.05 % at p = 0.9973 and 3.5 % at 0.9999 (k = 3), 0.4 % and 1.1 % for k = 10): common/Statistics.h.
using common::chiSquareQuantile;
using common::confidenceLevel;

}  // namespace uvs::planning
