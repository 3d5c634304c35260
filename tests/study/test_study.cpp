// The shared study runner: Wilson intervals against published values, shards that partition the trials,
// rows independent of the number of threads, and run folders with variants that merge into one run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "uvs/common/Error.h"
#include "uvs/study/Study.h"

namespace {

using namespace uvs::study;
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Study, WilsonIntervalsMatchPublishedValues) {
  // Newcombe (1998), Stat. Med. 17, Table I, method 3 (score, no continuity correction).
  const struct {
    int k, n;
    double lo, hi;
  } published[] = {{81, 263, 0.2553, 0.3662}, {15, 148, 0.0624, 0.1605}, {0, 20, 0.0, 0.1611}, {1, 29, 0.0061, 0.1718}};
  for (const auto& p : published) {
    const Rate r = wilson(p.k, p.n);
    EXPECT_NEAR(r.lo, p.lo, 1e-4) << p.k << "/" << p.n;
    EXPECT_NEAR(r.hi, p.hi, 1e-4) << p.k << "/" << p.n;
    EXPECT_DOUBLE_EQ(r.rate, double(p.k) / p.n);
  }
}

TEST(Study, ShardsPartitionTheTrialsAndRowsDoNotDependOnThreads) {
  StudyPlan plan;
  plan.trials = 23;
  std::vector<int> seen(23, 0);
  for (int i = 0; i < 4; ++i) {
    plan.parseShard(std::to_string(i) + "/4");
    for (int t : shardTrials(plan)) ++seen[t];
  }
  for (int k : seen) EXPECT_EQ(k, 1);
  EXPECT_THROW(plan.parseShard("4/4"), uvs::common::InputError);
  EXPECT_THROW(plan.parseShard("1-4"), uvs::common::InputError);
  plan.shard_index = 0;
  plan.shard_count = 1;
  auto run = [&](int jobs) {
    plan.jobs = jobs;
    std::vector<std::uint64_t> out(23);
    forEachTrial(plan, [&](std::size_t slot, int trial, std::uint64_t seed) { out[slot] = seed ^ std::uint64_t(trial); });
    return out;
  };
  EXPECT_EQ(run(1), run(3));
  EXPECT_NE(trialSeed(1, 0), trialSeed(1, 1));
  EXPECT_NE(trialSeed(1, 0), trialSeed(2, 0));
  // A trial's exception reaches the caller.
  EXPECT_THROW(forEachTrial(plan, [](std::size_t, int t, std::uint64_t) { if (t == 7) throw uvs::common::InputError("seven"); }),
               uvs::common::InputError);
}

// A study with two variants per trial: "a" reaches on even trials, "b" declines on every third.
StudyTable table(const StudyPlan& plan) {
  StudyTable t;
  t.experiment = "test";
  t.variants = {{"a", "panel 1"}, {"b", "panel 1"}};
  t.value_columns = {"x", "y"};
  t.x_column = "x";
  t.x_label = "x";
  t.metadata = {{"seed", plan.seed}, {"trials", plan.trials}};
  for (int trial : shardTrials(plan))
    for (int v = 0; v < 2; ++v) {
      TrialRow r;
      r.trial = trial;
      r.seed = trialSeed(plan.seed, trial);
      r.variant = v;
      r.values = {double(trial), v == 0 ? 0.5 * trial : std::nan("")};
      if (v == 0 && trial % 2) r.outcome = Outcome::failed, r.reason = "violated: x", r.message = "odd, trial";
      if (v == 1 && trial % 3 == 0) r.outcome = Outcome::declined, r.reason = "three", r.message = "no";
      t.rows.push_back(r);
    }
  return t;
}

TEST(Study, VariantsAreSummarisedApartAndTheirShardsMergeIntoOneRun) {
  const fs::path dir = fs::temp_directory_path() / ("uvs_test_study-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  StudyPlan plan;
  plan.trials = 30;
  const StudyTable whole = table(plan);
  const nlohmann::json s = summarise(whole);
  EXPECT_EQ(s["trials"], 30);
  EXPECT_EQ(s["variant_order"], nlohmann::json({"a", "b"}));
  EXPECT_EQ(s["variants"]["a"]["outcomes"]["reached"]["count"], 15);
  EXPECT_EQ(s["variants"]["a"]["moved_and_violated"], 15);
  EXPECT_EQ(s["variants"]["b"]["declined_by_reason"]["three"]["count"], 10);
  EXPECT_EQ(s["variants"]["b"]["outcomes"]["reached"]["count"], 20);
  EXPECT_EQ(s["variants"]["a"]["medians_over_reached"]["y"], 7.0);  // 0.5 * median of 0, 2, ..., 28
  writeStudyFolder(dir / "whole", whole);
  for (int i = 0; i < 3; ++i) {
    plan.parseShard(std::to_string(i) + "/3");
    writeStudyFolder(dir / ("s" + std::to_string(i)), table(plan));
  }
  const StudyTable merged = mergeStudyFolders({dir / "s2", dir / "s0", dir / "s1"});
  writeStudyFolder(dir / "merged", merged);
  for (const char* f : {"trials.csv", "failures.csv", "summary.json", "study.json"})
    EXPECT_EQ(slurp(dir / "merged" / f), slurp(dir / "whole" / f)) << f;
  EXPECT_TRUE(fs::exists(dir / "merged" / "study.png"));
  EXPECT_THROW(mergeStudyFolders({dir / "s0", dir / "s0"}), uvs::common::InputError);   // trials twice
  EXPECT_THROW(mergeStudyFolders({dir / "s0", dir / "nowhere"}), uvs::common::InputError);
  fs::remove_all(dir);
}

}  // namespace
