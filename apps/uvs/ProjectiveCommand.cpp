// uvs projective calibrate | servo | study: projective kinematics of an arm seen by an uncalibrated stereo rig.
#include <Eigen/Core>

#include <cstdio>
#include <stdexcept>

#include "Command.h"
#include "experiments/projective/CalibrationReport.h"
#include "experiments/projective/ServoReport.h"
#include "experiments/projective/ServoStudy.h"
#include "uvs/common/Error.h"
#include "uvs/io/ProjectiveModelFile.h"

namespace uvs::app {

namespace {

class CalibrateCommand final : public Command {
 public:
  CalibrateCommand()
      : Command({{"projective", "calibrate"},
                 "Three-step projective calibration from trial motions (Ruf et al. 1999)",
                 "the paper's experiment",
                 "runs/projective-calibrate"}) {}

 protected:
  int run() override {
    const exp::ProjectiveCalibrationScenario sc =
        scenario(exp::ProjectiveCalibrationScenario{}, exp::ProjectiveCalibrationScenario::fromJson);
    if (dumped(sc.toJson())) return kSuccess;
    const auto run = exp::runProjectiveCalibration(sc, sc.seed);
    exp::writeProjectiveCalibrationRunFolder(options().out, sc, run);
    if (!run.result.ok) {
      say("uvs projective calibrate: FAILED: %s\n", run.result.failure.c_str());
    } else {
      for (const auto& s : run.result.steps)
        say("uvs projective calibrate: %s: %.4f -> %.4f px, %d iterations, %.1f ms\n", s.name.c_str(), s.initial_rms_px,
            s.final_rms_px, s.iterations, s.time_ms);
      say("uvs projective calibrate: noise floor %.4f px; held-out prediction RMS %.4f px, max %.4f px\n",
          run.noise_floor_px, run.heldout_rms_px, run.heldout_max_px);
    }
    say("uvs projective calibrate: run folder %s\n", options().out.c_str());
    return run.result.ok ? kSuccess : kGoalFailed;
  }
};

// The model of --model, or the default calibration of the scenario's arm and markers; checked against the scenario.
projective::ProjectiveModel loadOrCalibrate(const std::string& model_file, const exp::ProjectiveServoScenario& sc,
                                            std::string& source) {
  projective::ProjectiveModel model;
  if (!model_file.empty()) {
    model = io::loadProjectiveModel(model_file);
    source = model_file;
  } else {
    exp::ProjectiveCalibrationScenario cal;
    cal.arm = sc.arm;
    cal.markers = sc.markers;
    cal.trials = sim::defaultTrials(sc.arm);
    const auto run = exp::runProjectiveCalibration(cal, sc.seed);
    if (!run.result.ok) throw std::runtime_error("the default calibration failed: " + run.result.failure);
    model = run.result.model;
    source = "default calibration (seed " + std::to_string(sc.seed) + ")";
  }
  if (model.markers.cols() != static_cast<Eigen::Index>(sc.markers.size()) || model.joints() != 6)
    throw InputError((model_file.empty() ? std::string("model") : model_file) + ": has " + std::to_string(model.joints()) +
                     " joints and " + std::to_string(model.markers.cols()) + " markers; the scenario needs 6 and " +
                     std::to_string(sc.markers.size()));
  return model;
}

const char* kModelHelp = "Calibrated model (model.json of `uvs projective calibrate`); default: calibrate first";

class ServoCommand final : public Command {
 public:
  ServoCommand()
      : Command({{"projective", "servo"},
                 "Joint-velocity servoing with the projective model (Ruf et al. 1999)",
                 "the embedded one",
                 "runs/projective-servo"}) {}

 protected:
  void addOptions(CLI::App& cmd) override {
    cmd.add_option("--model", model_, kModelHelp);
    cmd.add_option("--gain", gains_, "One closed loop per gain (overrides the scenario's gains)")->expected(1, 32);
  }

  int run() override {
    exp::ProjectiveServoScenario sc = scenario(exp::ProjectiveServoScenario{}, exp::ProjectiveServoScenario::fromJson);
    for (double g : gains_)
      if (!(g > 0)) throw InputError("--gain: every gain must be > 0 (got " + std::to_string(g) + ")");
    if (!gains_.empty()) sc.gains = gains_;
    if (dumped(sc.toJson())) return kSuccess;
    std::string source;
    const projective::ProjectiveModel model = loadOrCalibrate(model_, sc, source);
    const exp::ProjectiveServoResult res = exp::runProjectiveServo(sc, model);
    exp::writeProjectiveServoRunFolder(options().out, sc, res, model, source);
    say("uvs projective servo: start %.3g px from the goal images, tool %.3g m and %.3g deg from its goal pose\n",
        res.start_error_px, res.start_tool_offset_m, res.start_tool_offset_deg);
    if (sc.goal_path == exp::ProjectiveServoScenario::GoalPath::planned) printPlannedPath(sc, res);
    bool all = true;
    for (const auto& l : res.loops) {
      all = all && l.converged;
      print(l);
    }
    for (const auto* set : {&res.baselines, &res.sweep})
      for (const auto& l : *set) print(l);
    say("uvs projective servo: run folder %s\n", options().out.c_str());
    return all ? kSuccess : kGoalFailed;
  }

 private:
  void print(const exp::ServoLoop& l) const {
    const std::string gain = l.adaptive ? std::string("adaptive") : "gain " + std::to_string(l.gain).substr(0, 4);
    char joint[48] = "";
    if (l.final_joint_error_rad) std::snprintf(joint, sizeof joint, ", joint error %.3g rad", *l.final_joint_error_rad);
    say("uvs projective servo: %s, %s: %s after %.2f s; image error %.3g / %.3g px%s, "
        "tool error %.3g m %.3g deg, fitted rate %.3g /s, path deviation %.3g px\n",
        l.controller.c_str(), gain.c_str(), l.converged ? "converged" : l.stop_reason.c_str(), l.samples.back().t,
        l.final_error_left_px, l.final_error_right_px, joint, l.final_tool_error_m, l.final_tool_error_deg,
        l.fitted_rate, l.max_path_deviation_px);
  }

  void printPlannedPath(const exp::ProjectiveServoScenario& sc, const exp::ProjectiveServoResult& res) const {
    const std::string truth =
        sc.goal_pose ? "" : ", " + std::to_string((res.planned_goal.q - sc.goal).norm()).substr(0, 7) + " rad from the truth";
    say("uvs projective servo: planned path: goal configuration from the goal images at %.3g px RMS (%d "
        "equally good, the nearest taken)%s; %.3g s quintic in joint space\n",
        res.planned_goal.rms_px, res.planned_goal.solutions, truth.c_str(), res.path_duration_s);
  }

  std::string model_;  // empty: run the default calibration first
  std::vector<double> gains_;
};

class StudyCommand final : public Command {
 public:
  StudyCommand()
      : Command({{"projective", "study"},
                 "Monte Carlo study of the servo: random starts and goals, four controllers",
                 "the embedded servo scenario",
                 "runs/projective-study",
                 "Seed of the draws and the noise (overrides the scenario's)",
                 false}) {}

 protected:
  void addOptions(CLI::App& cmd) override {
    cmd.add_option("--model", model_, kModelHelp);
    cmd.add_option("--trials", trials_, "Number of random start/goal pairs")->capture_default_str();
    cmd.add_option("--spread-deg", spread_deg_, "Start: scenario start +- spread/2 per joint; goal: start +- spread")
        ->capture_default_str();
  }

  int run() override {
    const exp::ProjectiveServoScenario sc =
        scenario(exp::ProjectiveServoScenario{}, exp::ProjectiveServoScenario::fromJson);
    exp::ServoStudyOptions so;
    so.trials = trials_;
    so.spread = spread_deg_ * EIGEN_PI / 180;
    so.validate();
    std::string source;
    const projective::ProjectiveModel model = loadOrCalibrate(model_, sc, source);
    const exp::ServoStudy study = exp::runServoStudy(sc, model, so);
    exp::writeServoStudyRunFolder(options().out, sc, so, study, source);
    const nlohmann::json s = exp::servoStudySummary(sc, so, study, source);
    say("uvs projective study: %d trials, median tool offset %.3g m and %.3g deg, gain %g, noise %g px\n", so.trials,
        s["median_tool_offset_m"].get<double>(), s["median_tool_offset_deg"].get<double>(), sc.baseline_gain,
        sc.sigma_px);
    for (const auto& c : study.controllers) {
      const auto& r = s["controllers"][c];
      say("uvs projective study: %-19s %3d/%d converged (%.0f %%), median time %.3g s, median tool error "
          "%.3g mm %.3g deg, failures %s\n",
          c.c_str(), r["converged"].get<int>(), so.trials, 100 * r["success_rate"].get<double>(),
          r["median_time_s"].get<double>(), r["median_final_tool_error_mm"].get<double>(),
          r["median_final_tool_error_deg"].get<double>(), r["failures"].dump().c_str());
    }
    say("uvs projective study: run folder %s\n", options().out.c_str());
    return kSuccess;
  }

 private:
  std::string model_;
  int trials_ = 40;
  double spread_deg_ = 40.0;
};

}  // namespace

std::vector<std::unique_ptr<Command>> makeProjectiveCommands() {
  std::vector<std::unique_ptr<Command>> c;
  c.push_back(std::make_unique<CalibrateCommand>());
  c.push_back(std::make_unique<ServoCommand>());
  c.push_back(std::make_unique<StudyCommand>());
  return c;
}

}  // namespace uvs::app
