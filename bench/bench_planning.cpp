// Planning time of the default `uvs plan` scenario (ideal and real problems),
// and with the degrees forced to sigma = tau = 5. The seed paper reports
// 5.61 s in MATLAB on a 2.1 GHz Core 2 Duo.
#include <benchmark/benchmark.h>

#include "uvs/planning/Planner.h"
#include "experiments/plan/PlanRun.h"
#include "experiments/plan/PlanStudy.h"

namespace {

const uvs::experiments::PlanRun& prepared(bool real) {
  static const uvs::experiments::PlanScenario sc = uvs::experiments::PlanScenario::defaults();
  static const uvs::experiments::PlanRun ideal = uvs::experiments::preparePlanRun(sc, false, sc.seed);
  static const uvs::experiments::PlanRun noisy = uvs::experiments::preparePlanRun(sc, true, sc.seed);
  return real ? noisy : ideal;
}

void planDefault(benchmark::State& state) {
  const uvs::experiments::PlanRun& run = prepared(state.range(0) != 0);
  const uvs::planning::PlannerOptions options = uvs::experiments::PlanScenario::defaults().planner;
  double g = 0.0;
  for (auto _ : state) {
    const auto r = uvs::planning::plan(run.decision.problem, options);
    g = r.certificate.G;
    benchmark::DoNotOptimize(g);
  }
}

void planDegree5(benchmark::State& state) {
  const uvs::experiments::PlanRun& run = prepared(false);
  uvs::planning::PlannerOptions options = uvs::experiments::PlanScenario::defaults().planner;
  options.sigma = options.tau = options.max_sigma = options.max_tau = 5;
  double g = 0.0;
  for (auto _ : state) {
    const auto r = uvs::planning::plan(run.decision.problem, options);
    g = r.certificate.G;
    benchmark::DoNotOptimize(g);
  }
}

void certifyDefault(benchmark::State& state) {
  const uvs::experiments::PlanRun& run = prepared(false);
  const auto options = uvs::experiments::PlanScenario::defaults().planner;
  const auto r = uvs::planning::plan(run.decision.problem, options);
  for (auto _ : state) {
    const auto c = uvs::planning::certify(run.decision.problem, r.path, options.certify_factor * (options.samples + 1));
    benchmark::DoNotOptimize(c.G);
  }
}

}  // namespace

BENCHMARK(planDefault)->Name("plan_default")->ArgName("real")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(planDegree5)->Name("plan_sigma5_tau5")->Unit(benchmark::kMillisecond);
BENCHMARK(certifyDefault)->Name("certify_default")->Unit(benchmark::kMillisecond);

namespace {

// The main job's thinking on the default scenario's real run: measured images, pose and its bundle
// adjustment, reconstruction, planning, with and without the check under the estimate's uncertainty.
// Named <group>/uvs (without) and <group>/certified, so that the report prints the certificate's cost as a
// ratio of the two, measured in the same run (the issue asks for under 3).
void estimateAndPlanDefault(benchmark::State& state, bool certified) {
  uvs::experiments::PlanScenario sc = uvs::experiments::PlanScenario::defaults();
  sc.run_ideal = false;
  sc.uncertainty.enabled = certified;
  for (auto _ : state) {
    const uvs::experiments::PlanRun r = uvs::experiments::estimateAndPlan(sc, sc.seed);
    benchmark::DoNotOptimize(r.decision.plan.certificate.G);
  }
}

// Whole trials of `uvs plan study` (drawing, estimation, planning under uncertainty, tracking, truth check)
// per second, on one and two threads.
void studyTrials(benchmark::State& state) {
  const uvs::experiments::PlanScenario sc = uvs::experiments::PlanScenario::defaults();
  uvs::study::StudyPlan plan;
  plan.trials = 8;
  plan.jobs = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const auto table = uvs::experiments::runPlanStudy(sc, plan);
    benchmark::DoNotOptimize(table.rows.size());
  }
  state.SetItemsProcessed(state.iterations() * plan.trials);
}

}  // namespace

BENCHMARK_CAPTURE(estimateAndPlanDefault, nominal, false)->Name("estimate_and_plan_default/uvs")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(estimateAndPlanDefault, certified, true)->Name("estimate_and_plan_default/certified")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(studyTrials)->Name("plan_study_trials")->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)
    ->UseRealTime();
