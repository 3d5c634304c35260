#pragma once
/// \file PlanReport.h
/// The run folder of `uvs plan`: summary.json, planned and executed CSV logs,
/// the resolved scenario and the figures of the seed paper (Fig. 3-7).

#include <nlohmann/json.hpp>

#include <filesystem>

#include "experiments/plan/PlanRun.h"

namespace uvs::experiments {

nlohmann::json planSummary(const PlanScenario& scenario, const PlanOutcome& outcome);
void writePlanRunFolder(const std::filesystem::path& out, const PlanScenario& scenario, const PlanOutcome& outcome,
                        MediaStaging* media = nullptr);

}  // namespace uvs::experiments
