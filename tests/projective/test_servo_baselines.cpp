// The closed loops of `uvs projective servo` and their baselines: the metric IBVS Jacobian against finite
// differences of the images, the projective law against the miscalibrated metric baseline (it converges at
// the commanded rate where the baseline's rate, path and finally convergence degrade), the Broyden servo,
// the planned goal path, joint limits by clamping against scaling, and the servo scenario's checks.
#include <gtest/gtest.h>

#include <cmath>

#include "ServoBench.h"
#include "uvs/common/Error.h"
#include "uvs/sim/ArmWorld.h"
#include "experiments/projective/ServoReport.h"
#include "experiments/projective/ServoStudy.h"

namespace {

using namespace uvs::experiments;
using namespace uvs::io;
using namespace uvs::sim;
using uvs::test::bench;
using Vector6 = Eigen::Matrix<double, 6, 1>;

TEST(MetricImageJacobian, OfTheTrueModelMatchesFiniteDifferencesOfTheImages) {
  const auto& b = bench();
  // Level 0: the believed model is the truth, so the IBVS Jacobian is d(pixels)/dq exactly.
  const MetricArmModel truth = miscalibratedModel(ArmKind::puma560, b.rig, b.markers, Miscalibration{}, 0.0, 7);
  MetricImageJacobian jac(truth);
  const ArmForward arm = armOf(ArmKind::puma560);
  Random rng(8);
  for (int trial = 0; trial < 10; ++trial) {
    Vector6 q;
    for (int i = 0; i < 6; ++i) q(i) = rng.uniform(-0.5, 0.5);
    Eigen::Matrix2Xd l, r;
    {  // the noise-free pixels
      const auto pixels = markerPixels(arm, b.rig, b.markers, q);
      l = pixels.left;
      r = pixels.right;
    }
    Eigen::MatrixXd J;
    ASSERT_TRUE(jac.jacobian(q, l, r, J));
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
      Vector6 qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      Eigen::Matrix2Xd lp, rp, lm, rm;
      {  // the noise-free pixels
        const auto pixels = markerPixels(arm, b.rig, b.markers, qp);
        lp = pixels.left;
        rp = pixels.right;
      }
      {  // the noise-free pixels
        const auto pixels = markerPixels(arm, b.rig, b.markers, qm);
        lm = pixels.left;
        rm = pixels.right;
      }
      Eigen::VectorXd sp, sm;
      stackFeatures(lp, rp, sp);
      stackFeatures(lm, rm, sm);
      const Eigen::VectorXd fd = (sp - sm) / (2 * h);
      EXPECT_LT((fd - J.col(j)).norm(), 1e-4 * (1 + fd.norm())) << trial << " " << j;
    }
  }
  // A miscalibrated model gives another Jacobian, by about the size of its errors.
  MetricImageJacobian wrong(miscalibratedModel(ArmKind::puma560, b.rig, b.markers, Miscalibration{}, 1.0, 7));
  Vector6 q = Vector6::Constant(0.2);
  Eigen::Matrix2Xd l, r;
  {  // the noise-free pixels
    const auto pixels = markerPixels(arm, b.rig, b.markers, q);
    l = pixels.left;
    r = pixels.right;
  }
  Eigen::MatrixXd J0, J1;
  ASSERT_TRUE(jac.jacobian(q, l, r, J0));
  ASSERT_TRUE(wrong.jacobian(q, l, r, J1));
  const double rel = (J1 - J0).norm() / J0.norm();
  EXPECT_GT(rel, 0.01);
  EXPECT_LT(rel, 0.5);
}

TEST(MiscalibratedModel, ScalesOnePatternAndChecksItsInput) {
  const auto& b = bench();
  const MetricArmModel a = miscalibratedModel(ArmKind::puma560, b.rig, b.markers, Miscalibration{}, 1.0, 3);
  const MetricArmModel c = miscalibratedModel(ArmKind::puma560, b.rig, b.markers, Miscalibration{}, 2.0, 3);
  const double e1 = a.rig.left.K(0, 0) / b.rig.left.K(0, 0) - 1, e2 = c.rig.left.K(0, 0) / b.rig.left.K(0, 0) - 1;
  EXPECT_NEAR(std::abs(e1), 0.05, 1e-12);
  EXPECT_NEAR(e2, 2 * e1, 1e-12);  // the same sign, twice the size
  Miscalibration bad;
  bad.intrinsics = -0.1;
  EXPECT_THROW(miscalibratedModel(ArmKind::puma560, b.rig, b.markers, bad, 1.0, 3), std::invalid_argument);
  // An arm the simulation does not know is refused where a name can be wrong: the scenario file.
  try {
    ProjectiveServoScenario::fromJson(nlohmann::json::parse(R"({"arm": "kuka"})"), "s.json");
    FAIL() << "arm: kuka accepted";
  } catch (const uvs::common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("arm"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("viper850"), std::string::npos) << e.what();
  }
}

TEST(ArmWithLengthErrors, ScalesTheLinksOfBothArms) {
  Vector6 q;
  q << 0.2, -0.4, 0.3, 0.5, 0.6, -0.2;
  for (const ArmKind name : {ArmKind::puma560, ArmKind::viper850}) {
    const Eigen::Matrix4d T = armOf(name)(q), T0 = armWithLengthErrors(name, {})(q);
    EXPECT_LT((T - T0).norm(), 1e-15) << toString(name);
    const Eigen::Matrix4d T1 = armWithLengthErrors(name, {0.05, 0.05, 0.05, 0.05, 0.05, 0.05})(q);
    // Longer links put the flange farther out, by a few percent of its reach; the joints' rotations stay.
    const double reach = T.block<3, 1>(0, 3).norm(), moved = (T1.block<3, 1>(0, 3) - T.block<3, 1>(0, 3)).norm();
    EXPECT_GT(moved, 0.01 * reach) << toString(name);
    EXPECT_LT(moved, 0.1 * reach) << toString(name);
    EXPECT_LT((T1.topLeftCorner<3, 3>() - T.topLeftCorner<3, 3>()).norm(), 1e-12) << toString(name);
  }
}

ProjectiveServoScenario comparison() {
  ProjectiveServoScenario sc;  // the default 0.36 m / 37 deg alignment
  sc.gains = {0.5};
  sc.adaptive = false;
  sc.sigma_px = 0.0;
  sc.convergence_px = 0.01;
  sc.sweep = {1.0, 2.0, 4.0, 8.0};
  return sc;
}

TEST(ServoBaselines, ProjectiveLawConvergesWhereTheMiscalibratedBaselineDegrades) {
  const ProjectiveServoScenario sc = comparison();
  const ProjectiveServoResult res = runProjectiveServo(sc, bench().model);
  ASSERT_EQ(res.loops.size(), 1u);
  ASSERT_EQ(res.sweep.size(), 4u);
  const ServoLoop& p = res.loops[0];
  EXPECT_GT(res.start_tool_offset_m, 0.3);
  EXPECT_GT(res.start_tool_offset_deg, 30.0);
  ASSERT_TRUE(p.converged) << p.stop_reason;
  EXPECT_NEAR(p.fitted_rate / sc.baseline_gain, 1.0, 0.1);
  EXPECT_LT(p.final_joint_error_rad.value(), 1e-3);
  auto show = [&](const ServoLoop& l) {
    return l.controller + ": " + (l.converged ? "converged" : l.stop_reason) + ", rate/gain " +
           std::to_string(l.fitted_rate / sc.baseline_gain) + ", path deviation " + std::to_string(l.max_path_deviation_px) +
           " px, final image error " + std::to_string(l.final_error_left_px) + " px";
  };
  RecordProperty("projective", show(p));
  for (const auto& l : res.sweep) RecordProperty(l.controller, show(l));
  // The rate falls away from the gain and the image paths bend more as the miscalibration grows ...
  const ServoLoop &m1 = res.sweep[0], &m2 = res.sweep[1], &m4 = res.sweep[2];
  EXPECT_TRUE(m1.converged) << show(m1);
  EXPECT_TRUE(m2.converged) << show(m2);
  EXPECT_GT(std::abs(m2.fitted_rate / sc.baseline_gain - 1.0), 3 * std::abs(p.fitted_rate / sc.baseline_gain - 1.0)) << show(m2);
  EXPECT_GT(m1.max_path_deviation_px, 1.3 * p.max_path_deviation_px) << show(m1) << " / " << show(p);
  EXPECT_GT(m2.max_path_deviation_px, 2.5 * p.max_path_deviation_px) << show(m2) << " / " << show(p);
  EXPECT_GT(m2.max_path_deviation_px, m1.max_path_deviation_px);
  // ... at 4x (20 % intrinsics, 12 % link lengths, 8 deg and 8 cm on the rig) it still gets there, slowly and
  // along bent paths that run into joint 3's upper limit (45 deg, the goal is at 40), which the clamp slides along;
  EXPECT_TRUE(m4.converged) << show(m4);
  EXPECT_LT(m4.fitted_rate / sc.baseline_gain, 0.9) << show(m4);
  EXPECT_GT(m4.max_path_deviation_px, 5 * p.max_path_deviation_px) << show(m4);
  EXPECT_GT(m4.joint_limit_events, 0) << show(m4);
  // ... and at 8x it stops in a wrong local minimum, the tool far from its goal.
  const ServoLoop& m8 = res.sweep[3];
  EXPECT_FALSE(m8.converged) << show(m8);
  EXPECT_GT(m8.final_tool_error_deg, 10.0) << show(m8);
  EXPECT_EQ(p.joint_limit_events, 0);
  // Scaling the whole command at a limit instead of clamping the joint: the 4x baseline stops there.
  ProjectiveServoScenario scaled = comparison();
  scaled.joint_limit_mode = uvs::projective::ProjectiveServoOptions::JointLimitMode::scale;
  scaled.sweep = {4.0};
  const ProjectiveServoResult stopped = runProjectiveServo(scaled, bench().model);
  const ServoLoop& s4 = stopped.sweep[0];
  RecordProperty("metric-ibvs x4, joint limits by scaling", show(s4));
  EXPECT_FALSE(s4.converged) << show(s4);
  EXPECT_NE(s4.stop_reason.find("limit of joint 3"), std::string::npos) << show(s4);
  EXPECT_TRUE(stopped.loops[0].converged);
}

TEST(ServoBaselines, BroydenConvergesWithoutAModelAndRenewsItsJacobianWhenStalled) {
  ProjectiveServoScenario sc = comparison();
  sc.gains = {};
  sc.metric_baseline = false;
  const ProjectiveServoResult res = runProjectiveServo(sc, bench().model);
  ASSERT_EQ(res.baselines.size(), 2u);
  const ServoLoop& b = res.baselines[1];
  EXPECT_EQ(b.controller, "broyden");
  EXPECT_TRUE(b.converged) << b.stop_reason;
  EXPECT_LT(b.final_error_left_px, 0.02);
  EXPECT_LT(b.final_joint_error_rad.value(), 1e-2);
  // Noise-free, the first Jacobian from the probes is good enough to start exponentially.
  EXPECT_GT(b.fitted_rate / sc.baseline_gain, 0.3);
}

TEST(ServoBaselines, SameSeedSameRun) {
  ProjectiveServoScenario sc;
  sc.gains = {1.0};
  sc.sweep = {2.0};
  const auto a = runProjectiveServo(sc, bench().model), b = runProjectiveServo(sc, bench().model);
  ASSERT_EQ(a.baselines.size(), b.baselines.size());
  for (std::size_t i = 0; i < a.baselines.size(); ++i) {
    ASSERT_EQ(a.baselines[i].samples.size(), b.baselines[i].samples.size());
    EXPECT_EQ(a.baselines[i].samples.back().q, b.baselines[i].samples.back().q);
  }
  EXPECT_EQ(a.loops[0].samples.back().q, b.loops[0].samples.back().q);
}

TEST(ServoBaselines, PlannedGoalPathAvoidsTheDirectLawsLocalMinimum) {
  // A 0.38 m, 38 deg alignment with joint 6 turning 51 deg: the direct law stops with the plate turned the
  // wrong way; through the model's inverse kinematics and a joint-space path it gets there.
  ProjectiveServoScenario sc = comparison();
  sc.goal << -15, -5, 40, -10, -60, 80;
  sc.goal *= EIGEN_PI / 180;
  sc.metric_baseline = sc.broyden_baseline = false;
  const ProjectiveServoResult direct = runProjectiveServo(sc, bench().model);
  ASSERT_EQ(direct.loops.size(), 1u);
  EXPECT_FALSE(direct.loops[0].converged);
  EXPECT_NE(direct.loops[0].stop_reason.find("stalled"), std::string::npos) << direct.loops[0].stop_reason;
  EXPECT_GT(direct.loops[0].final_tool_error_deg, 30.0);
  sc.goal_path = ProjectiveServoScenario::GoalPath::planned;
  const ProjectiveServoResult planned = runProjectiveServo(sc, bench().model);
  ASSERT_TRUE(planned.planned_goal.ok()) << planned.planned_goal.status.message;
  EXPECT_LT((planned.planned_goal.q - sc.goal).norm(), 1e-4);
  const ServoLoop& l = planned.loops[0];
  EXPECT_TRUE(l.converged) << l.stop_reason;
  EXPECT_TRUE(l.planned);
  EXPECT_LT(l.final_joint_error_rad.value(), 1e-3);
  EXPECT_LT(l.final_tool_error_deg, 0.1);
  EXPECT_EQ(l.joint_limit_events, 0);
}

TEST(ServoBaselines, AGoalGivenAsAPoseIsReachedThroughItsReprojectedImages) {
  ProjectiveServoScenario sc = comparison();
  sc.metric_baseline = sc.broyden_baseline = false;
  Vector6 pose;
  pose << 0.10, -0.05, 0.08, 0.0, 15 * EIGEN_PI / 180, 20 * EIGEN_PI / 180;
  sc.goal_pose = pose;
  for (const auto path : {ProjectiveServoScenario::GoalPath::direct, ProjectiveServoScenario::GoalPath::planned}) {
    sc.goal_path = path;
    const ProjectiveServoResult res = runProjectiveServo(sc, bench().model);
    const ServoLoop& l = res.loops[0];
    EXPECT_TRUE(l.converged) << int(path) << ": " << l.stop_reason;
    EXPECT_FALSE(l.final_joint_error_rad.has_value());  // no goal configuration to compare with
    EXPECT_NEAR(res.start_tool_offset_m, pose.head<3>().norm(), 1e-9);
    EXPECT_NEAR(res.start_tool_offset_deg, 25.0, 1e-6);
    EXPECT_LT(l.final_tool_error_m, 1e-4) << int(path);
    EXPECT_LT(l.final_tool_error_deg, 0.05) << int(path);
  }
  // The scenario file form round trips, and refuses both goals at once.
  const ProjectiveServoScenario back = ProjectiveServoScenario::fromJson(sc.toJson(), "p");
  ASSERT_TRUE(back.goal_pose.has_value());
  EXPECT_LT((*back.goal_pose - pose).norm(), 1e-12);
}

// A planned path whose predicted images come within 5 px of a border is refused before moving; the truth
// along the same joint quintic agrees (the model is exact here), and the paths not refused keep the markers in.
TEST(ServoStudy, APlannedPathThatWouldLeaveTheImagesIsRefusedBeforeMoving) {
  ProjectiveServoScenario sc;
  sc.study.spread = 70 * kDeg;
  sc.sigma_px = 0.0;
  sc.gains = {sc.baseline_gain};
  sc.adaptive = false;
  sc.sweep.clear();
  sc.metric_baseline = sc.broyden_baseline = false;
  sc.goal_path = ProjectiveServoScenario::GoalPath::planned;
  const ArmWorld world = ArmWorld::of(sc.arm, sc.markers, 0.0);
  // The smallest margin of any marker to a border along the quintic from q0 to q1, by the truth.
  auto trueMargin = [&](const Vector6& q0, const Vector6& q1, double T, double& t_worst) {
    double worst = 1e9;
    for (int k = 0; k <= 400; ++k) {
      const double u = k / 400.0, p = u * u * u * (10 - 15 * u + 6 * u * u);
      Eigen::Matrix2Xd l, r;
      {  // the noise-free pixels
        const auto pixels = markerPixels(world.arm, world.rig, world.markers, Vector6(q0 + p * (q1 - q0)));
        l = pixels.left;
        r = pixels.right;
      }
      for (const Eigen::Matrix2Xd* m : {&l, &r})
        for (Eigen::Index i = 0; i < m->cols(); ++i) {
          const double d = std::min({(*m)(0, i), (*m)(1, i), world.rig.left.width - (*m)(0, i), world.rig.left.height - (*m)(1, i)});
          if (d < worst) worst = d, t_worst = u * T;
        }
    }
    return worst;
  };
  int refused = 0, accepted = 0;
  for (int t = 0; t < 60 && (refused < 2 || accepted < 5); ++t) {
    const auto [start, goal] = drawServoTrial(sc, uvs::study::trialSeed(7, t));
    sc.start = start;
    sc.goal = goal;
    double t_worst = 0;
    try {
      const ProjectiveServoResult res = runProjectiveServo(sc, bench().model);
      ++accepted;
      EXPECT_GE(trueMargin(start, res.planned_goal.q, res.path_duration_s, t_worst), -1e-3) << t;
      EXPECT_TRUE(res.loops[0].converged) << t << ": " << res.loops[0].stop_reason;
    } catch (const uvs::common::Declined& e) {
      const std::string what = e.what();
      if (what.find("refused before moving") == std::string::npos) continue;  // no goal configuration
      ++refused;
      EXPECT_LT(trueMargin(start, goal, 2.0, t_worst), 5.0 + 1e-3) << t << ": " << what;
    }
  }
  EXPECT_GE(refused, 2);
  EXPECT_GE(accepted, 5);
}

TEST(ServoStudy, DrawsValidTrialsReproduciblyWhateverTheThreadsAndThePlannedPathReachesEveryGoal) {
  ProjectiveServoScenario sc;
  uvs::study::StudyPlan plan;
  plan.trials = 3;
  plan.jobs = 1;
  const uvs::study::StudyTable a = runServoStudy(sc, bench().model, "test", plan);
  plan.jobs = 2;
  const uvs::study::StudyTable b = runServoStudy(sc, bench().model, "test", plan);
  ASSERT_EQ(a.variants.size(), 4u);
  ASSERT_EQ(a.rows.size(), 12u);
  ASSERT_EQ(b.rows.size(), a.rows.size());
  const JointLimits lim = sc.limits();
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    const auto& r = a.rows[i];
    EXPECT_EQ(r.trial, int(i / 4));
    EXPECT_EQ(r.variant, int(i % 4));
    EXPECT_EQ(r.outcome, b.rows[i].outcome) << i;
    EXPECT_EQ(r.reason, b.rows[i].reason) << i;
    for (std::size_t v = 0; v < r.values.size(); ++v) {
      if (!std::isnan(r.values[v])) {
        EXPECT_EQ(r.values[v], b.rows[i].values[v]) << i << " " << a.value_columns[v];
      }
    }
    // The trial's draw: inside the limits, away from the goal, and the same in every variant.
    const auto [start, goal] = drawServoTrial(sc, r.seed);
    EXPECT_TRUE(lim.contains(start) && lim.contains(goal));
    EXPECT_NEAR(r.values[6] * kDeg, start(0), 1e-12);
    EXPECT_NEAR(r.values[17] * kDeg, goal(5), 1e-12);
    EXPECT_GT(r.values[2], 1.0);  // start error, px
    const auto& first = a.rows[i - i % 4].values;  // the trial's draw is shared by its variants
    for (std::size_t v : {0, 1, 2, 6, 11, 12, 17}) EXPECT_EQ(r.values[v], first[v]) << i << " " << a.value_columns[v];
    if (a.variants[r.variant].name == "projective-planned") {
      EXPECT_EQ(r.outcome, uvs::study::Outcome::reached) << r.trial << ": " << r.reason << " " << r.message;
    }
    if (r.outcome == uvs::study::Outcome::reached) {  // the truth agrees: the tool is at its goal
      EXPECT_LE(r.values[4], 1e3 * sc.study.reach_tolerance_m);
      EXPECT_LE(r.values[5], sc.study.reach_tolerance_deg);
    }
  }
  const nlohmann::json s = uvs::study::summarise(a);
  EXPECT_EQ(s["trials"], 3);
  EXPECT_EQ(s["variants"]["projective-planned"]["outcomes"]["reached"]["rate"], 1.0);
  plan.trials = 0;
  EXPECT_THROW(runServoStudy(sc, bench().model, "test", plan), uvs::common::InputError);
}

std::string errorOf(const std::string& text) {
  try {
    ProjectiveServoScenario::fromJson(nlohmann::json::parse(text), "s.json");
  } catch (const uvs::common::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ProjectiveServoScenario, RoundTripsAndNamesEachBadKey) {
  const ProjectiveServoScenario d;
  EXPECT_EQ(ProjectiveServoScenario::fromJson(d.toJson(), "d").toJson(), d.toJson());
  EXPECT_EQ(errorOf(R"({"baselines": {"metric_ibvs": {"intrinsic_error": 0.1}}})").rfind("s.json: baselines.metric_ibvs.intrinsic_error: unknown key", 0), 0u)
      << errorOf(R"({"baselines": {"metric_ibvs": {"intrinsic_error": 0.1}}})");
  EXPECT_NE(errorOf(R"({"baselines": {"broyden": {"weight": 2}}})").find("baselines.broyden.weight"), std::string::npos);
  EXPECT_NE(errorOf(R"({"baselines": {"metric_ibvs": {"sweep": [1, 20]}}})").find("sweep level 20"), std::string::npos);
  EXPECT_NE(errorOf(R"({"start_deg": [0, -60, 0, 0, 0, 0]})").find("start_deg: is outside the joint limits"), std::string::npos);
  EXPECT_NE(errorOf(R"({"goal_deg": [0, 0, 0]})").find("goal_deg: must be a list of 6 numbers"), std::string::npos);
  EXPECT_NE(errorOf(R"({"adaptive_gain": {"at_zero": 0.5, "at_infinity": 1}})").find("adaptive_gain"), std::string::npos);
  EXPECT_NE(errorOf(R"({"joint_limits_deg": {"min": [0, 0, 0, 0, 0, 0], "max": [1, 1, 1, 1, 1, -1]}})").find("every min must be below its max"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"gains": []})").find("gains: must be a non-empty list"), std::string::npos);
  EXPECT_NE(errorOf(R"({"goal_deg": [0, 0, 0, 0, 0, 0], "goal_pose": {"translation_m": [0, 0, 0.1]}})").find("not both"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"goal_pose": {"translation_m": [0, 0]}})").find("goal_pose.translation_m: must be a list of 3"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"control": {"goal_path": "straight"}})").find("control.goal_path: must be one of direct, planned"),
            std::string::npos);
  // The Viper's limits come from ViSP and are applied when the arm changes.
  const auto v = ProjectiveServoScenario::fromJson(nlohmann::json::parse(R"({"arm": "viper850", "start_deg": [0, 0, 0, 0, 10, 0], "goal_deg": [5, 5, 5, 5, 20, 5]})"), "v");
  EXPECT_NEAR(v.limits().max(0), jointLimitsOf(ArmKind::viper850).max(0), 1e-12);
  EXPECT_EQ(errorOf(R"({"sweep": []})").rfind("s.json: sweep: unknown key", 0), 0u);
  EXPECT_EQ(errorOf(R"({"baselines": {"metric_ibvs": {"sweep": []}}})"), "no error");
}

}  // namespace
