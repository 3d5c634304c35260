#include "experiments/plan/PlanStudy.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <optional>

#include "experiments/plan/PlanRun.h"
#include "uvs/common/Error.h"
#include "uvs/common/Statistics.h"
#include "uvs/planning/TwoViewPlanner.h"
#include "uvs/sim/Random.h"
#include "uvs/study/Study.h"

namespace uvs::experiments {

using namespace uvs::sim;

namespace {

// The decision declined by the goodness-of-fit test (no pose explains the images at the stated noise): the
// estimate's region is not claimed there.
bool failedFit(const planning::TwoViewPlan& plan) {
  return plan.declined() && plan.status.message.rfind("the images fit no", 0) == 0;
}

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (const auto& b : points) g += b;
  return g / double(points.size());
}

double draw(Random& rng, const std::array<double, 2>& r) { return rng.uniform(r[0], r[1]); }

Eigen::Vector3d unitOrthogonalTo(const Eigen::Vector3d& u, Random& rng) {
  Eigen::Vector3d a(rng.gaussian(), rng.gaussian(), rng.gaussian());
  a -= a.dot(u) * u;
  return a.normalized();
}

// The desired camera: looking at the centroid g from direction u1 at distance r, rolled about its axis.
PoseConfig lookingAt(const Eigen::Vector3d& g, const Eigen::Vector3d& u1, double r, double roll) {
  const Eigen::Vector3d c = g - r * u1, z = u1;
  Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z);
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;  // c0Rc: the camera's axes in c0
  R << x, y, z;
  R = R * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::AngleAxisd aa(R);
  PoseConfig p;
  p.position = c;
  p.axis = aa.axis();
  p.angle_deg = aa.angle() * 180.0 / EIGEN_PI;
  return p;
}

bool geometryOk(const PlanScenario& s) {
  try {
    s.checkGeometry("trial");
  } catch (const common::InputError&) {
    return false;
  }
  // Visible with the planner's margin too, so that the plan's start and goal are admissible.
  const camera::AnyCamera model = s.camera.controller();
  const camera::CentralCamera& cam = *model;
  for (const vpHomogeneousMatrix& wMc : {vpHomogeneousMatrix(), s.desired.wMc()})
    for (const auto& b : s.points) {
      const vpColVector X = wMc.inverse() * vpColVector({b.x(), b.y(), b.z(), 1.0});
      Eigen::Vector2d p;
      if (!(X[2] > 0) || !cam.project(Eigen::Vector3d(X[0], X[1], X[2]), p) || !cam.isInsideImage(p, s.image_margin_px + 5))
        return false;
    }
  const Eigen::Vector3d c1 = s.desired.position;
  for (const auto& o : s.obstacles) {
    if (o.centre.norm() < o.radius + 0.05 || (o.centre - c1).norm() < o.radius + 0.05) return false;
    for (const auto& b : s.points)
      if ((b - o.centre).norm() < o.radius + 0.02) return false;
  }
  return true;
}

// The truth's verdict on one run.
study::TrialRow classify(const PlanRun& r) {
  study::TrialRow row;
  if (!r.ok()) {
    row.outcome = study::Outcome::declined;
    row.reason = "pose estimation";
    row.message = r.failure;
  } else if (!r.decision.plan.feasible) {
    row.outcome = study::Outcome::declined;
    row.reason = "no feasible plan";
    row.message = r.decision.plan.status + "; worst margin " + r.decision.plan.certificate.worst().kind;
  } else if (r.decision.declined()) {
    row.outcome = study::Outcome::declined;
    row.reason = failedFit(r.decision) ? "poor fit" : "uncertainty";
    row.message = r.decision.status.message;
  } else if (!r.tracking.violations.empty()) {
    row.outcome = study::Outcome::failed;
    row.reason = std::string("violated: ") + toString(r.tracking.violations.front().kind);
    row.message = r.tracking.violations.front().describe();
  } else if (!r.tracking.converged) {
    row.outcome = study::Outcome::failed;
    row.reason = "not converged";
    row.message = r.tracking.failure;
  }
  return row;
}

// The region's coordinates, in kColumns' order: the pose's 5, the scale, the intrinsics' 4.
const char* const kRegionColumns[] = {"z_pose_1", "z_pose_2", "z_pose_3", "z_pose_4", "z_pose_5",
                                      "z_scale",  "z_fx",     "z_fy",     "z_cx",     "z_cy"};

const std::vector<std::string> kColumns = {
    "desired_angle_deg",  "distance_factor",     "obstacle_radius_m",          "rotation_error_deg",
    "translation_direction_error_deg", "G_star", "min_obstacle_clearance_m", "min_image_margin_px",
    "max_deviation_px",   "final_image_error_px", "final_translation_error_m", "rotation_sigma_deg",
    "robust_clearance_m", "replans", "ba_cost", "rivals", "linear_rotation_error_deg", "setup_draws",
    "calibration_error_m2", "region_m2", "region_radius", "in_region", "in_region_moved", "lr_statistic",
    "in_lr_region", "in_lr_region_moved", kRegionColumns[0], kRegionColumns[1],
    kRegionColumns[2], kRegionColumns[3], kRegionColumns[4], kRegionColumns[5], kRegionColumns[6], kRegionColumns[7],
    kRegionColumns[8], kRegionColumns[9], "audit_scenes", "audit_optimistic", "audit_worst_excess_m",
    "audit_lr_scenes", "audit_lr_optimistic", "audit_lr_worst_excess_m", "audit_lr_stretch",
    "truth_excess_m", "truth_optimistic_in_region"};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The truth the study knows: the goal camera's pose in the start camera's frame (the world's) and the sensor's
// intrinsics.
planning::TrueGeometry trueGeometryOf(const PlanScenario& s) {
  planning::TrueGeometry truth;
  const vpHomogeneousMatrix wMcd = s.desired.wMc();
  for (int a = 0; a < 3; ++a) {
    truth.d_goal(a) = wMcd[a][3];
    for (int b = 0; b < 3; ++b) truth.R_goal(a, b) = wMcd[a][b];
  }
  const camera::AnyCamera sensor = s.camera.sensor();
  truth.intrinsics << sensor->fx(), sensor->fy(), sensor->cx(), sensor->cy();
  return truth;
}

// Where the truth lies in the certified region (coverage): |z|², the radius, inside or not; its likelihood
// ratio Λ and whether 0 <= Λ <= c² (the likelihood-ratio region of the same level); and z in the columns of
// kRegionColumns (NaN for a dimension the region has not); the truth placed in the best region or a rival's,
// whichever holds it nearest. All NaN without a region (no estimate, no covariance, the model fit).
std::vector<double> coverageValues(const PlanScenario& s, const PlanRun& r, bool moved) {
  constexpr std::size_t kZ = 7;  // the first z column
  std::vector<double> out(kZ + 10, kNaN);
  const planning::TwoViewEstimate& e = r.decision.estimate;
  const planning::TwoViewPlannerOptions options = plannerOptions(s, true);
  if (!r.ok() || !options.uncertainty.enabled || !e.bundle.ok() || !e.bundle.covariance_ok || e.model) return out;
  const planning::TrueGeometry truth = trueGeometryOf(s);
  std::optional<Eigen::VectorXd> best = planning::regionCoordinatesOf(e, options, truth);
  for (std::size_t k = 0; k < e.rival_minima.size(); ++k) {
    if (!e.rival_minima[k].covariance_ok) continue;
    const std::optional<Eigen::VectorXd> z = planning::regionCoordinatesOf(planning::rivalEstimate(e, k), options, truth);
    if (z && (!best || z->squaredNorm() < best->squaredNorm())) best = z;
  }
  const double c = r.decision.region_radius;
  // Counted where the fit test passed (the region's own assumption); a truth whose cost is below the
  // estimate's (Λ < 0 beyond the intrinsics' tolerance) is outside: the estimate missed a better minimum, and
  // the region the certificate covers is around the one it found.
  if (const std::optional<double> lambda = planning::likelihoodRatioOf(e, options, truth)) {
    out[4] = *lambda;
    if (!failedFit(r.decision)) {
      out[5] = *lambda <= c * c && *lambda > -1e-3 ? 1.0 : 0.0;
      out[6] = moved ? out[5] : kNaN;
    }
  }
  if (!best) return out;
  out[0] = best->squaredNorm();
  out[1] = c;
  out[2] = out[0] <= c * c ? 1.0 : 0.0;
  out[3] = moved ? out[2] : kNaN;
  // The region's layout: the pose (5), the scale (robot motion with an error), the intrinsics (4).
  const bool scale = e.scale_source.kind == planning::ScaleSource::Kind::robot_motion && e.scale_source.relative_error > 0;
  Eigen::Index j = 0;
  for (int d = 0; d < 10; ++d) {
    if ((d == 5 && !scale) || (d > 5 && best->size() < (scale ? 10 : 9))) continue;
    out[kZ + static_cast<std::size_t>(d)] = (*best)(j++);
  }
  return out;
}

// The truth a scene of the region stands for (its pose, scale and intrinsics), to measure its likelihood ratio.
planning::TrueGeometry geometryOf(const planning::TwoViewEstimate& e, const planning::SceneHypothesis& h) {
  planning::TrueGeometry t;
  t.R_goal = h.R_goal;
  t.d_goal = h.d_goal;
  const camera::CentralCamera& cam = h.camera ? **h.camera : *e.problem.camera;
  t.intrinsics << cam.fx(), cam.fy(), cam.cx(), cam.cy();
  return t;
}

// The scene on the likelihood-ratio region's boundary along the unit direction u of the region's coordinates:
// the largest s found with Λ(s u) <= c² (c = the radius), by steps of 1.3 from s = c out to 4c (or in, by
// halving, when the ellipsoid's point already lies outside), then six bisections; `stretch` = s / c (4: the
// valley did not close within 4 radii). nullopt when the data cannot be fitted near the estimate.
struct LikelihoodBoundary {
  planning::SceneHypothesis scene;
  double stretch = 0;
};
std::optional<LikelihoodBoundary> likelihoodBoundary(const planning::TwoViewEstimate& e,
                                                     const planning::TwoViewPlannerOptions& options,
                                                     const Eigen::VectorXd& u, double c) {
  // Λ at s u, the scene into h; nullopt where the data cannot be fitted.
  const auto lambdaAt = [&](double s, planning::SceneHypothesis& h) -> std::optional<double> {
    std::optional<planning::SceneHypothesis> hs = planning::sceneInRegion(e, options, s * u);
    if (!hs) return std::nullopt;
    h = std::move(*hs);
    return planning::likelihoodRatioOf(e, options, geometryOf(e, h));
  };
  const double c2 = c * c;
  LikelihoodBoundary inside;  // the last point found inside
  planning::SceneHypothesis h;
  double lo = 0, hi = c;
  std::optional<double> l = lambdaAt(hi, h);
  if (l && *l <= c2) {
    for (inside = {h, hi / c}; hi < 4 * c;) {
      lo = hi;
      hi = std::min(4 * c, hi * 1.3);
      l = lambdaAt(hi, h);
      if (!l || *l > c2) break;
      inside = {h, hi / c};
    }
    if (l && *l <= c2) return inside;  // open to 4 radii
  } else {
    for (int k = 0; k < 8 && !(l && *l <= c2); ++k) {  // inward: the LR region is the narrower here
      hi = lo = hi / 2;
      l = lambdaAt(lo, h);
    }
    if (!(l && *l <= c2)) return std::nullopt;
    inside = {h, lo / c};
    hi = 2 * lo;
  }
  for (int k = 0; k < 6; ++k) {
    const double mid = 0.5 * (lo + hi);
    l = lambdaAt(mid, h);
    if (l && *l <= c2) {
      lo = mid;
      inside = {h, mid / c};
    } else {
      hi = mid;
    }
  }
  return inside;
}

// The excess of a scene over the certified margins (m): how far its clearance or depth on the planned path
// falls below the certificate's (the depth's, per unit distance, as a length at the scene's point, at most
// one planning unit away: a far point's angular excess is not metres); the whole clearance for a scene
// whose pose cannot be resected.
double marginExcess(const planning::TwoViewPlan& plan, const std::vector<Eigen::Matrix2Xd>& pixels,
                    const planning::SceneHypothesis& h) {
  const planning::RobustMargin m = planning::marginOf(planning::marginsUnderHypothesis(plan.problem, pixels, h), 0);
  return !m.resected ? plan.certificate.clearance
                     : std::max(plan.certificate.clearance - m.clearance, (plan.certificate.depth - m.depth) * std::min(m.depth_range, 1.0));
}

// The certificate audited on a trial that moved (PlanStudyRanges::audit_scenes): scenes drawn on the boundary of
// the best region, each one's margins on the planned path against the certified ones; with audit_likelihood,
// along the same directions on the likelihood-ratio region's boundary too. NaN when not audited.
std::vector<double> auditValues(const PlanScenario& s, const PlanRun& r, bool moved, bool truth_in_region,
                                std::uint64_t seed) {
  std::vector<double> out(9, kNaN);
  const planning::TwoViewPlan& plan = r.decision;
  const int n = s.study.audit_scenes;
  if (n == 0 || !moved || !plan.estimate.bundle.covariance_ok || plan.region_dimensions == 0) return out;
  const planning::TwoViewPlannerOptions options = plannerOptions(s, true);
  const auto pixels = planning::plannedPixelsAt(plan.problem, plan.plan.path, 51);
  if (!pixels) return out;
  {
    // The truth itself as the scene (its points, goal and camera, in planning units): what the guarantee is
    // about. Where the truth lies in the region, its margins must be at least the certified ones.
    planning::SceneHypothesis truth;
    truth.points.resize(3, static_cast<Eigen::Index>(s.points.size()));
    for (std::size_t i = 0; i < s.points.size(); ++i) truth.points.col(static_cast<Eigen::Index>(i)) = s.points[i];
    const planning::TrueGeometry g = trueGeometryOf(s);
    truth.R_goal = g.R_goal;
    truth.points /= plan.metres_per_unit;
    truth.d_goal = g.d_goal / plan.metres_per_unit;
    truth.camera = s.camera.sensor();
    truth.label = "the truth";
    out[7] = marginExcess(plan, *pixels, truth);
    out[8] = truth_in_region ? (out[7] > 1e-3 ? 1.0 : 0.0) : kNaN;
  }
  Random rng(study::trialSeed(seed, 0x5eed));  // a stream of its own: the trial's other draws are untouched
  const double none = -std::numeric_limits<double>::infinity();
  double worst = none, worst_lr = none, stretch = 0;
  int scenes = 0, scenes_lr = 0;
  for (int m = 0; m < n; ++m) {
    Eigen::VectorXd u(plan.region_dimensions);
    for (Eigen::Index i = 0; i < u.size(); ++i) u(i) = rng.gaussian();
    u.normalize();
    if (const std::optional<planning::SceneHypothesis> h = planning::sceneInRegion(plan.estimate, options, plan.region_radius * u)) {
      ++scenes;
      worst = std::max(worst, marginExcess(plan, *pixels, *h));
    }
    if (!s.study.audit_likelihood || plan.estimate.model) continue;
    if (const std::optional<LikelihoodBoundary> b = likelihoodBoundary(plan.estimate, options, u, plan.region_radius)) {
      ++scenes_lr;
      worst_lr = std::max(worst_lr, marginExcess(plan, *pixels, b->scene));
      stretch = std::max(stretch, b->stretch);
    }
  }
  out[0] = scenes;
  if (scenes > 0) {
    out[1] = worst > 1e-3 ? 1.0 : 0.0;
    out[2] = worst;
  }
  if (s.study.audit_likelihood && !plan.estimate.model) {
    out[3] = scenes_lr;
    if (scenes_lr > 0) {
      out[4] = worst_lr > 1e-3 ? 1.0 : 0.0;
      out[5] = worst_lr;
      out[6] = stretch;
    }
  }
  return out;
}

// The planner's calibration error in the prior's metric: ((K̃ - K) / σ)², the sigmas of the uncertainty block.
double calibrationErrorM2(const PlanScenario& s) {
  const camera::AnyCamera sensor = s.camera.sensor();
  const auto& u = s.uncertainty;
  const double sf[2] = {u.focal_sigma_rel * sensor->fx(), u.focal_sigma_rel * sensor->fy()};
  const double e[4] = {s.estimated.px - sensor->fx(), s.estimated.py - sensor->fy(), s.estimated.u0 - sensor->cx(),
                       s.estimated.v0 - sensor->cy()};
  double m2 = 0;
  for (int j = 0; j < 4; ++j) {
    const double sigma = j < 2 ? sf[j] : u.principal_sigma_px;
    if (sigma > 0) m2 += e[j] * e[j] / (sigma * sigma);
    else if (e[j] != 0) return std::numeric_limits<double>::infinity();
  }
  return m2;
}

// One run's values (kColumns): the set-up drawn, the estimate's errors, the decision and, when the camera
// moved, the truth of its tracking (NaN where the run did not get that far); where the truth lay in the
// region, and the certificate's audit.
std::vector<double> trialValues(const PlanScenario& s, const PlanRun& r, int draws, std::uint64_t seed) {
  const Eigen::Vector3d g = centroid(s.points);
  const Eigen::Vector3d c1 = s.desired.position;
  const double angle = std::acos(std::clamp(g.normalized().dot((g - c1).normalized()), -1.0, 1.0)) * 180.0 / EIGEN_PI;
  const bool moved = r.ok() && r.decision.plan.feasible && !r.decision.declined();
  const auto& t = r.tracking;
  std::vector<double> v = {angle,
          (g - c1).norm() / g.norm(),
          s.obstacles.front().radius,
          r.ok() ? r.rotation_error_deg : kNaN,
          r.ok() ? r.translation_direction_error_deg : kNaN,
          r.ok() ? r.decision.plan.certificate.G : kNaN,
          moved ? t.min_obstacle_clearance_m : kNaN,
          moved ? t.min_image_margin_px : kNaN,
          moved ? t.max_deviation_px : kNaN,
          moved ? t.final_image_error_px : kNaN,
          moved ? t.final_translation_error_m : kNaN,
          r.decision.estimate.bundle.covariance_ok ? r.decision.estimate.bundle.rotationSigma() * (180.0 / 3.14159265358979323846) : kNaN,
          std::isfinite(r.decision.certificate.clearance) ? r.decision.certificate.clearance : kNaN,
          double(r.decision.replans),
          r.decision.estimate.bundle.ok() ? r.decision.estimate.bundle.final_cost : kNaN,
          double(r.decision.estimate.rival_minima.size()),
          r.ok() ? r.linear_rotation_error_deg : kNaN,
          double(draws),
          calibrationErrorM2(s)};
  const std::vector<double> coverage = coverageValues(s, r, moved);
  v.insert(v.end(), coverage.begin(), coverage.end());
  for (double x : auditValues(s, r, moved, coverage[5] == 1.0, seed)) v.push_back(x);
  return v;
}

// The planner's calibration drawn from the stated prior about the true camera (PlanStudyRanges::draw_calibration),
// from a stream of the trial's own.
void drawCalibration(PlanScenario& s, std::uint64_t seed) {
  if (!s.study.draw_calibration) return;
  Random rng(study::trialSeed(seed, 0xca1b));
  const camera::AnyCamera sensor = s.camera.sensor();
  const auto& u = s.uncertainty;
  s.estimated.px = sensor->fx() * (1.0 + u.focal_sigma_rel * rng.gaussian());
  s.estimated.py = sensor->fy() * (1.0 + u.focal_sigma_rel * rng.gaussian());
  s.estimated.u0 = sensor->cx() + u.principal_sigma_px * rng.gaussian();
  s.estimated.v0 = sensor->cy() + u.principal_sigma_px * rng.gaussian();
}

}  // namespace

PlanScenario drawPlanTrial(const PlanScenario& base, std::uint64_t seed, int* draws) {
  Random rng(seed);
  const Eigen::Vector3d g = centroid(base.points);
  const Eigen::Vector3d u0 = g.normalized();
  const PlanStudyRanges& R = base.study;
  if (!R.vary_setup) {
    PlanScenario s = base;
    s.seed = seed;
    s.run_ideal = false;
    s.run_real = true;
    s.baseline_straight = s.baseline_ibvs = s.baseline_perspective = false;
    drawCalibration(s, seed);
    return s;
  }
  for (int attempt = 0; attempt < 1000; ++attempt) {
    PlanScenario s = base;
    const double angle = draw(rng, R.angle_deg) * EIGEN_PI / 180.0;
    const Eigen::Vector3d axis = unitOrthogonalTo(u0, rng);
    const Eigen::Vector3d u1 = Eigen::AngleAxisd(angle, axis) * u0;
    s.desired = lookingAt(g, u1, draw(rng, R.distance_factor) * g.norm(), draw(rng, R.roll_deg) * EIGEN_PI / 180.0);
    const Eigen::Vector3d c1 = s.desired.position;
    ObstacleConfig o;
    o.radius = draw(rng, R.obstacle_radius_m);
    const Eigen::Vector3d side = unitOrthogonalTo(c1.normalized(), rng);
    o.centre = draw(rng, R.obstacle_fraction) * c1 + rng.uniform(0.0, R.obstacle_offset_m) * side;
    s.obstacles = {o};
    s.seed = seed;
    s.run_ideal = false;
    s.run_real = true;
    s.baseline_straight = s.baseline_ibvs = s.baseline_perspective = false;
    // On images, the two images a user would give: the detector sees every feature in both (as one teaches a
    // goal image), else the set-up is drawn again.
    std::string unseen;
    drawCalibration(s, seed);
    if (geometryOk(s) && measuredImagesDetected(s, unseen)) {
      if (draws) *draws = attempt + 1;
      return s;
    }
  }
  throw common::InputError("study: no valid set-up in 1000 draws around the scenario (check the study ranges)");
}

study::StudyTable runPlanStudy(const PlanScenario& base, const study::StudyPlan& plan,
                               const study::ProgressFn& progress) {
  study::StudyTable table;
  table.experiment = "plan";
  table.value_columns = kColumns;
  table.x_column = "desired_angle_deg";
  table.x_label = "angle between the start and desired viewing directions (deg)";
  table.metadata = {{"scenario", base.toJson()}, {"seed", plan.seed}, {"trials", plan.trials}};
  // Coverage against the region's confidence, the audit's optimistic trials, and the normalised errors.
  const double level = common::confidenceLevel(base.uncertainty.confidence_sigma);
  table.rate_columns = {{"in_region", level},    {"in_region_moved", level}, {"in_lr_region", level},
                       {"in_lr_region_moved", level}, {"audit_optimistic", 0.0}, {"audit_lr_optimistic", 0.0},
                       {"truth_optimistic_in_region", 0.0}};
  table.rms_columns.assign(std::begin(kRegionColumns), std::end(kRegionColumns));
  // Variants: the same set-up and seed at each noise amplitude and, when the scenario has faults, without
  // them, with them, and with them on the plain controller (what the compensation buys).
  struct Variant {
    std::optional<double> noise_px;
    int faults;  // 0: none, 1: the scenario's, 2: the scenario's without compensation
  };
  std::vector<Variant> variants;
  const std::vector<double>& levels = base.study.noise_px;
  const std::vector<std::optional<double>> noises =
      levels.empty() ? std::vector<std::optional<double>>{std::nullopt}
                     : std::vector<std::optional<double>>(levels.begin(), levels.end());
  const bool faulted = base.faults.any();
  for (const std::optional<double>& a : noises)
    for (int f = 0; f < (faulted ? 3 : 1); ++f) {
      variants.push_back({a, faulted ? f : 1});
      if (!a && !faulted) continue;
      std::string label = a ? "noise " + numberText(*a) + " px" : "";
      if (faulted) {
        const char* what[3] = {"no faults", "faults", "faults, no compensation"};
        label += (label.empty() ? "" : ", ") + std::string(what[f]);
      }
      table.variants.push_back({label, ""});
    }
  const std::size_t n_variants = variants.size();
  table.rows.resize(n_variants * study::shardTrials(plan).size());
  study::runTrials(
      plan, table,
      [&](std::size_t slot, int trial, std::uint64_t seed) {
        int draws = 1;
        const PlanScenario drawn = drawPlanTrial(base, seed, &draws);
        for (std::size_t v = 0; v < n_variants; ++v) {
          PlanScenario s = drawn;
          if (variants[v].noise_px) s.noise.amplitude_px = *variants[v].noise_px;
          if (variants[v].faults == 0) s.faults = FaultsConfig{};
          if (variants[v].faults == 2) s.faults.compensation = false;
          const PlanOutcome out = simulatePlan(s, seed);
          const PlanRun& r = *out.real;
          study::TrialRow row = classify(r);
          row.trial = trial;
          row.seed = seed;
          row.variant = static_cast<int>(v);
          row.values = trialValues(s, r, draws, seed);
          table.rows[n_variants * slot + v] = std::move(row);
        }
      },
      progress);
  return table;
}

}  // namespace uvs::experiments
