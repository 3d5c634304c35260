#pragma once
/// \file ServoReport.h
/// The run folder of `uvs projective servo`: summary.json, scenario.json, model.json, one CSV per loop, figures
/// (Fig. 4-6 of the paper, the baselines, the miscalibration sweep).

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "experiments/projective/ServoRun.h"

namespace uvs::experiments {

nlohmann::json projectiveServoSummary(const ProjectiveServoScenario& sc, const ProjectiveServoResult& result,
                                      const std::string& model_source);
void writeProjectiveServoRunFolder(const std::filesystem::path& out, const ProjectiveServoScenario& sc,
                                   const ProjectiveServoResult& result, const projective::ProjectiveModel& model,
                                   const std::string& model_source, MediaStaging* media = nullptr);

}  // namespace uvs::experiments
