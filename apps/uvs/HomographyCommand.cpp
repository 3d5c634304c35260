// uvs homography: homography-based servoing with respect to an unknown plane.
#include "Command.h"
#include "experiments/homography/HomographyReport.h"

namespace uvs::app {

namespace {

class HomographyCommand final : public Command {
 public:
  HomographyCommand()
      : Command({{"homography"},
                 "Homography-based servoing w.r.t. an unknown plane (Vargas, Malis 2005): mean, switching, oracle",
                 "the paper's simulation",
                 "runs/homography"}) {}

 protected:
  void addOptions(CLI::App& cmd) override {
    cmd.add_option("--mode", mode_, "mean | switching | oracle (overrides the scenario's control.mode)")
        ->check(CLI::IsMember({"mean", "switching", "oracle"}));
  }

  int run() override {
    exp::HomographyScenario sc = scenario(exp::HomographyScenario::defaults(), exp::HomographyScenario::fromJson);
    if (!mode_.empty()) sc.mode = homography::modeFromString(mode_);  // checked by CLI11
    if (dumped(sc.toJson())) return kSuccess;
    sc.checkGeometry(options().source());
    const auto outcome = exp::simulateHomography(sc, sc.mode, sc.seed);
    exp::writeHomographyRunFolder(options().out, sc, outcome);
    say("uvs homography: %s mode: %s after %d iterations; false solution detected at iteration %d (%s); "
        "final pose error %.3g m, %.3g deg\n",
        homography::toString(sc.mode), outcome.converged ? "converged" : outcome.failure.c_str(), outcome.iterations,
        outcome.detection_iteration, outcome.true_solution_identified ? "true one kept" : "not identified",
        outcome.final_translation_error_m, outcome.final_rotation_error_deg);
    say("uvs homography: run folder %s\n", options().out.c_str());
    return outcome.converged ? kSuccess : kGoalFailed;
  }

 private:
  std::string mode_;  // empty: the scenario's
};

}  // namespace

std::unique_ptr<Command> makeHomographyCommand() { return std::make_unique<HomographyCommand>(); }

}  // namespace uvs::app
