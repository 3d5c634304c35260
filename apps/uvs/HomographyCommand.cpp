// uvs homography: homography-based servoing with respect to an unknown plane.
#include <optional>

#include "Command.h"
#include "StudyCommand.h"
#include "experiments/homography/HomographyReport.h"
#include "experiments/homography/HomographyStudy.h"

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
    experiments::HomographyScenario sc = scenario(experiments::HomographyScenario::defaults(), experiments::HomographyScenario::fromJson);
    if (!mode_.empty()) sc.mode = homography::modeFromString(mode_);  // checked by CLI11
    if (dumped(sc.toJson())) return kSuccess;
    sc.checkGeometry(options().source());
    std::optional<experiments::MediaStaging> media;
    if (sc.measurement.images()) media.emplace(options().out);
    const auto outcome = experiments::simulateHomography(sc, sc.mode, sc.seed, media ? &*media : nullptr);
    experiments::writeHomographyRunFolder(options().out, sc, outcome, media ? &*media : nullptr);
    const std::string detection =
        outcome.detection_iteration
            ? "false solution detected at iteration " + std::to_string(*outcome.detection_iteration) + " (" +
                  (outcome.true_solution_identified ? "true one kept" : "not identified") + ")"
            : std::string("no false solution detected");
    say("uvs homography: %s mode: %s after %d iterations; %s; final pose error %.3g m, %.3g deg\n",
        homography::toString(sc.mode), outcome.converged ? "converged" : outcome.failure.c_str(), outcome.iterations,
        detection.c_str(), outcome.final_translation_error_m, outcome.final_rotation_error_deg);
    if (outcome.revisions > 0 && outcome.first_detection_iteration)
      say("uvs homography: the decision was revised %d time(s); first at iteration %d\n", outcome.revisions,
          *outcome.first_detection_iteration);
    say("uvs homography: stop at |e| < %.3g (noise %.3g px, %s)\n", outcome.convergence_threshold,
        outcome.noise_sigma_px, sc.detection_noise_px < 0 ? "estimated from the homography's residuals" : "given");
    if (outcome.imaging.used)
      say("uvs homography: measured on images (%s): detection error %.3g px RMS, %.3g px max over %d frames\n",
          sc.measurement.detector == experiments::MeasurementConfig::Detector::apriltag ? "AprilTag corners" : "vpDot2 dots",
          outcome.imaging.detection.rms_px, outcome.imaging.detection.max_px, outcome.imaging.detection.frames);
    say("uvs homography: run folder %s\n", options().out.c_str());
    return outcome.converged ? kSuccess : kGoalFailed;
  }

 private:
  std::string mode_;  // empty: the scenario's
};

class HomographyStudyCommand final : public StudyCommand {
 public:
  HomographyStudyCommand()
      : StudyCommand({{"homography", "study"},
                      "The homography servo over starts drawn around the reference camera: every mode at every "
                      "noise level of the scenario's study keys; the truth decides each run",
                      "the paper's simulation",
                      "runs/homography-study",
                      "Seed of the study (trial t uses a seed derived from it and t)",
                      true},
                     100) {}

 protected:
  int run() override {
    const experiments::HomographyScenario sc = scenario(experiments::HomographyScenario::defaults(), experiments::HomographyScenario::fromJson);
    if (dumped(sc.toJson())) return kSuccess;
    if (sc.measurement.images() && sc.study.noise_levels_given)
      throw common::InputError(options().source() + ": study.noise_levels_px: on images the noise is the sensor's "
                                                    "(measurement.noise_sigma); drop the key or run with source: geometric");
    sc.checkGeometry(options().source());
    finish(experiments::runHomographyStudy(sc, plan(sc.seed), progress()));
    return kSuccess;
  }
};

}  // namespace

std::unique_ptr<Command> makeHomographyCommand() { return std::make_unique<HomographyCommand>(); }
std::unique_ptr<Command> makeHomographyStudyCommand() { return std::make_unique<HomographyStudyCommand>(); }

}  // namespace uvs::app
