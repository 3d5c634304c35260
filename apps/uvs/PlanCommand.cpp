#include "PlanCommand.h"

#include <cstdio>
#include <iostream>

#include "Command.h"
#include "experiments/plan/PlanReport.h"
#include "experiments/plan/PlanScenario.h"
#include "experiments/plan/PlanRun.h"
#include "uvs/io/ScenarioReader.h"

namespace uvs::app {

CLI::App* setupPlan(CLI::App& parent, PlanOptions& o) {
  CLI::App* cmd = parent.add_subcommand(
      "plan",
      "Plan a constrained camera path for a unified-model camera (Shen, Chesi, Hung 2010) and track it by IBVS; "
      "ideal and real runs with baselines");
  cmd->add_option("scenario", o.scenario, "Scenario file (.json, .yaml); default: the paper's example");
  cmd->add_option("--out", o.out, "Run folder to write (replaced if it holds an earlier run)")->capture_default_str();
  cmd->add_option("--seed", o.seed, "Seed of the pixel noise (overrides the scenario's)");
  cmd->add_flag("--dump-scenario", o.dump_scenario, "Print the resolved scenario as JSON and exit");
  cmd->add_flag("--quiet,-q", o.quiet, "Print nothing on success");
  return cmd;
}

namespace {
void printRun(const exp::PlanRun& r) {
  if (!r.ok) {
    std::printf("uvs plan: %s run: %s\n", r.label.c_str(), r.failure.c_str());
    return;
  }
  const auto& p = r.plan;
  std::printf("uvs plan: %s run: %s, sigma = %d, tau = %d, G* = %.4f, %.1f ms (%s); worst margin %s %.4g\n",
              r.label.c_str(), p.feasible ? "feasible" : "INFEASIBLE", p.path.sigma(), p.path.tau(), p.certificate.G,
              p.time_ms, p.algorithm.c_str(), p.certificate.worst().kind.c_str(), p.certificate.worst().raw);
  if (!p.feasible) {
    std::printf("uvs plan: %s run: %s\n", r.label.c_str(), p.status.c_str());
    return;
  }
  const auto& t = r.tracking;
  std::printf("uvs plan: %s run: tracking %s; final image error %.3g px, pose error %.3g m %.3g deg, max deviation %.3g px\n",
              r.label.c_str(), t.converged ? "converged" : t.failure.c_str(), t.final_image_error_px,
              t.final_translation_error_m, t.final_rotation_error_deg, t.max_deviation_px);
}
}  // namespace

int runPlan(const PlanOptions& o) {
  return guarded("plan", [&]() {
    exp::PlanScenario sc = o.scenario.empty() ? exp::PlanScenario::defaults()
                                              : exp::PlanScenario::fromJson(io::loadDocument(o.scenario), o.scenario);
    if (o.seed) sc.seed = *o.seed;
    if (o.dump_scenario) {
      std::cout << sc.toJson().dump(2) << '\n';
      return int(kSuccess);
    }
    sc.checkGeometry(o.scenario.empty() ? "default scenario" : o.scenario);
    const exp::PlanOutcome outcome = exp::simulatePlan(sc, sc.seed);
    exp::writePlanRunFolder(o.out, sc, outcome);
    if (!o.quiet) {
      if (outcome.ideal) printRun(*outcome.ideal);
      if (outcome.real) printRun(*outcome.real);
      const auto& b = outcome.baselines;
      if (b.straight)
        std::printf("uvs plan: baseline straight path: %s (worst margin %s %.4g)\n",
                    b.straight->feasible() ? "feasible" : "violates its constraints", b.straight->worst().kind.c_str(),
                    b.straight->worst().raw);
      if (b.ibvs)
        std::printf("uvs plan: baseline plain IBVS: %s, min obstacle clearance %.3g m%s\n",
                    b.ibvs->converged ? "converged" : b.ibvs->failure.c_str(), b.ibvs->min_obstacle_clearance_m,
                    b.ibvs->min_obstacle_clearance_m < 0 ? " (collision)" : "");
      if (b.perspective)
        std::printf("uvs plan: baseline perspective camera (xi = 0): %s\n",
                    b.perspective->feasible ? "feasible" : b.perspective->status.c_str());
      std::printf("uvs plan: run folder %s\n", o.out.c_str());
    }
    return int(outcome.success() ? kSuccess : kGoalFailed);
  });
}

}  // namespace uvs::app
