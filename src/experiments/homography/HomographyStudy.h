#pragma once
/// \file HomographyStudy.h
/// `uvs homography study`: the homography servo over starts drawn around the reference camera, on the
/// shared study runner (uvs/study/Study.h). Trial t draws from its own seed (trialSeed(seed, t)) a start:
/// a rotation of study.rotation_deg about a uniformly random axis, a lateral offset of up to
/// study.lateral_m in a random direction, a depth offset in study.depth_m along the reference optical axis,
/// with every point inside the image (10 px from its border) at the start. Every trial runs every mode of
/// study.modes at every noise level of study.noise_levels_px (the scenario's noise model at that
/// amplitude), the study's variants; the modes at one level see the same noise (paired comparison).
///
/// The truth decides each row:
/// - reached: converged, with (switching, oracle) the true solution believed true and the camera within
///   study.reach_tolerance_m and reach_tolerance_deg of the reference; (mean) on the paper's equilibrium
///   line (eq. 29: rotation within the tolerance, the position's offset from the line through the reference
///   along n* within reach_tolerance_m);
/// - failed: "violated: point out of view" (a point left the image), "wrong solution" (the candidate believed
///   true at the end is the false one), "not converged", "converged off the goal", or the controller's
///   failure. The homography servo never declines: it has no plan to refuse.

#include <functional>

#include "experiments/homography/HomographyScenario.h"
#include "uvs/study/Study.h"

namespace uvs::experiments {

/// The scenario of one trial: the start drawn from its seed. \throws InputError if no start with every
/// point in view is found in 1000 draws.
HomographyScenario drawHomographyTrial(const HomographyScenario& base, std::uint64_t seed);

study::StudyTable runHomographyStudy(const HomographyScenario& base, const study::StudyPlan& plan,
                                     const study::ProgressFn& progress = {});

}  // namespace uvs::experiments
