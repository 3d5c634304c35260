#pragma once
/// \file PlanRun.h
/// The whole strategy of Shen, Chesi and Hung (CCA 2010) in simulation:
/// measured unified images -> virtual plane (estimated K) -> relative pose
/// and reconstruction -> constrained polynomial path -> planned image
/// trajectory -> closed-loop tracking by IBVS with feed-forward on
/// vpSimulatorCamera (true K, xi and pixel noise), then regulation to the
/// desired image. Plus the baselines: the straight path, plain IBVS, and the
/// same planning problem for a perspective camera.

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "uvs/servo/IbvsLaw.h"
#include "uvs/planning/TwoViewPlanner.h"
#include "experiments/common/Imaging.h"
#include "experiments/plan/PlanScenario.h"

namespace uvs::experiments {

/// One sample of the planned path (planning units, frame c0).
struct PlannedSample {
  double w = 0.0;
  Eigen::Vector3d d, theta_u;          ///< camera centre, orientation c0Rc(w) as theta-u
  Eigen::Matrix2Xd unified, virtual_px; ///< per point; NaN where undefined
};

struct TrackingSample {
  double t = 0.0, w = 0.0;
  Eigen::Vector3d position, theta_u;    ///< true camera pose wMc (metres, theta-u rad)
  common::Vector6d velocity = common::Vector6d::Zero(); ///< commanded twist (camera frame)
  Eigen::Matrix2Xd pixels;              ///< noise-free pixels of the true camera
  Eigen::Matrix2Xd reference;           ///< planned pixels s*(t) (what the controller tracks)
  double error_px = 0.0;                ///< RMS |measured - reference|
};

/// A constraint that the executed motion violated, as the simulation's truth saw it (never the controller's
/// estimate): the first time and the worst amount over the whole run.
struct ConstraintViolation {
  enum class Kind {
    behind_camera,  ///< a point left the plan's view cone of the true camera (the paper's: its depth Z fell to 0 or below; amount: m)
    outside_image,  ///< a point's true pixel left the image (amount: px beyond the border)
    dead_zone,      ///< a point's true pixel entered the mirror's dead zone (amount: px inside it)
    obstacle,       ///< the camera centre entered an obstacle's safe sphere (amount: m inside it)
    separation,     ///< two points' true image discs came closer than the gap the plan keeps them (amount: px)
  };
  Kind kind = Kind::outside_image;
  int index = 0;         ///< the point or obstacle, 0-based
  int other = -1;        ///< separation: the pair's second point (0-based); -1 for the other kinds
  double first_t = 0.0;  ///< s
  double worst_t = 0.0;  ///< s
  double amount = 0.0;   ///< worst depth of the violation, > 0, in the unit of the kind
  /// One line: "point 3 left the image at t = 4.12 s (by up to 3.1 px at t = 4.3 s)".
  std::string describe() const;
};
const char* toString(ConstraintViolation::Kind kind);

struct TrackingOutcome {
  bool converged = false;
  bool features_lost = false;
  int iterations = 0;
  double final_image_error_px = 0.0;       ///< RMS noise-free |p - p_desired| (true desired image)
  double final_translation_error_m = 0.0;
  double final_rotation_error_deg = 0.0;
  double max_deviation_px = 0.0;           ///< max over t <= T and points of |p(t) - p*(w(t))|
  double min_obstacle_clearance_m = 0.0;   ///< min over t of |c(t) - o_j| - a_j (negative: collision)
  double min_image_margin_px = 0.0;        ///< min over t and points of the true pixel's distance inside the image
  double min_depth_m = 0.0;                ///< min over t and points of the true view-cone margin (the depth Z for the paper's cone)
  double min_dead_zone_margin_px = 0.0;    ///< min over t and points of |p - centre| - radius (infinite: no dead zone)
  /// min over t and pairs of the true discs' gap less the gap the plan keeps the pair (infinite: no separation
  /// constraint)
  double min_separation_margin_px = 0.0;
  /// Periods after the loop's last command until the camera was at rest (a drive with a delay or acceleration
  /// limits does not stop at once), every one checked against the truth
  int braking_periods = 0;
  Eigen::Vector3d rest_position = Eigen::Vector3d::Zero();  ///< the camera centre at rest after the stop (world, m)
  std::vector<ConstraintViolation> violations;  ///< every constraint the executed motion broke (empty: safe)
  std::string failure;
  std::vector<TrackingSample> samples;
  nlohmann::json faults;  ///< faultsJson of the real run's loop (null without faults)
};

/// One complete run (ideal: exact K, no noise; real: K̃ and noise): the simulated world's two measured images,
/// the library's decision on them (planning/TwoViewPlanner.h), the truth's scores and the tracking.
struct PlanRun {
  /// A run whose planner's camera is `camera`, not made yet.
  explicit PlanRun(const camera::AnyCamera& camera) : decision(camera) {}
  std::string label;
  std::string failure;        ///< why the run has no estimate (the measurement, or the estimate's status); empty if it has
  /// The two images were measured and the library estimated the pose and the scene.
  bool ok() const { return failure.empty(); }
  planning::TwoViewPlan decision;  ///< estimate, plan, hypotheses, certificate and status, as a user's program gets them
  double rotation_error_deg = 0.0;            ///< estimated vs true relative rotation (after the refinement)
  double translation_direction_error_deg = 0.0;
  double linear_rotation_error_deg = 0.0;     ///< the same before the refinement (RANSAC and linear refit)
  double linear_translation_direction_error_deg = 0.0;
  double planning_scale = 1.0;                ///< metres per planning unit, for the figures (unknown scale: |d_true|)
  double measured_baseline_m = 0.0;           ///< scale robot: the robot's measured |d|
  std::vector<PlannedSample> planned;
  bool unified_image_inside = false;
  bool virtual_plane_inside = false;
  Eigen::Matrix2Xd measured_start, measured_goal;  ///< the two measured unified images (px)
  Eigen::VectorXd measured_radii;  ///< the features' image radii in the start image (px; empty: points)
  /// On images: the two frames the measured images were detected in (the second empty if the first failed).
  vpImage<unsigned char> start_frame, goal_frame;
  TrackingOutcome tracking;
};

struct PlanBaselines {
  std::optional<planning::Certificate> straight;  ///< margins of U = V = 0 (ideal problem)
  std::optional<TrackingOutcome> ibvs;            ///< plain IBVS to the desired image (ideal conditions)
  std::optional<planning::PlanResult> perspective; ///< the ideal planning problem with xi = 0
  std::vector<PlannedSample> perspective_planned;
};

struct PlanOutcome {
  std::optional<PlanRun> ideal, real;
  PlanBaselines baselines;
  ImagingOutcome imaging;  ///< the real run's image pipeline (used = false for geometric measurements)
  /// Every run feasible, its tracking converged, and the executed motion violated no constraint.
  bool success() const;
};

/// Runs the scenario with the given seed (the real run's noise).
/// With `measurement.source: images` the real run measures its two images and tracks on rendered frames
/// (vpDot2); `media` (may be null) receives the tracking's video and frames.
PlanOutcome simulatePlan(const PlanScenario& scenario, std::uint64_t seed, MediaStaging* media = nullptr);

/// With measurement on images: renders the start and goal views as the real run measures them (the same
/// frames, from the scenario's seed) and detects every feature in both; false with `problem` when one is not
/// found or two are one blob. A study draws set-ups until their two images pass, as a user teaches a goal
/// image whose features the detector sees. True at once for geometric measurement.
bool measuredImagesDetected(const PlanScenario& scenario, std::string& problem);

/// Steps 1-4 of one run alone (measured images, virtual plane, pose,
/// reconstruction, planning problem), with the noise draws simulatePlan
/// would use: for benchmarks and tests of the planner on the real problem.
PlanRun preparePlanRun(const PlanScenario& scenario, bool real, std::uint64_t seed);

/// Steps 1-5 of the real run (measured images, pose and its refinement, reconstruction, planning, and the
/// check under the estimate's uncertainty), without the tracking: what a benchmark of the main job's thinking
/// measures.
PlanRun estimateAndPlan(const PlanScenario& scenario, std::uint64_t seed);

/// What the scenario tells the library (a real set-up's knowledge): the planner, the linear route, the noise,
/// and the uncertainty check (the ideal run, real = false, has exact data and skips it).
planning::TwoViewPlannerOptions plannerOptions(const PlanScenario& scenario, bool real);

/// The separation against the truth at one instant t: every pair's true disc gap (pixels p of the camera-frame
/// points c_X through the true `camera`, discs of radius radius_m r imageScale(X), 0: points) less the gap
/// `problem` keeps the pair at (PlanningProblem::separationRequired); updates min_separation_margin_px and
/// records a negative one as a Kind::separation violation (index, other: the pair). A pair with a pixel not
/// finite is left to the image check. Nothing when the problem keeps no separation.
void checkSeparation(const planning::PlanningProblem& problem, const camera::CentralCamera& camera, double radius_m,
                     const Eigen::Matrix3Xd& c_X, const Eigen::Matrix2Xd& p, double t, TrackingOutcome& out);

/// Samples the planned path at `samples` + 1 values of w.
std::vector<PlannedSample> samplePlan(const planning::PlanningProblem& problem, const planning::PolynomialPath& path,
                                      int samples);

}  // namespace uvs::experiments
