#pragma once
// The subcommands of `uvs`: one class each, registered in main.cpp. The options every subcommand shares
// (scenario file, --out, --seed, --dump-scenario, --quiet) are declared once here; a subcommand adds its
// own in addOptions() and does its work in run(), which holds no mathematics: it reads the scenario,
// calls the experiment (src/experiments/<name>/), writes the run folder and prints a summary.

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uvs/io/ScenarioReader.h"

namespace uvs::app {

enum ExitCode : int { kSuccess = 0, kGoalFailed = 1, kBadInput = 2, kInternalError = 3 };

struct CommandSpec {
  std::vector<std::string> path;  ///< e.g. {"projective", "servo"}
  std::string description;
  std::string scenario_help;      ///< what the embedded default is
  std::string default_out;        ///< run folder
  std::string seed_help = "Seed of the pixel noise (overrides the scenario's)";
  bool dump_scenario = true;      ///< offers --dump-scenario
  bool scenario_file = true;      ///< takes a scenario file and --seed (not a merge of run folders)
  bool seeded = true;             ///< with scenario_file: takes --seed (false: nothing is drawn)
  bool run_folder = true;         ///< writes a run folder (takes --out)
  bool loop_progress = true;      ///< shows the progress of its closed loops (a study shows its trials')
};

/// The options every subcommand has.
struct CommonOptions {
  std::string scenario;  ///< empty: the embedded default
  std::string out;
  std::optional<std::uint64_t> seed;
  bool dump_scenario = false;
  bool quiet = false;
  double progress_every_s = 30;  ///< plain progress lines on a non-terminal stderr, every so many seconds
  /// The name of the scenario in messages: the file, or "default scenario".
  std::string source() const { return scenario.empty() ? "default scenario" : scenario; }
};

class Command {
 public:
  explicit Command(CommandSpec spec) : spec_(std::move(spec)) { options_.out = spec_.default_out; }
  virtual ~Command() = default;
  const CommandSpec& spec() const { return spec_; }
  /// "uvs projective servo" without "uvs ".
  std::string name() const;
  /// Declares the common options on `cmd`, then the subcommand's own.
  void setup(CLI::App& cmd);
  /// Runs the body; bad input prints one line "uvs <name>: <message>" and gives 2, other errors 3.
  int execute();

 protected:
  virtual void addOptions(CLI::App& /*cmd*/) {}
  virtual int run() = 0;
  const CommonOptions& options() const { return options_; }
  /// The scenario of the file, or `defaults` without one, with --seed applied.
  template <typename Scenario, typename FromJson>
  Scenario scenario(Scenario defaults, FromJson fromJson) const {
    Scenario sc = options_.scenario.empty() ? std::move(defaults)
                                            : fromJson(io::loadDocument(options_.scenario), options_.scenario);
    if (options_.seed) sc.seed = *options_.seed;
    return sc;
  }
  /// With --dump-scenario, prints the resolved scenario and returns true (the command then exits 0).
  bool dumped(const nlohmann::json& resolved) const;
  /// printf to stdout unless --quiet.
  void say(const char* format, ...) const __attribute__((format(printf, 2, 3)));

 private:
  CommandSpec spec_;
  CommonOptions options_;
};

std::unique_ptr<Command> makeIbvsCommand();
std::unique_ptr<Command> makePlanCommand();
std::unique_ptr<Command> makeHomographyCommand();
std::unique_ptr<Command> makeHomographyStudyCommand();
std::unique_ptr<Command> makePlanStudyCommand();
std::unique_ptr<Command> makePlanPhotosCommand();
std::unique_ptr<Command> makeStudyMergeCommand();
std::unique_ptr<Command> makeReplayCommand();
std::unique_ptr<Command> makeBiasCommand();
std::unique_ptr<Command> makeCameraCommand();
std::vector<std::unique_ptr<Command>> makeProjectiveCommands();  ///< calibrate, servo, study

}  // namespace uvs::app
