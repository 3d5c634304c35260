// uvs: one program, a subcommand per experiment (the registry below; each in its own file).
// Exit codes: 0 success, 1 the simulation ran but missed its goal, 2 bad usage or bad input,
// 3 internal error.
#include <CLI/CLI.hpp>

#include <map>
#include <memory>
#include <vector>

#include "Command.h"

int main(int argc, char** argv) {
  using namespace uvs::app;
  CLI::App app{"uvs: visual servoing for unified-model (perspective, fisheye, catadioptric) cameras"};
  app.set_version_flag("--version", "uvs " UVS_VERSION);
  app.require_subcommand(1);

  std::vector<std::unique_ptr<Command>> commands;
  commands.push_back(makeIbvsCommand());
  commands.push_back(makePlanCommand());
  commands.push_back(makeHomographyCommand());
  for (auto& c : makeProjectiveCommands()) commands.push_back(std::move(c));

  // Groups ("projective") are created on first use and need one of their subcommands.
  std::map<std::string, CLI::App*> groups;
  const std::map<std::string, std::string> group_help = {
      {"projective", "Projective kinematics of an arm seen by an uncalibrated stereo rig"}};
  std::vector<std::pair<CLI::App*, Command*>> parsed;
  for (auto& c : commands) {
    CLI::App* parent = &app;
    const auto& path = c->spec().path;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      CLI::App*& g = groups[path[i]];
      if (!g) {
        g = parent->add_subcommand(path[i], group_help.count(path[i]) ? group_help.at(path[i]) : "");
        g->require_subcommand(1);
      }
      parent = g;
    }
    CLI::App* cmd = parent->add_subcommand(path.back(), c->spec().description);
    c->setup(*cmd);
    parsed.emplace_back(cmd, c.get());
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kSuccess : kBadInput;
  }
  for (auto& [cmd, command] : parsed)
    if (cmd->parsed()) return command->execute();
  return kBadInput;
}
