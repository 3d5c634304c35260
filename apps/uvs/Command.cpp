#include "Command.h"

#include <cstdarg>
#include <cstdio>
#include <exception>
#include <iostream>

#include "Progress.h"
#include "uvs/common/Error.h"

namespace uvs::app {

std::string Command::name() const {
  std::string n;
  for (const auto& p : spec_.path) n += (n.empty() ? "" : " ") + p;
  return n;
}

void Command::setup(CLI::App& cmd) {
  if (spec_.scenario_file)
    cmd.add_option("scenario", options_.scenario, "Scenario file (.json, .yaml); default: " + spec_.scenario_help);
  if (spec_.run_folder)
    cmd.add_option("--out", options_.out, "Run folder to write (replaced if it holds an earlier run)")->capture_default_str();
  if (spec_.scenario_file && spec_.seeded) cmd.add_option("--seed", options_.seed, spec_.seed_help);
  if (spec_.dump_scenario)
    cmd.add_flag("--dump-scenario", options_.dump_scenario, "Print the resolved scenario as JSON and exit");
  cmd.add_flag("--quiet,-q", options_.quiet, "Print nothing on success");
  cmd.add_option("--progress-every", options_.progress_every_s,
                 "Seconds between progress lines on stderr when it is not a terminal (a job's log); 0: none. On a "
                 "terminal one line is rewritten in place")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  addOptions(cmd);
}

int Command::execute() {
  try {
    if (!spec_.loop_progress) return run();
    ProgressPrinter printer("uvs " + name(), options_.quiet, options_.progress_every_s);
    const common::ScopedProgressSink watch(printer.loopSink());
    return run();
  } catch (const common::Declined& e) {
    std::cerr << "uvs " << name() << ": declined before moving: " << e.what() << '\n';
    return kGoalFailed;
  } catch (const common::InputError& e) {
    std::cerr << "uvs " << name() << ": " << e.what() << '\n';
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "uvs " << name() << ": internal error: " << e.what() << '\n';
    return kInternalError;
  }
}

bool Command::dumped(const nlohmann::json& resolved) const {
  if (!options_.dump_scenario) return false;
  std::cout << resolved.dump(2) << '\n';
  return true;
}

void Command::say(const char* format, ...) const {
  if (options_.quiet) return;
  std::va_list args;
  va_start(args, format);
  std::vprintf(format, args);
  va_end(args);
}

}  // namespace uvs::app
