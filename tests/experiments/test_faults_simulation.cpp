// The loops through the faults of real set-ups (sim/Faults.h), the truth deciding: the delay compensation
// against a measurement three periods late (the error decays as the undelayed loop's; without it the loop
// fails), the defaults with latency 3 converging and staying in the image, a feature hidden for 1 s mid-path
// (the task goes on with the rest and reaches the goal), and an occlusion that leaves too few features
// (a safe stop naming them, the command zero).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "experiments/homography/HomographyRun.h"
#include "experiments/ibvs/IbvsRun.h"
#include "experiments/plan/PlanRun.h"

namespace {

using namespace uvs::experiments;

// The true RMS pixel error of each period.
std::vector<double> trueErrors(const IbvsOutcome& o) {
  std::vector<double> e;
  for (const IbvsSample& s : o.samples) {
    double sq = 0;
    for (Eigen::Index i = 0; i < s.pixels.cols(); ++i) sq += (s.pixels.col(i) - o.desired_pixels.col(i)).squaredNorm();
    e.push_back(std::sqrt(sq / double(s.pixels.cols())));
  }
  return e;
}

IbvsScenario fastIbvs() {
  IbvsScenario sc = IbvsScenario::defaults();
  sc.control.gain = 4.0;  // lambda dt = 0.16: three periods of latency are a large fraction of its time constant
  sc.perspective_baseline = false;
  return sc;
}

TEST(FaultsSimulation, DelayCompensationDecaysAsTheUndelayedLoopAndWithoutItTheLoopFails) {
  IbvsScenario sc = fastIbvs();
  const IbvsOutcome undelayed = simulateIbvs(sc, sc.camera.make(), sc.seed);
  ASSERT_TRUE(undelayed.converged) << undelayed.failure;
  sc.faults.measurement.latency_periods = 3;
  const IbvsOutcome compensated = simulateIbvs(sc, sc.camera.make(), sc.seed);
  ASSERT_TRUE(compensated.converged) << compensated.failure;
  EXPECT_LE(std::abs(compensated.iterations - undelayed.iterations), 0.1 * undelayed.iterations + 2);
  const std::vector<double> a = undelayed.samples.empty() ? std::vector<double>{} : trueErrors(undelayed),
                            b = trueErrors(compensated);
  ASSERT_FALSE(a.empty());
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k)
    EXPECT_LT(std::abs(a[k] - b[k]), 0.1 * a.front()) << "period " << k;
  EXPECT_GT(compensated.min_image_margin_px, 0.0);
  // The same loop and latency, the features used as measured.
  sc.faults.compensation = false;
  const IbvsOutcome plain = simulateIbvs(sc, sc.camera.make(), sc.seed);
  EXPECT_FALSE(plain.converged);
  // And an actuation delay of 2 periods with a latency of 1: predicted over the 3 together.
  sc.faults.compensation = true;
  sc.faults.measurement.latency_periods = 1;
  sc.faults.actuation.delay_periods = 2;
  const IbvsOutcome actuated = simulateIbvs(sc, sc.camera.make(), sc.seed);
  EXPECT_TRUE(actuated.converged) << actuated.failure;
  EXPECT_LE(std::abs(actuated.iterations - undelayed.iterations), 0.1 * undelayed.iterations + 3);
}

// The control period is given once (the controller's, which the loop and the plant follow): a loop at 25 ms,
// no default's, predicts over its own period. With the latency of 3 periods it decays as the undelayed loop
// at the same period.
TEST(FaultsSimulation, ALoopAtAPeriodOfNoDefaultCompensatesItsLatencyOverThatPeriod) {
  IbvsScenario sc = fastIbvs();
  sc.simulation.dt = 0.025;
  const IbvsOutcome undelayed = simulateIbvs(sc, sc.camera.make(), sc.seed);
  ASSERT_TRUE(undelayed.converged) << undelayed.failure;
  ASSERT_GT(undelayed.samples.size(), 2u);
  EXPECT_DOUBLE_EQ(undelayed.samples[2].t, 2 * 0.025);
  sc.faults.measurement.latency_periods = 3;
  const IbvsOutcome compensated = simulateIbvs(sc, sc.camera.make(), sc.seed);
  ASSERT_TRUE(compensated.converged) << compensated.failure;
  EXPECT_LE(std::abs(compensated.iterations - undelayed.iterations), 0.1 * undelayed.iterations + 2);
  const std::vector<double> a = trueErrors(undelayed), b = trueErrors(compensated);
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k)
    EXPECT_LT(std::abs(a[k] - b[k]), 0.1 * a.front()) << "period " << k;
}

TEST(FaultsSimulation, TheDefaultsWithLatencyThreeConvergeAndStaySafe) {
  IbvsScenario ibvs = IbvsScenario::defaults();
  ibvs.perspective_baseline = false;
  ibvs.faults.measurement.latency_periods = 3;
  const IbvsOutcome o = simulateIbvs(ibvs, ibvs.camera.make(), ibvs.seed);
  EXPECT_TRUE(o.converged) << o.failure;
  EXPECT_GT(o.min_image_margin_px, 0.0);
  PlanScenario plan = PlanScenario::defaults();
  plan.faults.measurement.latency_periods = 3;
  const PlanOutcome p = simulatePlan(plan, plan.seed);
  ASSERT_TRUE(p.real && p.real->ok());
  EXPECT_TRUE(p.real->tracking.converged) << p.real->tracking.failure;
  EXPECT_TRUE(p.real->tracking.violations.empty());
  EXPECT_TRUE(p.success());
}

TEST(FaultsSimulation, AFeatureHiddenForOneSecondMidPathLeavesTheTaskToTheOthers) {
  PlanScenario plan = PlanScenario::defaults();
  plan.faults.measurement.occlusions = {{4, 3.5, 4.5}};  // mid-path: the tracking lasts 8 s
  const PlanOutcome p = simulatePlan(plan, plan.seed);
  ASSERT_TRUE(p.real && p.real->ok());
  EXPECT_TRUE(p.real->tracking.converged) << p.real->tracking.failure;
  EXPECT_TRUE(p.real->tracking.violations.empty());
  EXPECT_EQ(p.real->tracking.faults["occluded_feature_periods"], std::lround(1.0 / plan.tracking.dt));
  IbvsScenario ibvs = IbvsScenario::defaults();
  ibvs.perspective_baseline = false;
  ibvs.faults.measurement.occlusions = {{2, 2.0, 3.0}};
  const IbvsOutcome o = simulateIbvs(ibvs, ibvs.camera.make(), ibvs.seed);
  EXPECT_TRUE(o.converged) << o.failure;
  EXPECT_EQ(o.faults["occluded_feature_periods"], std::lround(1.0 / ibvs.simulation.dt));
}

TEST(FaultsSimulation, AnOcclusionThatLeavesTooFewFeaturesStopsSafelyNamingThem) {
  IbvsScenario ibvs = IbvsScenario::defaults();
  ibvs.perspective_baseline = false;
  for (int i = 0; i < 5; ++i) ibvs.faults.measurement.occlusions.push_back({i, 2.0, 3.0});
  const IbvsOutcome o = simulateIbvs(ibvs, ibvs.camera.make(), ibvs.seed);
  EXPECT_FALSE(o.converged);
  EXPECT_NE(o.failure.find("the task lost its rank: 3 of 8 points measured"), std::string::npos) << o.failure;
  EXPECT_NE(o.failure.find("not measured: points 1, 2, 3, 4, 5"), std::string::npos) << o.failure;
  ASSERT_FALSE(o.samples.empty());
  EXPECT_NEAR(o.samples.back().t, 2.0, 1e-9);         // stopped at the first period without enough features
  EXPECT_EQ(o.samples.back().velocity.norm(), 0.0);   // and sent nothing
  EXPECT_GT(o.min_image_margin_px, 0.0);
}

// The stop mid-path under a drive two periods late and limited to 0.1 m/s²: the loop ends when too few points
// remain, and the camera moves on for the delay and v/(a dt) periods more, every one checked against the
// truth. An obstacle the planner was not told about, put where the camera comes to rest (clear of where the
// loop ended), is entered after the loop's last period, and the run is reported as violated.
TEST(FaultsSimulation, ALoopStoppedMidPathBrakesToRestAndEveryBrakingStepIsChecked) {
  PlanScenario plan = PlanScenario::defaults();
  plan.run_ideal = false;
  plan.baseline_straight = plan.baseline_ibvs = plan.baseline_perspective = false;
  plan.faults.actuation.delay_periods = 2;
  plan.faults.actuation.max_linear_acceleration = 0.1;
  // Stopped where it moves fastest: the period of the largest commanded speed of the run without the stop.
  double t_stop = 0, fastest = 0;
  const PlanOutcome free = simulatePlan(plan, plan.seed);
  for (const TrackingSample& s : free.real->tracking.samples)
    if (s.velocity.head<3>().norm() > fastest) {
      fastest = s.velocity.head<3>().norm();
      t_stop = s.t;
    }
  ASSERT_GT(fastest, 0.02);
  for (int i = 0; i < 13; ++i) plan.faults.measurement.occlusions.push_back({i, t_stop, 100.0});
  const PlanOutcome p = simulatePlan(plan, plan.seed);
  ASSERT_TRUE(p.real && p.real->ok()) << (p.real ? p.real->failure : "");
  const TrackingOutcome& t = p.real->tracking;
  ASSERT_FALSE(t.converged);
  ASSERT_FALSE(t.samples.empty());
  EXPECT_NEAR(t.samples.back().t, t_stop, 1e-9);
  EXPECT_TRUE(t.violations.empty());
  EXPECT_GE(t.braking_periods, plan.faults.actuation.delay_periods + 1);
  const Eigen::Vector3d end = t.samples.back().position;
  const double coast = (t.rest_position - end).norm();
  ASSERT_GT(coast, 0.5 * fastest * fastest / (2 * 0.1)) << "the camera stopped within " << coast << " m of where the loop ended";
  plan.unmodelled_obstacles = {{t.rest_position, 0.5 * coast}};
  const PlanOutcome hit = simulatePlan(plan, plan.seed);
  const TrackingOutcome& h = hit.real->tracking;
  EXPECT_NEAR(h.samples.back().t, t_stop, 1e-9);  // the same run
  ASSERT_EQ(h.violations.size(), 1u);
  EXPECT_EQ(h.violations.front().kind, ConstraintViolation::Kind::obstacle);
  EXPECT_GT(h.violations.front().first_t, h.samples.back().t);  // seen while braking only
  EXPECT_NEAR(h.violations.front().amount, 0.5 * coast, 1e-9);  // the rest position is the sphere's centre
  EXPECT_FALSE(hit.success());
}

// The homography servo through wrong detections: RANSAC's inliers give the fault-free answer, the plain DLT
// on every point ends off the goal (its noise estimate, inflated by the outliers, stops it early); hidden
// points leave the estimate while four remain, and fewer stop it naming the count.
TEST(FaultsSimulation, TheHomographyServoRejectsWrongDetectionsAndGoesOnWithoutHiddenPoints) {
  HomographyScenario sc = HomographyScenario::defaults();
  sc.faults.measurement.outlier_rate = 0.02;
  const HomographyOutcome robust = simulateHomography(sc, uvs::homography::Mode::switching, sc.seed);
  EXPECT_TRUE(robust.converged) << robust.failure;
  EXPECT_LT(robust.final_translation_error_m, 1e-4);
  EXPECT_GT(robust.faults["outliers_injected"].get<int>(), 0);
  EXPECT_EQ(robust.faults["points_rejected"], robust.faults["outliers_injected"]);
  sc.faults.compensation = false;
  const HomographyOutcome plain = simulateHomography(sc, uvs::homography::Mode::switching, sc.seed);
  EXPECT_GT(plain.final_translation_error_m, 100 * robust.final_translation_error_m + 1e-3);
  HomographyScenario hidden = HomographyScenario::defaults();
  hidden.faults.measurement.occlusions = {{0, 1.0, 2.0}, {3, 1.0, 2.0}};
  const HomographyOutcome two = simulateHomography(hidden, uvs::homography::Mode::switching, hidden.seed);
  EXPECT_TRUE(two.converged) << two.failure;
  EXPECT_LT(two.final_translation_error_m, 1e-6);
  for (int i = 1; i < 4; ++i) hidden.faults.measurement.occlusions.push_back({i == 3 ? 4 : i, 1.0, 2.0});
  const HomographyOutcome four = simulateHomography(hidden, uvs::homography::Mode::switching, hidden.seed);
  EXPECT_FALSE(four.converged);
  EXPECT_NE(four.failure.find("the homography lost its points: 2 of 7 measured (it needs 4)"), std::string::npos)
      << four.failure;
}

// The homography servo's Smith predictor on its task: at gain 5 (lambda dt = 0.5) three periods of latency
// throw the plain servo's points out of the image; predicted, it converges as the undelayed loop does, three
// iterations later (the latency itself).
TEST(FaultsSimulation, TheHomographyServoPredictsItsTaskOverTheLatency) {
  HomographyScenario sc = HomographyScenario::defaults();
  sc.gain = 5.0;
  const HomographyOutcome undelayed = simulateHomography(sc, uvs::homography::Mode::switching, sc.seed);
  ASSERT_TRUE(undelayed.converged) << undelayed.failure;
  sc.faults.measurement.latency_periods = 3;
  const HomographyOutcome predicted = simulateHomography(sc, uvs::homography::Mode::switching, sc.seed);
  EXPECT_TRUE(predicted.converged) << predicted.failure;
  EXPECT_LE(std::abs(predicted.iterations - (undelayed.iterations + 3)), 2);
  EXPECT_LT(predicted.final_translation_error_m, 1e-5);
  sc.faults.compensation = false;
  const HomographyOutcome plain = simulateHomography(sc, uvs::homography::Mode::switching, sc.seed);
  EXPECT_FALSE(plain.converged);
  EXPECT_NE(plain.failure.find("left the image"), std::string::npos) << plain.failure;
}

}  // namespace
