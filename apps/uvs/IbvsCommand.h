#pragma once
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace uvs::app {

struct IbvsOptions {
  std::string scenario;  // empty: the embedded default
  std::string out = "runs/ibvs";
  std::optional<std::uint64_t> seed;
  bool dump_scenario = false;
  bool quiet = false;
};

/// Registers `uvs ibvs` and its options; returns the subcommand.
CLI::App* setupIbvs(CLI::App& parent, IbvsOptions& options);
int runIbvs(const IbvsOptions& options);

}  // namespace uvs::app
