#pragma once
/// \file HomographyReport.h
/// The run folder of `uvs homography`: summary.json, scenario.json, log.csv, task.png (Fig. 3/4 of the paper);
/// on images also frames.png, bias.png and run.avi.

#include <nlohmann/json.hpp>

#include <filesystem>

#include "experiments/homography/HomographyRun.h"

namespace uvs::experiments {

nlohmann::json homographySummary(const HomographyScenario& scenario, const HomographyOutcome& outcome);
/// `media` (may be null): the image run's staged video and frames, moved into the folder.
void writeHomographyRunFolder(const std::filesystem::path& out, const HomographyScenario& scenario,
                              const HomographyOutcome& outcome, MediaStaging* media = nullptr);

}  // namespace uvs::experiments
