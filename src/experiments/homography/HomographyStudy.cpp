#include "experiments/homography/HomographyStudy.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <limits>

#include "experiments/homography/HomographyRun.h"
#include "uvs/common/Error.h"
#include "uvs/sim/Random.h"

namespace uvs::experiments {

using namespace uvs::sim;

namespace {

const std::vector<std::string> kColumns = {
    "initial_rotation_deg", "initial_translation_m", "iterations", "detection_iteration", "first_detection_iteration",
    "revisions", "identified", "final_translation_error_m", "final_rotation_error_deg", "noise_sigma_px",
    "convergence_threshold"};

std::string levelText(double px) {
  char b[32];
  std::snprintf(b, sizeof b, "%g px", px);
  return b;
}

// On images one level: the sensor's noise.
std::vector<double> levelsOf(const HomographyScenario& s) {
  return s.measurement.images() ? std::vector<double>{0.0} : s.study.noise_levels_px;
}

// With faults, each trial also runs without them and with them on the plain controller (faultModes).
int faultModes(const HomographyScenario& s) { return s.faults.any() ? 3 : 1; }
const char* const kFaultLabels[3] = {", no faults", ", faults", ", faults, no compensation"};

std::vector<study::Variant> variantsOf(const HomographyScenario& s) {
  const HomographyScenario::StudyRanges& st = s.study;
  const int nf = faultModes(s);
  std::vector<study::Variant> v;
  const std::vector<double> levels = s.measurement.images() ? std::vector<double>{0.0} : st.noise_levels_px;
  for (double level : levels)
    for (int f = 0; f < nf; ++f)
      for (homography::Mode m : st.modes) {
        const std::string where = s.measurement.images() ? "on images" : "at " + levelText(level);
        v.push_back({std::string(homography::toString(m)) + " " + where + (nf > 1 ? kFaultLabels[f] : ""),
                     s.measurement.images() ? "images" : "noise " + levelText(level)});
      }
  return v;
}

// The camera's distance from the line through the reference camera along n* (the equilibrium line of eq. 29).
double offLine(const HomographyScenario& s, const HomographyOutcome& o) {
  if (o.samples.empty()) return std::numeric_limits<double>::infinity();
  Eigen::Vector3d n;
  double d = 1;
  s.plane(n, d);
  // truth.t = cMc* t in units of d*: the camera centre in F* is -Rᵀ t d*.
  const auto& truth = o.samples.back().truth;
  const Eigen::Vector3d c = -(truth.R.transpose() * truth.t) * d;
  return (c - c.dot(n) * n).norm();
}

void classify(const HomographyScenario& s, homography::Mode mode, const HomographyOutcome& o, study::TrialRow& row) {
  const auto& st = s.study;
  auto fail = [&](const char* reason, const std::string& message) {
    row.outcome = study::Outcome::failed;
    row.reason = reason;
    row.message = message;
  };
  const bool wrong = o.detection_iteration && !o.true_solution_identified;
  if (o.out_of_view_iteration)  // the truth's view, not the source's
    return fail("violated: point out of view",
                "point " + std::to_string(*o.out_of_view_point + 1) + " left the true image at iteration " +
                    std::to_string(*o.out_of_view_iteration) + (o.failure.empty() ? "" : " (" + o.failure + ")"));
  if (mode != homography::Mode::mean && wrong)
    return fail("wrong solution", "the false solution is believed true at the end (" +
                                      (o.converged ? std::string("converged") : o.failure) + ")");
  if (o.iterations == 0 && o.failure.rfind("features lost", 0) == 0) {  // the start image unreadable: never moved
    row.outcome = study::Outcome::declined;
    row.reason = "start image unreadable";
    row.message = o.failure;
    return;
  }
  if (o.failure.rfind("features lost", 0) == 0) return fail("features lost", o.failure);  // on images
  if (!o.converged) return fail("not converged", o.failure);
  char b[200];
  if (mode == homography::Mode::mean) {
    const double off = offLine(s, o);
    if (o.final_rotation_error_deg > st.reach_tolerance_deg || off > st.reach_tolerance_m) {
      std::snprintf(b, sizeof b, "converged %.3g m from the equilibrium line with %.3g deg of rotation", off,
                    o.final_rotation_error_deg);
      return fail("converged off the goal", b);
    }
    return;
  }
  if (o.final_translation_error_m > st.reach_tolerance_m || o.final_rotation_error_deg > st.reach_tolerance_deg) {
    std::snprintf(b, sizeof b, "converged %.3g m and %.3g deg from the reference (tolerance %.3g m, %.3g deg)",
                  o.final_translation_error_m, o.final_rotation_error_deg, st.reach_tolerance_m, st.reach_tolerance_deg);
    return fail("converged off the goal", b);
  }
}

Eigen::Vector3d randomUnit(Random& rng) {
  return Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized();
}

}  // namespace

HomographyScenario drawHomographyTrial(const HomographyScenario& base, std::uint64_t seed) {
  Random rng(seed);
  const auto& st = base.study;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    HomographyScenario s = base;
    s.seed = seed;
    s.initial.axis = randomUnit(rng);
    s.initial.angle_deg = rng.uniform(st.rotation_deg[0], st.rotation_deg[1]);
    const double phi = rng.uniform(0.0, 2 * EIGEN_PI), r = rng.uniform(0.0, st.lateral_m);
    s.initial.position = {r * std::cos(phi), r * std::sin(phi), rng.uniform(st.depth_m[0], st.depth_m[1])};
    try {
      s.checkGeometry("trial");
      checkPointsVisible("trial", "initial", *s.camera.controller(), s.points, s.initial.wMc(), 10.0);
    } catch (const common::InputError&) {
      continue;
    }
    return s;
  }
  throw common::InputError("study: no start with every point in view in 1000 draws (check the study ranges)");
}

study::StudyTable runHomographyStudy(const HomographyScenario& base, const study::StudyPlan& plan,
                                     const study::ProgressFn& progress) {
  study::StudyTable table;
  table.experiment = "homography";
  table.variants = variantsOf(base);
  const std::vector<double> levels = levelsOf(base);
  table.value_columns = kColumns;
  table.x_column = "initial_rotation_deg";
  table.x_label = "initial rotation error (deg)";
  table.metadata = {{"scenario", base.toJson()}, {"seed", plan.seed}, {"trials", plan.trials}};
  const std::size_t nv = table.variants.size(), nm = base.study.modes.size();
  table.rows.resize(nv * study::shardTrials(plan).size());
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  study::runTrials(
      plan, table,
      [&](std::size_t slot, int trial, std::uint64_t seed) {
        HomographyScenario s = drawHomographyTrial(base, seed);
        const vpHomogeneousMatrix wMc = s.initial.wMc();
        const double rot0 = s.initial.angle_deg, tr0 = wMc.getTranslationVector().frobeniusNorm();
        const std::size_t nf = static_cast<std::size_t>(faultModes(base));
        for (std::size_t v = 0; v < nv; ++v) {
          const std::size_t level = v / (nm * nf), fault = (v / nm) % nf;
          const homography::Mode mode = base.study.modes[v % nm];
          if (!base.measurement.images()) s.noise.amplitude_px = levels[level];
          s.faults = base.faults;
          if (nf > 1 && fault == 0) s.faults = FaultsConfig{};
          if (nf > 1 && fault == 2) s.faults.compensation = false;
          const HomographyOutcome o = simulateHomography(s, mode, study::trialSeed(seed, static_cast<int>(level)));
          study::TrialRow row;
          row.trial = trial;
          row.seed = seed;
          row.variant = static_cast<int>(v);
          classify(s, mode, o, row);
          const bool decided = o.detection_iteration.has_value();
          row.values = {rot0,
                        tr0,
                        double(o.iterations),
                        o.detection_iteration ? double(*o.detection_iteration) : kNaN,
                        o.first_detection_iteration ? double(*o.first_detection_iteration) : kNaN,
                        double(o.revisions),
                        decided ? (o.true_solution_identified ? 1.0 : -1.0) : 0.0,
                        o.final_translation_error_m,
                        o.final_rotation_error_deg,
                        o.noise_sigma_px,
                        o.convergence_threshold};
          table.rows[nv * slot + v] = std::move(row);
        }
      },
      progress);
  return table;
}

}  // namespace uvs::experiments
