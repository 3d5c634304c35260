// uvs projective calibrate | servo | study: projective kinematics of an arm seen by an uncalibrated stereo rig.
#include <Eigen/Core>

#include <cstdio>
#include <stdexcept>

#include <optional>

#include "Command.h"
#include "StudyCommand.h"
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
    const experiments::ProjectiveCalibrationScenario sc =
        scenario(experiments::ProjectiveCalibrationScenario{}, experiments::ProjectiveCalibrationScenario::fromJson);
    if (dumped(sc.toJson())) return kSuccess;
    const auto run = experiments::runProjectiveCalibration(sc, sc.seed);
    experiments::writeProjectiveCalibrationRunFolder(options().out, sc, run);
    if (!run.result.ok()) {
      say("uvs projective calibrate: FAILED: %s\n", run.result.status.message.c_str());
    } else {
      for (const auto& s : run.result.steps)
        say("uvs projective calibrate: %s: %.4f -> %.4f px, %d iterations, %.1f ms\n", s.name.c_str(), s.initial_rms_px,
            s.final_rms_px, s.iterations, s.time_ms);
      say("uvs projective calibrate: noise floor %.4f px; held-out prediction RMS %.4f px, max %.4f px\n",
          run.noise_floor_px, run.heldout_rms_px, run.heldout_max_px);
      if (run.upgrade.ok()) {
        std::string angles, ratios;
        for (std::size_t i = 0; i < run.upgrade.invariants.angle_deg.size(); ++i) {
          char b[64];
          std::snprintf(b, sizeof b, "%s%.2f (%.2f)", i ? ", " : "", run.upgrade.invariants.angle_deg[i],
                        run.true_invariants.angle_deg[i]);
          angles += b;
          std::snprintf(b, sizeof b, "%s%.3f (%.3f)", i ? ", " : "", run.upgrade.invariants.distance_ratio[i],
                        run.true_invariants.distance_ratio[i]);
          ratios += b;
        }
        say("uvs projective calibrate: metric upgrade: angles between consecutive axes %s deg; distances / the "
            "largest %s (the arm's in brackets)\n", angles.c_str(), ratios.c_str());
      } else {
        say("uvs projective calibrate: metric upgrade refused: %s\n", run.upgrade.status.message.c_str());
      }
    }
    say("uvs projective calibrate: run folder %s\n", options().out.c_str());
    return run.result.ok() ? kSuccess : kGoalFailed;
  }
};

// The model of --model, or the default calibration of the scenario's arm and markers; checked against the scenario.
projective::ProjectiveModel loadOrCalibrate(const std::string& model_file, const experiments::ProjectiveServoScenario& sc,
                                            std::string& source) {
  projective::ProjectiveModel model;
  if (!model_file.empty()) {
    model = io::loadProjectiveModel(model_file);
    source = model_file;
  } else {
    experiments::ProjectiveCalibrationScenario cal;
    cal.arm = sc.arm;
    cal.markers = sc.markers;
    cal.trials = sim::defaultTrials(sc.arm);
    const auto run = experiments::runProjectiveCalibration(cal, sc.seed);
    if (!run.result.ok()) throw std::runtime_error("the default calibration failed: " + run.result.status.message);
    model = run.result.model;
    source = "default calibration (seed " + std::to_string(sc.seed) + ")";
  }
  if (model.markers.cols() != static_cast<Eigen::Index>(sc.markers.size()) || model.joints() != 6)
    throw common::InputError((model_file.empty() ? std::string("model") : model_file) + ": has " + std::to_string(model.joints()) +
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
    experiments::ProjectiveServoScenario sc = scenario(experiments::ProjectiveServoScenario{}, experiments::ProjectiveServoScenario::fromJson);
    for (double g : gains_)
      if (!(g > 0)) throw common::InputError("--gain: every gain must be > 0 (got " + std::to_string(g) + ")");
    if (!gains_.empty()) sc.gains = gains_;
    if (dumped(sc.toJson())) return kSuccess;
    std::string source;
    const projective::ProjectiveModel model = loadOrCalibrate(model_, sc, source);
    std::optional<experiments::MediaStaging> media;
    if (sc.measurement.images()) media.emplace(options().out);
    const experiments::ProjectiveServoResult res = experiments::runProjectiveServo(sc, model, media ? &*media : nullptr);
    experiments::writeProjectiveServoRunFolder(options().out, sc, res, model, source, media ? &*media : nullptr);
    say("uvs projective servo: start %.3g px from the goal images, tool %.3g m and %.3g deg from its goal pose\n",
        res.start_error_px, res.start_tool_offset_m, res.start_tool_offset_deg);
    if (sc.goal_path == experiments::ProjectiveServoScenario::GoalPath::planned) printPlannedPath(sc, res);
    bool all = true;
    for (const auto& l : res.loops) {
      all = all && l.converged;
      print(l);
    }
    for (const auto* set : {&res.baselines, &res.sweep})
      for (const auto& l : *set) print(l);
    if (res.images && !res.loops.empty()) {
      const auto& im = res.loops.front().imaging;
      say("uvs projective servo: measured on images (vpDot2 dots, both cameras); first loop's detection error "
          "%.3g / %.3g px RMS, %.3g / %.3g px max (left / right) over %d frames\n",
          im.left.detection.rms_px, im.right.detection.rms_px, im.left.detection.max_px, im.right.detection.max_px,
          im.left.detection.frames);
    }
    say("uvs projective servo: run folder %s\n", options().out.c_str());
    return all ? kSuccess : kGoalFailed;
  }

 private:
  void print(const experiments::ServoLoop& l) const {
    const std::string gain = l.adaptive ? std::string("adaptive") : "gain " + std::to_string(l.gain).substr(0, 4);
    char joint[48] = "";
    if (l.final_joint_error_rad) std::snprintf(joint, sizeof joint, ", joint error %.3g rad", *l.final_joint_error_rad);
    say("uvs projective servo: %s, %s: %s after %.2f s; image error %.3g / %.3g px%s, "
        "tool error %.3g m %.3g deg, fitted rate %.3g /s, path deviation %.3g px\n",
        l.controller.c_str(), gain.c_str(), l.converged ? "converged" : l.stop_reason.c_str(), l.samples.back().t,
        l.final_error_left_px, l.final_error_right_px, joint, l.final_tool_error_m, l.final_tool_error_deg,
        l.fitted_rate, l.max_path_deviation_px);
  }

  void printPlannedPath(const experiments::ProjectiveServoScenario& sc, const experiments::ProjectiveServoResult& res) const {
    const std::string truth =
        sc.goal_pose ? "" : ", " + std::to_string((res.planned_goal.q - sc.goal).norm()).substr(0, 7) + " rad from the truth";
    say("uvs projective servo: planned path: goal configuration from the goal images at %.3g px RMS (%d "
        "equally good, the nearest taken)%s; %.3g s quintic in joint space\n",
        res.planned_goal.rms_px, res.planned_goal.solutions, truth.c_str(), res.path_duration_s);
  }

  std::string model_;  // empty: run the default calibration first
  std::vector<double> gains_;
};

class ProjectiveStudyCommand final : public StudyCommand {
 public:
  ProjectiveStudyCommand()
      : StudyCommand({{"projective", "study"},
                      "The servo over drawn start and goal configurations, four controllers per trial; the truth "
                      "decides each: reached, declined before moving, or failed",
                      "the embedded servo scenario",
                      "runs/projective-study",
                      "Seed of the study (trial t uses a seed derived from it and t)",
                      true},
                     100) {}

 protected:
  void addStudyOptions(CLI::App& cmd) override {
    cmd.add_option("--model", model_, kModelHelp);
    cmd.add_option("--spread-deg", spread_deg_, "Overrides the scenario's study.spread_deg: start = start +- spread/2 "
                                                "per joint, goal = start +- spread");
  }

  int run() override {
    experiments::ProjectiveServoScenario sc = scenario(experiments::ProjectiveServoScenario{}, experiments::ProjectiveServoScenario::fromJson);
    if (spread_deg_) {
      if (!(*spread_deg_ > 0 && *spread_deg_ <= 180))
        throw common::InputError("--spread-deg: must be in (0, 180] (got " + experiments::numberText(*spread_deg_) + ")");
      sc.study.spread = *spread_deg_ * EIGEN_PI / 180;
    }
    if (dumped(sc.toJson())) return kSuccess;
    const study::StudyPlan p = plan(sc.seed);
    std::string source;
    const projective::ProjectiveModel model = loadOrCalibrate(model_, sc, source);
    finish(experiments::runServoStudy(sc, model, source, p, progress()));
    return kSuccess;
  }

 private:
  std::string model_;
  std::optional<double> spread_deg_;
};

}  // namespace

std::vector<std::unique_ptr<Command>> makeProjectiveCommands() {
  std::vector<std::unique_ptr<Command>> c;
  c.push_back(std::make_unique<CalibrateCommand>());
  c.push_back(std::make_unique<ServoCommand>());
  c.push_back(std::make_unique<ProjectiveStudyCommand>());
  return c;
}

}  // namespace uvs::app
