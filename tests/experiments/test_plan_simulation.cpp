// The whole `uvs plan` pipeline on the seed paper's example: feasible plans
// in ideal and real conditions, exact pose without noise, noise compensation,
// tracking convergence, baselines, infeasibility, reproducibility.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "experiments/plan/PlanReport.h"
#include "experiments/plan/PlanRun.h"
#include "experiments/plan/PlanStudy.h"

namespace {

using namespace uvs::experiments;
using namespace uvs::io;
using namespace uvs::sim;

const PlanOutcome& defaultOutcome() {
  static const PlanScenario sc = PlanScenario::defaults();
  static const PlanOutcome o = simulatePlan(sc, sc.seed);
  return o;
}

TEST(PlanSimulation, DefaultScenarioIsFeasibleAndInsideTheImageInBothRuns) {
  const PlanOutcome& o = defaultOutcome();
  ASSERT_TRUE(o.ideal && o.real);
  for (const PlanRun* r : {&*o.ideal, &*o.real}) {
    ASSERT_TRUE(r->ok()) << r->label << ": " << r->failure;
    EXPECT_TRUE(r->decision.plan.feasible) << r->label << ": " << r->decision.plan.status;
    EXPECT_TRUE(r->unified_image_inside) << r->label;
    EXPECT_GT(r->decision.plan.certificate.G, 0.0);
    for (const auto& m : r->decision.plan.certificate.margins) EXPECT_GT(m.raw, 0.0) << r->label << " " << m.kind;
  }
  EXPECT_TRUE(o.success());
}

TEST(PlanSimulation, NoiseFreePoseIsExactAndTrackingConvergesBelowOnePixel) {
  const PlanRun& r = *defaultOutcome().ideal;
  EXPECT_EQ(r.decision.estimate.pose.source, uvs::geometry::PoseSource::essential);  // the dice are not coplanar
  EXPECT_LT(r.rotation_error_deg, 1e-6);
  EXPECT_LT(r.translation_direction_error_deg, 1e-6);
  EXPECT_TRUE(r.tracking.converged) << r.tracking.failure;
  EXPECT_LT(r.tracking.final_image_error_px, 1.0);
  EXPECT_LT(r.tracking.final_translation_error_m, 1e-3);
  EXPECT_GT(r.tracking.min_obstacle_clearance_m, 0.0);
}

TEST(PlanSimulation, RealRunTracksWithinTwoPixels) {
  const PlanRun& r = *defaultOutcome().real;
  EXPECT_TRUE(r.tracking.converged) << r.tracking.failure;
  EXPECT_LT(r.tracking.final_image_error_px, 2.0);
  EXPECT_FALSE(r.tracking.features_lost);
  EXPECT_GT(r.tracking.min_obstacle_clearance_m, 0.0);
}

TEST(PlanSimulation, PlannedImageStartsAndEndsAtTheMeasuredImages) {
  const PlanRun& r = *defaultOutcome().real;  // noisy images and the estimated K
  const auto& first = r.planned.front().unified;
  const auto& last = r.planned.back().unified;
  EXPECT_LT((first - r.measured_start).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((last - r.measured_goal).cwiseAbs().maxCoeff(), 1e-9);
  // Without the noise terms (eq. 12-13) the model image would miss them by about the noise.
  EXPECT_GT(r.decision.problem.eps_start.cwiseAbs().maxCoeff(), 0.1);
}

TEST(PlanSimulation, BaselinesShowWhatThePlanBuys) {
  const PlanBaselines& b = defaultOutcome().baselines;
  ASSERT_TRUE(b.straight && b.ibvs && b.perspective);
  EXPECT_FALSE(b.straight->feasible());
  bool collides = false;
  for (const auto& m : b.straight->margins) collides |= m.kind == "obstacle" && m.raw < 0.0;
  EXPECT_TRUE(collides);
}

TEST(PlanSimulation, SameSeedSameRunDifferentSeedDifferentNoise) {
  PlanScenario sc = PlanScenario::defaults();
  sc.run_ideal = false;
  sc.baseline_ibvs = sc.baseline_perspective = sc.baseline_straight = false;
  const PlanOutcome a = simulatePlan(sc, 3), b = simulatePlan(sc, 3), c = simulatePlan(sc, 4);
  ASSERT_EQ(a.real->tracking.samples.size(), b.real->tracking.samples.size());
  EXPECT_EQ(a.real->measured_start, b.real->measured_start);
  EXPECT_EQ(a.real->decision.plan.path.parameters(), b.real->decision.plan.path.parameters());
  EXPECT_EQ(a.real->tracking.samples.back().velocity, b.real->tracking.samples.back().velocity);
  EXPECT_NE(a.real->measured_start, c.real->measured_start);
}

TEST(PlanSimulation, InfeasibleProblemsEndWithTheConstraintNamed) {
  PlanScenario sc = PlanScenario::defaults();
  sc.baseline_ibvs = sc.baseline_perspective = false;
  sc.obstacles = {{Eigen::Vector3d(0.0, 0.0, 0.02), 0.05}};  // encloses the initial camera centre
  const PlanOutcome o = simulatePlan(sc, 1);
  EXPECT_FALSE(o.success());
  ASSERT_TRUE(o.ideal);
  EXPECT_FALSE(o.ideal->decision.plan.feasible);
  EXPECT_NE(o.ideal->decision.plan.status.find("obstacle constraint of obstacle 1 is violated at w = 0"), std::string::npos)
      << o.ideal->decision.plan.status;
  const nlohmann::json s = planSummary(sc, o);
  EXPECT_EQ(s["feasible"], false);
  EXPECT_EQ(s["violated"][0], "obstacle");
}

TEST(PlanSimulation, APointBeyondNinetyDegreesIsEstimatedPlannedAndKeptInTheModelsView) {
  // A wide fisheye (xi = 1, focal 200 px: 126 deg from the axis at the image border) sees a point behind its
  // image plane, 100 deg off the desired camera's axis. It has no virtual-plane image: the linear step runs
  // on the bearings, and the planner keeps every point in the model's projectable cone instead of in front.
  PlanScenario sc = PlanScenario::defaults();
  sc.camera.px = sc.camera.py = 200.0;
  sc.estimated = {206, 195, 405, 302};  // the paper's K̃ errors (3 %, 2.5 %, 5 px, 2 px) at this focal length
  sc.points.push_back({-0.436, 0.0, 0.392});
  ASSERT_NO_THROW(sc.checkGeometry("test"));
  const PlanOutcome o = simulatePlan(sc, 1);
  for (const auto* run : {&o.ideal, &o.real}) {
    ASSERT_TRUE(*run && (*run)->ok()) << (*run ? (*run)->failure : "no run");
    const uvs::planning::PlanningProblem& pb = (*run)->decision.problem;
    EXPECT_GT(pb.view_cone, uvs::planning::kFrontCone + 0.1);
    ASSERT_EQ(pb.points.cols(), 16);
    // The goal camera sees point 16 behind its image plane, as the truth does.
    const Eigen::Vector3d X1 = pb.R_goal.transpose() * (pb.points.col(15) - pb.d_goal);
    EXPECT_LT(X1.z(), 0.0);
    EXPECT_TRUE((*run)->decision.planned()) << (*run)->decision.status.message;
    EXPECT_TRUE((*run)->tracking.converged) << (*run)->tracking.failure;
    EXPECT_TRUE((*run)->tracking.violations.empty());
    EXPECT_GT((*run)->tracking.min_depth_m, 0.0);
  }
  EXPECT_LT(o.ideal->rotation_error_deg, 1e-6);
  EXPECT_TRUE(o.success());
}

TEST(PlanReport, RunFolderHoldsTheFiguresAndLogs) {
  const PlanScenario sc = PlanScenario::defaults();
  const auto dir = std::filesystem::temp_directory_path() / ("uvs-test-plan-run-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  writePlanRunFolder(dir, sc, defaultOutcome());
  for (const char* f : {"summary.json", "scenario.json", "planned_path_ideal.csv", "planned_path_real.csv",
                        "executed_ideal.csv", "executed_real.csv", "unified_image_trajectories.png",
                        "virtual_plane_trajectories.png", "camera_path.png", "tracking_error.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  std::ifstream in(dir / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  for (const char* k : {"feasible", "planning_time_ms", "degrees", "G_star", "margins", "unified_image_inside",
                        "virtual_plane_inside", "tracking", "baselines", "seed", "ideal", "real"})
    EXPECT_TRUE(s.contains(k)) << k;
  for (const char* k : {"converged", "final_image_error_px", "final_translation_error_m", "final_rotation_error_deg",
                        "max_deviation_px"})
    EXPECT_TRUE(s["tracking"].contains(k)) << k;
  std::filesystem::remove_all(dir);
}

TEST(PlanScenario, BadInputNamesTheKey) {
  auto error = [](const char* doc) -> std::string {
    try {
      PlanScenario::fromJson(nlohmann::json::parse(doc), "p.json").checkGeometry("p.json");
    } catch (const uvs::common::InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(error(R"({"obstacles": [{"centre": [0, 0, 1], "radius": -1}]})").rfind("p.json: obstacles[1].radius: must be > 0", 0), 0u);
  EXPECT_EQ(error(R"({"obstacles": [{"center": [0, 0, 1]}]})").rfind("p.json: obstacles[1].center: unknown key", 0), 0u);
  EXPECT_EQ(error(R"({"obstacles": 3})").rfind("p.json: obstacles: must be a list", 0), 0u);
  EXPECT_EQ(error(R"({"scale": "huge"})").rfind("p.json: scale: must be one of robot, known, unknown", 0), 0u);
  EXPECT_EQ(error(R"({"scale": "unknown"})").rfind("p.json: scale: unknown: the obstacles are in metres", 0), 0u);
  EXPECT_EQ(error(R"({"pose_refinement": "magic"})").rfind("p.json: pose_refinement: must be one of bundle, free_points, none", 0), 0u);
  EXPECT_EQ(error(R"({"study": {"angle_deg": [90, 10]}})").rfind("p.json: study.angle_deg: must be [min, max]", 0), 0u);
  EXPECT_EQ(error(R"({"planner": {"certify_factor": 5}})").rfind("p.json: planner.certify_factor: must be in [10,", 0), 0u);
  EXPECT_EQ(error(R"({"planner": {"sigma": 4, "max_sigma": 3}})").rfind("p.json: planner.max_sigma: must be >= sigma", 0), 0u);
  EXPECT_EQ(error(R"({"runs": {"ideal": false, "real": false}})").rfind("p.json: runs.real: at least one", 0), 0u);
  EXPECT_EQ(error(R"({"camera": {"xi": 0}, "desired": {"position": [0, 0, 0.6], "angle_deg": 0}})")
                .rfind("p.json: desired: point 1 is not projectable", 0),
            0u);
  EXPECT_EQ(error(R"({"desired": {"position": [0, 0, 0.6], "angle_deg": 0}})").rfind("p.json: desired: point 1 projects to", 0), 0u);
  EXPECT_EQ(error(R"({"plane_normal": [0, 0, 0]})").rfind("p.json: plane_normal: must not be zero", 0), 0u);
  EXPECT_EQ(error(R"({"plane_normal": [0, 1]})").rfind("p.json: plane_normal: must be a list of 3 numbers", 0), 0u);
  PlanScenario d = PlanScenario::defaults();
  EXPECT_EQ(PlanScenario::fromJson(d.toJson(), "d").toJson(), d.toJson());
  d.plane_normal = Eigen::Vector3d(0, 0.6, -0.8);  // stated: round-trips too
  EXPECT_EQ(PlanScenario::fromJson(d.toJson(), "d").toJson(), d.toJson());
}

}  // namespace

namespace {

// The truth decides: an obstacle the planner was not told about, put where the executed path passes, makes
// the run a failure that names the obstacle, when and by how much, although the controller converged.
TEST(PlanTruth, ACollisionOfTheExecutedPathIsAFailureNamingTheObstacle) {
  PlanScenario sc = PlanScenario::defaults();
  sc.run_ideal = false;
  sc.baseline_straight = sc.baseline_ibvs = sc.baseline_perspective = false;
  const PlanOutcome clear = simulatePlan(sc, sc.seed);
  ASSERT_TRUE(clear.success());
  const auto& samples = clear.real->tracking.samples;
  const Eigen::Vector3d mid = samples[samples.size() / 3].position;
  sc.unmodelled_obstacles = {{mid, 0.03}};
  const PlanOutcome hit = simulatePlan(sc, sc.seed);
  ASSERT_TRUE(hit.real->tracking.converged);  // the controller believes it did well
  EXPECT_FALSE(hit.success());
  ASSERT_FALSE(hit.real->tracking.violations.empty());
  const ConstraintViolation& v = hit.real->tracking.violations.front();
  EXPECT_EQ(v.kind, ConstraintViolation::Kind::obstacle);
  EXPECT_EQ(v.index, 1);  // after the scenario's own obstacle
  EXPECT_GT(v.amount, 0.02);
  EXPECT_LE(v.amount, 0.03 + 1e-9);
  EXPECT_LT(v.first_t, samples[samples.size() / 3].t);
  EXPECT_EQ(v.describe().rfind("obstacle 2 safe sphere was entered by the camera at t = ", 0), 0u) << v.describe();
}

// Over drawn set-ups, some plans that are safe at the estimate are not for every scene its uncertainty allows:
// those are declined before moving (no tracking at all), naming the uncertainty; the same set-ups without the
// uncertainty check move.
TEST(PlanTruth, PlansUnsafeUnderTheUncertaintyAreDeclinedBeforeMoving) {
  const PlanScenario base = PlanScenario::defaults();
  // Find a declined set-up by estimation and planning alone (no tracking), then run it whole.
  int declined = -1;
  for (int t = 0; t < 200 && declined < 0; ++t) {
    const PlanScenario sc = drawPlanTrial(base, uvs::study::trialSeed(1, t));
    const PlanRun r = estimateAndPlan(sc, sc.seed);
    if (r.ok() && r.decision.plan.feasible && r.decision.declined() && r.decision.status.message.find("no path keeps") != std::string::npos) declined = t;
  }
  ASSERT_GE(declined, 0) << "no drawn set-up in 200 is unsafe under its uncertainty";
  PlanScenario sc = drawPlanTrial(base, uvs::study::trialSeed(1, declined));
  const PlanOutcome o = simulatePlan(sc, sc.seed);
  EXPECT_TRUE(o.real->decision.declined());
  EXPECT_TRUE(o.real->tracking.samples.empty());  // it did not move
  EXPECT_FALSE(o.success());
  EXPECT_NE(o.real->decision.status.message.find("3-sigma"), std::string::npos) << o.real->decision.status.message;
  sc.uncertainty.enabled = false;
  const PlanOutcome moved = simulatePlan(sc, sc.seed);
  EXPECT_FALSE(moved.real->decision.declined());
  EXPECT_FALSE(moved.real->tracking.samples.empty());
}

// The camera's body: with camera_body_radius_m the planner keeps the body's sphere clear of the obstacle and the
// truth checks the sphere, not the centre: the reported clearance is the body's (recomputed here from the
// executed positions), positive, and the centre passes at least the body's radius farther.
TEST(PlanTruth, TheCameraBodyIsKeptClearAndCheckedAsASphere) {
  PlanScenario sc = PlanScenario::defaults();
  sc.run_ideal = false;
  sc.baseline_straight = sc.baseline_ibvs = sc.baseline_perspective = false;
  sc.camera_body_radius_m = 0.02;
  const PlanOutcome o = simulatePlan(sc, sc.seed);
  ASSERT_TRUE(o.success()) << (o.real ? o.real->failure + o.real->decision.status.message : "");
  const TrackingOutcome& t = o.real->tracking;
  const ObstacleConfig& ob = sc.obstacles.front();
  double centre = std::numeric_limits<double>::infinity();
  for (const TrackingSample& smp : t.samples) centre = std::min(centre, (smp.position - ob.centre).norm() - ob.radius);
  EXPECT_GT(t.min_obstacle_clearance_m, 0.0);
  EXPECT_LE(t.min_obstacle_clearance_m, centre - 0.02 + 1e-12);  // the braking's periods may come closer still
  EXPECT_GT(centre, 0.02);
}

// The separation against the truth: a pair whose true images come closer than the gap the plan keeps is a
// violation naming both points and the shortfall (computed here from the pixels), a pair far apart is not,
// and a pair the problem lets come closer (its own gap, from the measured images) is held to that gap.
TEST(PlanTruth, ASeparationTheTruthBreaksIsReportedAsViolatedNamingThePair) {
  const uvs::camera::UnifiedCamera camera = PlanScenario::defaults().camera.make();
  Eigen::Matrix3Xd X(3, 3);
  X << 0.0, 0.004, 0.08,  //
      0.0, 0.0, 0.0,      //
      0.5, 0.5, 0.5;
  Eigen::Matrix2Xd p(2, 3);
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector2d q;
    ASSERT_TRUE(camera.project(X.col(i), q));
    p.col(i) = q;
  }
  const double gap01 = (p.col(0) - p.col(1)).norm();
  ASSERT_GT(gap01, 1.0);
  ASSERT_LT(gap01, 8.0);
  ASSERT_GT((p.col(0) - p.col(2)).norm() - gap01, 20.0);
  uvs::planning::PlanningProblem pb{uvs::camera::AnyCamera(camera)};
  pb.min_separation_px = 10.0;
  TrackingOutcome out;
  out.min_separation_margin_px = std::numeric_limits<double>::infinity();
  checkSeparation(pb, camera, 0.0, X, p, 1.5, out);
  ASSERT_EQ(out.violations.size(), 1u);
  const ConstraintViolation& v = out.violations.front();
  EXPECT_EQ(v.kind, ConstraintViolation::Kind::separation);
  EXPECT_EQ(v.index, 0);
  EXPECT_EQ(v.other, 1);
  EXPECT_NEAR(v.amount, 10.0 - gap01, 1e-9);
  EXPECT_NEAR(out.min_separation_margin_px, gap01 - 10.0, 1e-9);
  EXPECT_EQ(v.describe().rfind("points 1 and 2 came closer than the plan keeps them at t = 1.5 s", 0), 0u)
      << v.describe();
  // Discs: the radii add to the shortfall.
  TrackingOutcome discs;
  checkSeparation(pb, camera, 0.001, X, p, 1.5, discs);
  ASSERT_EQ(discs.violations.size(), 1u);
  EXPECT_NEAR(discs.violations.front().amount,
              10.0 - gap01 + 0.001 * (camera.imageScale(X.col(0)) + camera.imageScale(X.col(1))), 1e-9);
  // The pair's own smaller gap (as separation_from_images sets it).
  pb.pair_separation_px = Eigen::MatrixXd::Constant(3, 3, 10.0);
  pb.pair_separation_px(0, 1) = gap01 - 0.5;
  TrackingOutcome own;
  checkSeparation(pb, camera, 0.0, X, p, 1.5, own);
  EXPECT_TRUE(own.violations.empty());
  // No separation kept: nothing checked.
  pb.min_separation_px = 0.0;
  TrackingOutcome none;
  none.min_separation_margin_px = std::numeric_limits<double>::infinity();
  checkSeparation(pb, camera, 0.0, X, p, 1.5, none);
  EXPECT_TRUE(none.violations.empty());
  EXPECT_TRUE(std::isinf(none.min_separation_margin_px));
}

TEST(PlanTruth, TheBundleAdjustmentLowersThePoseErrorOfTheDefaultScenario) {
  PlanScenario sc = PlanScenario::defaults();
  sc.estimated = {sc.camera.px, sc.camera.py, sc.camera.u0, sc.camera.v0};  // noise alone
  double linear = 0, refined = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const PlanRun r = preparePlanRun(sc, true, seed);
    ASSERT_TRUE(r.ok()) << r.failure;
    linear += r.linear_rotation_error_deg;
    refined += r.rotation_error_deg;
  }
  RecordProperty("mean rotation error over 20 draws, linear / bundle (deg)",
                 std::to_string(linear / 20) + " / " + std::to_string(refined / 20));
  EXPECT_LT(refined, 0.6 * linear);
}

}  // namespace

namespace {

// Noise levels as a study dimension: each trial's set-up runs once per amplitude, and a level's rows are the
// rows a study at that noise alone gives (same set-ups, same seeds); a level listed twice is refused.
TEST(PlanStudy, NoiseLevelsAreVariantsOfTheSameTrials) {
  PlanScenario base = PlanScenario::defaults();
  base.study.noise_px = {0.5, 2.0};
  uvs::study::StudyPlan plan;
  plan.trials = 3;
  plan.jobs = 1;
  plan.seed = 11;
  const uvs::study::StudyTable levels = runPlanStudy(base, plan);
  ASSERT_EQ(levels.variants.size(), 2u);
  EXPECT_EQ(levels.variants[1].name, "noise 2 px");
  ASSERT_EQ(levels.rows.size(), 6u);
  PlanScenario alone = PlanScenario::defaults();
  alone.noise.amplitude_px = 2.0;
  const uvs::study::StudyTable single = runPlanStudy(alone, plan);
  ASSERT_EQ(single.rows.size(), 3u);
  for (int t = 0; t < 3; ++t) {
    const auto& a = levels.rows[static_cast<std::size_t>(2 * t + 1)];
    const auto& b = single.rows[static_cast<std::size_t>(t)];
    EXPECT_EQ(a.variant, 1);
    EXPECT_EQ(a.trial, b.trial);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.outcome, b.outcome) << t;
    EXPECT_EQ(a.message, b.message) << t;
    ASSERT_EQ(a.values.size(), b.values.size());
    for (std::size_t k = 0; k < a.values.size(); ++k) {
      if (!(std::isnan(a.values[k]) && std::isnan(b.values[k]))) {
        EXPECT_EQ(a.values[k], b.values[k]) << t << " " << k;
      }
    }
  }
  EXPECT_THROW(PlanScenario::fromJson(nlohmann::json::parse(R"({"study": {"noise_px": [1, 1]}})"), "s.json"),
               uvs::common::InputError);
  EXPECT_THROW(PlanScenario::fromJson(nlohmann::json::parse(R"({"study": {"noise_px": [-1]}})"), "s.json"),
               uvs::common::InputError);
}

}  // namespace
