#pragma once
/// \file HomographyReport.h
/// The run folder of `uvs homography`: summary.json, scenario.json, log.csv, task.png (Fig. 3/4 of the paper).

#include <nlohmann/json.hpp>

#include <filesystem>

#include "experiments/homography/HomographyRun.h"

namespace uvs::exp {

nlohmann::json homographySummary(const HomographyScenario& scenario, const HomographyOutcome& outcome);
void writeHomographyRunFolder(const std::filesystem::path& out, const HomographyScenario& scenario,
                              const HomographyOutcome& outcome);

}  // namespace uvs::exp
