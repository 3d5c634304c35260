#include "uvs/sim/ArmServo.h"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

#include "uvs/projective/ProjectiveGeometry.h"

namespace uvs::sim {

namespace {
constexpr double kDeg = EIGEN_PI / 180.0;

Eigen::Vector3d randomUnit(Random& rng) {
  Eigen::Vector3d v(rng.gaussian(), rng.gaussian(), rng.gaussian());
  return v.normalized();
}
double randomSign(Random& rng) { return rng.uniform() < 0.5 ? -1.0 : 1.0; }

double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}
}  // namespace

void Miscalibration::validate() const {
  auto check = [](double v, double hi, const char* f) {
    if (!(v >= 0 && v <= hi)) throw std::invalid_argument(std::string("Miscalibration: '") + f + "' is out of range");
  };
  check(intrinsics, 0.5, "intrinsics");
  check(link_lengths, 0.5, "link_lengths");
  check(rig_rotation_deg, 45, "rig_rotation_deg");
  check(rig_translation_m, 1, "rig_translation_m");
}

MetricArmModel miscalibratedModel(const std::string& arm, const StereoRig& rig, const std::vector<Eigen::Vector3d>& markers,
                                  const Miscalibration& mc, double level, std::uint64_t pattern_seed) {
  mc.validate();
  if (!(level >= 0)) throw std::invalid_argument("miscalibratedModel: the level must be >= 0");
  Random rng(pattern_seed);
  MetricArmModel out;
  std::array<double, 6> lengths{};
  for (double& e : lengths) e = level * mc.link_lengths * randomSign(rng);
  out.arm = armWithLengthErrors(arm, lengths);
  out.rig = rig;
  for (PinholeCamera* c : {&out.rig.left, &out.rig.right}) {
    const double e = level * mc.intrinsics;
    c->K(0, 0) *= 1 + e * randomSign(rng);
    c->K(1, 1) *= 1 + e * randomSign(rng);
    c->K(0, 2) *= 1 + e * randomSign(rng);
    c->K(1, 2) *= 1 + e * randomSign(rng);
  }
  // The rig's pose w.r.t. the base (the eye-to-hand calibration): cam_T_world · δT with δT a rotation about
  // the base origin and a translation.
  const Eigen::Vector3d axis = randomUnit(rng), dir = randomUnit(rng);
  Eigen::Matrix4d dT = Eigen::Matrix4d::Identity();
  dT.topLeftCorner<3, 3>() = Eigen::AngleAxisd(level * mc.rig_rotation_deg * kDeg, axis).toRotationMatrix();
  dT.topRightCorner<3, 1>() = level * mc.rig_translation_m * dir;
  out.rig.left.cam_T_world = out.rig.left.cam_T_world * dT;
  out.rig.right.cam_T_world = out.rig.right.cam_T_world * dT;
  out.markers = markers;
  return out;
}

ArmWorld ArmWorld::of(const std::string& name, std::vector<Eigen::Vector3d> markers, double sigma_px) {
  ArmWorld w;
  w.arm = armByName(name);
  w.rig = rigFacingFlange(w.arm);
  w.markers = std::move(markers);
  w.sigma_px = sigma_px;
  return w;
}

bool ArmWorld::observe(const Vector6& q, Random& rng, Eigen::Matrix2Xd& l, Eigen::Matrix2Xd& r, Eigen::Matrix2Xd& lm,
                       Eigen::Matrix2Xd& rm) const {
  return observeAtPose(arm(q), rng, l, r, lm, rm);
}

bool ArmWorld::sees(const Vector6& q) const {
  Eigen::Matrix2Xd l, r;
  bool visible = markerPixels(arm, rig, markers, q, l, r);
  for (Eigen::Index i = 0; visible && i < l.cols(); ++i) visible = rig.left.inImage(l.col(i)) && rig.right.inImage(r.col(i));
  return visible;
}

bool ArmWorld::observeAtPose(const Eigen::Matrix4d& T, Random& rng, Eigen::Matrix2Xd& l, Eigen::Matrix2Xd& r,
                             Eigen::Matrix2Xd& lm, Eigen::Matrix2Xd& rm) const {
  bool visible = markerPixelsAtPose(T, rig, markers, l, r);
  lm = l;
  rm = r;
  for (Eigen::Index i = 0; i < l.cols(); ++i) {
    lm.col(i) += sigma_px * Eigen::Vector2d(rng.gaussian(), rng.gaussian());
    rm.col(i) += sigma_px * Eigen::Vector2d(rng.gaussian(), rng.gaussian());
    visible = visible && rig.left.inImage(l.col(i)) && rig.right.inImage(r.col(i));
  }
  return visible;
}

Eigen::MatrixXd probeJacobian(const ArmWorld& world, const Vector6& q0, double step, Random& rng) {
  Eigen::Matrix2Xd l, r, lm, rm;
  world.observe(q0, rng, l, r, lm, rm);
  Eigen::VectorXd s0, s;
  stackFeatures(lm, rm, s0);
  Eigen::MatrixXd probes(s0.size(), 6);
  for (int j = 0; j < 6; ++j) {
    Vector6 q = q0;
    q(j) += step;
    world.observe(q, rng, l, r, lm, rm);
    stackFeatures(lm, rm, s);
    probes.col(j) = s;
  }
  return initialFromProbes(s0, probes, Eigen::VectorXd::Constant(6, step));
}

namespace {

// The truth of one period.
ServoSample sampleOf(const arm::ArmPeriod& p, const GeometricStereoSource& source) {
  ServoSample smp;
  smp.t = p.t;
  smp.q = p.q;
  smp.dq = p.step.dq;
  smp.left = source.truthLeft();
  smp.right = source.truthRight();
  smp.error_px = p.step.error_px;
  smp.condition = p.step.condition;
  smp.limited = p.step.limited;
  return smp;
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
                       const ArmGoal& goal, Random& rng, arm::ArmReference* reference) {
  ServoLoop loop;
  loop.gain = st.law.lambda;
  loop.adaptive = st.law.adaptive;
  arm::ArmServoController controller(jac, st, goal.measured_left, goal.measured_right, reference);
  SimulatedArm plant(q0, st.dt);
  GeometricStereoSource source(world, plant, rng);
  const arm::ArmLoopEnd end = arm::runArmLoop(plant, source, controller, st.dt, [&](const arm::ArmPeriod& p) {
    loop.samples.push_back(sampleOf(p, source));
  });
  loop.stop_reason = end.message;
  loop.converged = end.stop == arm::ArmStop::converged;
  loop.diverged = end.stop == arm::ArmStop::diverged || end.stop == arm::ArmStop::no_jacobian;
  loop.features_lost = end.stop == arm::ArmStop::features_lost;
  loop.planned = controller.followedReference();
  loop.joint_limit_events = controller.jointLimitEvents();
  loop.last_limiting_joint = controller.lastLimitingJoint();
  loop.singular_events = controller.singularEvents();
  loop.max_condition = controller.maxCondition();
  loop.renewals = controller.renewals();
  scoreLoop(world, goal, loop);
  return loop;
}

}  // namespace uvs::sim
