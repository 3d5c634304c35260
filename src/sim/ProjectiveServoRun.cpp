#include "uvs/sim/ProjectiveServoRun.h"

#include <Eigen/Geometry>

#include <cmath>

#include "uvs/report/Csv.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"
#include "uvs/sim/ProjectiveCalibrationRun.h"

namespace uvs::sim {

namespace {
constexpr double kDeg = EIGEN_PI / 180.0;

Eigen::Matrix<double, 6, 1> readAngles(ObjectReader& r, const char* key, const Eigen::Matrix<double, 6, 1>& fallback) {
  if (!r.has(key)) {
    r.raw(key);
    return fallback;
  }
  const nlohmann::json& j = r.raw(key);
  bool ok = j.is_array() && j.size() == 6;
  for (std::size_t i = 0; ok && i < 6; ++i) ok = j[i].is_number();
  if (!ok) r.fail(key, "must be a list of 6 numbers (degrees)");
  Eigen::Matrix<double, 6, 1> v;
  for (int i = 0; i < 6; ++i) v(i) = j[static_cast<std::size_t>(i)].get<double>() * kDeg;
  return v;
}
}  // namespace

ProjectiveServoScenario ProjectiveServoScenario::fromJson(const nlohmann::json& doc, const std::string& source) {
  ProjectiveServoScenario s;
  ObjectReader r(doc, source);
  r.text("name", s.name);
  r.text("description", s.description);
  r.seed("seed", s.seed);
  r.choice("arm", s.arm, {"puma560", "viper850"});
  r.vector3List("markers", s.markers, 3);
  s.start = readAngles(r, "start_deg", s.start);
  s.goal = readAngles(r, "goal_deg", s.goal);
  if (r.has("gains")) {
    const nlohmann::json& g = r.raw("gains");
    if (!g.is_array() || g.empty()) r.fail("gains", "must be a non-empty list of positive numbers");
    s.gains.clear();
    for (const auto& x : g) {
      if (!x.is_number() || !(x.get<double>() > 0)) r.fail("gains", "must be a non-empty list of positive numbers");
      s.gains.push_back(x.get<double>());
    }
  } else {
    r.raw("gains");
  }
  {
    ObjectReader c = r.child("control");
    c.number("dt", s.dt, 0.0, 10.0, true);
    c.number("max_time_s", s.max_time_s, 0.0, 1e5, true);
    c.number("convergence_px", s.convergence_px, 0.0, 1e6, true);
    c.number("max_joint_speed", s.max_joint_speed, 0.0, 1e6);
    c.number("damping", s.damping, 0.0, 1e6);
    c.finish();
  }
  {
    ObjectReader n = r.child("noise");
    n.number("sigma_px", s.sigma_px, 0.0, 100.0);
    n.finish();
  }
  r.finish();
  return s;
}

nlohmann::json ProjectiveServoScenario::toJson() const {
  nlohmann::json m = nlohmann::json::array();
  for (const auto& p : markers) m.push_back({p.x(), p.y(), p.z()});
  auto deg = [](const Eigen::Matrix<double, 6, 1>& q) {
    nlohmann::json a = nlohmann::json::array();
    for (int i = 0; i < 6; ++i) a.push_back(q(i) / kDeg);
    return a;
  };
  return {{"name", name},         {"description", description}, {"seed", seed},   {"arm", arm},
          {"markers", m},         {"start_deg", deg(start)},    {"goal_deg", deg(goal)},
          {"gains", gains},
          {"control",
           {{"dt", dt}, {"max_time_s", max_time_s}, {"convergence_px", convergence_px},
            {"max_joint_speed", max_joint_speed}, {"damping", damping}}},
          {"noise", {{"sigma_px", sigma_px}}}};
}

std::vector<ServoLoop> runProjectiveServo(const ProjectiveServoScenario& sc, const projective::ProjectiveModel& model,
                                          std::uint64_t seed) {
  if (model.joints() != 6)
    throw InputError("model: has " + std::to_string(model.joints()) + " joints, the arm has 6");
  if (model.markers.cols() != static_cast<Eigen::Index>(sc.markers.size()))
    throw InputError("model: has " + std::to_string(model.markers.cols()) + " markers, the scenario " +
                     std::to_string(sc.markers.size()));
  const ArmForward arm = armByName(sc.arm);
  const StereoRig rig = StereoRig::looking_at((arm(Eigen::Matrix<double, 6, 1>::Zero()) * Eigen::Vector4d(0, 0, 0, 1)).head<3>());
  const int m = static_cast<int>(sc.markers.size());
  Eigen::Matrix2Xd gl, gr;
  markerPixels(arm, rig, sc.markers, sc.goal, gl, gr);
  const Eigen::Matrix4d T_goal = arm(sc.goal);
  std::vector<ServoLoop> loops;
  Random rng(seed);
  for (double gain : sc.gains) {
    ServoLoop loop;
    loop.gain = gain;
    projective::ProjectiveServoOptions o;
    o.lambda = gain;
    o.max_joint_speed = sc.max_joint_speed;
    o.damping = sc.damping;
    projective::ProjectiveData ws(model);
    Eigen::MatrixXd J(4 * m, 6);
    Eigen::VectorXd e(4 * m), q = sc.start;
    Eigen::Matrix<double, 2, Eigen::Dynamic> Jl, Jr;
    for (int k = 0;; ++k) {
      ServoSample s;
      s.t = k * sc.dt;
      s.q = q;
      markerPixels(arm, rig, sc.markers, q, s.left, s.right);
      Eigen::Matrix2Xd l = s.left, r = s.right;
      for (int i = 0; i < m; ++i) {
        l.col(i) += sc.sigma_px * Eigen::Vector2d(rng.gaussian(), rng.gaussian());
        r.col(i) += sc.sigma_px * Eigen::Vector2d(rng.gaussian(), rng.gaussian());
      }
      projective::forwardKinematics(model, ws, q);
      for (int i = 0; i < m; ++i) {
        const Eigen::Vector4d M = projective::triangulate(model.P, model.Pp, l.col(i), r.col(i));
        projective::motorImageJacobian(model, ws, M, Jl, Jr);
        J.middleRows(4 * i, 2) = Jl;
        J.middleRows(4 * i + 2, 2) = Jr;
        e.segment<2>(4 * i) = l.col(i) - gl.col(i);
        e.segment<2>(4 * i + 2) = r.col(i) - gr.col(i);
      }
      s.error_px = std::sqrt(e.squaredNorm() / (2 * m));
      const bool done = s.error_px < sc.convergence_px + 1.5 * sc.sigma_px;
      const bool timeout = s.t >= sc.max_time_s;
      if (!done && !timeout) {
        const auto c = projective::projectiveServoLaw(o, J, e, q, sc.dt, {}, {});
        s.dq = c.dq;
        loop.joint_limit_events += c.limited_by_joint;
      } else {
        s.dq.setZero();
      }
      loop.samples.push_back(s);
      if (done || timeout) {
        loop.converged = done;
        break;
      }
      q += s.dq * sc.dt;
    }
    const ServoSample& last = loop.samples.back();
    loop.final_error_left_px = std::sqrt((last.left - gl).colwise().squaredNorm().mean());
    loop.final_error_right_px = std::sqrt((last.right - gr).colwise().squaredNorm().mean());
    loop.final_joint_error_rad = (last.q - sc.goal).norm();
    const Eigen::Matrix4d T = arm(last.q);
    loop.final_tool_error_m = (T.block<3, 1>(0, 3) - T_goal.block<3, 1>(0, 3)).norm();
    loop.final_tool_error_deg =
        Eigen::AngleAxisd(Eigen::Matrix3d(T.topLeftCorner<3, 3>().transpose() * T_goal.topLeftCorner<3, 3>())).angle() / kDeg;
    // Rate fitted on the decay between 50 % and 1 % of the initial error (least squares on log error).
    const double e0 = loop.samples.front().error_px;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (const auto& smp : loop.samples)
      if (smp.error_px < 0.5 * e0 && smp.error_px > 0.01 * e0) {
        const double y = std::log(smp.error_px);
        sx += smp.t, sy += y, sxx += smp.t * smp.t, sxy += smp.t * y, ++n;
      }
    if (n > 2) loop.fitted_rate = -(n * sxy - sx * sy) / (n * sxx - sx * sx);
    loops.push_back(std::move(loop));
  }
  return loops;
}

nlohmann::json projectiveServoSummary(const ProjectiveServoScenario& sc, const std::vector<ServoLoop>& loops,
                                      const std::string& model_source) {
  nlohmann::json runs = nlohmann::json::array();
  bool all = !loops.empty();
  for (const auto& l : loops) {
    all = all && l.converged;
    runs.push_back({{"gain", l.gain},
                    {"converged", l.converged},
                    {"iterations", static_cast<int>(l.samples.size()) - 1},
                    {"final_image_error_left_px", l.final_error_left_px},
                    {"final_image_error_right_px", l.final_error_right_px},
                    {"final_joint_error_rad", l.final_joint_error_rad},
                    {"final_tool_error_m", l.final_tool_error_m},
                    {"final_tool_error_deg", l.final_tool_error_deg},
                    {"fitted_rate_per_s", l.fitted_rate},
                    {"fitted_rate_over_gain", l.gain > 0 ? l.fitted_rate / l.gain : 0.0},
                    {"joint_limit_events", l.joint_limit_events}});
  }
  return {{"scenario", sc.name}, {"seed", sc.seed}, {"model", model_source}, {"converged", all}, {"runs", runs},
          {"baselines", nullptr}};  // the metric-IBVS and Broyden baselines are issue 6's remaining part
}

void writeProjectiveServoRunFolder(const std::filesystem::path& out, const ProjectiveServoScenario& sc,
                                   const std::vector<ServoLoop>& loops, const projective::ProjectiveModel& model,
                                   const std::string& model_source) {
  report::RunFolder folder(out);
  folder.writeJson("summary.json", projectiveServoSummary(sc, loops, model_source));
  folder.writeJson("scenario.json", sc.toJson());
  folder.writeJson("model.json", projectiveModelToJson(model));
  for (const auto& l : loops) {
    std::vector<std::string> h = {"t", "error_px"};
    for (int i = 1; i <= 6; ++i) h.push_back("q" + std::to_string(i));
    for (int i = 1; i <= 6; ++i) h.push_back("dq" + std::to_string(i));
    for (std::size_t k = 1; k <= sc.markers.size(); ++k)
      for (const char* f : {"u", "v", "u_right", "v_right"}) h.push_back(std::string(f) + std::to_string(k));
    report::CsvTable csv(h);
    for (const auto& s : l.samples) {
      std::vector<double> row = {s.t, s.error_px};
      for (int i = 0; i < 6; ++i) row.push_back(s.q(i));
      for (int i = 0; i < 6; ++i) row.push_back(s.dq(i));
      for (Eigen::Index k = 0; k < s.left.cols(); ++k) row.insert(row.end(), {s.left(0, k), s.left(1, k), s.right(0, k), s.right(1, k)});
      csv.addRow(row);
    }
    char name[64];
    std::snprintf(name, sizeof name, "log_gain_%g.csv", l.gain);
    folder.writeText(name, csv.text());
  }
  if (loops.empty()) {
    folder.commit();
    return;
  }
  const ServoLoop& ref = loops.back();
  // Fig. 4: marker trajectories in both images (the last gain), Fig. 5: joints, Fig. 6: error per gain.
  report::Figure fi;
  fi.columns = 2;
  fi.width_px = 1600;
  fi.height_px = 700;
  for (int cam = 0; cam < 2; ++cam) {
    report::Axes a = report::imageAxes(
        std::string(cam == 0 ? "left" : "right") + " image, gain " + std::to_string(ref.gain).substr(0, 4), 640, 480);
    for (std::size_t k = 0; k < sc.markers.size(); ++k) {
      report::Curve c;
      for (const auto& s : ref.samples) {
        const auto& img = cam == 0 ? s.left : s.right;
        c.x.push_back(img(0, static_cast<Eigen::Index>(k)));
        c.y.push_back(img(1, static_cast<Eigen::Index>(k)));
      }
      a.curves.push_back({{c.x.front()}, {c.y.front()}, "", "ko "});
      a.curves.push_back({{c.x.back()}, {c.y.back()}, "", "r+ "});
      a.curves.push_back(std::move(c));
    }
    fi.panels.push_back(std::move(a));
  }
  report::savePng(fi, folder.path("marker_trajectories.png"));
  report::Axes aj = report::lineAxes("joint angles, gain " + std::to_string(ref.gain).substr(0, 4), "t (s)", "rad");
  for (int i = 0; i < 6; ++i) {
    report::Curve c;
    c.label = "q" + std::to_string(i + 1);
    for (const auto& s : ref.samples) {
      c.x.push_back(s.t);
      c.y.push_back(s.q(i));
    }
    aj.curves.push_back(std::move(c));
  }
  report::savePng(aj, folder.path("joints.png"));
  report::Axes ae = report::lineAxes("image error for several gains", "t (s)", "RMS error (px)", true);
  ae.legend_corner = 3;
  for (const auto& l : loops) {
    report::Curve c;
    c.label = "lambda = " + std::to_string(l.gain).substr(0, 4);
    for (const auto& s : l.samples) {
      c.x.push_back(s.t);
      c.y.push_back(std::max(s.error_px, 1e-6));
    }
    ae.curves.push_back(std::move(c));
  }
  report::savePng(ae, folder.path("error.png"));
  folder.commit();
}

}  // namespace uvs::sim
