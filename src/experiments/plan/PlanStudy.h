#pragma once
/// \file PlanStudy.h
/// `uvs plan study`: the real run of the main job (K̃, pixel noise, the robot's scale) on set-ups drawn
/// around the scenario (PlanStudyRanges): a desired camera elsewhere around the points and looking at them,
/// an obstacle on the straight path. The truth decides each trial: reached safely, declined before moving
/// (with the reason), or failed (a violated constraint, lost features, no convergence).

#include <cstdint>

#include "experiments/plan/PlanScenario.h"
#include "uvs/study/Study.h"

namespace uvs::experiments {

/// The scenario of one trial, drawn from its seed: the desired pose and the obstacle replaced, the ideal
/// run and the baselines off. A set-up whose points are not all in both images, or (on images) whose two
/// images the detector does not find every feature in, is drawn again; `draws` (if given) receives how
/// many draws it took (the study's column setup_draws). \throws InputError if no valid set-up is found in
/// 1000 draws.
PlanScenario drawPlanTrial(const PlanScenario& base, std::uint64_t seed, int* draws = nullptr);

/// Runs the trials of the plan's shard. The table's metadata holds the scenario and the study's seed.
study::StudyTable runPlanStudy(const PlanScenario& base, const study::StudyPlan& plan,
                               const study::ProgressFn& progress = {});

}  // namespace uvs::experiments
