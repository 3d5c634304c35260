#pragma once
/// \file PlanScenario.h
/// Scenario of `uvs plan`: the path-planning strategy of Shen, Chesi and Hung
/// (CCA 2010) from two measured unified images to a tracked closed loop.
///
/// The world frame is the initial camera frame c0 (the initial camera is at
/// the origin with the identity rotation, as in the paper). File schema
/// (JSON or YAML; every key optional, defaults from PlanScenario::defaults()):
/// \code
/// name, description: string       seed: integer >= 0
/// camera:           {px, py, u0, v0, xi, width, height}   true camera (simulation)
/// estimated_camera: {px, py, u0, v0}                      K̃ used by planner and controller in the real run
/// points:    [[x, y, z], ...]    scene points in c0 (metres), at least 5 (non-planar) or 4 (planar)
/// tags:      [{id, centre: [x, y, z], facing: [x, y, z], size}, ...]   instead of points: AprilTags (36h11,
///                                 ids 0..586, each once) whose black squares' corners are the points (tag k's
///                                 corners are points 4k+1..4k+4, tagCorners' order), `facing` the direction
///                                 its printed face looks (towards the cameras), `size` the black square's
///                                 side (m). Detected by vpDetectorAprilTag (measurement.detector: apriltag, the
///                                 default with tags), the corners of the two views matched by id
/// desired:   {position, axis, angle_deg}                  desired camera pose in c0
/// obstacles: [{centre: [x, y, z], radius}]                spheres in c0 (metres); radius = safe distance
/// unmodelled_obstacles: [{centre, radius}]               in the world but not told to the planner (truth only)
/// dead_zone_px: number                                    radius of the catadioptric blind spot around (u0, v0); 0 = none
/// camera_body_radius_m: number                            the camera's body as a sphere about its centre (m, >= 0;
///                                                         0 = a point): the planner keeps it, the truth checks it
/// measurement: {source: geometric|images, ...}            experiments/common/Imaging.h; images: the real run's two
///                                                         images and its tracking are rendered and detected (vpDot2)
/// scale: robot | known | unknown   where the planner's metric scale comes from (see PlanScenario::Scale)
/// scale_error: number              robot: relative error of the measured |d| (drawn per run), default 0.01
/// pose_estimation: auto | essential | homography
/// plane_normal: [x, y, z]          a planar target's known normal (c0, away from the camera): of the minima the
///                                  data allow, the one nearest it is kept (absent: every one is a hypothesis)
/// pose_refinement: bundle | free_points | none   two-view bundle adjustment on the unit sphere (default;
///                                  with scale: known, the object's geometry in it), the same with the object
///                                  only scaling free points, or the linear estimate
/// constraints: {image_margin_px, min_depth, min_separation_px}   min_depth in planning units;
///                                  min_separation_px: the gap between every two feature images' discs along
///                                  the plan (default: 2 px on images with dots, what vpDot2 needs between two
///                                  blobs, their radii measured in the start image; 0 otherwise: no constraint)
/// planner:  {sigma, tau, max_sigma, max_tau, samples, certify_factor, algorithm, max_evaluations, starts,
///            feasibility_only, margin_target, regularisation}   (margin_target: 1e9 and
///            regularisation: 0 give the paper's pure max-min)
/// tracking: {duration_s, dt, gain, settle_s, convergence_px}
/// noise:    {model, amplitude_px}                         the real run's pixel noise
/// runs:     {ideal, real}                                 booleans
/// baselines: {straight, ibvs, perspective}                booleans
/// uncertainty: {enabled, confidence_sigma, rounds, clearance_margin_m, focal_sigma_rel, principal_sigma_px,
///               estimate_intrinsics}                     planning under the pose and calibration uncertainty
/// study:    {vary_setup, distance_factor, angle_deg, roll_deg, obstacle_fraction, obstacle_radius_m: [min, max],
///            obstacle_offset_m, noise_px: [A, ...], draw_calibration, audit_scenes}
///                                                         the set-ups of `uvs plan study` (PlanStudyRanges);
///                                                         noise_px: one variant per noise amplitude
/// \endcode

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "uvs/geometry/TwoView.h"
#include "uvs/planning/Planner.h"
#include "experiments/common/Config.h"
#include "experiments/common/Imaging.h"

namespace uvs::experiments {

/// The ranges `uvs plan study` draws its set-ups from (key `study`): the desired camera looks at the
/// points' centroid g from distance_factor x the start's distance |g|, its viewing direction angle_deg away
/// from the start's (about a random axis), rolled by roll_deg about its optical axis; one obstacle on the
/// straight segment between the camera centres at obstacle_fraction of it, moved sideways by up to
/// obstacle_offset_m, of radius obstacle_radius_m.
struct PlanStudyRanges {
  bool vary_setup = true;  ///< false: every trial keeps the scenario's set-up, only the noise differs
  std::array<double, 2> distance_factor{0.85, 1.15};
  std::array<double, 2> angle_deg{20.0, 130.0};
  std::array<double, 2> roll_deg{-30.0, 30.0};
  std::array<double, 2> obstacle_fraction{0.35, 0.65};
  std::array<double, 2> obstacle_radius_m{0.03, 0.07};
  double obstacle_offset_m = 0.02;
  /// The planner's calibration drawn per trial from the stated prior (key `draw_calibration`): the estimated
  /// camera is the true one plus a normal error of the `uncertainty` block's sigmas (focal_sigma_rel × f,
  /// principal_sigma_px), as a user's calibration is one draw of its own error. False: every trial keeps the
  /// scenario's estimated_camera.
  bool draw_calibration = false;
  /// The certificate audited on every trial that moves (key `audit_scenes`): this many scenes on the boundary of
  /// the certified region (|z| = its radius, directions drawn from the trial's seed) evaluated on the planned
  /// path; the trial's audit is optimistic when one keeps a smaller clearance or depth than the certificate
  /// stated, by more than 1 mm. 0: no audit.
  int audit_scenes = 0;
  /// The audit's scenes also on the boundary of the likelihood-ratio region (key `audit_likelihood`): along
  /// each drawn direction, the point where the truth's likelihood ratio (planning::likelihoodRatioOf) reaches
  /// the radius², found by a line search from the estimate (at most 4 radii out), its margins against the
  /// certified ones (columns audit_lr_*). About ten scenes fitted per direction: slower.
  bool audit_likelihood = false;
  /// Noise levels as a study dimension (key `noise_px`): each trial's set-up is run once per amplitude (px,
  /// the scenario's noise model), one variant each, "noise A px"; empty: the scenario's noise only.
  std::vector<double> noise_px;
};

struct ObstacleConfig {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.05;
};

struct TrackingConfig {
  double duration_s = 8.0;     ///< time to run along the planned path, w(t) quintic
  double dt = 0.02;            ///< control period
  double gain = 5.0;           ///< lambda of the tracking law
  double settle_s = 6.0;       ///< regulation to the desired image after the path
  /// The regulation ends when the RMS measured image error is below this plus
  /// 1.25 times the RMS of the pixel noise (the measured error's floor).
  double convergence_px = 0.5;
};

/// One AprilTag of a tag scene.
struct TagConfig {
  int id = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d facing = -Eigen::Vector3d::UnitZ();  ///< unit
  double size = 0.05;                                 ///< the black square's side (m)
};

struct PlanScenario {
  std::string name, description;
  std::uint64_t seed = 1;
  CameraConfig camera;
  IntrinsicsConfig estimated{412, 390, 405, 302};  ///< seed eq. 33
  std::vector<Eigen::Vector3d> points;
  /// A tag scene: `points` are then the tags' corners (4 a tag, tagCorners' order); empty: a scene of points.
  std::vector<TagConfig> tags;
  PoseConfig desired;
  std::vector<ObstacleConfig> obstacles;
  /// Obstacles in the world that the planner is not told about (a what-if; the truth checks them, numbered
  /// after the known ones).
  std::vector<ObstacleConfig> unmodelled_obstacles;
  double dead_zone_px = 0.0;
  double camera_body_radius_m = 0.0;  ///< every obstacle, known or not, grown by it for the planner and the truth
  /// Where the metric scale of the two-view reconstruction comes from (two views fix it only up to |d|):
  /// - robot: |d| from the robot's own measured motion between the two views (it was at the desired pose
  ///   to take the desired image), with a relative error drawn in [-scale_error, scale_error];
  /// - known: from a known object size (the reconstruction fitted to the points' true geometry);
  /// - unknown: none; the plan is in units of |d|, which cannot place obstacles given in metres (refused),
  ///   and the controller takes |d| = 1 m for its ranges (its feed-forward is then off by the factor |d|).
  enum class Scale { robot, known, unknown } scale = Scale::robot;
  double scale_error = 0.01;
  /// Planning under the estimate's uncertainty (key `uncertainty`): the plan must keep every obstacle clear
  /// and every point in front for each sigma-point hypothesis at confidence_sigma (RobustCertificate.h);
  /// otherwise it is planned again with the failing obstacle grown, up to `rounds` times, then declined.
  struct Uncertainty {
    bool enabled = true;
    double confidence_sigma = 3.0;
    int rounds = 3;
    /// The clearance every hypothesis must keep (it covers the gaps between the sampled hypotheses), and the
    /// step by which a failing obstacle is grown beyond its deficit.
    double clearance_margin_m = 0.01;
    /// The calibration's uncertainty (the planner's K is an estimate), its prior: 1-sigma relative error of
    /// px, py and error of u0, v0 in pixels (0: none). The defaults are those the paper's K̃ (eq. 33) is a
    /// plausible draw of: 3 % and 5 px (its error is 1.0, 0.83, 1.0 and 0.4 sigma).
    double focal_sigma_rel = 0.03, principal_sigma_px = 5.0;
    /// The intrinsics estimated with the pose under that prior (planning::UncertaintyOptions).
    bool estimate_intrinsics = true;
  } uncertainty;
  PlanStudyRanges study;
  geometry::PoseMethod pose_estimation = geometry::PoseMethod::automatic;
  std::optional<Eigen::Vector3d> plane_normal;  ///< stated by the user: removes the other decompositions
  /// bundle: the two-view bundle adjustment on the unit sphere after the linear estimate (its covariance is
  /// the pose's uncertainty); none: the linear estimate alone.
  enum class PoseRefinement { bundle, free_points, none } pose_refinement = PoseRefinement::bundle;
  double image_margin_px = 5.0;
  double min_depth = 0.0;
  std::optional<double> min_separation_px;  ///< unset: minSeparationPx()'s default
  /// The separation gap the planner is told: the scenario's, or 2 px on images with dots, 0 otherwise.
  double minSeparationPx() const;
  planning::PlannerOptions planner;
  TrackingConfig tracking;
  NoiseConfig noise{sim::PixelNoise::Model::uniform, 1.0};
  MeasurementConfig measurement;
  /// What a real loop meets (Config.h), in the real run's tracking loop; none by default.
  FaultsConfig faults;
  bool run_ideal = true, run_real = true;
  bool baseline_straight = true, baseline_ibvs = true, baseline_perspective = true;

  /// The seed paper's example (§IV): K (eq. 32), K̃ (eq. 33), xi = 1, 800x600,
  /// desired camera at [-22, 0, 60] cm rotated 2.1991 rad about y, the pips
  /// of five dice, one obstacle on the straight path, noise in [-1, 1] px.
  static PlanScenario defaults();
  static PlanScenario fromJson(const nlohmann::json& doc, const std::string& source);
  nlohmann::json toJson() const;
  /// Every point projectable and inside the image at the initial and desired
  /// poses (noise-free), enough points. \throws InputError.
  void checkGeometry(const std::string& source) const;
};

}  // namespace uvs::experiments
