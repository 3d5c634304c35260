#include "experiments/ibvs/IbvsReport.h"

#include <cmath>

#include "uvs/report/Csv.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {

nlohmann::json outcomeJson(const IbvsOutcome& o) {
  nlohmann::json lost = nlohmann::json::array();
  for (int i : o.lost_points) lost.push_back(i + 1);
  return {{"converged", o.converged},
          {"iterations", o.iterations},
          {"final_image_error_px", o.final_image_error_px},
          {"final_translation_error_m", o.final_translation_error_m},
          {"final_rotation_error_deg", o.final_rotation_error_deg},
          {"features_lost", o.features_lost},
          {"lost_iteration", o.lost_iteration.value_or(-1)},  // -1: none (the file's format)
          {"lost_points", lost},
          {"min_image_margin_px", finiteOrNull(o.min_image_margin_px)},
          {"failure", o.failure}};
}

report::Axes imageAxes(const IbvsScenario& sc, const IbvsOutcome& o, const std::string& title) {
  report::Axes ax = report::imageAxes(title, sc.camera.width, sc.camera.height);
  const int n = static_cast<int>(sc.points.size());
  for (int i = 0; i < n; ++i) {
    report::Curve c;
    for (const IbvsSample& s : o.samples) {
      if (!std::isfinite(s.pixels(0, i))) continue;
      c.x.push_back(s.pixels(0, i));
      c.y.push_back(s.pixels(1, i));
    }
    if (c.x.empty()) continue;
    report::Curve start{{c.x.front()}, {c.y.front()}, "", "ko "};
    ax.curves.push_back(std::move(c));
    ax.curves.push_back(std::move(start));
    if (std::isfinite(o.desired_pixels(0, i)))
      ax.curves.push_back({{o.desired_pixels(0, i)}, {o.desired_pixels(1, i)}, "", "r+3 "});
  }
  return ax;
}

// log.csv: a row per sample, the pose, the commanded twist, the error and every point's noise-free pixels.
std::string logCsv(const IbvsScenario& sc, const IbvsOutcome& o) {
  const int n = static_cast<int>(sc.points.size());
  std::vector<std::string> header = {"iteration", "t", "x", "y", "z", "tux", "tuy", "tuz",
                                     "vx", "vy", "vz", "wx", "wy", "wz", "error_px"};
  for (int i = 1; i <= n; ++i) {
    header.push_back("u" + std::to_string(i));
    header.push_back("v" + std::to_string(i));
  }
  report::CsvTable csv(header);
  for (std::size_t k = 0; k < o.samples.size(); ++k) {
    const IbvsSample& s = o.samples[k];
    std::vector<double> row = {static_cast<double>(k), s.t, s.position.x(), s.position.y(), s.position.z(),
                               s.theta_u.x(), s.theta_u.y(), s.theta_u.z()};
    for (int j = 0; j < 6; ++j) row.push_back(s.velocity(j));
    row.push_back(s.error_px);
    for (int i = 0; i < n; ++i) {
      row.push_back(s.pixels(0, i));
      row.push_back(s.pixels(1, i));
    }
    csv.addRow(row);
  }
  return csv.text();
}

// The commanded twist along the run: linear and angular velocity, one panel each.
report::Figure velocityFigure(const IbvsOutcome& o) {
  report::Figure vel;
  vel.width_px = 900;
  vel.height_px = 900;
  const char* names[6] = {"v_x", "v_y", "v_z", "w_x", "w_y", "w_z"};
  for (int part = 0; part < 2; ++part) {
    report::Axes a;
    a.title = part == 0 ? "linear velocity (camera frame)" : "angular velocity (camera frame)";
    a.xlabel = "t (s)";
    a.ylabel = part == 0 ? "m/s" : "rad/s";
    for (int j = 0; j < 3; ++j) {
      report::Curve c;
      c.label = names[3 * part + j];
      for (const IbvsSample& s : o.samples) {
        c.x.push_back(s.t);
        c.y.push_back(s.velocity(3 * part + j));
      }
      a.curves.push_back(std::move(c));
    }
    vel.panels.push_back(std::move(a));
  }
  return vel;
}

}  // namespace

nlohmann::json ibvsSummary(const IbvsScenario& sc, const IbvsOutcome& o, const IbvsOutcome* perspective) {
  nlohmann::json j = outcomeJson(o);
  j["scenario"] = sc.name;
  j["seed"] = sc.seed;
  if (sc.camera.unified())
    j["xi"] = sc.camera.xi;
  else
    j["camera_model"] = sc.camera.modelName();
  j["points"] = sc.points.size();
  j["measurement"] = measurementJson(sc.measurement, o.imaging);
  if (sc.faults.any()) j["faults"] = o.faults;
  j["time_per_iteration_us"] = o.time_per_iteration_us;
  j["min_interaction_rank"] = o.min_rank;
  j["max_interaction_condition"] = o.max_condition;
  if (perspective) {
    nlohmann::json b = outcomeJson(*perspective);
    b["xi"] = 0.0;
    int visible = 0;
    if (!perspective->samples.empty()) {
      const auto& first = perspective->samples.front().pixels;
      const camera::UnifiedCamera cam = sc.camera.make().withXi(0.0);
      for (int i = 0; i < first.cols(); ++i)
        if (std::isfinite(first(0, i)) && cam.isInsideImage(first.col(i), sc.simulation.image_margin_px)) ++visible;
    }
    b["points_visible_at_start"] = visible;
    j["perspective_baseline"] = b;
  } else {
    j["perspective_baseline"] = nullptr;
  }
  return j;
}

void writeIbvsRunFolder(const std::filesystem::path& out, const IbvsScenario& sc, const IbvsOutcome& o,
                        const IbvsOutcome* perspective, MediaStaging* media) {
  report::RunFolder folder(out);
  const auto in_folder = [&folder](const std::string& name) { return folder.path(name); };
  if (media) media->moveInto(in_folder);
  writeImagingRecord(in_folder, o.imaging, sc.camera, sc.measurement, sc.name);
  folder.writeJson("summary.json", ibvsSummary(sc, o, perspective));
  folder.writeJson("scenario.json", sc.toJson());

  folder.writeText("log.csv", logCsv(sc, o));

  // Image trajectories, beside the perspective baseline's view.
  report::Figure image;
  image.columns = perspective ? 2 : 1;
  image.width_px = perspective ? 1600 : 900;
  image.height_px = 720;
  char title[128];
  std::snprintf(title, sizeof title, "%s: %s (o start, + goal)", sc.camera.label().c_str(),
                o.converged ? "converged" : "failed");
  image.panels.push_back(imageAxes(sc, o, title));
  if (perspective) {
    std::snprintf(title, sizeof title, "same K, xi = 0: %s", perspective->converged ? "converged" : perspective->failure.c_str());
    image.panels.push_back(imageAxes(sc, *perspective, title));
  }
  report::savePng(image, folder.path("image_trajectories.png"));

  report::Axes ea = report::lineAxes("image error", "t (s)", "RMS error (px)", true);
  report::Curve ec;
  ec.label = sc.camera.unified() ? "xi = " + std::to_string(sc.camera.xi).substr(0, 4) : sc.camera.label();
  for (const IbvsSample& s : o.samples) {
    ec.x.push_back(s.t);
    ec.y.push_back(std::max(s.error_px, 1e-6));
  }
  ea.curves.push_back(ec);
  report::savePng(ea, folder.path("error.png"));

  report::savePng(velocityFigure(o), folder.path("velocity.png"));
  folder.commit();
}

}  // namespace uvs::experiments
