#include "experiments/projective/ServoStudy.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "uvs/common/Error.h"
#include "uvs/report/Csv.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"

namespace uvs::exp {

using namespace uvs::io;
using namespace uvs::sim;

namespace {

ServoStudyOutcome outcomeOf(const ServoLoop& l, const std::string& controller) {
  ServoStudyOutcome o;
  o.controller = controller;
  o.converged = l.converged;
  o.time_s = l.samples.back().t;
  o.final_tool_error_m = l.final_tool_error_m;
  o.final_tool_error_deg = l.final_tool_error_deg;
  if (!l.converged) {
    if (l.features_lost) o.failure = "features lost";
    else if (l.diverged) o.failure = "diverged";
    else if (l.stop_reason.find("limit of joint") != std::string::npos) o.failure = "joint limit";
    else if (l.stop_reason.find("stalled") != std::string::npos) o.failure = "local minimum";
    else if (l.stop_reason == "time limit") o.failure = "time limit";
    else o.failure = l.stop_reason;
  }
  return o;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

void ServoStudyOptions::validate() const {
  if (trials < 1 || trials > 100000) throw InputError("--trials: must be in [1, 100000] (got " + std::to_string(trials) + ")");
  if (!(spread > 0 && spread <= EIGEN_PI))
    throw InputError("--spread-deg: must be in (0, 180] (got " + std::to_string(spread / kDeg) + ")");
}

ServoStudy runServoStudy(const ProjectiveServoScenario& sc, const projective::ProjectiveModel& model,
                         const ServoStudyOptions& options) {
  options.validate();
  const ArmWorld world = ArmWorld::of(sc.arm, sc.markers, 0.0);
  const JointLimits lim = sc.limits();
  Random draws(sc.seed);
  ServoStudy study;
  for (int t = 0; t < options.trials; ++t) {
    ServoStudyTrial trial;
    int tries = 0;
    for (;; ++tries) {
      if (tries == 1000)
        throw InputError("trial " + std::to_string(t + 1) +
                         ": no start and goal inside the joint limits with every marker in view after 1000 draws "
                         "(reduce --spread-deg or move start_deg)");
      for (int i = 0; i < 6; ++i) trial.start(i) = sc.start(i) + options.spread * (draws.uniform() - 0.5);
      for (int i = 0; i < 6; ++i) trial.goal(i) = trial.start(i) + options.spread * (2 * draws.uniform() - 1);
      if (lim.contains(trial.start) && lim.contains(trial.goal) && world.sees(trial.start) && world.sees(trial.goal)) break;
    }
    study.rejected_draws += tries;
    ProjectiveServoScenario s = sc;
    s.start = trial.start;
    s.goal = trial.goal;
    s.goal_pose.reset();
    s.seed = sc.seed + 1009ULL * static_cast<std::uint64_t>(t + 1);
    s.gains.clear();
    s.adaptive = false;
    s.sweep.clear();
    s.metric_baseline = s.broyden_baseline = true;
    s.goal_path = ProjectiveServoScenario::GoalPath::direct;
    const ProjectiveServoResult direct = runProjectiveServo(s, model);
    trial.start_error_px = direct.start_error_px;
    trial.tool_offset_m = direct.start_tool_offset_m;
    trial.tool_offset_deg = direct.start_tool_offset_deg;
    // baselines: projective, metric-ibvs, broyden (at the baseline gain)
    trial.outcomes.push_back(outcomeOf(direct.baselines[0], "projective"));
    s.gains = {sc.baseline_gain};
    s.metric_baseline = s.broyden_baseline = false;
    s.goal_path = ProjectiveServoScenario::GoalPath::planned;
    try {
      const ProjectiveServoResult planned = runProjectiveServo(s, model);
      trial.outcomes.push_back(outcomeOf(planned.loops[0], "projective-planned"));
    } catch (const InputError& e) {  // the goal images are not reachable by the model
      ServoStudyOutcome o;
      o.controller = "projective-planned";
      o.failure = e.what();
      trial.outcomes.push_back(o);
    }
    trial.outcomes.push_back(outcomeOf(direct.baselines[1], "metric-ibvs"));
    trial.outcomes.push_back(outcomeOf(direct.baselines[2], "broyden"));
    study.trials.push_back(std::move(trial));
  }
  return study;
}

nlohmann::json servoStudySummary(const ProjectiveServoScenario& sc, const ServoStudyOptions& options,
                                 const ServoStudy& study, const std::string& model_source) {
  nlohmann::json per = nlohmann::json::object();
  for (std::size_t c = 0; c < study.controllers.size(); ++c) {
    int ok = 0;
    std::vector<double> times, deg, mm;
    nlohmann::json failures = nlohmann::json::object();
    for (const auto& t : study.trials) {
      const auto& o = t.outcomes[c];
      if (o.converged) {
        ++ok;
        times.push_back(o.time_s);
        deg.push_back(o.final_tool_error_deg);
        mm.push_back(1e3 * o.final_tool_error_m);
      } else {
        failures[o.failure] = failures.value(o.failure, 0) + 1;
      }
    }
    const double n = static_cast<double>(study.trials.size());
    per[study.controllers[c]] = {{"converged", ok},
                                 {"success_rate", n > 0 ? ok / n : 0.0},
                                 {"median_time_s", median(times)},
                                 {"median_final_tool_error_mm", median(mm)},
                                 {"median_final_tool_error_deg", median(deg)},
                                 {"failures", failures}};
  }
  std::vector<double> offm, offd;
  for (const auto& t : study.trials) {
    offm.push_back(t.tool_offset_m);
    offd.push_back(t.tool_offset_deg);
  }
  return {{"scenario", sc.name},
          {"seed", sc.seed},
          {"model", model_source},
          {"trials", static_cast<int>(study.trials.size())},
          {"spread_deg", options.spread / kDeg},
          {"gain", sc.baseline_gain},
          {"noise_sigma_px", sc.sigma_px},
          {"draws_rejected", study.rejected_draws},
          {"median_tool_offset_m", median(offm)},
          {"median_tool_offset_deg", median(offd)},
          {"controllers", per}};
}

void writeServoStudyRunFolder(const std::filesystem::path& out, const ProjectiveServoScenario& sc,
                              const ServoStudyOptions& options, const ServoStudy& study, const std::string& model_source) {
  report::RunFolder folder(out);
  folder.writeJson("summary.json", servoStudySummary(sc, options, study, model_source));
  folder.writeJson("scenario.json", sc.toJson());
  std::vector<std::string> h = {"trial", "start_error_px", "tool_offset_m", "tool_offset_deg"};
  for (int i = 1; i <= 6; ++i) h.push_back("start_q" + std::to_string(i) + "_deg");
  for (int i = 1; i <= 6; ++i) h.push_back("goal_q" + std::to_string(i) + "_deg");
  for (const auto& c : study.controllers)
    for (const char* f : {"_converged", "_time_s", "_tool_error_mm", "_tool_error_deg"}) h.push_back(c + f);
  report::CsvTable csv(h);
  std::string failures = "trial,controller,failure\n";
  for (std::size_t t = 0; t < study.trials.size(); ++t) {
    const auto& tr = study.trials[t];
    std::vector<double> row = {double(t + 1), tr.start_error_px, tr.tool_offset_m, tr.tool_offset_deg};
    for (int i = 0; i < 6; ++i) row.push_back(tr.start(i) / kDeg);
    for (int i = 0; i < 6; ++i) row.push_back(tr.goal(i) / kDeg);
    for (const auto& o : tr.outcomes) {
      row.insert(row.end(), {o.converged ? 1.0 : 0.0, o.time_s, 1e3 * o.final_tool_error_m, o.final_tool_error_deg});
      if (!o.converged) failures += std::to_string(t + 1) + "," + o.controller + ",\"" + o.failure + "\"\n";
    }
    csv.addRow(row);
  }
  folder.writeText("trials.csv", csv.text());
  folder.writeText("failures.csv", failures);
  // One panel per controller: every trial at its initial tool offset, converged (green o) or not (red x).
  report::Figure fig;
  fig.columns = 2;
  fig.width_px = 1400;
  fig.height_px = 1100;
  for (std::size_t c = 0; c < study.controllers.size(); ++c) {
    report::Curve ok{{}, {}, "converged", "go "}, bad{{}, {}, "not converged", "rx "};
    int n_ok = 0;
    for (const auto& t : study.trials) {
      report::Curve& target = t.outcomes[c].converged ? ok : bad;
      n_ok += t.outcomes[c].converged;
      target.x.push_back(t.tool_offset_deg);
      target.y.push_back(t.tool_offset_m);
    }
    char title[128];
    std::snprintf(title, sizeof title, "%s: %d of %zu converged", study.controllers[c].c_str(), n_ok, study.trials.size());
    report::Axes a = report::lineAxes(title, "initial tool rotation error (deg)", "initial tool translation error (m)");
    if (!ok.x.empty()) a.curves.push_back(ok);
    if (!bad.x.empty()) a.curves.push_back(bad);
    a.legend_corner = 2;
    fig.panels.push_back(std::move(a));
  }
  report::savePng(fig, folder.path("study.png"));
  folder.commit();
}

}  // namespace uvs::exp
