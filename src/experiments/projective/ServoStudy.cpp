#include "experiments/projective/ServoStudy.h"

#include <cstdio>
#include <limits>
#include <optional>

#include "experiments/projective/ServoRun.h"
#include "uvs/common/Error.h"
#include "uvs/sim/Random.h"

namespace uvs::experiments {

using namespace uvs::sim;

namespace {

const char* kPanel = "at the baseline gain";
const std::vector<study::Variant> kControllers = {
    {"projective", kPanel}, {"projective-planned", kPanel}, {"metric-ibvs", kPanel}, {"broyden", kPanel}};

const std::vector<std::string> kColumns = {
    "tool_offset_deg", "tool_offset_m", "start_error_px", "time_s", "final_tool_error_mm", "final_tool_error_deg",
    "start_q1_deg",    "start_q2_deg",  "start_q3_deg",   "start_q4_deg", "start_q5_deg", "start_q6_deg",
    "goal_q1_deg",     "goal_q2_deg",   "goal_q3_deg",    "goal_q4_deg",  "goal_q5_deg",  "goal_q6_deg"};

// The truth's verdict on one loop.
void classify(const ServoLoop& l, const ProjectiveServoScenario::StudyRanges& tol, study::TrialRow& row) {
  row.message = l.stop_reason;
  if (l.left_joint_range) {  // the truth: it moved and broke a joint range, whatever the loop then did
    row.outcome = study::Outcome::failed;
    row.reason = "violated: joint range";
    return;
  }
  if (l.out_of_view_t) {  // the truth: a marker left a camera's view, whatever the source reported
    row.outcome = study::Outcome::failed;
    row.reason = "violated: marker out of view";
    return;
  }
  if (l.converged) {
    if (l.final_tool_error_m <= tol.reach_tolerance_m && l.final_tool_error_deg <= tol.reach_tolerance_deg) return;
    row.outcome = study::Outcome::failed;
    row.reason = "converged off the goal";
    char b[160];
    std::snprintf(b, sizeof b, "image error converged with the tool %.3g mm and %.3g deg from its goal (tolerance %.3g mm, %.3g deg)",
                  1e3 * l.final_tool_error_m, l.final_tool_error_deg, 1e3 * tol.reach_tolerance_m, tol.reach_tolerance_deg);
    row.message = b;
    return;
  }
  row.outcome = study::Outcome::failed;
  if (l.features_lost) row.reason = "features lost";
  else if (l.rank_lost) row.reason = "stopped safely: markers hidden";
  else if (l.diverged) row.reason = "diverged";
  else if (l.stop_reason.find("limit of joint") != std::string::npos) row.reason = "joint limit";
  else if (l.stop_reason.find("stalled") != std::string::npos) row.reason = "local minimum";
  else if (l.stop_reason == "time limit") row.reason = "time limit";
  else row.reason = "stopped";
}

// The verdict and values (kColumns) of one controller's loop; none: its planned path was refused before
// moving (`unreachable` says why).
void fillLoopRow(const ServoLoop* l, const std::string& unreachable, const ProjectiveServoResult& direct,
                 const Vector6& start, const Vector6& goal, const ProjectiveServoScenario::StudyRanges& tol,
                 study::TrialRow& row) {
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (l) {
    classify(*l, tol, row);
  } else {
    row.outcome = study::Outcome::declined;
    row.reason = "planned path refused";
    row.message = unreachable;
  }
  row.values = {direct.start_tool_offset_deg, direct.start_tool_offset_m, direct.start_error_px,
                l ? l->samples.back().t : kNaN, l ? 1e3 * l->final_tool_error_m : kNaN,
                l ? l->final_tool_error_deg : kNaN};
  for (int i = 0; i < 6; ++i) row.values.push_back(start(i) / kDeg);
  for (int i = 0; i < 6; ++i) row.values.push_back(goal(i) / kDeg);
}

}  // namespace

std::pair<Vector6, Vector6> drawServoTrial(const ProjectiveServoScenario& sc, std::uint64_t seed) {
  const ArmWorld world = ArmWorld::of(sc.arm, sc.markers, 0.0);
  const JointLimits lim = sc.limits();
  const double spread = sc.study.spread;
  Random draws(seed);
  Vector6 start, goal;
  for (int tries = 0; tries < 1000; ++tries) {
    for (int i = 0; i < 6; ++i) start(i) = sc.start(i) + spread * (draws.uniform() - 0.5);
    for (int i = 0; i < 6; ++i) goal(i) = start(i) + spread * (2 * draws.uniform() - 1);
    if (lim.contains(start) && lim.contains(goal) && world.sees(start) && world.sees(goal)) return {start, goal};
  }
  throw common::InputError("study: no start and goal inside the joint limits with every marker in view after 1000 draws "
                   "(reduce study.spread_deg or move start_deg)");
}

study::StudyTable runServoStudy(const ProjectiveServoScenario& sc, const projective::ProjectiveModel& model,
                                const std::string& model_source, const study::StudyPlan& plan,
                                const study::ProgressFn& progress) {
  study::StudyTable table;
  table.experiment = "projective";
  // With faults, every controller also runs without them and with them on the plain controller, each
  // fault mode a panel.
  const int modes = sc.faults.any() ? 3 : 1;
  const char* const kModes[3] = {"no faults", "faults", "faults, no compensation"};
  for (int f = 0; f < modes; ++f)
    for (const study::Variant& c : kControllers)
      table.variants.push_back(modes == 1 ? c : study::Variant{c.name + ", " + kModes[f], kModes[f]});
  table.value_columns = kColumns;
  table.x_column = "tool_offset_deg";
  table.x_label = "initial tool rotation error (deg)";
  table.metadata = {{"scenario", sc.toJson()}, {"model", model_source}, {"seed", plan.seed}, {"trials", plan.trials}};
  const std::size_t nc = kControllers.size(), n = table.variants.size();
  table.rows.resize(n * study::shardTrials(plan).size());
  study::runTrials(
      plan, table,
      [&](std::size_t slot, int trial, std::uint64_t seed) {
        const auto [start, goal] = drawServoTrial(sc, seed);
        for (int f = 0; f < modes; ++f) {
          ProjectiveServoScenario s = sc;
          s.start = start;
          s.goal = goal;
          s.goal_pose.reset();
          s.seed = seed;
          s.gains.clear();
          s.adaptive = false;
          s.sweep.clear();
          if (modes > 1 && f == 0) s.faults = ProjectiveServoScenario().faults;
          if (f == 2) s.faults.compensation = false;
          s.metric_baseline = s.broyden_baseline = true;
          s.goal_path = ProjectiveServoScenario::GoalPath::direct;
          const ProjectiveServoResult direct = runProjectiveServo(s, model);
          s.gains = {sc.baseline_gain};
          s.metric_baseline = s.broyden_baseline = false;
          s.goal_path = ProjectiveServoScenario::GoalPath::planned;
          std::optional<ProjectiveServoResult> planned;
          std::string unreachable;
          try {
            planned = runProjectiveServo(s, model);
          } catch (const common::Declined& e) {  // no goal configuration for the goal images, or a predicted marker leaves an image: refused before moving
            unreachable = e.what();
          }
          const ServoLoop* loops[4] = {&direct.baselines[0], planned ? &planned->loops[0] : nullptr,
                                       &direct.baselines[1], &direct.baselines[2]};
          for (std::size_t c = 0; c < nc; ++c) {
            const std::size_t v = static_cast<std::size_t>(f) * nc + c;
            study::TrialRow row;
            row.trial = trial;
            row.seed = seed;
            row.variant = static_cast<int>(v);
            fillLoopRow(loops[c], unreachable, direct, start, goal, sc.study, row);
            table.rows[n * slot + v] = std::move(row);
          }
        }
      },
      progress);
  return table;
}

}  // namespace uvs::experiments
