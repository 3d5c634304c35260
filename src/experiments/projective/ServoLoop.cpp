#include "experiments/projective/ServoLoop.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <memory>

#include "uvs/sim/Faults.h"

namespace uvs::experiments {

using namespace uvs::sim;

namespace {
constexpr double kDeg = EIGEN_PI / 180.0;

double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}
}  // namespace

namespace {

// The truth of one period.
ServoSample sampleOf(const arm::ArmPeriod& p, const Eigen::Matrix2Xd& truth_left, const Eigen::Matrix2Xd& truth_right) {
  ServoSample smp;
  smp.t = p.t;
  smp.q = p.q;
  smp.dq = p.step.dq;
  smp.left = truth_left;
  smp.right = truth_right;
  smp.error_px = p.step.error_px;
  smp.condition = p.step.condition;
  smp.limited = p.step.limited;
  return smp;
}

// The truth's view at time t: every marker in front of both cameras and inside both images.
void checkView(const ArmWorld& world, const StereoPixels& pixels, double t, ServoLoop& loop) {
  if (loop.out_of_view_t) return;
  for (Eigen::Index i = 0; i < pixels.left.cols(); ++i) {
    const Eigen::Vector2d l = pixels.left.col(i), r = pixels.right.col(i);
    const bool seen = l.allFinite() && r.allFinite() && world.rig.left.inImage(l) && world.rig.right.inImage(r);
    if (!seen) {
      loop.out_of_view_t = t;
      loop.out_of_view_marker = static_cast<int>(i);
      return;
    }
  }
}

// Final errors against the truth, the fitted rate and the straightness of the image paths.
void scoreLoop(const ArmWorld& world, const ArmGoal& goal, ServoLoop& loop) {
  const Eigen::Matrix2Xd &tl = goal.left, &tr = goal.right;
  const ServoSample& last = loop.samples.back();
  loop.final_error_left_px = std::sqrt((last.left - tl).colwise().squaredNorm().mean());
  loop.final_error_right_px = std::sqrt((last.right - tr).colwise().squaredNorm().mean());
  if (goal.q) loop.final_joint_error_rad = (last.q - *goal.q).norm();
  const Eigen::Matrix4d T = world.arm(last.q), &Tg = goal.tool_pose;
  loop.final_tool_error_m = (T.block<3, 1>(0, 3) - Tg.block<3, 1>(0, 3)).norm();
  loop.final_tool_error_deg =
      Eigen::AngleAxisd(Eigen::Matrix3d(T.topLeftCorner<3, 3>().transpose() * Tg.topLeftCorner<3, 3>())).angle() / kDeg;
  const double e0 = loop.samples.front().error_px;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const auto& p : loop.samples)
    if (p.error_px < 0.5 * e0 && p.error_px > 0.01 * e0) {
      const double y = std::log(p.error_px);
      sx += p.t, sy += y, sxx += p.t * p.t, sxy += p.t * y, ++n;
    }
  if (n > 2 && !loop.planned) loop.fitted_rate = -(n * sxy - sx * sy) / (n * sxx - sx * sx);
  const ServoSample& first = loop.samples.front();
  for (const auto& p : loop.samples)
    for (Eigen::Index i = 0; i < tl.cols(); ++i) {
      loop.max_path_deviation_px =
          std::max({loop.max_path_deviation_px, segmentDistance(p.left.col(i), first.left.col(i), tl.col(i)),
                    segmentDistance(p.right.col(i), first.right.col(i), tr.col(i))});
    }
}

}  // namespace

ServoLoop closeArmLoop(const ArmWorld& world, ArmImageJacobian& jac, const arm::ArmServoSettings& st, const Vector6& q0,
                       const ArmGoal& goal, Random& rng, arm::ArmReference* reference, const ArmImaging* imaging,
                       const FaultsConfig* faults, std::uint64_t fault_seed) {
  ServoLoop loop;
  loop.gain = st.law.lambda;
  loop.adaptive = st.law.adaptive;
  arm::ArmServoController controller(jac, st, goal.measured_left, goal.measured_right, reference);
  const bool faulted = faults && faults->any();
  FaultyArm plant(q0, st.dt, faulted ? faults->actuation : sim::ActuationFaults{});
  GeometricStereoSource geometric(world, plant, rng);
  std::unique_ptr<StereoImaging> images;
  if (imaging) {
    images = std::make_unique<StereoImaging>(*imaging->config, world, [&world, &plant] { return world.arm(plant.joints()); },
                                             imaging->views, imaging->seed, imaging->videos, imaging->frames);
    images->setDesired(imaging->desired_left, imaging->desired_right);
  }
  arm::StereoPointSource& clean = images ? static_cast<arm::StereoPointSource&>(*images) : geometric;
  std::optional<FaultyStereoSource> faulty;
  if (faulted && faults->measurement.any()) faulty.emplace(clean, faults->measurement, st.dt, fault_seed);
  arm::StereoPointSource& source = faulty ? static_cast<arm::StereoPointSource&>(*faulty) : clean;
  Eigen::Matrix2Xd truth_left, truth_right;  // the noise-free pixels now
  const JointLimits& range = st.limits;
  const arm::ArmLoopEnd end = arm::runArmLoop(plant, source, controller, [&](const arm::ArmPeriod& p) {
    {  // the noise-free pixels
      const auto pixels = markerPixels(world.arm, world.rig, world.markers, p.q);
      truth_left = pixels.left;
      truth_right = pixels.right;
      checkView(world, pixels, p.t, loop);
    }
    loop.samples.push_back(sampleOf(p, truth_left, truth_right));
    if (!range.contains(p.q)) loop.left_joint_range = true;
  });
  // The stop: zero velocities until the drive is at rest, each period checked against the truth.
  const double t_end = loop.samples.empty() ? 0.0 : loop.samples.back().t;
  loop.braking_periods = brakeToRest(plant, [&](int k) {
    const Vector6 q = plant.joints();
    checkView(world, markerPixels(world.arm, world.rig, world.markers, q), t_end + (k + 1) * st.dt, loop);
    if (!range.contains(q)) loop.left_joint_range = true;
  });
  loop.stop_reason = end.status.message;
  if (images) {
    if (end.status.stop == servo::Stop::features_lost && !faulty) loop.stop_reason = images->problem();
    loop.imaging = images->finish();
  }
  const servo::Stop stop = end.status.stop;
  loop.converged = stop == servo::Stop::converged;
  loop.diverged = stop == servo::Stop::diverged || stop == servo::Stop::no_jacobian;
  loop.features_lost = stop == servo::Stop::features_lost;
  loop.rank_lost = stop == servo::Stop::rank_lost;
  loop.planned = controller.followedReference();
  loop.joint_limit_events = controller.jointLimitEvents();
  loop.singular_events = controller.singularEvents();
  loop.max_condition = controller.maxCondition();
  loop.renewals = controller.renewals();
  if (faulted) {
    loop.faults = faults->toJson();
    const FaultyPointSource* f = faulty ? &faulty->faults() : nullptr;
    loop.faults["dropped_frames"] = f ? f->dropped() : 0;
    loop.faults["outliers_injected"] = f ? f->outliers() : 0;
    loop.faults["swaps_injected"] = f ? f->swaps() : 0;
    loop.faults["occluded_marker_periods"] = f ? f->occluded() : 0;
    loop.faults["plant_clipped_periods"] = plant.clippedPeriods();
    loop.faults["points_rejected"] = controller.rejectedPoints();
    loop.faults["swaps_detected"] = controller.swapsDetected();
    loop.faults["acceleration_limited_periods"] = controller.accelerationLimitedPeriods();
  }
  scoreLoop(world, goal, loop);
  return loop;
}

}  // namespace uvs::experiments
