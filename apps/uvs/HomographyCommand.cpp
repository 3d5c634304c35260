#include "HomographyCommand.h"

#include <cstdio>
#include <iostream>

#include "Command.h"
#include "experiments/homography/HomographyRun.h"
#include "uvs/io/ScenarioReader.h"

namespace uvs::app {

CLI::App* setupHomography(CLI::App& parent, HomographyOptions& o) {
  CLI::App* cmd = parent.add_subcommand(
      "homography", "Homography-based servoing w.r.t. an unknown plane (Vargas, Malis 2005): mean, switching, oracle");
  cmd->add_option("scenario", o.scenario, "Scenario file (.json, .yaml); default: the paper's simulation");
  cmd->add_option("--mode", o.mode, "mean | switching | oracle (overrides the scenario's control.mode)")
      ->check(CLI::IsMember({"mean", "switching", "oracle"}));
  cmd->add_option("--out", o.out, "Run folder to write (replaced if it holds an earlier run)")->capture_default_str();
  cmd->add_option("--seed", o.seed, "Seed of the pixel noise (overrides the scenario's)");
  cmd->add_flag("--dump-scenario", o.dump_scenario, "Print the resolved scenario as JSON and exit");
  cmd->add_flag("--quiet,-q", o.quiet, "Print nothing on success");
  return cmd;
}

int runHomography(const HomographyOptions& o) {
  return guarded("homography", [&]() {
    exp::HomographyScenario sc = o.scenario.empty()
                                     ? exp::HomographyScenario::defaults()
                                     : exp::HomographyScenario::fromJson(io::loadDocument(o.scenario), o.scenario);
    if (o.seed) sc.seed = *o.seed;
    if (!o.mode.empty()) sc.mode = homography::modeFromString(o.mode);  // checked by CLI11
    if (o.dump_scenario) {
      std::cout << sc.toJson().dump(2) << '\n';
      return int(kSuccess);
    }
    sc.checkGeometry(o.scenario.empty() ? "default scenario" : o.scenario);
    const auto outcome = exp::simulateHomography(sc, sc.mode, sc.seed);
    exp::writeHomographyRunFolder(o.out, sc, outcome);
    if (!o.quiet) {
      std::printf("uvs homography: %s mode: %s after %d iterations; false solution detected at iteration %d (%s); "
                  "final pose error %.3g m, %.3g deg\n",
                  homography::toString(sc.mode), outcome.converged ? "converged" : outcome.failure.c_str(), outcome.iterations,
                  outcome.detection_iteration, outcome.true_solution_identified ? "true one kept" : "not identified",
                  outcome.final_translation_error_m, outcome.final_rotation_error_deg);
      std::printf("uvs homography: run folder %s\n", o.out.c_str());
    }
    return int(outcome.converged ? kSuccess : kGoalFailed);
  });
}

}  // namespace uvs::app
