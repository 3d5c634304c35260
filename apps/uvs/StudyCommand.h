#pragma once
// The study subcommands (`uvs plan study`, `uvs projective study`, `uvs homography study`) share their
// options (--trials, --jobs, --shard), their progress line and their printed summary; `uvs study merge`
// joins the shards of any of them.

#include <functional>
#include <string>

#include "Command.h"
#include "uvs/study/Study.h"

namespace uvs::app {

class StudyCommand : public Command {
 public:
  StudyCommand(CommandSpec spec, int default_trials);

 protected:
  /// Declares --trials, --jobs, --shard, then the study's own options (addStudyOptions).
  void addOptions(CLI::App& cmd) final;
  virtual void addStudyOptions(CLI::App& /*cmd*/) {}
  /// The validated plan of this process, with the study's seed. \throws InputError naming the option.
  study::StudyPlan plan(std::uint64_t seed) const;
  /// Progress on stderr (not with --quiet): one line rewritten in place on a terminal (trials done, rate,
  /// time left), a plain line every --progress-every seconds otherwise (a cluster job's log); the trials a
  /// resumed shard found done are said first.
  study::ProgressFn progress() const;
  /// Writes the run folder and prints the summary (per variant when the study has variants).
  void finish(const study::StudyTable& table) const;

 private:
  study::StudyPlan plan_;
  std::string shard_;
};

}  // namespace uvs::app
