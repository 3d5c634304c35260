#pragma once
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace uvs::app {

struct HomographyOptions {
  std::string scenario;
  std::string out = "runs/homography";
  std::string mode;  // empty: the scenario's
  std::optional<std::uint64_t> seed;
  bool dump_scenario = false;
  bool quiet = false;
};

CLI::App* setupHomography(CLI::App& parent, HomographyOptions& options);
int runHomography(const HomographyOptions& options);

}  // namespace uvs::app
