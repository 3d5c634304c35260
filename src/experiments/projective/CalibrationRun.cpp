#include "experiments/projective/CalibrationRun.h"

#include <cmath>
#include <cstdio>

#include "uvs/io/ProjectiveModelFile.h"
#include "uvs/common/Error.h"
#include "uvs/report/Csv.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"

namespace uvs::exp {

using namespace uvs::io;
using namespace uvs::sim;

namespace {
constexpr double kDeg = EIGEN_PI / 180.0;
// The paper's Table 1 (pixels per axis), for comparison in the summary.
const double kPaperFixed[6] = {0.55, 0.14, 0.15, 0.16, 0.16, 0.24};
const double kPaperFree[6] = {0.13, 0.10, 0.09, 0.12, 0.10, 0.16};
}  // namespace

ProjectiveCalibrationScenario ProjectiveCalibrationScenario::fromJson(const nlohmann::json& doc, const std::string& source) {
  ProjectiveCalibrationScenario s;
  ObjectReader r(doc, source);
  r.text("name", s.name);
  r.text("description", s.description);
  r.seed("seed", s.seed);
  r.choice("arm", s.arm, {"puma560", "viper850"});
  r.vector3List("markers", s.markers, 3);
  {
    const double sigma = s.trials.sigma_px;
    s.trials = defaultTrials(s.arm);  // the arm's own trial motions unless the file gives them
    s.trials.sigma_px = sigma;
    ObjectReader t = r.child("trials");
    t.jointAnglesDeg("base_q_deg", s.trials.base_q);
    t.integer("positions", s.trials.positions, 3, 1000);
    double step_deg = s.trials.step / kDeg;
    t.number("step_deg", step_deg, 0.0, 60.0, true);
    s.trials.step = step_deg * kDeg;
    t.finish();
  }
  {
    ObjectReader n = r.child("noise");
    n.number("sigma_px", s.trials.sigma_px, 0.0, 100.0);
    n.finish();
  }
  {
    ObjectReader v = r.child("validation");
    v.integer("configurations", s.validation_configurations, 1, 100000);
    v.number("range_deg", s.validation_range_deg, 0.0, 180.0, true);
    v.finish();
  }
  {
    ObjectReader c = r.child("calibration");
    c.integer("max_iterations", s.calibration.max_iterations, 1, 100000);
    c.finish();
  }
  r.finish();
  return s;
}

nlohmann::json ProjectiveCalibrationScenario::toJson() const {
  nlohmann::json m = nlohmann::json::array();
  for (const auto& p : markers) m.push_back({p.x(), p.y(), p.z()});
  nlohmann::json q = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) q.push_back(trials.base_q(i) / kDeg);
  return {{"name", name},
          {"description", description},
          {"seed", seed},
          {"arm", arm},
          {"markers", m},
          {"trials", {{"base_q_deg", q}, {"positions", trials.positions}, {"step_deg", trials.step / kDeg}}},
          {"noise", {{"sigma_px", trials.sigma_px}}},
          {"validation", {{"configurations", validation_configurations}, {"range_deg", validation_range_deg}}},
          {"calibration", {{"max_iterations", calibration.max_iterations}}}};
}

ProjectiveCalibrationRun runProjectiveCalibration(const ProjectiveCalibrationScenario& sc, std::uint64_t seed) {
  const ArmForward arm = armByName(sc.arm);
  const StereoRig rig = rigFacingFlange(arm);
  Random rng(seed);
  ProjectiveCalibrationRun run;
  run.data = simulateTrials(arm, rig, sc.markers, sc.trials, rng);
  // A camera measures only what it sees: every trial observation must be in front of and inside both images.
  for (const auto& t : run.data.trials)
    for (std::size_t k = 0; k < t.left.size(); ++k)
      for (Eigen::Index m = 0; m < t.left[k].cols(); ++m) {
        const Eigen::Vector2d a = t.left[k].col(m), b = t.right[k].col(m);
        if (a.allFinite() && b.allFinite() && rig.left.inImage(a) && rig.right.inImage(b)) continue;
        char msg[200];
        std::snprintf(msg, sizeof msg,
                      "trials: joint %d, position %zu: marker %ld is outside a camera's image (left %.0f %.0f, right "
                      "%.0f %.0f px of 640 x 480); change trials.base_q_deg or step_deg",
                      t.joint + 1, k + 1, static_cast<long>(m + 1), a.x(), a.y(), b.x(), b.y());
        throw InputError(msg);
      }
  run.result = projective::calibrate(run.data, sc.calibration);
  if (run.result.residual_coordinates > 0)
    run.noise_floor_px = sc.trials.sigma_px * std::sqrt(1.0 - static_cast<double>(run.result.free_parameters) /
                                                                   run.result.residual_coordinates);
  // The simulation knows its noise: a final RMS far above the floor is a failed calibration (a local minimum
  // of the bundle adjustment), not a model.
  if (run.result.ok && !run.result.steps.empty() &&
      run.result.steps.back().final_rms_px > 3.0 * run.noise_floor_px + 0.1) {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "the final RMS %.3g px is far above the noise floor %.3g px: the bundle adjustment stopped in a "
                  "local minimum (try other trial motions)",
                  run.result.steps.back().final_rms_px, run.noise_floor_px);
    run.result.ok = false;
    run.result.failure = msg;
  }
  if (!run.result.ok) return run;
  // Held-out configurations: noise-free truth against the calibrated model's prediction.
  projective::ProjectiveData ws(run.result.model);
  double sum = 0.0;
  int count = 0;
  // Held-out configurations where every marker is in view (drawn until enough are, at most 100 tries each).
  for (int c = 0, tries = 0; c < sc.validation_configurations && tries < 100 * sc.validation_configurations; ++tries) {
    Eigen::Matrix<double, 6, 1> q;
    for (int i = 0; i < 6; ++i) q(i) = rng.uniform(-1.0, 1.0) * sc.validation_range_deg * kDeg;
    Eigen::Matrix2Xd l, r;
    bool visible = markerPixels(arm, rig, sc.markers, q, l, r);
    for (Eigen::Index k = 0; visible && k < l.cols(); ++k) visible = rig.left.inImage(l.col(k)) && rig.right.inImage(r.col(k));
    if (!visible) continue;
    ++c;
    ++run.heldout_configurations;
    projective::forwardKinematics(run.result.model, ws, q);
    for (Eigen::Index k = 0; k < l.cols(); ++k) {
      Eigen::Vector2d pl, pr;
      if (!projective::predictMarker(run.result.model, ws, static_cast<int>(k), pl, pr)) continue;
      for (const double e : {(pl - l.col(k)).norm(), (pr - r.col(k)).norm()}) {
        sum += e * e / 2.0;
        run.heldout_max_px = std::max(run.heldout_max_px, e);
        ++count;
      }
    }
  }
  run.heldout_rms_px = std::sqrt(sum / std::max(1, count));
  return run;
}

nlohmann::json projectiveCalibrationSummary(const ProjectiveCalibrationScenario& sc, const ProjectiveCalibrationRun& run) {
  const auto& res = run.result;
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : res.steps)
    steps.push_back({{"name", s.name},
                     {"initial_rms_px", s.initial_rms_px},
                     {"final_rms_px", s.final_rms_px},
                     {"rms_px_per_axis", s.rms_px_per_axis},
                     {"iterations", s.iterations},
                     {"time_ms", s.time_ms},
                     {"converged", s.converged},
                     {"message", s.message}});
  nlohmann::json table = nlohmann::json::array();
  for (int j = 0; j < 6; ++j) {
    nlohmann::json row = {{"axis", j + 1}, {"paper_fixed_3d_points_px", kPaperFixed[j]}, {"paper_free_3d_points_px", kPaperFree[j]}};
    if (res.steps.size() >= 1 && res.steps[0].rms_px_per_axis.size() > static_cast<std::size_t>(j))
      row["fixed_3d_points_px"] = res.steps[0].rms_px_per_axis[static_cast<std::size_t>(j)];
    if (res.steps.size() >= 3 && res.steps[2].rms_px_per_axis.size() > static_cast<std::size_t>(j))
      row["free_3d_points_px"] = res.steps[2].rms_px_per_axis[static_cast<std::size_t>(j)];
    table.push_back(row);
  }
  return {{"scenario", sc.name},
          {"seed", sc.seed},
          {"ok", res.ok},
          {"failure", res.failure},
          {"table1", table},
          {"rig_reprojection_rms_px", res.rig_rms_px},
          {"steps", steps},
          {"total_rms_px", res.steps.empty() ? 0.0 : res.steps.back().final_rms_px},
          {"noise_sigma_px", sc.trials.sigma_px},
          {"noise_floor_px", run.noise_floor_px},
          {"residual_coordinates", res.residual_coordinates},
          {"free_parameters", res.free_parameters},
          {"heldout_rms_px", run.heldout_rms_px},
          {"heldout_max_px", run.heldout_max_px},
          {"heldout_configurations", run.heldout_configurations},
          {"heldout_configurations", sc.validation_configurations},
          {"total_time_ms", res.total_time_ms}};
}

void writeProjectiveCalibrationRunFolder(const std::filesystem::path& out, const ProjectiveCalibrationScenario& sc,
                                         const ProjectiveCalibrationRun& run) {
  report::RunFolder folder(out);
  folder.writeJson("summary.json", projectiveCalibrationSummary(sc, run));
  folder.writeJson("scenario.json", sc.toJson());
  if (run.result.ok) folder.writeJson("model.json", projectiveModelToJson(run.result.model));
  // Observations and final residuals.
  report::CsvTable csv({"joint", "position", "marker", "angle_rad", "u", "v", "u_right", "v_right", "res_u", "res_v",
                        "res_u_right", "res_v_right"});
  projective::ProjectiveData ws(run.result.model);
  for (const auto& t : run.data.trials)
    for (std::size_t k = 0; k < t.angles.size(); ++k) {
      Eigen::VectorXd q = t.q_start;
      q(t.joint) = t.angles[k];
      if (run.result.ok) projective::forwardKinematics(run.result.model, ws, q);
      for (Eigen::Index m = 0; m < t.left[k].cols(); ++m) {
        Eigen::Vector2d pl = Eigen::Vector2d::Constant(NAN), pr = pl;
        if (run.result.ok) projective::predictMarker(run.result.model, ws, static_cast<int>(m), pl, pr);
        csv.addRow({static_cast<double>(t.joint + 1), static_cast<double>(k), static_cast<double>(m + 1), t.angles[k],
                    t.left[k](0, m), t.left[k](1, m), t.right[k](0, m), t.right[k](1, m), t.left[k](0, m) - pl.x(),
                    t.left[k](1, m) - pl.y(), t.right[k](0, m) - pr.x(), t.right[k](1, m) - pr.y()});
      }
    }
  folder.writeText("observations.csv", csv.text());
  // Fig. 2: the trial-motion image trajectories in both cameras.
  report::Figure f;
  f.columns = 2;
  f.width_px = 1600;
  f.height_px = 700;
  for (int cam = 0; cam < 2; ++cam) {
    report::Axes a = report::imageAxes(cam == 0 ? "left camera: trial motions" : "right camera: trial motions", 640, 480);
    for (const auto& t : run.data.trials)
      for (Eigen::Index m = 0; m < t.left[0].cols(); ++m) {
        report::Curve c;
        for (std::size_t k = 0; k < t.angles.size(); ++k) {
          const auto& img = cam == 0 ? t.left[k] : t.right[k];
          c.x.push_back(img(0, m));
          c.y.push_back(img(1, m));
        }
        const char* colours[6] = {"b", "r", "G", "m", "c", "q"};
        c.style = std::string(colours[t.joint % 6]) + "-o2";
        a.curves.push_back(std::move(c));
      }
    f.panels.push_back(std::move(a));
  }
  report::savePng(f, folder.path("trial_motions.png"));
  // Residuals per axis after steps 1 and 3, beside the paper's Table 1.
  report::Axes a = report::lineAxes("RMS residual per axis (px)", "axis", "px");
  auto series = [&](const char* label, const char* style, const std::vector<double>& y) {
    report::Curve c{{}, {}, label, style};
    for (std::size_t j = 0; j < y.size(); ++j) {
      c.x.push_back(static_cast<double>(j + 1));
      c.y.push_back(y[j]);
    }
    a.curves.push_back(c);
  };
  if (run.result.steps.size() >= 3) {
    series("step 1 (fixed 3D points)", "b-o2", run.result.steps[0].rms_px_per_axis);
    series("step 3 (free 3D points)", "r-s2", run.result.steps[2].rms_px_per_axis);
  }
  series("paper, fixed", "b|d1", std::vector<double>(kPaperFixed, kPaperFixed + 6));
  series("paper, free", "r|d1", std::vector<double>(kPaperFree, kPaperFree + 6));
  series("noise floor", "k;1", std::vector<double>(6, run.noise_floor_px));
  a.range = std::array<double, 4>{0.5, 6.5, 0.0, 0.8};
  a.legend_corner = 3;
  report::savePng(a, folder.path("residuals_per_axis.png"));
  folder.commit();
}

}  // namespace uvs::exp
