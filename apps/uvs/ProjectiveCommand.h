#pragma once
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace uvs::app {

struct ProjectiveCalibrateOptions {
  std::string scenario;
  std::string out = "runs/projective-calibrate";
  std::optional<std::uint64_t> seed;
  bool dump_scenario = false;
  bool quiet = false;
};

/// Registers `uvs projective` with its subcommand `calibrate`.
CLI::App* setupProjective(CLI::App& parent, ProjectiveCalibrateOptions& calibrate, CLI::App*& calibrate_cmd);
int runProjectiveCalibrate(const ProjectiveCalibrateOptions& options);

}  // namespace uvs::app
