#include "experiments/projective/ServoRun.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>

#include "uvs/arm/GoalPath.h"
#include "uvs/common/Error.h"

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {
using GoalPath = ProjectiveServoScenario::GoalPath;
}  // namespace

namespace {

// The flange's goal pose: at the goal configuration, or displaced from the start by goal_pose.
Eigen::Matrix4d goalToolPose(const ProjectiveServoScenario& sc, const ArmWorld& world) {
  if (!sc.goal_pose) return world.arm(sc.goal);
  Eigen::Matrix4d dT = Eigen::Matrix4d::Identity();
  const Eigen::Vector3d w = sc.goal_pose->tail<3>();
  if (w.norm() > 0) dT.topLeftCorner<3, 3>() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  dT.topRightCorner<3, 1>() = sc.goal_pose->head<3>();
  return world.arm(sc.start) * dT;
}

// Teach by showing: the goal images, measured once with the run's noise, at the goal configuration or
// reprojected from the goal pose.
ArmGoal showGoal(const ProjectiveServoScenario& sc, const ArmWorld& world, const ArmImaging* imaging) {
  Random goal_rng(sc.seed);
  ArmGoal goal;
  goal.tool_pose = goalToolPose(sc, world);
  if (!sc.goal_pose) goal.q = sc.goal;
  const ArmWorld::Observation shown = world.observeAtPose(goal.tool_pose, goal_rng);
  goal.left = shown.truth.left;
  goal.right = shown.truth.right;
  goal.measured_left = shown.left;
  goal.measured_right = shown.right;
  if (!shown.visible)
    throw common::InputError(sc.goal_pose ? "goal_pose: a marker is behind a camera or outside its image at the goal pose"
                                  : "goal_deg: a marker is behind a camera or outside its image at the goal configuration");
  if (imaging) {
    StereoImaging teach(*imaging->config, world, [&goal] { return goal.tool_pose; }, imaging->views, imaging->seed ^ 0x7EAC4ULL);
    std::string problem;
    if (!teach.detectAt(goal.tool_pose, goal.measured_left, goal.measured_right, problem))
      throw common::Declined("the goal images: " + problem + ": refused before moving");
  }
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
  if (sc.faults.any()) sim::configureForFaults(sc.faults, st);
  return st;
}

// The start's image error and tool offset from the goal (noise-free).
void startOffsets(const ProjectiveServoScenario& sc, const ArmWorld& world, const ArmGoal& goal,
                  ProjectiveServoResult& res) {
  if (!world.sees(sc.start))
    throw common::InputError("start_deg: a marker is behind a camera or outside its image at the start configuration");
  Eigen::Matrix2Xd l, r;
  {  // the noise-free pixels
    const auto pixels = markerPixels(world.arm, world.rig, world.markers, sc.start);
    l = pixels.left;
    r = pixels.right;
  }
  Eigen::VectorXd s, s_goal;
  stackFeatures(l, r, s);
  stackFeatures(goal.left, goal.right, s_goal);
  res.start_error_px = std::sqrt((s - s_goal).squaredNorm() / double(2 * sc.markers.size()));
  const Eigen::Matrix4d T0 = world.arm(sc.start), &Tg = goal.tool_pose;
  res.start_tool_offset_m = (T0.block<3, 1>(0, 3) - Tg.block<3, 1>(0, 3)).norm();
  res.start_tool_offset_deg =
      Eigen::AngleAxisd(Eigen::Matrix3d(T0.topLeftCorner<3, 3>().transpose() * Tg.topLeftCorner<3, 3>())).angle() / kDeg;
}

// goal_path planned: the library's goal path (the goal configuration from the goal images by the model alone,
// a joint quintic to it, checked in view before moving); a refusal is the scenario's, named by its key.
std::optional<arm::GoalPathPlan> planGoalPath(const ProjectiveServoScenario& sc, const projective::ProjectiveModel& model,
                                              const ArmGoal& goal, const arm::ArmServoSettings& st,
                                              const camera::StereoRig& image_sizes, ProjectiveServoResult& res) {
  if (sc.goal_path != GoalPath::planned) return std::nullopt;
  arm::GoalPathOptions o;
  o.max_joint_speed = st.law.max_joint_speed;
  o.duration_s = sc.path_duration_s;
  o.inverse.seed = sc.seed;
  arm::GoalPathPlan plan =
      arm::planGoalPath(model, goal.measured_left, goal.measured_right, sc.start, st.limits, image_sizes, o);
  res.planned_goal = plan.goal;
  res.path_duration_s = plan.duration_s;
  if (!plan.planned())
    throw common::Declined("control.goal_path: planned: " + plan.status.message +
                           (plan.status.code == common::StatusCode::declined ? ": refused before moving" : ""));
  return plan;
}

// The baselines at one gain: the projective law again, the miscalibrated metric IBVS (and its sweep), Broyden.
void runBaselines(const ProjectiveServoScenario& sc, const ArmWorld& world, const ArmGoal& goal,
                  const arm::ArmServoSettings& st, const std::function<std::uint64_t()>& loopSeed,
                  const ArmImaging* imaging, ProjectiveServoResult& res) {
  const FaultsConfig* faults = sc.faults.any() ? &sc.faults : nullptr;
  arm::ArmServoSettings sb = st;
  sb.law.lambda = sc.baseline_gain;
  // The miscalibration's signs and directions come from the seed; every level scales the same pattern.
  const std::uint64_t pattern = sc.seed + 104729ULL;
  if (sc.metric_baseline) {
    MetricImageJacobian jac(miscalibratedModel(sc.arm, world.rig, sc.markers, sc.miscalibration, 1.0, pattern));
    const std::uint64_t seed = loopSeed();
    Random rng(seed);
    res.baselines.push_back(closeArmLoop(world, jac, sb, sc.start, goal, rng, nullptr, imaging, faults, seed));
    res.baselines.back().controller = "metric-ibvs";
    for (double level : sc.sweep) {
      MetricImageJacobian js(miscalibratedModel(sc.arm, world.rig, sc.markers, sc.miscalibration, level, pattern));
      const std::uint64_t seed_s = loopSeed();
      Random rs(seed_s);
      res.sweep.push_back(closeArmLoop(world, js, sb, sc.start, goal, rs, nullptr, imaging, faults, seed_s));
      res.sweep.back().controller = "metric-ibvs x" + numberText(level);
    }
  }
  if (sc.broyden_baseline) {
    const std::uint64_t seed = loopSeed();
    Random rng(seed);
    servo::BroydenOptions bo;
    bo.min_step = sc.broyden_min_step;
    bo.weight = sc.broyden_weight;
    // The probe moves measured as the loop measures: on images, each probe's two frames rendered and detected.
    std::unique_ptr<StereoImaging> probe_images;
    if (imaging)
      probe_images = std::make_unique<StereoImaging>(*imaging->config, world, [&] { return world.arm(sc.start); },
                                                     imaging->views, imaging->seed ^ 0xB40D3ULL);
    auto probe = [&](const Vector6& q) {
      if (!probe_images) return probeJacobian(world, q, sc.probe_step, rng);
      return probeJacobian(
          [&](const Vector6& qp, Eigen::Matrix2Xd& l, Eigen::Matrix2Xd& r) {
            std::string problem;
            if (!probe_images->detectAt(world.arm(qp), l, r, problem))
              throw common::Declined("baselines.broyden: a probe move's images: " + problem + ": refused before moving");
          },
          q, sc.probe_step);
    };
    BroydenImageJacobian jac(probe(sc.start), arm::BroydenImageJacobianOptions{bo}, probe);
    res.baselines.push_back(closeArmLoop(world, jac, sb, sc.start, goal, rng, nullptr, imaging, faults, seed));
    res.baselines.back().controller = "broyden";
  }
}

}  // namespace

ProjectiveServoResult runProjectiveServo(const ProjectiveServoScenario& sc, const projective::ProjectiveModel& model,
                                         MediaStaging* media) {
  if (model.joints() != 6)
    throw common::InputError("model: has " + std::to_string(model.joints()) + " joints, the arm has 6");
  if (model.markers.cols() != static_cast<Eigen::Index>(sc.markers.size()))
    throw common::InputError("model: has " + std::to_string(model.markers.cols()) + " markers, the scenario " +
                     std::to_string(sc.markers.size()));
  const bool on_images = sc.measurement.images();
  // On images the frames carry their own noise: the world adds none.
  const ArmWorld world = ArmWorld::of(sc.arm, sc.markers, on_images ? 0.0 : sc.sigma_px);
  ArmImaging imaging;
  imaging.config = &sc.measurement;
  imaging.seed = sc.seed;
  if (on_images) imaging.views = {world.arm(sc.start), goalToolPose(sc, world)};
  const ArmImaging* loop_imaging = on_images ? &imaging : nullptr;
  const ArmGoal goal = showGoal(sc, world, loop_imaging);
  imaging.desired_left = goal.measured_left;
  imaging.desired_right = goal.measured_right;
  const arm::ArmServoSettings st = servoSettings(sc);
  ProjectiveServoResult res;
  res.images = on_images;
  startOffsets(sc, world, goal, res);
  std::optional<arm::GoalPathPlan> planned = planGoalPath(sc, model, goal, st, world.rig, res);
  arm::PlannedGoalPath* path = planned ? &*planned->path : nullptr;

  // Every loop draws its noise from its own stream, seed + 7919 (k + 1), so that loops do not depend on each other.
  int stream = 0;
  auto loopSeed = [&]() { return sc.seed + 7919ULL * static_cast<std::uint64_t>(++stream); };
  const FaultsConfig* faults = sc.faults.any() ? &sc.faults : nullptr;
  auto projectiveLoop = [&](const projective::ProjectiveServoOptions& law) {
    arm::ArmServoSettings s = st;
    s.law.lambda = law.lambda;
    s.law.adaptive = law.adaptive;
    s.law.lambda_inf = law.lambda_inf;
    s.law.slope = law.slope;
    ProjectiveImageJacobian jac(model);
    const std::uint64_t seed = loopSeed();
    Random rng(seed);
    // The first projective loop is the one recorded.
    ArmImaging recorded = imaging;
    if (media && res.loops.empty()) {
      if (sc.measurement.video) recorded.videos = {media->path("run_left.avi"), media->path("run_right.avi")};
      if (sc.measurement.record_frames) recorded.frames = {media->path("frames_left"), media->path("frames_right")};
    }
    ServoLoop l = closeArmLoop(world, jac, s, sc.start, goal, rng, path, on_images ? &recorded : nullptr, faults, seed);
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
  runBaselines(sc, world, goal, st, loopSeed, loop_imaging, res);
  return res;
}

}  // namespace uvs::experiments
