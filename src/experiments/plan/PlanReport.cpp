#include "experiments/plan/PlanReport.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>
#include <cmath>

#include <visp3/io/vpImageIo.h>

#include "uvs/report/Csv.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {

nlohmann::json marginsJson(const planning::Certificate& c) {
  nlohmann::json m = nlohmann::json::object();
  for (const auto& x : c.margins) {
    m[x.kind] = {{"raw", x.raw}, {"normalised", x.normalised}, {"w", x.w}, {"index", x.index + 1}, {"subject", x.subject()}};
    if (x.other) m[x.kind]["other"] = *x.other + 1;
  }
  return m;
}

nlohmann::json violated(const planning::Certificate& c) {
  nlohmann::json v = nlohmann::json::array();
  for (const auto& x : c.margins)
    if (x.raw <= 0.0) v.push_back(x.kind);
  return v;
}

nlohmann::json trackingJson(const TrackingOutcome& t) {
  nlohmann::json violations = nlohmann::json::array();
  for (const auto& v : t.violations)
    violations.push_back({{"kind", toString(v.kind)},
                          {"index", v.index + 1},
                          {"other", v.other >= 0 ? nlohmann::json(v.other + 1) : nlohmann::json(nullptr)},
                          {"first_t_s", v.first_t},
                          {"worst_t_s", v.worst_t},
                          {"amount", finiteOrNull(v.amount)},
                          {"unit", v.kind == ConstraintViolation::Kind::behind_camera ||
                                           v.kind == ConstraintViolation::Kind::obstacle
                                       ? "m"
                                       : "px"},
                          {"message", v.describe()}});
  return {{"converged", t.converged},
          {"safe", t.violations.empty()},
          {"violations", violations},
          {"min_image_margin_px", finiteOrNull(t.min_image_margin_px)},
          {"min_depth_m", finiteOrNull(t.min_depth_m)},
          {"min_dead_zone_margin_px", finiteOrNull(t.min_dead_zone_margin_px)},
          {"min_separation_margin_px", finiteOrNull(t.min_separation_margin_px)},
          {"braking_periods", t.braking_periods},
          {"rest_position_m", {t.rest_position.x(), t.rest_position.y(), t.rest_position.z()}},
          {"features_lost", t.features_lost},
          {"iterations", t.iterations},
          {"final_image_error_px", t.final_image_error_px},
          {"final_translation_error_m", t.final_translation_error_m},
          {"final_rotation_error_deg", t.final_rotation_error_deg},
          {"max_deviation_px", t.max_deviation_px},
          {"faults", t.faults},
          {"min_obstacle_clearance_m", finiteOrNull(t.min_obstacle_clearance_m)},
          {"collision", t.min_obstacle_clearance_m < 0.0},
          {"failure", t.failure}};
}

nlohmann::json runJson(const PlanRun& r) {
  nlohmann::json j;
  j["ok"] = r.ok();
  j["failure"] = r.failure;
  if (!r.ok()) {
    j["feasible"] = false;
    return j;
  }
  const auto& p = r.decision.plan;
  j["feasible"] = p.feasible;
  j["planning_time_ms"] = p.time_ms;
  j["degrees"] = {{"sigma", p.path.sigma()}, {"tau", p.path.tau()}};
  j["G_star"] = p.certificate.G;
  j["G_optimiser"] = p.G_optimiser;
  j["margins"] = marginsJson(p.certificate);
  j["violated"] = violated(p.certificate);
  j["certification_samples"] = p.certificate.samples;
  j["algorithm"] = p.algorithm;
  j["optimiser_status"] = p.status;
  j["evaluations"] = p.evaluations;
  nlohmann::json attempts = nlohmann::json::array();
  for (const auto& a : p.attempts) attempts.push_back({{"sigma", a.sigma}, {"tau", a.tau}, {"G", a.G}, {"evaluations", a.evaluations}});
  j["attempts"] = attempts;
  j["unified_image_inside"] = r.unified_image_inside;
  j["virtual_plane_inside"] = r.virtual_plane_inside;
  const auto& ba = r.decision.estimate.bundle;
  j["pose_estimation"] = {
      {"method", geometry::toString(r.decision.estimate.pose.source)},
      {"rotation_error_deg", r.rotation_error_deg},
      {"translation_direction_error_deg", r.translation_direction_error_deg},
      {"linear_rotation_error_deg", r.linear_rotation_error_deg},
      {"linear_translation_direction_error_deg", r.linear_translation_direction_error_deg},
      {"homography_rms_px", r.decision.estimate.pose.homography_rms_px},
      {"bundle_adjustment",
       ba.ok() ? nlohmann::json{{"initial_cost", ba.initial_cost},
                              {"final_cost", ba.final_cost},
                              {"residuals", ba.residuals},
                              {"covariance_ok", ba.covariance_ok},
                              {"unknowns", r.decision.estimate.model ? "the known object's pose and the goal's (12)"
                                                                     : "the relative pose and free points"},
                              {"rotation_sigma_deg", ba.rotationSigma() * 180.0 / EIGEN_PI},
                              {"direction_sigma_deg", ba.directionSigma() * 180.0 / EIGEN_PI}}
             : nlohmann::json(nullptr)}};
  {
    // The minima the data allow (for a plane: its decompositions), and why each other one was removed.
    const auto& e = r.decision.estimate;
    nlohmann::json normals = nlohmann::json::array();
    for (const auto& n : e.plane_normals) normals.push_back({n.x(), n.y(), n.z()});
    j["hypotheses"] = {{"planar", e.planar},
                       {"minima_kept", e.ok() ? 1 + e.rival_minima.size() : 0},
                       {"plane_normals", normals},
                       {"removed", e.removed}};
  }
  j["declined"] = r.decision.declined();
  j["decline_reason"] = r.decision.declined() ? r.decision.status.message : std::string();
  j["uncertainty"] = {{"description", r.decision.uncertainty},
                      {"robust_clearance", finiteOrNull(r.decision.certificate.clearance)},
                      {"robust_depth_margin", finiteOrNull(r.decision.certificate.depth)},
                      {"replans", r.decision.replans},
                      {"safe_under_uncertainty", !r.decision.declined() && !r.decision.uncertainty.empty()}};
  j["metric_scale"] = {{"measured_baseline_m", r.measured_baseline_m > 0 ? nlohmann::json(r.measured_baseline_m)
                                                                       : nlohmann::json(nullptr)},
                        {"controller_metres_per_unit", r.decision.metres_per_unit}};
  j["length_scale"] = r.decision.problem.length_scale;
  j["pixel_scale"] = r.decision.problem.pixel_scale;
  j["tracking"] = p.feasible && !r.decision.declined() ? trackingJson(r.tracking) : nlohmann::json(nullptr);
  return j;
}

std::string fmt(const char* f, double v) {
  char b[96];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The pair of points closest in the executed image (every sample, every pair): its segment and distance.
struct ClosestPair {
  double distance = std::numeric_limits<double>::infinity();
  Eigen::Vector2d a, b;
  int i = -1, j = -1;
};
ClosestPair closestExecuted(const TrackingOutcome& t) {
  ClosestPair c;
  for (const auto& s : t.samples)
    for (Eigen::Index i = 0; i < s.pixels.cols(); ++i)
      for (Eigen::Index j = i + 1; j < s.pixels.cols(); ++j) {
        const double d = (s.pixels.col(i) - s.pixels.col(j)).norm();
        if (d < c.distance) c = {d, s.pixels.col(i), s.pixels.col(j), static_cast<int>(i), static_cast<int>(j)};
      }
  return c;
}

// A circle of radius r px around the middle of a and b, and the segment a-b: a pair marked so that it shows
// at the scale of the whole image.
report::Curve ringAround(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double r, std::string label, std::string style) {
  report::Curve c{{}, {}, std::move(label), std::move(style)};
  const Eigen::Vector2d m = 0.5 * (a + b);
  for (int k = 0; k <= 48; ++k) {
    const double t = 2.0 * EIGEN_PI * k / 48.0;
    c.x.push_back(m.x() + r * std::cos(t));
    c.y.push_back(m.y() + r * std::sin(t));
  }
  return c;
}

// The planned minimum separation (the certificate's pair at its w) and the executed closest pair, marked.
void markSeparation(report::Axes& ax, const PlanRun& run, const TrackingOutcome* executed) {
  ax.legend = true;
  ax.legend_corner = 3;
  const auto& cert = run.decision.plan.certificate;
  const auto m = std::find_if(cert.margins.begin(), cert.margins.end(), [](const auto& x) { return x.kind == "separation"; });
  if (m != cert.margins.end() && m->other) {
    Eigen::Vector2d a, b;
    const auto& pb = run.decision.problem;
    if (planning::plannedPixel(pb, run.decision.plan.path, m->index, m->w, a) &&
        planning::plannedPixel(pb, run.decision.plan.path, *m->other, m->w, b))
      ax.curves.push_back(ringAround(a, b, 30.0,
                                     fmt("planned: min gap %.2f px", m->raw) + " (points " + std::to_string(m->index + 1) +
                                         ", " + std::to_string(*m->other + 1) + fmt(", w = %.2f)", m->w),
                                     "m-3"));
  }
  if (executed && !executed->samples.empty()) {
    const ClosestPair c = closestExecuted(*executed);
    if (c.i >= 0)
      ax.curves.push_back(ringAround(c.a, c.b, 45.0,
                                     fmt("executed: centres %.2f px apart", c.distance) + " (points " +
                                         std::to_string(c.i + 1) + ", " + std::to_string(c.j + 1) + ")",
                                     "c-3"));
  }
}

report::Axes imagePanel(const std::vector<PlannedSample>& planned, bool virtual_plane, const PlanScenario& sc,
                        const std::string& title, const TrackingOutcome* executed, const PlanRun* run = nullptr) {
  report::Axes ax = report::imageAxes(title, sc.camera.width, sc.camera.height);
  if (planned.empty()) return ax;
  const Eigen::Index n = planned.front().unified.cols();
  for (Eigen::Index i = 0; i < n; ++i) {
    report::Curve c;
    for (const auto& s : planned) {
      const auto& m = virtual_plane ? s.virtual_px : s.unified;
      if (!std::isfinite(m(0, i))) continue;
      c.x.push_back(m(0, i));
      c.y.push_back(m(1, i));
    }
    if (c.x.empty()) continue;
    ax.curves.push_back({{c.x.front()}, {c.y.front()}, "", "ko "});
    ax.curves.push_back({{c.x.back()}, {c.y.back()}, "", "r+ "});
    ax.curves.push_back(std::move(c));
  }
  if (executed && !virtual_plane) {
    for (Eigen::Index i = 0; i < n; ++i) {
      report::Curve c;
      c.style = "k:1";
      for (const auto& s : executed->samples) {
        if (!std::isfinite(s.pixels(0, i))) continue;
        c.x.push_back(s.pixels(0, i));
        c.y.push_back(s.pixels(1, i));
      }
      ax.curves.push_back(std::move(c));
    }
  }
  if (run && !virtual_plane && run->decision.problem.min_separation_px > 0) markSeparation(ax, *run, executed);
  return ax;
}

void addFrustum(report::Scene3& sc, const Eigen::Vector3d& c, const Eigen::Matrix3d& R, double size, const char* style) {
  const Eigen::Vector3d corners[4] = {R * Eigen::Vector3d(-0.5, -0.4, 1.0) * size, R * Eigen::Vector3d(0.5, -0.4, 1.0) * size,
                                      R * Eigen::Vector3d(0.5, 0.4, 1.0) * size, R * Eigen::Vector3d(-0.5, 0.4, 1.0) * size};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d a = c + corners[k], b = c + corners[(k + 1) % 4];
    sc.curves.push_back({{c.x(), a.x(), b.x()}, {c.y(), a.y(), b.y()}, {c.z(), a.z(), b.z()}, "", style});
  }
}

}  // namespace

nlohmann::json planSummary(const PlanScenario& sc, const PlanOutcome& o) {
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["seed"] = sc.seed;
  j["measurement"] = measurementJson(sc.measurement, o.imaging);
  j["success"] = o.success();
  const PlanRun* main = o.real ? &*o.real : &*o.ideal;
  // The main (real, else ideal) run's figures at top level, as a script reads them.
  const nlohmann::json m = runJson(*main);
  for (auto it = m.begin(); it != m.end(); ++it) j[it.key()] = it.value();
  j["main_run"] = main->label;
  if (o.ideal) j["ideal"] = runJson(*o.ideal);
  if (o.real) j["real"] = runJson(*o.real);
  nlohmann::json b = nlohmann::json::object();
  if (o.baselines.straight)
    b["straight_path"] = {{"feasible", o.baselines.straight->feasible()},
                          {"G", o.baselines.straight->G},
                          {"margins", marginsJson(*o.baselines.straight)},
                          {"violated", violated(*o.baselines.straight)}};
  if (o.baselines.ibvs) b["plain_ibvs"] = trackingJson(*o.baselines.ibvs);
  if (o.baselines.perspective) {
    const auto& p = *o.baselines.perspective;
    bool inside = true;
    for (const auto& s : o.baselines.perspective_planned)
      for (Eigen::Index i = 0; i < s.unified.cols(); ++i)
        if (!(std::isfinite(s.unified(0, i)) && s.unified(0, i) >= 0 && s.unified(0, i) <= sc.camera.width &&
              s.unified(1, i) >= 0 && s.unified(1, i) <= sc.camera.height))
          inside = false;
    b["perspective_camera"] = {{"xi", 0.0},
                               {"feasible", p.feasible},
                               {"G_star", p.certificate.G},
                               {"margins", marginsJson(p.certificate)},
                               {"violated", violated(p.certificate)},
                               {"image_inside", inside},
                               {"status", p.status}};
  }
  j["baselines"] = b;
  return j;
}

namespace {

// planned_path_<run>.csv and executed_<run>.csv.
void writeRunCsvs(report::RunFolder& folder, const PlanRun& r, int n) {
  std::vector<std::string> h = {"w", "x", "y", "z", "tux", "tuy", "tuz"};
  for (int i = 1; i <= n; ++i)
    for (const char* f : {"u", "v", "vp_u", "vp_v"}) h.push_back(std::string(f) + std::to_string(i));
  report::CsvTable planned(h);
  for (const auto& s : r.planned) {
    std::vector<double> row = {s.w, s.d.x(), s.d.y(), s.d.z(), s.theta_u.x(), s.theta_u.y(), s.theta_u.z()};
    for (int i = 0; i < n; ++i)
      row.insert(row.end(), {s.unified(0, i), s.unified(1, i), s.virtual_px(0, i), s.virtual_px(1, i)});
    planned.addRow(row);
  }
  folder.writeText("planned_path_" + r.label + ".csv", planned.text());
  if (!r.decision.plan.feasible) return;
  std::vector<std::string> he = {"t", "w", "x", "y", "z", "tux", "tuy", "tuz", "vx", "vy", "vz", "wx", "wy", "wz", "error_px"};
  for (int i = 1; i <= n; ++i)
    for (const char* f : {"u", "v", "ref_u", "ref_v"}) he.push_back(std::string(f) + std::to_string(i));
  report::CsvTable exec(he);
  for (const auto& s : r.tracking.samples) {
    std::vector<double> row = {s.t, s.w, s.position.x(), s.position.y(), s.position.z(), s.theta_u.x(), s.theta_u.y(), s.theta_u.z()};
    for (int k = 0; k < 6; ++k) row.push_back(s.velocity(k));
    row.push_back(s.error_px);
    for (int i = 0; i < n; ++i) row.insert(row.end(), {s.pixels(0, i), s.pixels(1, i), s.reference(0, i), s.reference(1, i)});
    exec.addRow(row);
  }
  folder.writeText("executed_" + r.label + ".csv", exec.text());
}

// Fig. 3/5 and 4/6: unified and virtual-plane image trajectories, ideal and real.
void writeImageFigures(report::RunFolder& folder, const PlanScenario& sc, const std::vector<const PlanRun*>& runs) {
  for (int vp = 0; vp < 2; ++vp) {
    report::Figure f;
    f.columns = static_cast<int>(runs.size());
    f.width_px = 820 * f.columns;
    f.height_px = 700;
    for (const PlanRun* r : runs) {
      std::string title = std::string(vp ? "virtual plane, " : sc.camera.unified() ? "unified image (" : "image (") +
                          (vp ? "" : sc.camera.label() + "), ") + r->label;
      if (r->ok()) title += vp ? (r->virtual_plane_inside ? ": inside" : ": leaves the image") : (r->unified_image_inside ? ": inside" : ": leaves the image");
      f.panels.push_back(imagePanel(r->ok() ? r->planned : std::vector<PlannedSample>{}, vp == 1, sc, title,
                                    r->ok() && r->decision.plan.feasible && vp == 0 ? &r->tracking : nullptr,
                                    r->ok() && r->decision.plan.feasible ? r : nullptr));
    }
    report::savePng(f, folder.path(vp ? "virtual_plane_trajectories.png" : "unified_image_trajectories.png"));
  }
}

report::Curve3 positionsCurve(const std::vector<TrackingSample>& samples, const char* label, const char* style) {
  report::Curve3 c{{}, {}, {}, label, style};
  for (const auto& s : samples) {
    c.x.push_back(s.position.x());
    c.y.push_back(s.position.y());
    c.z.push_back(s.position.z());
  }
  return c;
}

// Fig. 7: the camera path in 3D, metres, frame c0.
void writeCameraPath(report::RunFolder& folder, const PlanScenario& sc, const PlanOutcome& o) {
  const PlanRun* main = o.real ? &*o.real : &*o.ideal;
  report::Scene3 scene;
  scene.title = "camera path (" + main->label + "), metres, initial camera frame";
  scene.xlabel = "x";
  scene.ylabel = "y";
  scene.zlabel = "z";
  report::Curve3 pts{{}, {}, {}, "points", "k. "};
  for (const auto& p : sc.points) {
    pts.x.push_back(p.x());
    pts.y.push_back(p.y());
    pts.z.push_back(p.z());
  }
  scene.curves.push_back(pts);
  for (const auto& ob : sc.obstacles) scene.spheres.push_back({ob.centre.x(), ob.centre.y(), ob.centre.z(), ob.radius, "r"});
  const Eigen::Vector3d d_true = sc.desired.position;
  const vpHomogeneousMatrix wMcd = sc.desired.wMc();
  Eigen::Matrix3d R_true;
  for (unsigned r = 0; r < 3; ++r)
    for (unsigned c = 0; c < 3; ++c) R_true(r, c) = wMcd[r][c];
  scene.curves.push_back({{0.0, d_true.x()}, {0.0, d_true.y()}, {0.0, d_true.z()}, "straight path", "h|1"});
  if (main->ok()) {
    report::Curve3 planned{{}, {}, {}, "planned", "b-3"};
    for (const auto& s : main->planned) {
      const Eigen::Vector3d c = s.d * main->planning_scale;
      planned.x.push_back(c.x());
      planned.y.push_back(c.y());
      planned.z.push_back(c.z());
    }
    scene.curves.push_back(planned);
    if (main->decision.plan.feasible) scene.curves.push_back(positionsCurve(main->tracking.samples, "executed", "G-1"));
    const double size = 0.06;
    addFrustum(scene, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), size, "k-2");
    addFrustum(scene, main->decision.plan.path.d(0.5) * main->planning_scale, main->decision.plan.path.R(0.5), size, "b-2");
    addFrustum(scene, d_true, R_true, size, "k-2");
  }
  if (o.baselines.ibvs) scene.curves.push_back(positionsCurve(o.baselines.ibvs->samples, "plain IBVS (no plan)", "m-1"));
  report::savePng(scene, folder.path("camera_path.png"));
}

// Tracking error against time.
void writeTrackingError(report::RunFolder& folder, const PlanScenario& sc, const std::vector<const PlanRun*>& runs) {
  report::Axes ea = report::lineAxes("image error against the planned trajectory", "t (s)", "RMS error (px)", true);
  ea.vertical_lines.push_back(sc.tracking.duration_s);
  for (const PlanRun* r : runs) {
    if (!r->ok() || !r->decision.plan.feasible) continue;
    report::Curve c;
    c.label = r->label;
    for (const auto& s : r->tracking.samples) {
      c.x.push_back(s.t);
      c.y.push_back(std::max(s.error_px, 1e-4));
    }
    ea.curves.push_back(c);
  }
  report::savePng(ea, folder.path("tracking_error.png"));
}

}  // namespace

void writePlanRunFolder(const std::filesystem::path& out, const PlanScenario& sc, const PlanOutcome& o,
                        MediaStaging* media) {
  report::RunFolder folder(out);
  const auto in_folder = [&folder](const std::string& name) { return folder.path(name); };
  if (media) media->moveInto(in_folder);
  writeImagingRecord(in_folder, o.imaging, sc.camera, sc.measurement, sc.name);
  folder.writeJson("summary.json", planSummary(sc, o));
  folder.writeJson("scenario.json", sc.toJson());
  std::vector<const PlanRun*> runs;
  if (o.ideal) runs.push_back(&*o.ideal);
  if (o.real) runs.push_back(&*o.real);
  for (const PlanRun* r : runs)
    if (r->ok()) writeRunCsvs(folder, *r, static_cast<int>(sc.points.size()));
  // The two images the real run measured (what a user hands the library), also when it declined on them.
  if (o.real) {
    if (o.real->start_frame.getSize() > 0) vpImageIo::write(o.real->start_frame, folder.path("measured_start.png").string());
    if (o.real->goal_frame.getSize() > 0) vpImageIo::write(o.real->goal_frame, folder.path("measured_goal.png").string());
  }
  writeImageFigures(folder, sc, runs);
  writeCameraPath(folder, sc, o);
  writeTrackingError(folder, sc, runs);
  folder.commit();
}

}  // namespace uvs::experiments
