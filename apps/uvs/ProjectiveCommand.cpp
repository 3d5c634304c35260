#include "ProjectiveCommand.h"

#include <cstdio>
#include <iostream>

#include "Command.h"
#include "uvs/io/ProjectiveModelFile.h"
#include "experiments/projective/CalibrationRun.h"
#include "experiments/projective/ServoRun.h"
#include "experiments/projective/ServoStudy.h"

namespace uvs::app {

CLI::App* setupProjective(CLI::App& parent, ProjectiveCommands& commands) {
  ProjectiveCalibrateOptions& o = commands.calibrate;
  ProjectiveServoOptions& so = commands.servo;
  ProjectiveStudyOptions& st = commands.study;
  CLI::App* cmd = parent.add_subcommand("projective", "Projective kinematics of an arm seen by an uncalibrated stereo rig");
  cmd->require_subcommand(1);
  CLI::App* cal = cmd->add_subcommand("calibrate", "Three-step projective calibration from trial motions (Ruf et al. 1999)");
  cal->add_option("scenario", o.scenario, "Scenario file (.json, .yaml); default: the paper's experiment");
  cal->add_option("--out", o.out, "Run folder to write (replaced if it holds an earlier run)")->capture_default_str();
  cal->add_option("--seed", o.seed, "Seed of the pixel noise (overrides the scenario's)");
  cal->add_flag("--dump-scenario", o.dump_scenario, "Print the resolved scenario as JSON and exit");
  cal->add_flag("--quiet,-q", o.quiet, "Print nothing on success");
  commands.calibrate_cmd = cal;
  CLI::App* sv = cmd->add_subcommand("servo", "Joint-velocity servoing with the projective model (Ruf et al. 1999)");
  sv->add_option("scenario", so.scenario, "Scenario file (.json, .yaml); default: the embedded one");
  sv->add_option("--model", so.model, "Calibrated model (model.json of `uvs projective calibrate`); default: calibrate first");
  sv->add_option("--gain", so.gains, "One closed loop per gain (overrides the scenario's gains)")->expected(1, 32);
  sv->add_option("--out", so.out, "Run folder to write (replaced if it holds an earlier run)")->capture_default_str();
  sv->add_option("--seed", so.seed, "Seed of the pixel noise (overrides the scenario's)");
  sv->add_flag("--dump-scenario", so.dump_scenario, "Print the resolved scenario as JSON and exit");
  sv->add_flag("--quiet,-q", so.quiet, "Print nothing on success");
  commands.servo_cmd = sv;
  CLI::App* sd = cmd->add_subcommand("study", "Monte Carlo study of the servo: random starts and goals, four controllers");
  sd->add_option("scenario", st.scenario, "Servo scenario file (.json, .yaml); default: the embedded one");
  sd->add_option("--model", st.model, "Calibrated model (model.json of `uvs projective calibrate`); default: calibrate first");
  sd->add_option("--trials", st.trials, "Number of random start/goal pairs")->capture_default_str();
  sd->add_option("--spread-deg", st.spread_deg, "Start: scenario start +- spread/2 per joint; goal: start +- spread")
      ->capture_default_str();
  sd->add_option("--out", st.out, "Run folder to write (replaced if it holds an earlier run)")->capture_default_str();
  sd->add_option("--seed", st.seed, "Seed of the draws and the noise (overrides the scenario's)");
  sd->add_flag("--quiet,-q", st.quiet, "Print nothing on success");
  commands.study_cmd = sd;
  return cmd;
}

int runProjectiveCalibrate(const ProjectiveCalibrateOptions& o) {
  return guarded("projective calibrate", [&]() {
    exp::ProjectiveCalibrationScenario sc =
        o.scenario.empty() ? exp::ProjectiveCalibrationScenario{}
                           : exp::ProjectiveCalibrationScenario::fromJson(io::loadDocument(o.scenario), o.scenario);
    if (o.seed) sc.seed = *o.seed;
    if (o.dump_scenario) {
      std::cout << sc.toJson().dump(2) << '\n';
      return int(kSuccess);
    }
    const auto run = exp::runProjectiveCalibration(sc, sc.seed);
    exp::writeProjectiveCalibrationRunFolder(o.out, sc, run);
    if (!o.quiet) {
      if (!run.result.ok) {
        std::printf("uvs projective calibrate: FAILED: %s\n", run.result.failure.c_str());
      } else {
        for (const auto& s : run.result.steps)
          std::printf("uvs projective calibrate: %s: %.4f -> %.4f px, %d iterations, %.1f ms\n", s.name.c_str(),
                      s.initial_rms_px, s.final_rms_px, s.iterations, s.time_ms);
        std::printf("uvs projective calibrate: noise floor %.4f px; held-out prediction RMS %.4f px, max %.4f px\n",
                    run.noise_floor_px, run.heldout_rms_px, run.heldout_max_px);
      }
      std::printf("uvs projective calibrate: run folder %s\n", o.out.c_str());
    }
    return int(run.result.ok ? kSuccess : kGoalFailed);
  });
}

namespace {
// The model of --model, or the default calibration of the scenario's arm and markers; checked against the scenario.
projective::ProjectiveModel loadOrCalibrate(const std::string& model_file, const exp::ProjectiveServoScenario& sc,
                                            std::string& source) {
  projective::ProjectiveModel model;
  if (!model_file.empty()) {
    model = io::projectiveModelFromJson(io::loadDocument(model_file), model_file);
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
}  // namespace

int runProjectiveServo(const ProjectiveServoOptions& o) {
  return guarded("projective servo", [&]() {
    exp::ProjectiveServoScenario sc = o.scenario.empty()
                                          ? exp::ProjectiveServoScenario{}
                                          : exp::ProjectiveServoScenario::fromJson(io::loadDocument(o.scenario), o.scenario);
    if (o.seed) sc.seed = *o.seed;
    for (double g : o.gains)
      if (!(g > 0)) throw InputError("--gain: every gain must be > 0 (got " + std::to_string(g) + ")");
    if (!o.gains.empty()) sc.gains = o.gains;
    if (o.dump_scenario) {
      std::cout << sc.toJson().dump(2) << '\n';
      return int(kSuccess);
    }
    std::string source;
    const projective::ProjectiveModel model = loadOrCalibrate(o.model, sc, source);
    const exp::ProjectiveServoResult res = exp::runProjectiveServo(sc, model);
    exp::writeProjectiveServoRunFolder(o.out, sc, res, model, source);
    bool all = true;
    auto print = [&](const exp::ServoLoop& l) {
      const std::string gain = l.adaptive ? std::string("adaptive") : "gain " + std::to_string(l.gain).substr(0, 4);
      char joint[48] = "";
      if (l.final_joint_error_rad) std::snprintf(joint, sizeof joint, ", joint error %.3g rad", *l.final_joint_error_rad);
      std::printf("uvs projective servo: %s, %s: %s after %.2f s; image error %.3g / %.3g px%s, "
                  "tool error %.3g m %.3g deg, fitted rate %.3g /s, path deviation %.3g px\n",
                  l.controller.c_str(), gain.c_str(), l.converged ? "converged" : l.stop_reason.c_str(),
                  l.samples.back().t, l.final_error_left_px, l.final_error_right_px, joint, l.final_tool_error_m,
                  l.final_tool_error_deg, l.fitted_rate, l.max_path_deviation_px);
    };
    if (!o.quiet)
      std::printf("uvs projective servo: start %.3g px from the goal images, tool %.3g m and %.3g deg from its goal pose\n",
                  res.start_error_px, res.start_tool_offset_m, res.start_tool_offset_deg);
    if (!o.quiet && sc.goal_path == exp::ProjectiveServoScenario::GoalPath::planned)
      std::printf("uvs projective servo: planned path: goal configuration from the goal images at %.3g px RMS (%d "
                  "equally good, the nearest taken)%s; %.3g s quintic in joint space\n",
                  res.planned_goal.rms_px, res.planned_goal.solutions,
                  sc.goal_pose ? ""
                               : (", " + std::to_string((res.planned_goal.q - sc.goal).norm()).substr(0, 7) +
                                  " rad from the truth")
                                     .c_str(),
                  res.path_duration_s);
    for (const auto& l : res.loops) {
      all = all && l.converged;
      if (!o.quiet) print(l);
    }
    if (!o.quiet)
      for (const auto* set : {&res.baselines, &res.sweep})
        for (const auto& l : *set) print(l);
    if (!o.quiet) std::printf("uvs projective servo: run folder %s\n", o.out.c_str());
    return int(all ? kSuccess : kGoalFailed);
  });
}

int runProjectiveStudy(const ProjectiveStudyOptions& o) {
  return guarded("projective study", [&]() {
    exp::ProjectiveServoScenario sc = o.scenario.empty()
                                          ? exp::ProjectiveServoScenario{}
                                          : exp::ProjectiveServoScenario::fromJson(io::loadDocument(o.scenario), o.scenario);
    if (o.seed) sc.seed = *o.seed;
    exp::ServoStudyOptions so;
    so.trials = o.trials;
    so.spread = o.spread_deg * EIGEN_PI / 180;
    so.validate();
    std::string source;
    const projective::ProjectiveModel model = loadOrCalibrate(o.model, sc, source);
    const exp::ServoStudy study = exp::runServoStudy(sc, model, so);
    exp::writeServoStudyRunFolder(o.out, sc, so, study, source);
    if (!o.quiet) {
      const nlohmann::json s = exp::servoStudySummary(sc, so, study, source);
      std::printf("uvs projective study: %d trials, median tool offset %.3g m and %.3g deg, gain %g, noise %g px\n",
                  so.trials, s["median_tool_offset_m"].get<double>(), s["median_tool_offset_deg"].get<double>(),
                  sc.baseline_gain, sc.sigma_px);
      for (const auto& c : study.controllers) {
        const auto& r = s["controllers"][c];
        std::printf("uvs projective study: %-19s %3d/%d converged (%.0f %%), median time %.3g s, median tool error "
                    "%.3g mm %.3g deg, failures %s\n",
                    c.c_str(), r["converged"].get<int>(), so.trials, 100 * r["success_rate"].get<double>(),
                    r["median_time_s"].get<double>(), r["median_final_tool_error_mm"].get<double>(),
                    r["median_final_tool_error_deg"].get<double>(), r["failures"].dump().c_str());
      }
      std::printf("uvs projective study: run folder %s\n", o.out.c_str());
    }
    return int(kSuccess);
  });
}

}  // namespace uvs::app
