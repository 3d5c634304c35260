// `uvs homography` closed loops: the three modes on the paper's set-up, noise
// and calibration error, reproducibility, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "experiments/homography/HomographyReport.h"

namespace {

using namespace uvs::experiments;
using namespace uvs::io;
using namespace uvs::sim;
using uvs::homography::Mode;

TEST(HomographySimulation, SwitchingDetectsTheFalseSolutionAndReachesTheGoal) {
  const HomographyScenario sc = HomographyScenario::defaults();
  const HomographyOutcome o = simulateHomography(sc, Mode::switching, sc.seed);
  EXPECT_TRUE(o.converged) << o.failure;
  ASSERT_TRUE(o.detection_iteration);
  EXPECT_GT(*o.detection_iteration, 0);
  EXPECT_TRUE(o.true_solution_identified);
  EXPECT_LT(o.final_translation_error_m, 1e-6);
  EXPECT_LT(o.final_rotation_error_deg, 1e-3);
  // 36 deg at the start, as in the paper.
  EXPECT_NEAR(o.samples.front().rotation_error_deg, 36.0, 1e-9);
}

TEST(HomographySimulation, MeanModeStopsOnTheEquilibriumLineWithTheFalseNormalReversed) {
  const HomographyScenario sc = HomographyScenario::defaults();
  const HomographyOutcome o = simulateHomography(sc, Mode::mean, sc.seed);
  EXPECT_TRUE(o.converged) << o.failure;  // e -> 0 ...
  EXPECT_GT(o.final_translation_error_m, 1e-3);  // ... but not at the goal
  EXPECT_LT(o.final_rotation_error_deg, 1e-3);
  const auto& last = o.samples.back();
  const auto& tr = last.true_candidate == 1 ? last.step.b : last.step.a;
  const auto& fa = last.true_candidate == 1 ? last.step.a : last.step.b;
  EXPECT_GT(std::abs(tr.t.normalized().dot(tr.n)), 1.0 - 1e-6);  // t_a along n_a (Fig. 3)
  EXPECT_LT(fa.n.dot(tr.n), -1.0 + 1e-6);                         // n_b -> -n_a
}

TEST(HomographySimulation, OracleAndNoisyMiscalibratedRunsConverge) {
  HomographyScenario sc = HomographyScenario::defaults();
  const HomographyOutcome oracle = simulateHomography(sc, Mode::oracle, sc.seed);
  EXPECT_TRUE(oracle.converged);
  EXPECT_LT(oracle.final_translation_error_m, 1e-6);
  sc.noise.amplitude_px = 0.2;
  sc.estimated.px *= 1.03;
  sc.estimated.u0 += 4.0;
  sc.convergence = 2e-2;
  const HomographyOutcome noisy = simulateHomography(sc, Mode::switching, 7);
  EXPECT_TRUE(noisy.converged) << noisy.failure;
  EXPECT_TRUE(noisy.true_solution_identified);
  EXPECT_LT(noisy.final_translation_error_m, 0.05);
  const HomographyOutcome again = simulateHomography(sc, Mode::switching, 7);
  ASSERT_EQ(again.samples.size(), noisy.samples.size());
  EXPECT_EQ(again.samples.back().step.v, noisy.samples.back().step.v);
}

// The noise-aware stop: the default scenario with 0.5 px of noise converges with the default keys, at the
// true solution, with a threshold that follows the noise the controller estimated from the residuals.
TEST(HomographySimulation, TheDefaultWithNoiseConvergesWithTheDefaultThreshold) {
  HomographyScenario sc = HomographyScenario::defaults();
  sc.noise.amplitude_px = 0.5;  // uniform: sigma = 0.5 / sqrt(3) px
  for (std::uint64_t seed : {1, 2, 3}) {
    const HomographyOutcome o = simulateHomography(sc, Mode::switching, seed);
    EXPECT_TRUE(o.converged) << seed << ": " << o.failure;
    EXPECT_TRUE(o.true_solution_identified) << seed;
    // Pooled over the run; half of the residuals' variance is the reference image's, drawn once: about 15 %.
    EXPECT_NEAR(o.noise_sigma_px, 0.5 / std::sqrt(3.0), 0.3 * 0.5 / std::sqrt(3.0)) << seed;
    EXPECT_GT(o.convergence_threshold, 1e3 * sc.convergence) << seed;  // set by the noise, not the 1e-6 floor
    EXPECT_LT(o.final_translation_error_m, 0.05) << seed;
    EXPECT_LT(o.final_rotation_error_deg, 3.0) << seed;
    EXPECT_LT(o.iterations, sc.max_iterations / 2) << seed;
  }
  // The paper's set-up without noise keeps the paper's behaviour: the exact rule, the 1e-6 stop.
  const HomographyOutcome exact = simulateHomography(HomographyScenario::defaults(), Mode::switching, 1);
  EXPECT_EQ(exact.noise_sigma_px, 0.0);
  EXPECT_EQ(exact.convergence_threshold, 1e-6);
  EXPECT_EQ(exact.revisions, 0);
}

// The truth's view in every period, not the source's: the image's right or bottom border is moved inside the
// farthest the oracle run's points reach that way (clear of the start and the goal). The run is seen out of
// view in the period the source reports the loss; with the source's frames two periods late the loop goes on
// after the exit, and the truth still names the first period whose true pixels (recomputed here from its true
// poses) left the image.
TEST(HomographySimulation, APointOutOfTheTrueViewIsSeenWhateverTheSourceReports) {
  HomographyScenario sc = HomographyScenario::defaults();
  sc.initial.position = {0.0, 0.0, -0.1};  // behind the goal, turned about the optical axis: the points
  sc.initial.axis = {0.0, 0.0, 1.0};       // sweep along arcs
  sc.initial.angle_deg = 80.0;
  Eigen::Vector3d n;
  double d = 1;
  sc.plane(n, d);
  // The farthest pixel coordinate (axis 0: u, 1: v) of the points at one period.
  auto farthest = [&](const HomographySample& smp, const uvs::camera::CentralCamera& cam, int axis) {
    double x = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& X : sc.points) {
      Eigen::Vector2d p;
      if (!cam.project(smp.truth.R * X + smp.truth.t * d, p)) return std::numeric_limits<double>::infinity();
      x = std::max(x, p(axis));
    }
    return x;
  };
  const uvs::camera::AnyCamera wide = sc.camera.controller();
  const HomographyOutcome free = simulateHomography(sc, Mode::oracle, sc.seed);
  ASSERT_TRUE(free.converged) << free.failure;
  EXPECT_FALSE(free.out_of_view_iteration);
  EXPECT_GT(free.min_image_margin_px, 0.0);
  int axis = 0;
  double reach[2] = {0, 0}, excursion[2] = {0, 0};
  for (int a = 0; a < 2; ++a) {
    for (const HomographySample& smp : free.samples) reach[a] = std::max(reach[a], farthest(smp, *wide, a));
    excursion[a] = reach[a] - std::max(farthest(free.samples.front(), *wide, a), farthest(free.samples.back(), *wide, a));
  }
  axis = excursion[1] > excursion[0] ? 1 : 0;
  ASSERT_GT(excursion[axis], 5) << "the points do not move out towards the right or bottom border (" << excursion[0]
                                 << ", " << excursion[1] << " px)";
  (axis == 0 ? sc.camera.width : sc.camera.height) = static_cast<int>(std::floor(reach[axis])) - 2;
  const uvs::camera::AnyCamera narrow = sc.camera.controller();
  const double border = axis == 0 ? narrow->width() : narrow->height();  // CentralCamera::imageMargin
  const auto firstOut = [&](const HomographyOutcome& o) {
    for (const HomographySample& smp : o.samples)
      if (farthest(smp, *narrow, axis) > border) return smp.k;
    return -1;
  };
  const HomographyOutcome out = simulateHomography(sc, Mode::oracle, sc.seed);
  // Without faults the source reports the loss in the same period (the loop's last, not a sample).
  ASSERT_TRUE(out.out_of_view_iteration);
  EXPECT_EQ(firstOut(out), -1);
  EXPECT_EQ(*out.out_of_view_iteration, out.samples.back().k + 1);
  EXPECT_LT(out.min_image_margin_px, 0.0);
  EXPECT_FALSE(out.converged);
  sc.faults.measurement.latency_periods = 2;
  const HomographyOutcome late = simulateHomography(sc, Mode::oracle, sc.seed);
  ASSERT_TRUE(late.out_of_view_iteration);
  EXPECT_EQ(*late.out_of_view_iteration, firstOut(late));
  EXPECT_GT(late.samples.back().k, *late.out_of_view_iteration);  // the source told the loop later
}

TEST(HomographyScenario, DegenerateTargetsAndBadKeysAreReported) {
  auto error = [](const char* doc) -> std::string {
    try {
      HomographyScenario::fromJson(nlohmann::json::parse(doc), "h.json").checkGeometry("h.json");
    } catch (const uvs::common::InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(error(R"({"points": [[0,0,1],[0.1,0,1],[0,0.1,1]]})").rfind("h.json: points: needs at least 4", 0), 0u);
  EXPECT_NE(error(R"({"points": [[0,0,1],[0.1,0,1],[0.2,0,1],[0,0.1,1]]})").find("collinear"), std::string::npos);
  EXPECT_NE(error(R"({"points": [[0,0,1],[0.1,0,1],[0,0.1,1],[0.1,0.1,1.2]]})").find("not planar"), std::string::npos);
  EXPECT_EQ(error(R"({"camera": {"xi": 1}})").rfind("h.json: camera: homography servoing needs a perspective camera", 0), 0u);
  EXPECT_EQ(error(R"({"control": {"mode": "average"}})").rfind("h.json: control.mode: must be one of mean, switching, oracle", 0), 0u);
  EXPECT_EQ(error(R"({"control": {"lambda_f": -1}})").rfind("h.json: control.lambda_f: must be in (0", 0), 0u);
  EXPECT_EQ(error(R"({"control": {"detection": {"noise_px": "loud"}}})"),
            "h.json: control.detection.noise_px: must be auto or a number >= 0 (got \"loud\")");
  EXPECT_EQ(error(R"({"control": {"detection": {"cusum": 3}}})").rfind("h.json: control.detection.cusum: unknown key", 0), 0u)
      << error(R"({"control": {"detection": {"cusum": 3}}})");
  EXPECT_EQ(error(R"({"study": {"modes": ["switching", "guess"]}})"),
            "h.json: study.modes: must be a list of mean, switching, oracle (got \"guess\")");
  EXPECT_EQ(error(R"({"study": {"rotation_deg": [50, 10]}})"), "h.json: study.rotation_deg: must be [low, high] with low <= high");
  const HomographyScenario d = HomographyScenario::defaults();
  EXPECT_EQ(HomographyScenario::fromJson(d.toJson(), "d").toJson(), d.toJson());
  EXPECT_EQ(error("{}"), "no error");
}

}  // namespace
