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

struct ProjectiveStudyOptions {
  std::string scenario;
  std::string model;  // empty: run the default calibration first
  int trials = 40;
  double spread_deg = 40.0;
  std::string out = "runs/projective-study";
  std::optional<std::uint64_t> seed;
  bool quiet = false;
};

struct ProjectiveCommands {
  ProjectiveCalibrateOptions calibrate;
  ProjectiveServoOptions servo;
  ProjectiveStudyOptions study;
  CLI::App *calibrate_cmd = nullptr, *servo_cmd = nullptr, *study_cmd = nullptr;
};

/// Registers `uvs projective` with its subcommands `calibrate`, `servo` and `study`.
CLI::App* setupProjective(CLI::App& parent, ProjectiveCommands& commands);
int runProjectiveCalibrate(const ProjectiveCalibrateOptions& options);
int runProjectiveServo(const ProjectiveServoOptions& options);
int runProjectiveStudy(const ProjectiveStudyOptions& options);

}  // namespace uvs::app
