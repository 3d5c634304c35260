#pragma once
/// \file ServoStudy.h
/// `uvs projective study`: the servo scenario over drawn start and goal configurations, on the shared
/// study runner (uvs/study/Study.h). Trial t draws from its own seed (trialSeed(seed, t)): a start (the
/// scenario's start ± spread/2 per joint) and a goal (the start ± spread per joint), both inside the joint
/// limits with every marker in view of both cameras, and the pixel noise of its four loops. Each trial runs
/// four controllers at the baseline gain, the study's variants:
/// - projective: the projective law, direct;
/// - projective-planned: the projective law along the planned goal path;
/// - metric-ibvs: classical IBVS with the scenario's miscalibrated metric model;
/// - broyden: the model-free Broyden servo.
///
/// The truth decides each row:
/// - reached: the loop converged and the true tool error is within the study's tolerances;
/// - declined ("planned path refused", projective-planned only): no goal configuration for the goal images,
///   or the model predicts a marker within 5 px of an image border along the path (checked before moving);
/// - failed: "violated: marker out of view" (a marker left a camera's image, or went behind it: the loop moved
///   and broke visibility), "joint limit" (the guard stopped the arm at a limit), "local minimum" (stalled),
///   "time limit", "diverged", or "converged off the goal" (image error small, true tool error not).

#include <functional>

#include "experiments/projective/ServoScenario.h"
#include "uvs/study/Study.h"

namespace uvs::experiments {

/// The start and goal of one trial, drawn from its seed. \throws InputError when no valid pair is found in
/// 1000 draws (the message names the study's spread_deg).
std::pair<Vector6, Vector6> drawServoTrial(const ProjectiveServoScenario& sc, std::uint64_t seed);

/// Runs the trials of the plan's shard with the calibrated model. The table's metadata holds the scenario,
/// the model's source, the study's seed and trial count.
study::StudyTable runServoStudy(const ProjectiveServoScenario& sc, const projective::ProjectiveModel& model,
                                const std::string& model_source, const study::StudyPlan& plan,
                                const study::ProgressFn& progress = {});

}  // namespace uvs::experiments
