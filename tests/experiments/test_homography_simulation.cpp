// `uvs homography` closed loops: the three modes on the paper's set-up, noise
// and calibration error, reproducibility, bad input.
#include <gtest/gtest.h>

#include "experiments/homography/HomographyReport.h"

namespace {

using namespace uvs::exp;
using namespace uvs::io;
using namespace uvs::sim;
using uvs::homography::Mode;

TEST(HomographySimulation, SwitchingDetectsTheFalseSolutionAndReachesTheGoal) {
  const HomographyScenario sc = HomographyScenario::defaults();
  const HomographyOutcome o = simulateHomography(sc, Mode::switching, sc.seed);
  EXPECT_TRUE(o.converged) << o.failure;
  EXPECT_GT(o.detection_iteration, 0);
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

TEST(HomographyScenario, DegenerateTargetsAndBadKeysAreReported) {
  auto error = [](const char* doc) -> std::string {
    try {
      HomographyScenario::fromJson(nlohmann::json::parse(doc), "h.json").checkGeometry("h.json");
    } catch (const uvs::InputError& e) {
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
  const HomographyScenario d = HomographyScenario::defaults();
  EXPECT_EQ(HomographyScenario::fromJson(d.toJson(), "d").toJson(), d.toJson());
  EXPECT_EQ(error("{}"), "no error");
}

}  // namespace
