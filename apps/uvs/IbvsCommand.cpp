// uvs ibvs: eye-in-hand IBVS of a unified-model camera, with a perspective baseline.
#include <optional>

#include "Command.h"
#include "experiments/ibvs/IbvsReport.h"
#include "experiments/ibvs/IbvsRun.h"
#include "experiments/ibvs/IbvsScenario.h"

namespace uvs::app {

namespace {

class IbvsCommand final : public Command {
 public:
  IbvsCommand()
      : Command({{"ibvs"},
                 "Eye-in-hand IBVS of a unified-model camera on vpSimulatorCamera, with a perspective baseline",
                 "the embedded scenario",
                 "runs/ibvs"}) {}

 protected:
  int run() override {
    experiments::IbvsScenario sc = scenario(experiments::IbvsScenario::defaults(), experiments::IbvsScenario::fromJson);
    if (dumped(sc.toJson())) return kSuccess;
    sc.checkGeometry(options().source());
    const camera::AnyCamera camera = sc.camera.controller();
    std::optional<experiments::MediaStaging> media;
    if (sc.measurement.images()) media.emplace(options().out);
    const experiments::IbvsOutcome outcome = experiments::simulateIbvs(sc, *camera, sc.seed, media ? &*media : nullptr);
    std::optional<experiments::IbvsOutcome> perspective;
    if (sc.perspective_baseline && camera.unified() && sc.camera.xi != 0.0)
      perspective = experiments::simulateIbvs(sc, camera.unified()->withXi(0.0), sc.seed);
    experiments::writeIbvsRunFolder(options().out, sc, outcome, perspective ? &*perspective : nullptr, media ? &*media : nullptr);
    if (outcome.imaging.used)
      say("uvs ibvs: images: %d frames, detection error %.3g px RMS, %.3g px max\n", outcome.imaging.detection.frames,
          outcome.imaging.detection.rms_px, outcome.imaging.detection.max_px);
    const std::string lens = sc.camera.unified() ? sc.camera.label() : sc.camera.label() + " camera";
    say("uvs ibvs: %s (%s): %s after %d iterations; image error %.3g px, pose error %.3g m, %.3g deg\n",
        sc.name.c_str(), lens.c_str(), outcome.converged ? "converged" : outcome.failure.c_str(), outcome.iterations,
        outcome.final_image_error_px, outcome.final_translation_error_m, outcome.final_rotation_error_deg);
    if (perspective)
      say("uvs ibvs: perspective baseline (xi = 0): %s\n",
          perspective->converged ? "converged" : perspective->failure.c_str());
    say("uvs ibvs: run folder %s\n", options().out.c_str());
    return outcome.converged ? kSuccess : kGoalFailed;
  }
};

}  // namespace

std::unique_ptr<Command> makeIbvsCommand() { return std::make_unique<IbvsCommand>(); }

}  // namespace uvs::app
