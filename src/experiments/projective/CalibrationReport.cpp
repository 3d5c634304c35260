#include "experiments/projective/CalibrationReport.h"

#include <cmath>
#include <cstdio>

#include "uvs/io/ProjectiveModelFile.h"
#include "uvs/report/Csv.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {
// The paper's Table 1 (pixels per axis), for comparison in the summary.
const double kPaperFixed[6] = {0.55, 0.14, 0.15, 0.16, 0.16, 0.24};
const double kPaperFree[6] = {0.13, 0.10, 0.09, 0.12, 0.10, 0.16};
}  // namespace

namespace {

// Table 1, lower half: the upgraded invariants beside the simulated arm's.
nlohmann::json upgradeJson(const ProjectiveCalibrationRun& run) {
  const auto& up = run.upgrade;
  nlohmann::json j = {{"ok", up.ok()}, {"failure", up.status.message}, {"null_space_gap", up.null_space_gap},
                      {"conic_residual", up.conic_residual}, {"non_euclidean", up.non_euclidean}};
  nlohmann::json pairs = nlohmann::json::array();
  const auto& tr = run.true_invariants;
  for (std::size_t i = 0; i < tr.angle_deg.size(); ++i) {
    nlohmann::json p = {{"axes", {i + 1, i + 2}},
                        {"true_angle_deg", tr.angle_deg[i]},
                        {"true_distance_ratio", tr.distance_ratio[i]}};
    if (up.ok() && i < up.invariants.angle_deg.size()) {
      p["angle_deg"] = up.invariants.angle_deg[i];
      p["distance_ratio"] = up.invariants.distance_ratio[i];
    }
    pairs.push_back(p);
  }
  j["consecutive_axes"] = pairs;
  j["note"] =
      "angles between consecutive joint axes and the distances between them divided by the largest, from the "
      "projective operators alone (the absolute dual quadric they all keep), beside the simulated arm's";
  return j;
}

}  // namespace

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
          {"ok", res.ok()},
          {"failure", res.status.message},
          {"table1", table},
          {"table1_columns",
           "fixed_3d_points_px: per-axis RMS after step 1 (each joint's operator refined alone, the markers held "
           "at the triangulation of the first position, eq. 26), the paper's 'fixed 3D points'; free_3d_points_px: "
           "after step 3 (every operator and the markers refined together, eq. 28), its 'free 3D points'"},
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
          {"heldout_configurations_requested", sc.validation_configurations},
          {"total_time_ms", res.total_time_ms},
          {"metric_upgrade", upgradeJson(run)}};
}

void writeProjectiveCalibrationRunFolder(const std::filesystem::path& out, const ProjectiveCalibrationScenario& sc,
                                         const ProjectiveCalibrationRun& run) {
  report::RunFolder folder(out);
  folder.writeJson("summary.json", projectiveCalibrationSummary(sc, run));
  folder.writeJson("scenario.json", sc.toJson());
  if (run.result.ok()) folder.writeJson("model.json", projectiveModelToJson(run.result.model));
  // Observations and final residuals.
  report::CsvTable csv({"joint", "position", "marker", "angle_rad", "u", "v", "u_right", "v_right", "res_u", "res_v",
                        "res_u_right", "res_v_right"});
  projective::ProjectiveData ws(run.result.model);
  for (const auto& t : run.data.trials)
    for (std::size_t k = 0; k < t.angles.size(); ++k) {
      Eigen::VectorXd q = t.q_start;
      q(t.joint) = t.angles[k];
      if (run.result.ok()) projective::forwardKinematics(run.result.model, ws, q);
      for (Eigen::Index m = 0; m < t.left[k].cols(); ++m) {
        Eigen::Vector2d pl = Eigen::Vector2d::Constant(NAN), pr = pl;
        if (run.result.ok()) projective::predictMarker(run.result.model, ws, static_cast<int>(m), pl, pr);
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

}  // namespace uvs::experiments
