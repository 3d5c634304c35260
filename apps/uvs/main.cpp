// uvs: one program, a subcommand per experiment (the registry below; each in its own file).
// Exit codes: 0 success, 1 the simulation ran but missed its goal, 2 bad usage or bad input,
// 3 internal error.
#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include <map>
#include <memory>
#include <vector>

#include "Command.h"

int main(int argc, char** argv) {
  using namespace uvs::app;
  // Ceres logs through glog: its solver warnings (a failed step inside a bounded search) are not the user's.
  google::InitGoogleLogging(argv[0]);
  FLAGS_minloglevel = google::GLOG_FATAL;
  CLI::App app{"uvs: visual servoing for unified-model (perspective, fisheye, catadioptric) cameras"};
  app.set_version_flag("--version", "uvs " UVS_VERSION);
  app.require_subcommand(1);

  std::vector<std::unique_ptr<Command>> commands;
  commands.push_back(makeIbvsCommand());
  commands.push_back(makePlanCommand());
  commands.push_back(makePlanStudyCommand());
  commands.push_back(makePlanPhotosCommand());
  commands.push_back(makeHomographyCommand());
  commands.push_back(makeHomographyStudyCommand());
  for (auto& c : makeProjectiveCommands()) commands.push_back(std::move(c));
  commands.push_back(makeStudyMergeCommand());
  commands.push_back(makeReplayCommand());
  commands.push_back(makeBiasCommand());
  commands.push_back(makeCameraCommand());

  // A command's path names its parents: a parent that is not a command itself ("projective", "study") is a
  // group that needs one of its subcommands; "plan" is both a command and the parent of "plan study".
  std::map<std::string, CLI::App*> apps;
  const std::map<std::string, std::string> group_help = {
      {"projective", "Projective kinematics of an arm seen by an uncalibrated stereo rig"},
      {"study", "Studies over many drawn scenarios: merge the shards of one study"}};
  std::vector<std::pair<CLI::App*, Command*>> parsed;
  for (auto& c : commands) {
    CLI::App* parent = &app;
    const auto& path = c->spec().path;
    std::string key;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      key += "/" + path[i];
      CLI::App*& g = apps[key];
      if (!g) {
        g = parent->add_subcommand(path[i], group_help.count(path[i]) ? group_help.at(path[i]) : "");
        g->require_subcommand(1);
      }
      parent = g;
    }
    CLI::App* cmd = parent->add_subcommand(path.back(), c->spec().description);
    apps[key + "/" + path.back()] = cmd;
    c->setup(*cmd);
    parsed.emplace_back(cmd, c.get());
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kSuccess : kBadInput;
  }
  // The deepest parsed command runs ("plan study", not "plan").
  Command* chosen = nullptr;
  std::size_t depth = 0;
  for (auto& [cmd, command] : parsed)
    if (cmd->parsed() && command->spec().path.size() > depth) {
      chosen = command;
      depth = command->spec().path.size();
    }
  if (chosen) return chosen->execute();
  return kBadInput;
}
