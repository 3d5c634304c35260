#include "experiments/plan/PlanStudy.h"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>

#include "experiments/plan/PlanRun.h"
#include "uvs/common/Error.h"
#include "uvs/sim/Random.h"

namespace uvs::experiments {

using namespace uvs::sim;

namespace {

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
    row.reason = r.decision.status.message.rfind("the images fit no", 0) == 0 ? "poor fit" : "uncertainty";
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

const std::vector<std::string> kColumns = {
    "desired_angle_deg",  "distance_factor",     "obstacle_radius_m",          "rotation_error_deg",
    "translation_direction_error_deg", "G_star", "min_obstacle_clearance_m", "min_image_margin_px",
    "max_deviation_px",   "final_image_error_px", "final_translation_error_m", "rotation_sigma_deg",
    "robust_clearance_m", "replans", "ba_cost", "rivals", "linear_rotation_error_deg", "setup_draws"};

// One run's values (kColumns): the set-up drawn, the estimate's errors, the decision and, when the camera
// moved, the truth of its tracking (NaN where the run did not get that far).
std::vector<double> trialValues(const PlanScenario& s, const PlanRun& r, int draws) {
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d g = centroid(s.points);
  const Eigen::Vector3d c1 = s.desired.position;
  const double angle = std::acos(std::clamp(g.normalized().dot((g - c1).normalized()), -1.0, 1.0)) * 180.0 / EIGEN_PI;
  const bool moved = r.ok() && r.decision.plan.feasible && !r.decision.declined();
  const auto& t = r.tracking;
  return {angle,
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
          double(draws)};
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
          row.values = trialValues(s, r, draws);
          table.rows[n_variants * slot + v] = std::move(row);
        }
      },
      progress);
  return table;
}

}  // namespace uvs::experiments
