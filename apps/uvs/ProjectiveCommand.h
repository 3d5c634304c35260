#pragma once
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace uvs::app {

struct ProjectiveCalibrateOptions {
  std::string scenario;
  std::string out = "runs/projective-calibrate";
  std::optional<std::uint64_t> seed;
  bool dump_scenario = false;
  bool quiet = false;
};

struct ProjectiveServoOptions {
  std::string scenario;
  std::string model;  // empty: run the default calibration first
  std::vector<double> gains;
  std::string out = "runs/projective-servo";
  std::optional<std::uint64_t> seed;
  bool dump_scenario = false;
  bool quiet = false;
};

/// Registers `uvs projective` with its subcommands `calibrate` and `servo`.
CLI::App* setupProjective(CLI::App& parent, ProjectiveCalibrateOptions& calibrate, CLI::App*& calibrate_cmd,
                          ProjectiveServoOptions& servo, CLI::App*& servo_cmd);
int runProjectiveCalibrate(const ProjectiveCalibrateOptions& options);
int runProjectiveServo(const ProjectiveServoOptions& options);

}  // namespace uvs::app
