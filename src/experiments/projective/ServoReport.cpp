#include "experiments/projective/ServoReport.h"

#include <algorithm>
#include <cmath>

#include "uvs/io/ProjectiveModelFile.h"
#include "uvs/report/Csv.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {
using GoalPath = ProjectiveServoScenario::GoalPath;
}  // namespace

namespace {
nlohmann::json loopJson(const ServoLoop& l) {
  nlohmann::json j = {{"controller", l.controller},
          {"gain", l.adaptive ? nlohmann::json("adaptive") : nlohmann::json(l.gain)},
          {"converged", l.converged},
          {"diverged", l.diverged},
          {"features_lost", l.features_lost},
          {"out_of_view_t_s", l.out_of_view_t ? nlohmann::json(*l.out_of_view_t) : nlohmann::json(nullptr)},
          {"out_of_view_marker", l.out_of_view_marker + 1},  // 1-based, 0: none
          {"braking_periods", l.braking_periods},
          {"rank_lost", l.rank_lost},
          {"left_joint_range", l.left_joint_range},
          {"stop_reason", l.stop_reason},
          {"iterations", static_cast<int>(l.samples.size()) - 1},
          {"time_s", l.samples.back().t},
          {"final_image_error_left_px", l.final_error_left_px},
          {"final_image_error_right_px", l.final_error_right_px},
          {"final_joint_error_rad", l.final_joint_error_rad ? nlohmann::json(*l.final_joint_error_rad) : nlohmann::json(nullptr)},
          {"final_tool_error_m", l.final_tool_error_m},
          {"final_tool_error_deg", l.final_tool_error_deg},
          {"fitted_rate_per_s", l.fitted_rate},
          {"goal_path", l.planned ? "planned" : "direct"},
          {"fitted_rate_over_gain",
           l.adaptive || l.planned || l.gain <= 0 ? nlohmann::json(nullptr) : nlohmann::json(l.fitted_rate / l.gain)},
          {"max_path_deviation_px", l.max_path_deviation_px},
          {"joint_limit_events", l.joint_limit_events},
          {"jacobian_renewals", l.renewals},
          {"singular_events", l.singular_events},
          {"max_condition", l.max_condition}};
  if (!l.faults.is_null()) j["faults"] = l.faults;
  if (l.imaging.left.used)
    j["detection"] = {{"left", l.imaging.left.detection.toJson()}, {"right", l.imaging.right.detection.toJson()}};
  return j;
}
}  // namespace

nlohmann::json projectiveServoSummary(const ProjectiveServoScenario& sc, const ProjectiveServoResult& res,
                                      const std::string& model_source) {
  nlohmann::json runs = nlohmann::json::array();
  bool all = !res.loops.empty();
  int limit_events = 0, singular_events = 0;
  for (const auto& l : res.loops) {
    all = all && l.converged;
    limit_events += l.joint_limit_events;
    singular_events += l.singular_events;
    runs.push_back(loopJson(l));
  }
  nlohmann::json baselines = nullptr;
  if (!res.baselines.empty()) {
    baselines = {{"gain", sc.baseline_gain}};
    for (const auto& b : res.baselines) baselines[b.controller] = loopJson(b);
    if (sc.metric_baseline) {
      baselines["metric-ibvs"]["miscalibration"] = {{"intrinsics_error", sc.miscalibration.intrinsics},
                                                    {"link_length_error", sc.miscalibration.link_lengths},
                                                    {"rig_rotation_error_deg", sc.miscalibration.rig_rotation_deg},
                                                    {"rig_translation_error_m", sc.miscalibration.rig_translation_m}};
      nlohmann::json sweep = nlohmann::json::array();
      for (std::size_t i = 0; i < res.sweep.size(); ++i) {
        nlohmann::json j = loopJson(res.sweep[i]);
        j["level"] = sc.sweep[i];
        sweep.push_back(j);
      }
      baselines["metric-ibvs"]["sweep"] = sweep;
    }
    if (sc.broyden_baseline) {
      baselines["broyden"]["probe_moves"] = 6;
      baselines["broyden"]["probe_step_deg"] = sc.probe_step / kDeg;
    }
  }
  nlohmann::json planned = nullptr;
  if (sc.goal_path == GoalPath::planned) {
    planned = {{"goal_estimate_deg", degreesJson(Vector6(res.planned_goal.q))},
               {"goal_estimate_error_rad", sc.goal_pose ? nlohmann::json(nullptr)
                                                        : nlohmann::json((Vector6(res.planned_goal.q) - sc.goal).norm())},
               {"image_rms_px", res.planned_goal.rms_px},
               {"equally_good_configurations", res.planned_goal.solutions},
               {"path_duration_s", res.path_duration_s}};
  }
  nlohmann::json measurement = {{"source", sc.measurement.images() ? "images" : "geometric"}};
  if (res.images && !res.loops.empty()) {
    // The recorded loop (the first projective one): each camera's detection against the true projections.
    measurement = {{"left", measurementJson(sc.measurement, res.loops.front().imaging.left)},
                   {"right", measurementJson(sc.measurement, res.loops.front().imaging.right)},
                   {"source", "images"},
                   {"detector", "dots"},
                   {"recorded_loop", "the first projective loop"},
                   {"broyden_probes", "on images (each probe move rendered and detected)"}};
  }
  return {{"scenario", sc.name},
          {"seed", sc.seed},
          {"measurement", measurement},
          {"goal_path", toString(sc.goal_path)},
          {"planned_path", planned},
          {"model", model_source},
          {"noise_sigma_px", sc.sigma_px},
          {"convergence_threshold_px", sc.convergence_px + 2.0 * sc.sigma_px},
          {"start",
           {{"image_error_px", res.start_error_px},
            {"tool_offset_m", res.start_tool_offset_m},
            {"tool_offset_deg", res.start_tool_offset_deg}}},
          {"converged", all},
          {"joint_limit_events", limit_events},
          {"singular_events", singular_events},
          {"runs", runs},
          {"baselines", baselines}};
}

namespace {
std::string loopFile(const ServoLoop& l) {
  if (l.controller == "projective") return l.adaptive ? "log_adaptive.csv" : "log_gain_" + numberText(l.gain) + ".csv";
  std::string name = l.controller;
  for (char& c : name)
    if (c == ' ') c = '_';
  return "baseline_" + name + ".csv";
}

std::string loopLabel(const ServoLoop& l) {
  if (l.controller == "projective") return l.adaptive ? "adaptive" : "lambda = " + numberText(l.gain);
  return l.controller;
}

std::string loopCsv(const ServoLoop& l, std::size_t markers) {
  std::vector<std::string> h = {"t", "error_px", "condition"};
  for (int i = 1; i <= 6; ++i) h.push_back("q" + std::to_string(i));
  for (int i = 1; i <= 6; ++i) h.push_back("dq" + std::to_string(i));
  for (std::size_t k = 1; k <= markers; ++k)
    for (const char* f : {"u", "v", "u_right", "v_right"}) h.push_back(std::string(f) + std::to_string(k));
  report::CsvTable csv(h);
  for (const auto& s : l.samples) {
    std::vector<double> row = {s.t, s.error_px, s.condition};
    for (int i = 0; i < 6; ++i) row.push_back(s.q(i));
    for (int i = 0; i < 6; ++i) row.push_back(s.dq(i));
    for (Eigen::Index k = 0; k < s.left.cols(); ++k) row.insert(row.end(), {s.left(0, k), s.left(1, k), s.right(0, k), s.right(1, k)});
    csv.addRow(row);
  }
  return csv.text();
}

report::Axes imagePanel(const ServoLoop& l, int cam, const std::string& title, bool zoom = false) {
  report::Axes a = report::imageAxes(title, 640, 480);
  if (zoom) {  // the data's bounding box with a margin, at the image's aspect ratio
    Eigen::Array2d lo = Eigen::Array2d::Constant(1e300), hi = -lo;
    for (const auto& s : l.samples) {
      const auto& img = cam == 0 ? s.left : s.right;
      lo = lo.min(img.rowwise().minCoeff().array());
      hi = hi.max(img.rowwise().maxCoeff().array());
    }
    const Eigen::Array2d c = 0.5 * (lo + hi);
    const double half = std::max(0.5 * (hi - lo).maxCoeff(), 10.0) * 1.15;
    a.range = std::array<double, 4>{c.x() - half * 4 / 3, c.x() + half * 4 / 3, c.y() - half, c.y() + half};
  }
  const Eigen::Index m = l.samples.front().left.cols();
  for (Eigen::Index k = 0; k < m; ++k) {
    report::Curve c;
    for (const auto& s : l.samples) {
      const auto& img = cam == 0 ? s.left : s.right;
      c.x.push_back(img(0, k));
      c.y.push_back(img(1, k));
    }
    a.curves.push_back({{c.x.front()}, {c.y.front()}, "", "ko "});
    a.curves.push_back({{c.x.back()}, {c.y.back()}, "", "r+ "});
    a.curves.push_back(std::move(c));
  }
  return a;
}

report::Curve errorCurve(const ServoLoop& l, std::string label, std::string style = "") {
  report::Curve c;
  c.label = std::move(label);
  c.style = std::move(style);
  for (const auto& s : l.samples) {
    c.x.push_back(s.t);
    c.y.push_back(std::max(s.error_px, 1e-6));
  }
  return c;
}
}  // namespace

namespace {

// Fig. 4: marker trajectories in both images, Fig. 5: joints (the largest constant gain), Fig. 6: error per gain.
void writeLoopFigures(report::RunFolder& folder, const ProjectiveServoResult& res) {
  const ServoLoop* ref = &res.loops.front();
  for (const auto& l : res.loops)
    if (!l.adaptive && l.gain >= ref->gain) ref = &l;
  report::Figure fi;
  fi.columns = 2;
  fi.width_px = 1600;
  fi.height_px = 700;
  for (int cam = 0; cam < 2; ++cam)
    fi.panels.push_back(imagePanel(*ref, cam, std::string(cam == 0 ? "left" : "right") + " image, " + loopLabel(*ref)));
  report::savePng(fi, folder.path("marker_trajectories.png"));
  report::Axes aj = report::lineAxes("joint angles, " + loopLabel(*ref), "t (s)", "rad");
  for (int i = 0; i < 6; ++i) {
    report::Curve c;
    c.label = "q" + std::to_string(i + 1);
    for (const auto& s : ref->samples) {
      c.x.push_back(s.t);
      c.y.push_back(s.q(i));
    }
    aj.curves.push_back(std::move(c));
  }
  report::savePng(aj, folder.path("joints.png"));
  report::Axes ae = report::lineAxes("projective law: image error for several gains", "t (s)", "RMS error (px)", true);
  ae.legend_corner = 3;
  for (const auto& l : res.loops) ae.curves.push_back(errorCurve(l, loopLabel(l)));
  report::savePng(ae, folder.path("error.png"));
}

// Baselines: their image trajectories (left camera, the right one is in the CSVs) and error decays.
void writeBaselineFigures(report::RunFolder& folder, const ProjectiveServoScenario& sc, const ProjectiveServoResult& res) {
  report::Figure fb;
  fb.columns = static_cast<int>(res.baselines.size());
  fb.width_px = 700 * fb.columns;
  fb.height_px = 1100;
  for (int cam = 0; cam < 2; ++cam)
    for (const auto& b : res.baselines)
      fb.panels.push_back(imagePanel(b, cam,
                                     b.controller + (cam == 0 ? ", left" : ", right") + " (gain " +
                                         numberText(sc.baseline_gain) + (b.converged ? ")" : ", not converged)"),
                                     true));
  report::savePng(fb, folder.path("baselines_trajectories.png"));
  report::Axes ab = report::lineAxes("image error at gain " + numberText(sc.baseline_gain) + ": projective law and baselines",
                                     "t (s)", "RMS error (px)", true);
  ab.legend_corner = 3;
  const char* styles[] = {"b-2", "r-2", "g-2"};
  for (std::size_t i = 0; i < res.baselines.size(); ++i)
    ab.curves.push_back(errorCurve(res.baselines[i], loopLabel(res.baselines[i]), styles[i % 3]));
  const char* sweep_styles[] = {"c|1", "m|1", "h|1", "k|1", "p|1", "q|1"};
  for (std::size_t i = 0; i < res.sweep.size(); ++i)
    ab.curves.push_back(errorCurve(res.sweep[i], res.sweep[i].controller, sweep_styles[i % 6]));
  report::savePng(ab, folder.path("baselines_error.png"), 1100, 700);
}

// Against the miscalibration level: the rate (over the gain) and the image-path deviation of the metric
// baseline, converged (o) or not (x), with the projective law's values as horizontal lines.
void writeSweepFigure(report::RunFolder& folder, const ProjectiveServoScenario& sc, const ProjectiveServoResult& res) {
  const ServoLoop& proj = res.baselines.front();
  const double lo = 0.0, hi = *std::max_element(sc.sweep.begin(), sc.sweep.end()) * 1.05 + 1e-9;
  report::Figure fs;
  fs.columns = 2;
  fs.width_px = 1500;
  fs.height_px = 600;
  report::Axes ar = report::lineAxes("convergence rate / gain", "miscalibration level (x the scenario's errors)", "rate / gain");
  report::Axes ad = report::lineAxes("max image-path deviation from the straight line", "miscalibration level", "px", true);
  report::Curve rc{{}, {}, "metric IBVS", "r-2"}, dc{{}, {}, "metric IBVS", "r-2"};
  report::Curve rx{{}, {}, "not converged", "kx "}, dx{{}, {}, "not converged", "kx "};
  for (std::size_t i = 0; i < res.sweep.size(); ++i) {
    const ServoLoop& l = res.sweep[i];
    rc.x.push_back(sc.sweep[i]);
    rc.y.push_back(l.fitted_rate / sc.baseline_gain);
    dc.x.push_back(sc.sweep[i]);
    dc.y.push_back(std::max(l.max_path_deviation_px, 1e-3));
    if (!l.converged) {
      rx.x.push_back(sc.sweep[i]);
      rx.y.push_back(rc.y.back());
      dx.x.push_back(sc.sweep[i]);
      dx.y.push_back(dc.y.back());
    }
  }
  rc.style = dc.style = "r-2o";
  ar.curves = {rc, {{lo, hi}, {proj.fitted_rate / sc.baseline_gain, proj.fitted_rate / sc.baseline_gain}, "projective", "b|2"}};
  ad.curves = {dc, {{lo, hi}, {proj.max_path_deviation_px, proj.max_path_deviation_px}, "projective", "b|2"}};
  if (!rx.x.empty()) {
    ar.curves.push_back(rx);
    ad.curves.push_back(dx);
  }
  ar.legend_corner = 0;
  ad.legend_corner = 2;
  fs.panels = {ar, ad};
  report::savePng(fs, folder.path("miscalibration_sweep.png"));
}

}  // namespace

void writeProjectiveServoRunFolder(const std::filesystem::path& out, const ProjectiveServoScenario& sc,
                                   const ProjectiveServoResult& res, const projective::ProjectiveModel& model,
                                   const std::string& model_source, MediaStaging* media) {
  report::RunFolder folder(out);
  const auto in_folder = [&folder](const std::string& name) { return folder.path(name); };
  if (media) media->moveInto(in_folder);
  if (res.images && !res.loops.empty()) {
    const ServoLoop& recorded = res.loops.front();
    const ArmWorld world = ArmWorld::of(sc.arm, sc.markers, 0.0);
    writeImagingRecord(in_folder, recorded.imaging.left, rigCameraConfig(world.rig.left), sc.measurement,
                       sc.name + " (left camera)", "left_", "frames_left");
    writeImagingRecord(in_folder, recorded.imaging.right, rigCameraConfig(world.rig.right), sc.measurement,
                       sc.name + " (right camera)", "right_", "frames_right");
  }
  folder.writeJson("summary.json", projectiveServoSummary(sc, res, model_source));
  folder.writeJson("scenario.json", sc.toJson());
  folder.writeJson("model.json", io::projectiveModelToJson(model));
  for (const auto* set : {&res.loops, &res.baselines, &res.sweep})
    for (const auto& l : *set)
      if (!(set == &res.baselines && l.controller == "projective")) folder.writeText(loopFile(l), loopCsv(l, sc.markers.size()));
  if (!res.loops.empty()) writeLoopFigures(folder, res);
  if (!res.loops.empty() && !res.baselines.empty()) writeBaselineFigures(folder, sc, res);
  if (!res.loops.empty() && !res.baselines.empty() && !res.sweep.empty()) writeSweepFigure(folder, sc, res);
  folder.commit();
}


}  // namespace uvs::experiments
