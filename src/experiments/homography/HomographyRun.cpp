#include "experiments/homography/HomographyRun.h"

#include <visp3/robot/vpSimulatorCamera.h>

#include <Eigen/Geometry>

#include <cmath>

#include "uvs/report/Csv.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"
#include "uvs/homography/HomographyController.h"
#include "uvs/sim/Random.h"
#include "uvs/sim/SimulatedCamera.h"

namespace uvs::exp {

using namespace uvs::io;
using namespace uvs::sim;

using homography::Solution;

namespace {

// The truth of one period: cMc* (t in units of d*), which candidate is the truth, the pose errors.
void recordHomography(const vpSimulatorCamera& robot, const homography::HomographyController& controller,
                      const Eigen::Vector3d& n_star, double d_star, const EyeInHandPeriod& period,
                      HomographyOutcome& out) {
  const vpHomogeneousMatrix wMc = robot.getPosition();
  const vpHomogeneousMatrix cMw = wMc.inverse();  // = cMc*
  HomographySample smp;
  smp.k = period.k;
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 3; ++c) smp.truth.R(r, c) = cMw[r][c];
    smp.truth.t(r) = cMw[r][3] / d_star;
  }
  smp.truth.n = n_star;
  smp.translation_error_m = translationError(wMc, vpHomogeneousMatrix());
  smp.rotation_error_deg = rotationErrorDeg(wMc, vpHomogeneousMatrix());
  out.final_translation_error_m = smp.translation_error_m;
  out.final_rotation_error_deg = smp.rotation_error_deg;
  if (period.last && (period.stop == LoopStop::features_lost || period.stop == LoopStop::controller_failed)) return;
  smp.step = controller.lastStep();
  auto err = [&](const Solution& s) { return (s.n - n_star).norm() + (s.t - smp.truth.t).norm(); };
  smp.true_candidate = err(smp.step.a) <= err(smp.step.b) ? 0 : 1;
  out.final_task_norm = smp.step.e.norm();
  out.samples.push_back(smp);
}

}  // namespace

HomographyOutcome simulateHomography(const HomographyScenario& sc, homography::Mode mode, std::uint64_t seed) {
  const int n = static_cast<int>(sc.points.size());
  const UnifiedCamera cam = sc.camera.make();
  const UnifiedCamera est(sc.estimated.px, sc.estimated.py, sc.estimated.u0, sc.estimated.v0, 0.0, sc.camera.width,
                          sc.camera.height);
  Eigen::Vector3d n_star;
  double d_star = 1.0;
  sc.plane(n_star, d_star);
  Random rng(seed);
  const PixelNoise noise = sc.noise.pixelNoise();
  Eigen::Matrix3Xd points(3, n);
  // The reference image, measured once.
  Eigen::Matrix2Xd m_star(2, n);
  for (int i = 0; i < n; ++i) {
    points.col(i) = sc.points[static_cast<std::size_t>(i)];
    Eigen::Vector2d p;
    cam.project(points.col(i), p);
    m_star.col(i) = est.pixelToNormalized(p + noise.draw2(rng));
  }
  homography::HomographyControllerOptions o;
  o.servo.mode = mode;
  o.servo.lambda = sc.gain;
  o.servo.lambda_f = sc.lambda_f;
  o.servo.normal_prior = n_star;
  o.convergence = sc.convergence;
  homography::HomographyController controller(est, m_star, o);

  vpSimulatorCamera robot;
  configureSimulatedCamera(robot, sc.dt, sc.initial.wMc());
  ProjectedPointSource source(cam, points, robot, noise, rng);
  EyeInHandLoopLimits limits;
  limits.dt = sc.dt;
  limits.max_iterations = sc.max_iterations;
  HomographyOutcome out;
  out.mode = mode;
  const EyeInHandLoopEnd end = runEyeInHandLoop(robot, source, controller, limits, [&](const EyeInHandPeriod& p) {
    recordHomography(robot, controller, n_star, d_star, p, out);
  });
  out.iterations = end.iterations;
  out.converged = end.stop == LoopStop::converged;
  const int k = end.last_period;
  if (end.stop == LoopStop::features_lost)
    out.failure = "a point left the image at iteration " + std::to_string(k);
  else if (end.stop == LoopStop::controller_failed)
    out.failure = "iteration " + std::to_string(k) + ": " + controller.failure();
  else if (!out.converged)
    out.failure = "no convergence within " + std::to_string(sc.max_iterations) + " iterations";
  out.detection_iteration = controller.servo().detectionIteration();
  if (!out.samples.empty()) {
    const auto& last = out.samples.back();
    out.true_solution_identified = last.step.believed_true >= 0 && last.step.believed_true == last.true_candidate;
  }
  return out;
}

nlohmann::json homographySummary(const HomographyScenario& sc, const HomographyOutcome& o) {
  nlohmann::json j = {{"scenario", sc.name},
                      {"mode", homography::toString(o.mode)},
                      {"converged", o.converged},
                      {"iterations", o.iterations},
                      {"detection_iteration", o.detection_iteration},
                      {"true_solution_identified", o.true_solution_identified},
                      {"final_translation_error_m", o.final_translation_error_m},
                      {"final_rotation_error_deg", o.final_rotation_error_deg},
                      {"final_task_norm", o.final_task_norm},
                      {"failure", o.failure},
                      {"seed", sc.seed}};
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

void writeHomographyRunFolder(const std::filesystem::path& out, const HomographyScenario& sc, const HomographyOutcome& o) {
  report::RunFolder folder(out);
  folder.writeJson("summary.json", homographySummary(sc, o));
  folder.writeJson("scenario.json", sc.toJson());
  report::CsvTable csv({"iteration", "ta_x", "ta_y", "ta_z", "ra_x", "ra_y", "ra_z", "tb_x", "tb_y", "tb_z", "rb_x",
                        "rb_y", "rb_z", "nb_x", "nb_y", "nb_z", "e_tx", "e_ty", "e_tz", "e_rx", "e_ry", "e_rz", "vx",
                        "vy", "vz", "wx", "wy", "wz", "alpha_a", "alpha_b", "believed_true", "true_candidate",
                        "translation_error_m", "rotation_error_deg"});
  for (const auto& s : o.samples) {
    const auto& st = s.step;
    const Eigen::Vector3d ra = homography::gibbs(st.a.R), rb = homography::gibbs(st.b.R);
    std::vector<double> row = {static_cast<double>(s.k)};
    for (const Eigen::Vector3d* x : {&st.a.t, &ra, &st.b.t, &rb, &st.b.n})
      row.insert(row.end(), {x->x(), x->y(), x->z()});
    for (int k = 0; k < 6; ++k) row.push_back(st.e(k));
    for (int k = 0; k < 6; ++k) row.push_back(st.v(k));
    row.insert(row.end(), {st.alpha_a, st.alpha_b, static_cast<double>(st.believed_true),
                           static_cast<double>(s.true_candidate), s.translation_error_m, s.rotation_error_deg});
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
    if (o.detection_iteration >= 0) a.vertical_lines.push_back(o.detection_iteration);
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

}  // namespace uvs::exp
