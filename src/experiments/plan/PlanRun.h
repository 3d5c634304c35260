#pragma once
/// \file PlanSimulation.h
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

#include "uvs/control/IbvsLaw.h"
#include "uvs/geometry/TwoView.h"
#include "uvs/planning/Planner.h"
#include "experiments/plan/PlanScenario.h"

namespace uvs::exp {

/// One sample of the planned path (planning units, frame c0).
struct PlannedSample {
  double w = 0.0;
  Eigen::Vector3d d, theta_u;          ///< camera centre, orientation c0Rc(w) as theta-u
  Eigen::Matrix2Xd unified, virtual_px; ///< per point; NaN where undefined
};

struct TrackingSample {
  double t = 0.0, w = 0.0;
  Eigen::Vector3d position, theta_u;    ///< true camera pose wMc (metres, theta-u rad)
  Vector6d velocity = Vector6d::Zero(); ///< commanded twist (camera frame)
  Eigen::Matrix2Xd pixels;              ///< noise-free pixels of the true camera
  Eigen::Matrix2Xd reference;           ///< planned pixels s*(t) (what the controller tracks)
  double error_px = 0.0;                ///< RMS |measured - reference|
};

struct TrackingOutcome {
  bool converged = false;
  bool features_lost = false;
  int iterations = 0;
  double final_image_error_px = 0.0;       ///< RMS noise-free |p - p_desired| (true desired image)
  double final_translation_error_m = 0.0;
  double final_rotation_error_deg = 0.0;
  double max_deviation_px = 0.0;           ///< max over t <= T and points of |p(t) - p*(w(t))|
  double min_obstacle_clearance_m = 0.0;   ///< min over t of |c(t) - o_j| - a_j (negative: collision)
  std::string failure;
  std::vector<TrackingSample> samples;
};

/// One complete run (ideal: exact K, no noise; real: K̃ and noise).
struct PlanRun {
  std::string label;
  bool ok = false;            ///< pose estimation and reconstruction succeeded
  std::string failure;        ///< why not
  geometry::RelativePose pose{};
  double rotation_error_deg = 0.0;            ///< estimated vs true relative rotation
  double translation_direction_error_deg = 0.0;
  double planning_scale = 1.0;                ///< metres per planning unit (known: ~1; unknown: |d_true| for figures)
  planning::PlanningProblem problem;
  planning::PlanResult plan;
  std::vector<PlannedSample> planned;
  bool unified_image_inside = false;
  bool virtual_plane_inside = false;
  Eigen::Matrix2Xd measured_start, measured_goal;  ///< the two measured unified images (px)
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
  bool success() const;  ///< every run feasible and its tracking converged
};

/// Runs the scenario with the given seed (the real run's noise).
PlanOutcome simulatePlan(const PlanScenario& scenario, std::uint64_t seed);

/// Steps 1-4 of one run alone (measured images, virtual plane, pose,
/// reconstruction, planning problem), with the noise draws simulatePlan
/// would use: for benchmarks and tests of the planner on the real problem.
PlanRun preparePlanRun(const PlanScenario& scenario, bool real, std::uint64_t seed);

/// Samples the planned path at `samples` + 1 values of w.
std::vector<PlannedSample> samplePlan(const planning::PlanningProblem& problem, const planning::PolynomialPath& path,
                                      int samples);

}  // namespace uvs::exp
