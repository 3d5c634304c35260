#include "IbvsCommand.h"

#include <cstdio>
#include <iostream>

#include "Command.h"
#include "experiments/ibvs/IbvsReport.h"
#include "experiments/ibvs/IbvsScenario.h"
#include "experiments/ibvs/IbvsRun.h"
#include "uvs/io/ScenarioReader.h"

namespace uvs::app {

CLI::App* setupIbvs(CLI::App& parent, IbvsOptions& o) {
  CLI::App* cmd = parent.add_subcommand(
      "ibvs", "Eye-in-hand IBVS of a unified-model camera on vpSimulatorCamera, with a perspective baseline");
  cmd->add_option("scenario", o.scenario, "Scenario file (.json, .yaml); default: the embedded scenario");
  cmd->add_option("--out", o.out, "Run folder to write (replaced if it holds an earlier run)")->capture_default_str();
  cmd->add_option("--seed", o.seed, "Seed of the pixel noise (overrides the scenario's)");
  cmd->add_flag("--dump-scenario", o.dump_scenario, "Print the resolved scenario as JSON and exit");
  cmd->add_flag("--quiet,-q", o.quiet, "Print nothing on success");
  return cmd;
}

int runIbvs(const IbvsOptions& o) {
  return guarded("ibvs", [&]() {
    exp::IbvsScenario sc = o.scenario.empty() ? exp::IbvsScenario::defaults()
                                              : exp::IbvsScenario::fromJson(io::loadDocument(o.scenario), o.scenario);
    if (o.seed) sc.seed = *o.seed;
    if (o.dump_scenario) {
      std::cout << sc.toJson().dump(2) << '\n';
      return int(kSuccess);
    }
    const std::string source = o.scenario.empty() ? "default scenario" : o.scenario;
    sc.checkGeometry(source);
    const UnifiedCamera camera = sc.camera.make();
    const exp::IbvsOutcome outcome = exp::simulateIbvs(sc, camera, sc.seed);
    std::optional<exp::IbvsOutcome> perspective;
    if (sc.perspective_baseline && sc.camera.xi != 0.0) perspective = exp::simulateIbvs(sc, camera.withXi(0.0), sc.seed);
    exp::writeIbvsRunFolder(o.out, sc, outcome, perspective ? &*perspective : nullptr);
    if (!o.quiet) {
      std::printf("uvs ibvs: %s (xi = %g): %s after %d iterations; image error %.3g px, pose error %.3g m, %.3g deg\n",
                  sc.name.c_str(), sc.camera.xi, outcome.converged ? "converged" : outcome.failure.c_str(),
                  outcome.iterations, outcome.final_image_error_px, outcome.final_translation_error_m,
                  outcome.final_rotation_error_deg);
      if (perspective)
        std::printf("uvs ibvs: perspective baseline (xi = 0): %s\n",
                    perspective->converged ? "converged" : perspective->failure.c_str());
      std::printf("uvs ibvs: run folder %s\n", o.out.c_str());
    }
    return int(outcome.converged ? kSuccess : kGoalFailed);
  });
}

}  // namespace uvs::app
