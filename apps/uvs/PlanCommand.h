#pragma once
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace uvs::app {

struct PlanOptions {
  std::string scenario;
  std::string out = "runs/plan";
  std::optional<std::uint64_t> seed;
  bool dump_scenario = false;
  bool quiet = false;
};

CLI::App* setupPlan(CLI::App& parent, PlanOptions& options);
int runPlan(const PlanOptions& options);

}  // namespace uvs::app
