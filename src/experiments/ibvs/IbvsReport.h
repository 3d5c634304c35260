#pragma once
/// \file IbvsReport.h
/// The run folder of `uvs ibvs`: summary.json, log.csv, scenario.json and
/// PNG figures (image trajectories, error, velocity).

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>

#include "experiments/ibvs/IbvsRun.h"

namespace uvs::experiments {

/// The figures a script reads. `perspective` may be null (baseline off).
nlohmann::json ibvsSummary(const IbvsScenario& scenario, const IbvsOutcome& outcome, const IbvsOutcome* perspective);

/// Writes the whole run folder at `out`, or nothing if anything fails.
void writeIbvsRunFolder(const std::filesystem::path& out, const IbvsScenario& scenario, const IbvsOutcome& outcome,
                        const IbvsOutcome* perspective, MediaStaging* media = nullptr);

}  // namespace uvs::experiments
