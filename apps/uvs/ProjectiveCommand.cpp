#include "ProjectiveCommand.h"

#include <cstdio>
#include <iostream>

#include "Command.h"
#include "uvs/sim/ProjectiveCalibrationRun.h"

namespace uvs::app {

CLI::App* setupProjective(CLI::App& parent, ProjectiveCalibrateOptions& o, CLI::App*& calibrate_cmd) {
  CLI::App* cmd = parent.add_subcommand("projective", "Projective kinematics of an arm seen by an uncalibrated stereo rig");
  cmd->require_subcommand(1);
  CLI::App* cal = cmd->add_subcommand("calibrate", "Three-step projective calibration from trial motions (Ruf et al. 1999)");
  cal->add_option("scenario", o.scenario, "Scenario file (.json, .yaml); default: the paper's experiment");
  cal->add_option("--out", o.out, "Run folder to write (replaced if it holds an earlier run)")->capture_default_str();
  cal->add_option("--seed", o.seed, "Seed of the pixel noise (overrides the scenario's)");
  cal->add_flag("--dump-scenario", o.dump_scenario, "Print the resolved scenario as JSON and exit");
  cal->add_flag("--quiet,-q", o.quiet, "Print nothing on success");
  calibrate_cmd = cal;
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

}  // namespace uvs::app
