#pragma once
/// \file CalibrationReport.h
/// The run folder of `uvs projective calibrate`: summary.json (Table 1 beside the paper's), scenario.json,
/// model.json, observations.csv, figures.

#include <nlohmann/json.hpp>

#include <filesystem>

#include "experiments/projective/CalibrationRun.h"

namespace uvs::experiments {

nlohmann::json projectiveCalibrationSummary(const ProjectiveCalibrationScenario& sc, const ProjectiveCalibrationRun& run);
void writeProjectiveCalibrationRunFolder(const std::filesystem::path& out, const ProjectiveCalibrationScenario& sc,
                                         const ProjectiveCalibrationRun& run);

}  // namespace uvs::experiments
