// `uvs homography` closed loops: the three modes on the paper's set-up, noise
// and calibration error, reproducibility, bad input.
#include <gtest/gtest.h>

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
