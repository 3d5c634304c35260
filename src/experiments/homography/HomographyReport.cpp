#include "experiments/homography/HomographyReport.h"

#include "uvs/report/Csv.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"

namespace uvs::experiments {

using homography::Solution;

nlohmann::json homographySummary(const HomographyScenario& sc, const HomographyOutcome& o) {
  nlohmann::json j = {{"scenario", sc.name},
                      {"mode", homography::toString(o.mode)},
                      {"converged", o.converged},
                      {"iterations", o.iterations},
                      {"detection_iteration", o.detection_iteration.value_or(-1)},  // -1: none (the file's format)
                      {"first_detection_iteration", o.first_detection_iteration.value_or(-1)},
                      {"detection_revisions", o.revisions},
                      {"paper_detection_iteration", 14},
                      {"paper_detection_note",
                       "the paper (Fig. 4) switches at its iteration 14 on a set-up it gives only as a 36 deg initial "
                       "rotation; its points, rotation axis and translation are not given, and the detection iteration "
                       "depends on them (uvs's default: 7 points, axis (0.3, 0.2, 1), 0.3 m offset)"},
                      {"noise_sigma_px", o.noise_sigma_px},
                      {"noise_source", sc.detection_noise_px < 0 ? "estimated from the homography's residuals" : "scenario (control.detection.noise_px)"},
                      {"convergence_threshold", o.convergence_threshold},
                      {"true_solution_identified", o.true_solution_identified},
                      {"final_translation_error_m", o.final_translation_error_m},
                      {"final_rotation_error_deg", o.final_rotation_error_deg},
                      {"final_task_norm", o.final_task_norm},
                      {"min_image_margin_px", finiteOrNull(o.min_image_margin_px)},
                      {"out_of_view_iteration", o.out_of_view_iteration.value_or(-1)},  // -1: none
                      {"out_of_view_point", o.out_of_view_point ? *o.out_of_view_point + 1 : 0},  // 1-based, 0: none
                      {"braking_periods", o.braking_periods},
                      {"failure", o.failure},
                      {"seed", sc.seed}};
  j["measurement"] = measurementJson(sc.measurement, o.imaging);
  if (sc.faults.any()) j["faults"] = o.faults;
  if (!o.samples.empty()) {
    const auto& s = o.samples.back();
    const Solution& tr = s.true_candidate == 1 ? s.step.b : s.step.a;
    const Solution& fa = s.true_candidate == 1 ? s.step.a : s.step.b;
    j["final_true_translation"] = {tr.t.x(), tr.t.y(), tr.t.z()};
    j["final_false_normal"] = {fa.n.x(), fa.n.y(), fa.n.z()};
    j["final_false_normal_dot_true"] = fa.n.dot(tr.n);
  }
  return j;
}

void writeHomographyRunFolder(const std::filesystem::path& out, const HomographyScenario& sc, const HomographyOutcome& o,
                              MediaStaging* media) {
  report::RunFolder folder(out);
  const auto in_folder = [&folder](const std::string& name) { return folder.path(name); };
  if (media) media->moveInto(in_folder);
  writeImagingRecord(in_folder, o.imaging, sc.camera, sc.measurement, sc.name);
  folder.writeJson("summary.json", homographySummary(sc, o));
  folder.writeJson("scenario.json", sc.toJson());
  report::CsvTable csv({"iteration", "ta_x", "ta_y", "ta_z", "ra_x", "ra_y", "ra_z", "tb_x", "tb_y", "tb_z", "rb_x",
                        "rb_y", "rb_z", "nb_x", "nb_y", "nb_z", "e_tx", "e_ty", "e_tz", "e_rx", "e_ry", "e_rz", "vx",
                        "vy", "vz", "wx", "wy", "wz", "alpha_a", "alpha_b", "believed_true", "true_candidate",
                        "translation_error_m", "rotation_error_deg", "margin_a_sd", "margin_b_sd", "evidence_a",
                        "evidence_b", "noise_sigma_px"});
  for (const auto& s : o.samples) {
    const auto& st = s.step;
    const Eigen::Vector3d ra = homography::gibbs(st.a.R), rb = homography::gibbs(st.b.R);
    std::vector<double> row = {static_cast<double>(s.k)};
    for (const Eigen::Vector3d* x : {&st.a.t, &ra, &st.b.t, &rb, &st.b.n})
      row.insert(row.end(), {x->x(), x->y(), x->z()});
    for (int k = 0; k < 6; ++k) row.push_back(st.e(k));
    for (int k = 0; k < 6; ++k) row.push_back(st.v(k));
    row.insert(row.end(), {st.alpha_a, st.alpha_b, static_cast<double>(st.believed_true.value_or(-1)),
                           static_cast<double>(s.true_candidate), s.translation_error_m, s.rotation_error_deg,
                           st.margin_a.z, st.margin_b.z, st.evidence_a, st.evidence_b, st.sigma * sc.estimated.px});
    csv.addRow(row);
  }
  folder.writeText("log.csv", csv.text());

  // Fig. 3 / 4 of the paper: the true solution's t and r, and the camera velocity, against iterations.
  report::Figure f;
  f.width_px = 1000;
  f.height_px = 1100;
  const char* axes[3] = {"x", "y", "z"};
  for (int panel = 0; panel < 3; ++panel) {
    report::Axes a;
    a.xlabel = "iteration";
    a.title = panel == 0 ? "t_a (true solution)" : panel == 1 ? "r_a = tan(theta/2) u (true solution)" : "camera velocity";
    if (o.detection_iteration) a.vertical_lines.push_back(*o.detection_iteration);
    const int curves = panel == 2 ? 6 : 3;
    for (int c = 0; c < curves; ++c) {
      report::Curve cv;
      cv.label = panel == 2 ? std::string(c < 3 ? "v_" : "w_") + axes[c % 3] : axes[c];
      for (const auto& s : o.samples) {
        const Solution& tr = s.true_candidate == 1 ? s.step.b : s.step.a;
        double y = 0.0;
        if (panel == 0) y = tr.t(c);
        if (panel == 1) y = homography::gibbs(tr.R)(c);
        if (panel == 2) y = s.step.v(c);
        cv.x.push_back(s.k);
        cv.y.push_back(y);
      }
      a.curves.push_back(std::move(cv));
    }
    f.panels.push_back(std::move(a));
  }
  report::savePng(f, folder.path("task.png"));
  folder.commit();
}

}  // namespace uvs::experiments
