#include "StudyCommand.h"

#include "Progress.h"

#include <cmath>
#include <cstdio>
#include <memory>

namespace uvs::app {

namespace {
CommandSpec withoutLoopProgress(CommandSpec spec) {
  spec.loop_progress = false;  // the trials' progress instead
  return spec;
}
}  // namespace

StudyCommand::StudyCommand(CommandSpec spec, int default_trials) : Command(withoutLoopProgress(std::move(spec))) {
  plan_.trials = default_trials;
}

void StudyCommand::addOptions(CLI::App& cmd) {
  cmd.add_option("--trials", plan_.trials, "Number of drawn trials")->capture_default_str();
  cmd.add_option("--jobs", plan_.jobs, "Worker threads (0: every core)")->capture_default_str();
  cmd.add_option("--shard", shard_, "Run every K-th trial from the I-th (I/K, 0 <= I < K) for a cluster; join "
                                    "the shards with `uvs study merge`. A shard run again in its --out folder "
                                    "resumes after the trials it had finished");
  addStudyOptions(cmd);
}

study::StudyPlan StudyCommand::plan(std::uint64_t seed) const {
  study::StudyPlan p = plan_;
  p.seed = seed;
  p.folder = options().out;
  if (!shard_.empty()) p.parseShard(shard_);
  p.validate();
  return p;
}

study::ProgressFn StudyCommand::progress() const {
  auto printer = std::make_shared<ProgressPrinter>("uvs " + name(), options().quiet, options().progress_every_s);
  if (!printer->active()) return {};
  auto first = std::make_shared<int>(-1);
  const std::string folder = options().out;
  return [printer, first, folder](const study::Progress& p) {
    if (*first < 0) {
      *first = p.done;
      if (p.resumed > 0)
        printer->note("resuming " + folder + ": " + std::to_string(p.resumed) + " of " + std::to_string(p.total) +
                      " trials already done (" + study::kJournalFile + ")");
      return;
    }
    const double elapsed = printer->elapsedSeconds(), rate = elapsed > 0 ? (p.done - *first) / elapsed : 0.0;
    char line[160];
    std::snprintf(line, sizeof line, "%d/%d trials, %.2f trials/s, %s left", p.done, p.total, rate,
                  p.done == p.total ? "0 s" : durationText(rate > 0 ? (p.total - p.done) / rate : NAN).c_str());
    printer->show(line, p.done == p.total);
  };
}

namespace {

void printOutcomes(const std::function<void(const std::string&)>& line,
                   const nlohmann::json& s, const std::string& prefix) {
  char b[200];
  for (const char* o : {"reached", "declined", "failed"}) {
    const auto& r = s["outcomes"][o];
    std::snprintf(b, sizeof b, "%s%-8s %5d  %5.1f %%  [%.1f, %.1f] %%", prefix.c_str(), o, r["count"].get<int>(),
                  100 * r["rate"].get<double>(), 100 * r["ci95"][0].get<double>(), 100 * r["ci95"][1].get<double>());
    line(b);
  }
  for (const char* group : {"declined_by_reason", "failed_by_reason"})
    for (const auto& [reason, r] : s[group].items()) {
      std::snprintf(b, sizeof b, "%s  %s %s: %d", prefix.c_str(), group[0] == 'd' ? "declined" : "failed",
                    reason.c_str(), r["count"].get<int>());
      line(b);
    }
  line(prefix + "moved and violated a constraint: " + std::to_string(s["moved_and_violated"].get<int>()));
}

}  // namespace

void StudyCommand::finish(const study::StudyTable& table) const {
  study::writeStudyFolder(options().out, table);
  const nlohmann::json s = study::summarise(table);
  const std::string name = this->name();
  auto line = [&](const std::string& text) { say("uvs %s: %s\n", name.c_str(), text.c_str()); };
  line(std::to_string(s["trials"].get<int>()) + " trials (seed " +
       std::to_string(s["study"]["seed"].get<std::uint64_t>()) + ")");
  if (table.variants.empty()) {
    printOutcomes(line, s, "");
  } else {
    for (const auto& v : s["variant_order"]) {
      line(v.get<std::string>() + ":");
      printOutcomes(line, s["variants"][v.get<std::string>()], "  ");
    }
  }
  line("run folder " + options().out);
}

namespace {

class StudyMergeCommand final : public Command {
 public:
  StudyMergeCommand()
      : Command({{"study", "merge"},
                 "Join the run folders of the shards of one study (--shard I/K) into the outputs of one run",
                 "",
                 "runs/study-merged",
                 "",
                 false,
                 false}) {}

 protected:
  void addOptions(CLI::App& cmd) override {
    cmd.add_option("folders", folders_, "The shards' run folders")->required()->expected(1, -1);
  }
  int run() override {
    std::vector<std::filesystem::path> dirs(folders_.begin(), folders_.end());
    const study::StudyTable table = study::mergeStudyFolders(dirs);
    study::writeStudyFolder(options().out, table);
    say("uvs study merge: %zu rows from %zu folders into %s\n", table.rows.size(), dirs.size(), options().out.c_str());
    return kSuccess;
  }

 private:
  std::vector<std::string> folders_;
};

}  // namespace

std::unique_ptr<Command> makeStudyMergeCommand() { return std::make_unique<StudyMergeCommand>(); }

}  // namespace uvs::app
