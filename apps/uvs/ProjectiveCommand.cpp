#include "ProjectiveCommand.h"

#include <cstdio>
#include <iostream>

#include "Command.h"
#include "uvs/sim/ProjectiveCalibrationRun.h"
#include "uvs/sim/ProjectiveServoRun.h"

namespace uvs::app {

CLI::App* setupProjective(CLI::App& parent, ProjectiveCalibrateOptions& o, CLI::App*& calibrate_cmd,
                          ProjectiveServoOptions& so, CLI::App*& servo_cmd) {
  CLI::App* cmd = parent.add_subcommand("projective", "Projective kinematics of an arm seen by an uncalibrated stereo rig");
  cmd->require_subcommand(1);
  CLI::App* cal = cmd->add_subcommand("calibrate", "Three-step projective calibration from trial motions (Ruf et al. 1999)");
  cal->add_option("scenario", o.scenario, "Scenario file (.json, .yaml); default: the paper's experiment");
  cal->add_option("--out", o.out, "Run folder to write (replaced if it holds an earlier run)")->capture_default_str();
  cal->add_option("--seed", o.seed, "Seed of the pixel noise (overrides the scenario's)");
  cal->add_flag("--dump-scenario", o.dump_scenario, "Print the resolved scenario as JSON and exit");
  cal->add_flag("--quiet,-q", o.quiet, "Print nothing on success");
  calibrate_cmd = cal;
  CLI::App* sv = cmd->add_subcommand("servo", "Joint-velocity servoing with the projective model (Ruf et al. 1999)");
  sv->add_option("scenario", so.scenario, "Scenario file (.json, .yaml); default: the embedded one");
  sv->add_option("--model", so.model, "Calibrated model (model.json of `uvs projective calibrate`); default: calibrate first");
  sv->add_option("--gain", so.gains, "One closed loop per gain (overrides the scenario's gains)")->expected(1, 32);
  sv->add_option("--out", so.out, "Run folder to write (replaced if it holds an earlier run)")->capture_default_str();
  sv->add_option("--seed", so.seed, "Seed of the pixel noise (overrides the scenario's)");
  sv->add_flag("--dump-scenario", so.dump_scenario, "Print the resolved scenario as JSON and exit");
  sv->add_flag("--quiet,-q", so.quiet, "Print nothing on success");
  servo_cmd = sv;
  return cmd;
}

int runProjectiveCalibrate(const ProjectiveCalibrateOptions& o) {
  return guarded("projective calibrate", [&]() {
    sim::ProjectiveCalibrationScenario sc =
        o.scenario.empty() ? sim::ProjectiveCalibrationScenario{}
                           : sim::ProjectiveCalibrationScenario::fromJson(sim::loadDocument(o.scenario), o.scenario);
    if (o.seed) sc.seed = *o.seed;
    if (o.dump_scenario) {
      std::cout << sc.toJson().dump(2) << '\n';
      return int(kSuccess);
    }
    const auto run = sim::runProjectiveCalibration(sc, sc.seed);
    sim::writeProjectiveCalibrationRunFolder(o.out, sc, run);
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

int runProjectiveServo(const ProjectiveServoOptions& o) {
  return guarded("projective servo", [&]() {
    sim::ProjectiveServoScenario sc = o.scenario.empty()
                                          ? sim::ProjectiveServoScenario{}
                                          : sim::ProjectiveServoScenario::fromJson(sim::loadDocument(o.scenario), o.scenario);
    if (o.seed) sc.seed = *o.seed;
    for (double g : o.gains)
      if (!(g > 0)) throw InputError("--gain: every gain must be > 0 (got " + std::to_string(g) + ")");
    if (!o.gains.empty()) sc.gains = o.gains;
    if (o.dump_scenario) {
      std::cout << sc.toJson().dump(2) << '\n';
      return int(kSuccess);
    }
    projective::ProjectiveModel model;
    std::string source;
    if (!o.model.empty()) {
      model = sim::projectiveModelFromJson(sim::loadDocument(o.model), o.model);
      source = o.model;
    } else {
      sim::ProjectiveCalibrationScenario cal;
      cal.arm = sc.arm;
      cal.markers = sc.markers;
      cal.trials = sim::defaultTrials(sc.arm);
      const auto run = sim::runProjectiveCalibration(cal, sc.seed);
      if (!run.result.ok) throw std::runtime_error("the default calibration failed: " + run.result.failure);
      model = run.result.model;
      source = "default calibration (seed " + std::to_string(sc.seed) + ")";
    }
    if (model.markers.cols() != static_cast<Eigen::Index>(sc.markers.size()) || model.joints() != 6)
      throw InputError((o.model.empty() ? std::string("model") : o.model) + ": has " + std::to_string(model.joints()) +
                       " joints and " + std::to_string(model.markers.cols()) + " markers; the scenario needs 6 and " +
                       std::to_string(sc.markers.size()));
    const sim::ProjectiveServoResult res = sim::runProjectiveServo(sc, model);
    sim::writeProjectiveServoRunFolder(o.out, sc, res, model, source);
    bool all = true;
    auto print = [&](const sim::ServoLoop& l) {
      const std::string gain = l.adaptive ? std::string("adaptive") : "gain " + std::to_string(l.gain).substr(0, 4);
      std::printf("uvs projective servo: %s, %s: %s after %.2f s; image error %.3g / %.3g px, joint error %.3g rad, "
                  "tool error %.3g m %.3g deg, fitted rate %.3g /s, path deviation %.3g px\n",
                  l.controller.c_str(), gain.c_str(), l.converged ? "converged" : l.stop_reason.c_str(),
                  l.samples.back().t, l.final_error_left_px, l.final_error_right_px, l.final_joint_error_rad,
                  l.final_tool_error_m, l.final_tool_error_deg, l.fitted_rate, l.max_path_deviation_px);
    };
    if (!o.quiet)
      std::printf("uvs projective servo: start %.3g px from the goal images, tool %.3g m and %.3g deg from its goal pose\n",
                  res.start_error_px, res.start_tool_offset_m, res.start_tool_offset_deg);
    if (!o.quiet && sc.goal_path == "planned")
      std::printf("uvs projective servo: planned path: goal configuration from the goal images at %.3g px RMS (%d "
                  "equally good, the nearest taken), %.3g rad from the truth; %.3g s quintic in joint space\n",
                  res.planned_goal.rms_px, res.planned_goal.solutions, (res.planned_goal.q - sc.goal).norm(),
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

}  // namespace uvs::app
