// The shared study runner: Wilson intervals against published values, shards that partition the trials,
// rows independent of the number of threads, and run folders with variants that merge into one run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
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
  t.value_columns = {"x", "y", "hit", "err"};
  t.rate_columns = {{"hit", 0.25}};
  t.rms_columns = {"err"};
  t.x_column = "x";
  t.x_label = "x";
  t.metadata = {{"seed", plan.seed}, {"trials", plan.trials}};
  for (int trial : shardTrials(plan))
    for (int v = 0; v < 2; ++v) {
      TrialRow r;
      r.trial = trial;
      r.seed = trialSeed(plan.seed, trial);
      r.variant = v;
      r.values = {double(trial), v == 0 ? 0.5 * trial : std::nan(""), v == 0 ? double(trial % 4 == 0) : std::nan(""),
                  trial % 2 ? 2.0 : -2.0};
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
  // Among the 30 that moved (15 reached, 15 violated), and the rate and RMS columns over their finite rows.
  EXPECT_EQ(s["variants"]["a"]["violated_of_moved"]["count"], 15);
  EXPECT_EQ(s["variants"]["a"]["violated_of_moved"]["of"], 30);
  EXPECT_EQ(s["variants"]["a"]["rates"]["hit"]["count"], 8);  // trials 0, 4, ..., 28
  EXPECT_EQ(s["variants"]["a"]["rates"]["hit"]["of"], 30);
  EXPECT_EQ(s["variants"]["a"]["rates"]["hit"]["stated"], 0.25);
  EXPECT_EQ(s["variants"]["b"]["rates"]["hit"]["of"], 0);  // no finite value: no rate
  EXPECT_TRUE(s["variants"]["b"]["rates"]["hit"]["rate"].is_null());
  EXPECT_DOUBLE_EQ(s["variants"]["b"]["rms"]["err"]["rms"].get<double>(), 2.0);
  EXPECT_NEAR(s["variants"]["b"]["rms"]["err"]["robust_sigma"].get<double>(), 2 * 1.4826, 1e-4);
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

// The table() study run by runTrials: body computes each trial's rows from its seed alone, counting its calls;
// `stop_after` > 0 throws (a kill) once that many trials have run in this call.
StudyTable runToy(const StudyPlan& plan, std::atomic<int>& calls, int stop_after = 0, const ProgressFn& progress = {}) {
  StudyTable t = table(plan);
  const StudyTable expected = t;
  std::fill(t.rows.begin(), t.rows.end(), TrialRow{});
  runTrials(plan, t, [&](std::size_t slot, int trial, std::uint64_t seed) {
    if (stop_after > 0 && calls >= stop_after) throw std::runtime_error("killed");
    ++calls;
    EXPECT_EQ(seed, trialSeed(plan.seed, trial));
    for (int v = 0; v < 2; ++v) t.rows[2 * slot + v] = expected.rows[2 * slot + v];
    t.rows[2 * slot].values[1] = std::sqrt(2.0) * trial;  // a value that only exact text survives
  }, progress);
  return t;
}

TEST(Study, AShardStoppedMidwayResumesFromItsJournalToTheSameOutputs) {
  const fs::path dir = fs::temp_directory_path() / ("uvs_test_resume-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  StudyPlan plan;
  plan.trials = 40;
  plan.jobs = 2;
  plan.parseShard("1/2");
  std::atomic<int> calls{0};
  plan.folder = dir / "whole";
  writeStudyFolder(plan.folder, runToy(plan, calls));
  EXPECT_EQ(calls, 20);
  EXPECT_FALSE(fs::exists(plan.folder / kJournalFile));  // removed with the run folder's commit

  // Stopped after 7 trials: the journal holds them (and the thread in flight's, if it finished).
  plan.folder = dir / "resumed";
  calls = 0;
  EXPECT_THROW(runToy(plan, calls, 7), std::runtime_error);
  ASSERT_TRUE(fs::exists(plan.folder / kJournalFile));
  EXPECT_THROW(mergeStudyFolders({plan.folder}), uvs::common::InputError);  // unfinished
  { std::ofstream(plan.folder / kJournalFile, std::ios::app) << "{\"trial\": 3, \"ro"; }  // a torn last line
  const int first = calls;
  calls = 0;
  std::vector<Progress> seen;
  const StudyTable t = runToy(plan, calls, 0, [&](const Progress& p) { seen.push_back(p); });
  EXPECT_GE(first, 7);
  EXPECT_EQ(first + calls, 20);  // no trial ran twice
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front().resumed, first);
  EXPECT_EQ(seen.front().done, first);
  EXPECT_EQ(seen.back().done, 20);
  writeStudyFolder(plan.folder, t);
  for (const char* f : {"trials.csv", "failures.csv", "summary.json", "study.json"})
    EXPECT_EQ(slurp(dir / "resumed" / f), slurp(dir / "whole" / f)) << f;

  // A journal of another seed, trial count or shard is refused, naming what differs.
  plan.folder = dir / "other";
  calls = 0;
  EXPECT_THROW(runToy(plan, calls, 3), std::runtime_error);
  auto refusal = [&](StudyPlan other) {
    try {
      runToy(other, calls);
    } catch (const uvs::common::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  StudyPlan seed = plan;
  seed.seed = 2;
  EXPECT_NE(refusal(seed).find("its seed differs (1, this run 2)"), std::string::npos) << refusal(seed);
  StudyPlan shard = plan;
  shard.parseShard("0/2");
  EXPECT_NE(refusal(shard).find("its shard differs"), std::string::npos) << refusal(shard);
  // A folder of the user's is not written into.
  fs::create_directories(dir / "mine");
  std::ofstream(dir / "mine" / "notes.txt") << "mine";
  StudyPlan mine = plan;
  mine.folder = dir / "mine";
  EXPECT_NE(refusal(mine).find("is not a uvs run folder"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "mine" / kJournalFile));
  fs::remove_all(dir);
}

}  // namespace
