#include "experiments/projective/ServoScenario.h"

#include <cstdio>

#include "uvs/common/Error.h"

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {
using GoalPath = ProjectiveServoScenario::GoalPath;
using JointLimitMode = projective::ProjectiveServoOptions::JointLimitMode;
constexpr NamedValue<GoalPath> kGoalPaths[] = {{"direct", GoalPath::direct}, {"planned", GoalPath::planned}};
constexpr NamedValue<JointLimitMode> kLimitModes[] = {{"clamp", JointLimitMode::clamp}, {"scale", JointLimitMode::scale}};
}  // namespace

const char* toString(ProjectiveServoScenario::GoalPath path) { return nameOf(path, kGoalPaths); }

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
        b.fail("metric_ibvs", "sweep level " + numberText(level) +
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
  readScenarioHeader(r, s.name, s.description, s.seed);
  r.choice("arm", s.arm, kArms);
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
    JointLimits lim = jointLimitsOf(s.arm);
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
  s.measurement.read(r.child("measurement"), false);
  readBaselines(r.child("baselines"), s);
  s.faults.read(r.child("faults"));
  s.faults.checkFeatures(r, s.markers.size());
  {
    ObjectReader st = r.child("study");
    double spread = s.study.spread / kDeg, mm = 1e3 * s.study.reach_tolerance_m;
    st.number("spread_deg", spread, 0.0, 180.0, true);
    st.number("reach_tolerance_mm", mm, 0.0, 1e4, true);
    st.number("reach_tolerance_deg", s.study.reach_tolerance_deg, 0.0, 180.0, true);
    st.finish();
    s.study.spread = spread * kDeg;
    s.study.reach_tolerance_m = mm / 1e3;
  }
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
          {"arm", sim::toString(arm)},
          {"markers", m},
          {"start_deg", degreesJson(start)},
          {goal_pose ? "goal_pose" : "goal_deg",
           goal_pose ? nlohmann::json{{"translation_m", {(*goal_pose)(0), (*goal_pose)(1), (*goal_pose)(2)}},
                                      {"rotation_deg", {(*goal_pose)(3) / kDeg, (*goal_pose)(4) / kDeg, (*goal_pose)(5) / kDeg}}}
                     : degreesJson(goal)},
          {"joint_limits_deg", {{"min", degreesJson(lim.min)}, {"max", degreesJson(lim.max)}}},
          {"gains", gains},
          {"adaptive_gain",
           {{"enabled", adaptive}, {"at_zero", adaptive_at_zero}, {"at_infinity", adaptive_at_infinity},
            {"slope_at_zero", adaptive_slope}}},
          {"control",
           {{"dt", dt}, {"max_time_s", max_time_s}, {"convergence_px", convergence_px},
            {"max_joint_speed", max_joint_speed}, {"damping", damping}, {"limit_avoidance", limit_avoidance},
            {"singular_condition", singular_condition}, {"goal_path", toString(goal_path)},
            {"path_duration_s", path_duration_s}, {"joint_limits", nameOf(joint_limit_mode, kLimitModes)}}},
          {"noise", {{"sigma_px", sigma_px}}},
          {"measurement", measurement.toJson()},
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
              {"weight", broyden_weight}}}}},
          {"faults", faults.toJson()},
          {"study",
           {{"spread_deg", study.spread / kDeg},
            {"reach_tolerance_mm", 1e3 * study.reach_tolerance_m},
            {"reach_tolerance_deg", study.reach_tolerance_deg}}}};
}

}  // namespace uvs::experiments
