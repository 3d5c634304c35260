#pragma once
/// \file Study.h
/// Monte Carlo studies over drawn scenarios, for every method: the trial runner (threads, shards), the
/// table of trial outcomes, the summary with 95 % intervals, the run folder, and the merge of shards.
///
/// Reproducibility: trial t draws everything from trialSeed(seed, t) (splitmix64 of the study seed and t),
/// so a trial's row does not depend on the number of threads, on the shard that ran it, or on the other
/// trials. A shard I/K runs the trials t with t mod K = I; merging the K run folders gives the outputs of one
/// run of all trials, byte for byte.
///
/// Resuming: while a shard runs, each finished trial's rows are appended to a journal in its run folder
/// (kJournalFile, one JSON line per trial, values at full precision). A shard that is killed or preempted and
/// run again with the same study, scenario, seed, trial count and shard reads the journal and runs only the
/// trials it lacks; since each trial depends on its seed alone, the outputs equal those of an uninterrupted
/// run, byte for byte. The journal is removed when the run folder is written. A journal of another study is
/// refused naming what differs; `uvs study merge` refuses an unfinished shard.
///
/// Every trial ends in one outcome:
/// - reached: the executed motion reached the goal and the truth saw no constraint violated;
/// - declined: the method refused to move, before moving, with a reason (e.g. no plan is safe);
/// - failed: it moved and did not succeed (a violated constraint, lost features, no convergence), with a reason.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "uvs/common/Statistics.h"

namespace uvs::study {

/// Which trials this process runs, and how.
struct StudyPlan {
  int trials = 100;
  int jobs = 0;  ///< worker threads; 0: every core
  int shard_index = 0, shard_count = 1;
  std::uint64_t seed = 1;
  /// The shard's run folder, where runTrials keeps its journal; empty: no journal (nothing resumes).
  std::filesystem::path folder;
  /// \throws InputError naming the option (--trials, --jobs, --shard).
  void validate() const;
  /// "I/K" -> shard_index, shard_count. \throws InputError for a malformed value.
  void parseShard(const std::string& text);
};

std::uint64_t trialSeed(std::uint64_t study_seed, int trial);
/// The trials of the plan's shard, ascending.
std::vector<int> shardTrials(const StudyPlan& plan);

/// How far a shard is: trials done of its total, `resumed` of them read from the journal of an earlier run.
struct Progress {
  int done = 0, total = 0, resumed = 0;
};
/// Called once before the first trial runs (done == resumed), then after each trial, serialised.
using ProgressFn = std::function<void(const Progress&)>;
using TrialBody = std::function<void(std::size_t slot, int trial, std::uint64_t seed)>;

/// Runs body(slot, trial, seed) for every trial of the shard (slot: its index in shardTrials) on the plan's
/// threads. The first exception thrown by a trial is rethrown after every worker has stopped.
void forEachTrial(const StudyPlan& plan, const TrialBody& body, const ProgressFn& progress = {});

/// The journal of a shard's finished trials, in its run folder while it runs.
inline constexpr const char* kJournalFile = "trials.partial.jsonl";

/// Wilson score interval of k successes in n trials (95 % by default): common/Statistics.h.
using common::Rate;
using common::wilson;

enum class Outcome { reached, declined, failed };
const char* toString(Outcome outcome);

/// One of the methods a study runs on every trial (a controller, a mode at a noise level, ...). Variants
/// that share a `panel` are drawn in one panel of study.png (e.g. the modes at one noise level).
struct Variant {
  std::string name;   ///< unique within the study; a CSV cell (no commas)
  std::string panel;  ///< empty: the variant's own panel
};

/// One trial's row: its outcome, a short reason (a category, e.g. "obstacle"), a message, and named values.
/// Values are written at full precision; NaN is written as "nan".
struct TrialRow {
  int trial = 0;
  std::uint64_t seed = 0;
  int variant = 0;  ///< index into StudyTable::variants (0 when the study has none)
  Outcome outcome = Outcome::reached;
  std::string reason;   ///< empty for reached
  std::string message;  ///< one line, for failures.csv
  std::vector<double> values;  ///< in the order of StudyTable::value_columns
};

/// A 0/1 value column whose rate the summary states, over the rows where it is finite (NaN: not defined for
/// that row), with its 95 % interval beside the level it should have: e.g. how often the truth lay in the
/// certified region, against the region's confidence.
struct RateColumn {
  std::string column;
  double stated = std::numeric_limits<double>::quiet_NaN();  ///< the level claimed (NaN: none)
};

/// The rows of a study and what they mean. `x_column` names the value the figure plots the outcome against.
/// A study without variants has one row per trial; with variants, one row per trial and variant, the
/// trial's draw (set-up, seeds) shared by its variants, rows ordered by trial then variant.
struct StudyTable {
  std::string experiment;  ///< e.g. "plan"
  std::vector<Variant> variants;
  std::vector<std::string> value_columns;
  std::string x_column, x_label;
  nlohmann::json metadata;  ///< scenario, ranges, seed, trials: written to study.json, carried by merges
  /// Rates of 0/1 columns, and the root mean square of normalised-error columns (1 for standard normal
  /// errors), each over the rows where the column is finite; in summary.json, carried by merges.
  std::vector<RateColumn> rate_columns;
  std::vector<std::string> rms_columns;
  std::vector<TrialRow> rows;
};

/// summary.json: counts and rates with 95 % intervals per outcome, the declined and failed ones by reason,
/// the number of trials that moved and violated a constraint (failed with a reason "violated: ...") and its
/// rate among those that moved (reached or failed), medians of the values over the reached trials, and the
/// table's rate and RMS columns. With variants, these per variant under "variants"
/// (and their order under "variant_order").
nlohmann::json summarise(const StudyTable& table);
/// Runs the shard's trials into table.rows, resuming from the journal in plan.folder (see the file comment).
/// The table is set up before (experiment, variants, columns, metadata) with table.rows sized R x the shard's
/// trials; body fills rows [R slot, R slot + R) of its trial (R rows per trial: one per variant).
/// \throws InputError for a folder that is not a run folder, or a journal of another study (naming what
/// differs) or a corrupt one (naming the line).
void runTrials(const StudyPlan& plan, StudyTable& table, const TrialBody& body, const ProgressFn& progress = {});

/// Writes trials.csv, failures.csv, summary.json, study.json and study.png into `out` (all or nothing).
void writeStudyFolder(const std::filesystem::path& out, const StudyTable& table);
/// Reads the run folders of the shards of one study and joins them (rows sorted by trial).
/// \throws InputError for a missing folder, a folder of another study, an unfinished shard (a journal), or a
/// trial (and variant) present twice.
StudyTable mergeStudyFolders(const std::vector<std::filesystem::path>& folders);

}  // namespace uvs::study
