#include "experiments/projective/ServoRun.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>

#include "uvs/io/ProjectiveModelFile.h"
#include "uvs/common/Error.h"
#include "uvs/report/Csv.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"
#include "experiments/projective/CalibrationRun.h"

namespace uvs::exp {

using namespace uvs::io;
using namespace uvs::sim;

namespace {
constexpr double kDeg = EIGEN_PI / 180.0;

nlohmann::json degrees(const Vector6& q) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) a.push_back(q(i) / kDeg);
  return a;
}

using GoalPath = ProjectiveServoScenario::GoalPath;
using JointLimitMode = projective::ProjectiveServoOptions::JointLimitMode;
constexpr NamedValue<GoalPath> kGoalPaths[] = {{"direct", GoalPath::direct}, {"planned", GoalPath::planned}};
constexpr NamedValue<JointLimitMode> kLimitModes[] = {{"clamp", JointLimitMode::clamp}, {"scale", JointLimitMode::scale}};

std::string gainText(double g) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", g);
  return b;
}
}  // namespace

namespace {

void readControl(ObjectReader c, ProjectiveServoScenario& s) {
  c.number("dt", s.dt, 0.0, 10.0, true);
  c.number("max_time_s", s.max_time_s, 0.0, 1e5, true);
  c.number("convergence_px", s.convergence_px, 0.0, 1e6, true);
  c.number("max_joint_speed", s.max_joint_speed, 0.0, 1e6);
  c.number("damping", s.damping, 0.0, 1e6);
  c.number("limit_avoidance", s.limit_avoidance, 0.0, 1e6);
  c.number("singular_condition", s.singular_condition, 1.0, 1e16);
  c.choice("goal_path", s.goal_path, kGoalPaths);
  c.number("path_duration_s", s.path_duration_s, 0.0, 1e4);
  c.choice("joint_limits", s.joint_limit_mode, kLimitModes);
  c.finish();
}

void readAdaptiveGain(ObjectReader& r, ProjectiveServoScenario& s) {
  ObjectReader a = r.child("adaptive_gain");
  a.boolean("enabled", s.adaptive);
  a.number("at_zero", s.adaptive_at_zero, 0.0, 1e3, true);
  a.number("at_infinity", s.adaptive_at_infinity, 0.0, 1e3, true);
  a.number("slope_at_zero", s.adaptive_slope, 0.0, 1e3, true);
  a.finish();
  if (s.adaptive_at_infinity > s.adaptive_at_zero) r.fail("adaptive_gain", "at_infinity must not exceed at_zero");
}

void readBaselines(ObjectReader b, ProjectiveServoScenario& s) {
  b.number("gain", s.baseline_gain, 0.0, 1e3, true);
  {
    ObjectReader m = b.child("metric_ibvs");
    m.boolean("enabled", s.metric_baseline);
    m.number("intrinsics_error", s.miscalibration.intrinsics, 0.0, 0.5);
    m.number("link_length_error", s.miscalibration.link_lengths, 0.0, 0.5);
    m.number("rig_rotation_error_deg", s.miscalibration.rig_rotation_deg, 0.0, 45.0);
    m.number("rig_translation_error_m", s.miscalibration.rig_translation_m, 0.0, 1.0);
    if (m.has("sweep") && m.raw("sweep").is_array() && m.raw("sweep").empty()) {
      s.sweep.clear();
    } else {
      m.numbers("sweep", s.sweep, 0, 0.0, 100.0);
    }
    m.finish();
    for (double level : s.sweep)
      if (level * s.miscalibration.intrinsics > 0.5 || level * s.miscalibration.link_lengths > 0.5 ||
          level * s.miscalibration.rig_rotation_deg > 45 || level * s.miscalibration.rig_translation_m > 1)
        b.fail("metric_ibvs", "sweep level " + gainText(level) +
                                  " takes an error beyond its range (0.5 relative, 45 deg, 1 m)");
  }
  {
    ObjectReader g = b.child("broyden");
    g.boolean("enabled", s.broyden_baseline);
    double probe = s.probe_step / kDeg, min_step = s.broyden_min_step / kDeg;
    g.number("probe_step_deg", probe, 0.0, 30.0, true);
    g.number("min_step_deg", min_step, 0.0, 30.0);
    g.number("weight", s.broyden_weight, 0.0, 1.0, true);
    g.finish();
    s.probe_step = probe * kDeg;
    s.broyden_min_step = min_step * kDeg;
  }
  b.finish();
}

// A start or goal outside the joint limits names the joint, its angle and its range.
void checkInsideLimits(const ObjectReader& r, const ProjectiveServoScenario& s) {
  const JointLimits lim = s.limits();
  auto inside = [&](const char* key, const Vector6& q) {
    for (int i = 0; i < 6; ++i)
      if (q(i) < lim.min(i) || q(i) > lim.max(i)) {
        char b[160];
        std::snprintf(b, sizeof b, "is outside the joint limits (joint %d: %g deg, range [%g, %g] deg)", i + 1,
                      q(i) / kDeg, lim.min(i) / kDeg, lim.max(i) / kDeg);
        r.fail(key, b);
      }
  };
  inside("start_deg", s.start);
  if (!s.goal_pose) inside("goal_deg", s.goal);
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
  r.jointAnglesDeg("start_deg", s.start);
  r.jointAnglesDeg("goal_deg", s.goal);
  if (r.has("goal_pose")) {
    if (r.has("goal_deg")) r.fail("goal_pose", "give the goal as goal_deg or as goal_pose, not both");
    ObjectReader g = r.child("goal_pose");
    std::vector<double> t = {0, 0, 0}, w = {0, 0, 0};
    g.numbers("translation_m", t, 3, -10.0, 10.0);
    g.numbers("rotation_deg", w, 3, -360.0, 360.0);
    g.finish();
    Vector6 pose;
    pose << t[0], t[1], t[2], w[0] * kDeg, w[1] * kDeg, w[2] * kDeg;
    s.goal_pose = pose;
  } else {
    r.raw("goal_pose");
  }
  if (r.has("joint_limits_deg")) {
    ObjectReader l = r.child("joint_limits_deg");
    JointLimits lim = jointLimitsByName(s.arm);
    l.jointAnglesDeg("min", lim.min);
    l.jointAnglesDeg("max", lim.max);
    l.finish();
    if (!(lim.min.array() < lim.max.array()).all()) r.fail("joint_limits_deg", "every min must be below its max");
    s.joint_limits = lim;
  } else {
    r.raw("joint_limits_deg");
  }
  r.numbers("gains", s.gains, 0, 1e-6, 1e3);
  readAdaptiveGain(r, s);
  readControl(r.child("control"), s);
  {
    ObjectReader n = r.child("noise");
    n.number("sigma_px", s.sigma_px, 0.0, 100.0);
    n.finish();
  }
  readBaselines(r.child("baselines"), s);
  r.finish();
  checkInsideLimits(r, s);
  return s;
}

nlohmann::json ProjectiveServoScenario::toJson() const {
  nlohmann::json m = nlohmann::json::array();
  for (const auto& p : markers) m.push_back({p.x(), p.y(), p.z()});
  const JointLimits lim = limits();
  return {{"name", name},
          {"description", description},
          {"seed", seed},
          {"arm", arm},
          {"markers", m},
          {"start_deg", degrees(start)},
          {goal_pose ? "goal_pose" : "goal_deg",
           goal_pose ? nlohmann::json{{"translation_m", {(*goal_pose)(0), (*goal_pose)(1), (*goal_pose)(2)}},
                                      {"rotation_deg", {(*goal_pose)(3) / kDeg, (*goal_pose)(4) / kDeg, (*goal_pose)(5) / kDeg}}}
                     : degrees(goal)},
          {"joint_limits_deg", {{"min", degrees(lim.min)}, {"max", degrees(lim.max)}}},
          {"gains", gains},
          {"adaptive_gain",
           {{"enabled", adaptive}, {"at_zero", adaptive_at_zero}, {"at_infinity", adaptive_at_infinity},
            {"slope_at_zero", adaptive_slope}}},
          {"control",
           {{"dt", dt}, {"max_time_s", max_time_s}, {"convergence_px", convergence_px},
            {"max_joint_speed", max_joint_speed}, {"damping", damping}, {"limit_avoidance", limit_avoidance},
            {"singular_condition", singular_condition}, {"goal_path", nameOf(goal_path, kGoalPaths)},
            {"path_duration_s", path_duration_s}, {"joint_limits", nameOf(joint_limit_mode, kLimitModes)}}},
          {"noise", {{"sigma_px", sigma_px}}},
          {"baselines",
           {{"gain", baseline_gain},
            {"metric_ibvs",
             {{"enabled", metric_baseline},
              {"intrinsics_error", miscalibration.intrinsics},
              {"link_length_error", miscalibration.link_lengths},
              {"rig_rotation_error_deg", miscalibration.rig_rotation_deg},
              {"rig_translation_error_m", miscalibration.rig_translation_m},
              {"sweep", sweep}}},
            {"broyden",
             {{"enabled", broyden_baseline},
              {"probe_step_deg", probe_step / kDeg},
              {"min_step_deg", broyden_min_step / kDeg},
              {"weight", broyden_weight}}}}}};
}

namespace {

// Teach by showing: the goal images, measured once with the run's noise, at the goal configuration or
// reprojected from the goal pose.
ArmGoal showGoal(const ProjectiveServoScenario& sc, const ArmWorld& world) {
  Random goal_rng(sc.seed);
  ArmGoal goal;
  if (sc.goal_pose) {
    Eigen::Matrix4d dT = Eigen::Matrix4d::Identity();
    const Eigen::Vector3d w = sc.goal_pose->tail<3>();
    if (w.norm() > 0) dT.topLeftCorner<3, 3>() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    dT.topRightCorner<3, 1>() = sc.goal_pose->head<3>();
    goal.tool_pose = world.arm(sc.start) * dT;
  } else {
    goal.q = sc.goal;
    goal.tool_pose = world.arm(sc.goal);
  }
  if (!world.observeAtPose(goal.tool_pose, goal_rng, goal.left, goal.right, goal.measured_left, goal.measured_right))
    throw InputError(sc.goal_pose ? "goal_pose: a marker is behind a camera or outside its image at the goal pose"
                                  : "goal_deg: a marker is behind a camera or outside its image at the goal configuration");
  return goal;
}

arm::ArmServoSettings servoSettings(const ProjectiveServoScenario& sc) {
  arm::ArmServoSettings st;
  st.dt = sc.dt;
  st.max_time_s = sc.max_time_s;
  st.stop_px = sc.convergence_px + 2.0 * sc.sigma_px;
  st.singular_condition = sc.singular_condition;
  st.limits = sc.limits();
  st.law.max_joint_speed = sc.max_joint_speed;
  st.law.damping = sc.damping;
  st.law.limit_avoidance = sc.limit_avoidance;
  st.law.joint_limits = sc.joint_limit_mode;
  return st;
}

// The start's image error and tool offset from the goal (noise-free).
void startOffsets(const ProjectiveServoScenario& sc, const ArmWorld& world, const ArmGoal& goal,
                  ProjectiveServoResult& res) {
  if (!world.sees(sc.start))
    throw InputError("start_deg: a marker is behind a camera or outside its image at the start configuration");
  Eigen::Matrix2Xd l, r;
  markerPixels(world.arm, world.rig, world.markers, sc.start, l, r);
  Eigen::VectorXd s, s_goal;
  stackFeatures(l, r, s);
  stackFeatures(goal.left, goal.right, s_goal);
  res.start_error_px = std::sqrt((s - s_goal).squaredNorm() / double(2 * sc.markers.size()));
  const Eigen::Matrix4d T0 = world.arm(sc.start), &Tg = goal.tool_pose;
  res.start_tool_offset_m = (T0.block<3, 1>(0, 3) - Tg.block<3, 1>(0, 3)).norm();
  res.start_tool_offset_deg =
      Eigen::AngleAxisd(Eigen::Matrix3d(T0.topLeftCorner<3, 3>().transpose() * Tg.topLeftCorner<3, 3>())).angle() / kDeg;
}

// goal_path planned: the goal configuration from the goal images by the model alone, and a joint quintic to it.
std::unique_ptr<arm::PlannedGoalPath> planGoalPath(const ProjectiveServoScenario& sc,
                                                   const projective::ProjectiveModel& model, const ArmGoal& goal,
                                                   const arm::ArmServoSettings& st, ProjectiveServoResult& res) {
  if (sc.goal_path != GoalPath::planned) return nullptr;
  projective::ImageInverseOptions io;
  io.seed = sc.seed;
  res.planned_goal = projective::imageInverseKinematics(model, goal.measured_left, goal.measured_right, sc.start,
                                                        st.limits.min, st.limits.max, io);
  if (!res.planned_goal.ok) throw InputError("control.goal_path: planned: " + res.planned_goal.failure);
  const Vector6 q_goal = res.planned_goal.q;
  res.path_duration_s = arm::plannedPathDuration(sc.start, q_goal, sc.max_joint_speed, sc.path_duration_s);
  return std::make_unique<arm::PlannedGoalPath>(model, sc.start, q_goal, res.path_duration_s);
}

// The baselines at one gain: the projective law again, the miscalibrated metric IBVS (and its sweep), Broyden.
void runBaselines(const ProjectiveServoScenario& sc, const ArmWorld& world, const ArmGoal& goal,
                  const arm::ArmServoSettings& st, const std::function<Random()>& loopRng,
                  ProjectiveServoResult& res) {
  arm::ArmServoSettings sb = st;
  sb.law.lambda = sc.baseline_gain;
  // The miscalibration's signs and directions come from the seed; every level scales the same pattern.
  const std::uint64_t pattern = sc.seed + 104729ULL;
  if (sc.metric_baseline) {
    MetricImageJacobian jac(miscalibratedModel(sc.arm, world.rig, sc.markers, sc.miscalibration, 1.0, pattern));
    Random rng = loopRng();
    res.baselines.push_back(closeArmLoop(world, jac, sb, sc.start, goal, rng));
    res.baselines.back().controller = "metric-ibvs";
    for (double level : sc.sweep) {
      MetricImageJacobian js(miscalibratedModel(sc.arm, world.rig, sc.markers, sc.miscalibration, level, pattern));
      Random rs = loopRng();
      res.sweep.push_back(closeArmLoop(world, js, sb, sc.start, goal, rs));
      res.sweep.back().controller = "metric-ibvs x" + gainText(level);
    }
  }
  if (sc.broyden_baseline) {
    Random rng = loopRng();
    BroydenOptions bo;
    bo.min_step = sc.broyden_min_step;
    bo.weight = sc.broyden_weight;
    BroydenImageJacobian jac(probeJacobian(world, sc.start, sc.probe_step, rng), bo,
                             [&](const Vector6& q) { return probeJacobian(world, q, sc.probe_step, rng); });
    res.baselines.push_back(closeArmLoop(world, jac, sb, sc.start, goal, rng));
    res.baselines.back().controller = "broyden";
  }
}

}  // namespace

ProjectiveServoResult runProjectiveServo(const ProjectiveServoScenario& sc, const projective::ProjectiveModel& model) {
  if (model.joints() != 6)
    throw InputError("model: has " + std::to_string(model.joints()) + " joints, the arm has 6");
  if (model.markers.cols() != static_cast<Eigen::Index>(sc.markers.size()))
    throw InputError("model: has " + std::to_string(model.markers.cols()) + " markers, the scenario " +
                     std::to_string(sc.markers.size()));
  const ArmWorld world = ArmWorld::of(sc.arm, sc.markers, sc.sigma_px);
  const ArmGoal goal = showGoal(sc, world);
  const arm::ArmServoSettings st = servoSettings(sc);
  ProjectiveServoResult res;
  startOffsets(sc, world, goal, res);
  const std::unique_ptr<arm::PlannedGoalPath> path = planGoalPath(sc, model, goal, st, res);

  // Every loop draws its noise from its own stream, seed + 7919 (k + 1), so that loops do not depend on each other.
  int stream = 0;
  auto loopRng = [&]() { return Random(sc.seed + 7919ULL * static_cast<std::uint64_t>(++stream)); };
  auto projectiveLoop = [&](const projective::ProjectiveServoOptions& law) {
    arm::ArmServoSettings s = st;
    s.law.lambda = law.lambda;
    s.law.adaptive = law.adaptive;
    s.law.lambda_inf = law.lambda_inf;
    s.law.slope = law.slope;
    ProjectiveImageJacobian jac(model);
    Random rng = loopRng();
    ServoLoop l = closeArmLoop(world, jac, s, sc.start, goal, rng, path.get());
    l.controller = "projective";
    return l;
  };
  for (double g : sc.gains) {
    projective::ProjectiveServoOptions o;
    o.lambda = g;
    res.loops.push_back(projectiveLoop(o));
  }
  if (sc.adaptive) {
    projective::ProjectiveServoOptions o;
    o.adaptive = true;
    o.lambda = sc.adaptive_at_zero;
    o.lambda_inf = sc.adaptive_at_infinity;
    o.slope = sc.adaptive_slope;
    res.loops.push_back(projectiveLoop(o));
  }
  if (!sc.metric_baseline && !sc.broyden_baseline) return res;
  projective::ProjectiveServoOptions base;
  base.lambda = sc.baseline_gain;
  stream = 100;
  res.baselines.push_back(projectiveLoop(base));
  runBaselines(sc, world, goal, st, loopRng, res);
  return res;
}

namespace {
nlohmann::json loopJson(const ServoLoop& l) {
  return {{"controller", l.controller},
          {"gain", l.adaptive ? nlohmann::json("adaptive") : nlohmann::json(l.gain)},
          {"converged", l.converged},
          {"diverged", l.diverged},
          {"features_lost", l.features_lost},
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
    planned = {{"goal_estimate_deg", degrees(Vector6(res.planned_goal.q))},
               {"goal_estimate_error_rad", sc.goal_pose ? nlohmann::json(nullptr)
                                                        : nlohmann::json((Vector6(res.planned_goal.q) - sc.goal).norm())},
               {"image_rms_px", res.planned_goal.rms_px},
               {"equally_good_configurations", res.planned_goal.solutions},
               {"path_duration_s", res.path_duration_s}};
  }
  return {{"scenario", sc.name},
          {"seed", sc.seed},
          {"goal_path", nameOf(sc.goal_path, kGoalPaths)},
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
  if (l.controller == "projective") return l.adaptive ? "log_adaptive.csv" : "log_gain_" + gainText(l.gain) + ".csv";
  std::string name = l.controller;
  for (char& c : name)
    if (c == ' ') c = '_';
  return "baseline_" + name + ".csv";
}

std::string loopLabel(const ServoLoop& l) {
  if (l.controller == "projective") return l.adaptive ? "adaptive" : "lambda = " + gainText(l.gain);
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

void writeProjectiveServoRunFolder(const std::filesystem::path& out, const ProjectiveServoScenario& sc,
                                   const ProjectiveServoResult& res, const projective::ProjectiveModel& model,
                                   const std::string& model_source) {
  report::RunFolder folder(out);
  folder.writeJson("summary.json", projectiveServoSummary(sc, res, model_source));
  folder.writeJson("scenario.json", sc.toJson());
  folder.writeJson("model.json", projectiveModelToJson(model));
  for (const auto* set : {&res.loops, &res.baselines, &res.sweep})
    for (const auto& l : *set)
      if (!(set == &res.baselines && l.controller == "projective")) folder.writeText(loopFile(l), loopCsv(l, sc.markers.size()));
  if (res.loops.empty()) {
    folder.commit();
    return;
  }
  // Fig. 4: marker trajectories in both images, Fig. 5: joints (the largest constant gain), Fig. 6: error per gain.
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
  if (res.baselines.empty()) {
    folder.commit();
    return;
  }
  // Baselines: their image trajectories (left camera, the right one is in the CSVs) and error decays.
  report::Figure fb;
  fb.columns = static_cast<int>(res.baselines.size());
  fb.width_px = 700 * fb.columns;
  fb.height_px = 1100;
  for (int cam = 0; cam < 2; ++cam)
    for (const auto& b : res.baselines)
      fb.panels.push_back(imagePanel(b, cam,
                                     b.controller + (cam == 0 ? ", left" : ", right") + " (gain " +
                                         gainText(sc.baseline_gain) + (b.converged ? ")" : ", not converged)"),
                                     true));
  report::savePng(fb, folder.path("baselines_trajectories.png"));
  report::Axes ab = report::lineAxes("image error at gain " + gainText(sc.baseline_gain) + ": projective law and baselines",
                                     "t (s)", "RMS error (px)", true);
  ab.legend_corner = 3;
  const char* styles[] = {"b-2", "r-2", "g-2"};
  for (std::size_t i = 0; i < res.baselines.size(); ++i)
    ab.curves.push_back(errorCurve(res.baselines[i], loopLabel(res.baselines[i]), styles[i % 3]));
  const char* sweep_styles[] = {"c|1", "m|1", "h|1", "k|1", "p|1", "q|1"};
  for (std::size_t i = 0; i < res.sweep.size(); ++i)
    ab.curves.push_back(errorCurve(res.sweep[i], res.sweep[i].controller, sweep_styles[i % 6]));
  report::savePng(ab, folder.path("baselines_error.png"), 1100, 700);
  if (!res.sweep.empty()) {
    // Against the miscalibration level: the rate (over the gain) and the image-path deviation of the metric
    // baseline, converged (o) or not (x), with the projective law's values as horizontal lines.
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
  folder.commit();
}

}  // namespace uvs::exp
