// uvs plan: the main job. Plan a constrained camera path for a unified-model camera and track it by IBVS.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <functional>

#include <optional>

#include "Command.h"
#include "StudyCommand.h"
#include "experiments/plan/PlanReport.h"
#include "experiments/plan/PlanRun.h"
#include "experiments/plan/PlanScenario.h"
#include "experiments/plan/PlanStudy.h"
#include "uvs/study/Study.h"

namespace uvs::app {

namespace {

class PlanCommand final : public Command {
 public:
  PlanCommand()
      : Command({{"plan"},
                 "Plan a constrained camera path for a unified-model camera (Shen, Chesi, Hung 2010) and track it by "
                 "IBVS; ideal and real runs with baselines",
                 "the paper's example",
                 "runs/plan"}) {}

 protected:
  int run() override {
    experiments::PlanScenario sc = scenario(experiments::PlanScenario::defaults(), experiments::PlanScenario::fromJson);
    if (dumped(sc.toJson())) return kSuccess;
    sc.checkGeometry(options().source());
    std::optional<experiments::MediaStaging> media;
    if (sc.measurement.images()) media.emplace(options().out);
    const experiments::PlanOutcome outcome = experiments::simulatePlan(sc, sc.seed, media ? &*media : nullptr);
    experiments::writePlanRunFolder(options().out, sc, outcome, media ? &*media : nullptr);
    if (outcome.imaging.used)
      say("uvs plan: images: %d frames, detection error %.3g px RMS, %.3g px max\n", outcome.imaging.detection.frames,
          outcome.imaging.detection.rms_px, outcome.imaging.detection.max_px);
    if (outcome.ideal) printRun(*outcome.ideal);
    if (outcome.real) printRun(*outcome.real);
    printBaselines(outcome.baselines);
    say("uvs plan: run folder %s\n", options().out.c_str());
    return outcome.success() ? kSuccess : kGoalFailed;
  }

 private:
  void printRun(const experiments::PlanRun& r) const {
    if (!r.ok()) {
      say("uvs plan: %s run: %s\n", r.label.c_str(), r.failure.c_str());
      return;
    }
    const auto& p = r.decision.plan;
    say("uvs plan: %s run: %s, sigma = %d, tau = %d, G* = %.4f, %.1f ms (%s); worst margin %s %.4g\n", r.label.c_str(),
        p.feasible ? "feasible" : "INFEASIBLE", p.path.sigma(), p.path.tau(), p.certificate.G, p.time_ms,
        p.algorithm.c_str(), p.certificate.worst().kind.c_str(), p.certificate.worst().raw);
    if (!p.feasible) {
      say("uvs plan: %s run: %s\n", r.label.c_str(), p.status.c_str());
      return;
    }
    if (r.decision.declined()) {
      std::fprintf(stderr, "uvs plan: %s run: DECLINED before moving: %s\n", r.label.c_str(), r.decision.status.message.c_str());
      return;
    }
    if (!r.decision.uncertainty.empty())
      say("uvs plan: %s run: safe under the estimate's uncertainty (%s; %d re-plans)\n", r.label.c_str(),
          r.decision.uncertainty.c_str(), r.decision.replans);
    const auto& t = r.tracking;
    say("uvs plan: %s run: tracking %s; final image error %.3g px, pose error %.3g m %.3g deg, max deviation %.3g px\n",
        r.label.c_str(), t.converged ? "converged" : t.failure.c_str(), t.final_image_error_px,
        t.final_translation_error_m, t.final_rotation_error_deg, t.max_deviation_px);
    // The truth decides: a violated constraint is a failure whatever the controller believed.
    for (const auto& v : t.violations) std::fprintf(stderr, "uvs plan: %s run: UNSAFE: %s\n", r.label.c_str(), v.describe().c_str());
    if (t.violations.empty())
      say("uvs plan: %s run: executed path safe: image margin >= %.3g px, depth >= %.3g m, obstacle clearance >= %.3g m\n",
          r.label.c_str(), t.min_image_margin_px, t.min_depth_m, t.min_obstacle_clearance_m);
  }

  void printBaselines(const experiments::PlanBaselines& b) const {
    if (b.straight)
      say("uvs plan: baseline straight path: %s (worst margin %s %.4g)\n",
          b.straight->feasible() ? "feasible" : "violates its constraints", b.straight->worst().kind.c_str(),
          b.straight->worst().raw);
    if (b.ibvs)
      say("uvs plan: baseline plain IBVS: %s, min obstacle clearance %.3g m%s\n",
          b.ibvs->converged ? "converged" : b.ibvs->failure.c_str(), b.ibvs->min_obstacle_clearance_m,
          b.ibvs->min_obstacle_clearance_m < 0 ? " (collision)" : "");
    if (b.perspective)
      say("uvs plan: baseline perspective camera (xi = 0): %s\n",
          b.perspective->feasible ? "feasible" : b.perspective->status.c_str());
  }
};

// Prints "done/total" on a terminal, nothing when piped.
class PlanStudyCommand final : public StudyCommand {
 public:
  PlanStudyCommand()
      : StudyCommand({{"plan", "study"},
                      "The main job over set-ups drawn around the scenario (desired pose, obstacle, noise); the truth "
                      "decides each trial: reached safely, declined before moving, or failed",
                      "the paper's example",
                      "runs/plan-study",
                      "Seed of the study (trial t uses a seed derived from it and t)",
                      true},
                     100) {}

 protected:
  int run() override {
    const experiments::PlanScenario sc = scenario(experiments::PlanScenario::defaults(), experiments::PlanScenario::fromJson);
    if (dumped(sc.toJson())) return kSuccess;
    sc.checkGeometry(options().source());
    finish(experiments::runPlanStudy(sc, plan(sc.seed), progress()));
    return kSuccess;
  }
};

}  // namespace

std::unique_ptr<Command> makePlanCommand() { return std::make_unique<PlanCommand>(); }
std::unique_ptr<Command> makePlanStudyCommand() { return std::make_unique<PlanStudyCommand>(); }

}  // namespace uvs::app
