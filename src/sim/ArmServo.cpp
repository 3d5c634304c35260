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

void stackFeatures(const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right, Eigen::VectorXd& s) {
  const Eigen::Index m = left.cols();
  s.resize(4 * m);
  for (Eigen::Index i = 0; i < m; ++i) {
    s.segment<2>(4 * i) = left.col(i);
    s.segment<2>(4 * i + 2) = right.col(i);
  }
}

bool ProjectiveImageJacobian::jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right,
                                       Eigen::MatrixXd& J) {
  const Eigen::Index m = left.cols();
  J.resize(4 * m, 6);
  projective::forwardKinematics(model_, ws_, q);
  for (Eigen::Index i = 0; i < m; ++i) {
    const projective::Vector4d M = projective::triangulate(model_.P, model_.Pp, left.col(i), right.col(i));
    if (!projective::motorImageJacobian(model_, ws_, M, Jl_, Jr_)) return false;
    J.middleRows(4 * i, 2) = Jl_;
    J.middleRows(4 * i + 2, 2) = Jr_;
  }
  return true;
}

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

bool MetricImageJacobian::jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right,
                                   Eigen::MatrixXd& J) {
  const Eigen::Index m = left.cols();
  J.resize(4 * m, 6);
  // Point Jacobians of the believed arm by central differences of its forward kinematics.
  const double h = 1e-6;
  std::array<Eigen::Matrix4d, 12> Ts;
  for (int j = 0; j < 6; ++j) {
    Vector6 qp = q, qm = q;
    qp(j) += h;
    qm(j) -= h;
    Ts[static_cast<std::size_t>(2 * j)] = model_.arm(qp);
    Ts[static_cast<std::size_t>(2 * j + 1)] = model_.arm(qm);
  }
  const Eigen::Matrix4d T = model_.arm(q);
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::Vector4d X = model_.markers[static_cast<std::size_t>(i)].homogeneous();
    Eigen::Matrix<double, 3, 6> Jp;
    for (std::size_t j = 0; j < 6; ++j) Jp.col(static_cast<Eigen::Index>(j)) = ((Ts[2 * j] - Ts[2 * j + 1]) * X).head<3>() / (2 * h);
    const Eigen::Vector3d p = (T * X).head<3>();
    for (int cam = 0; cam < 2; ++cam) {
      const PinholeCamera& c = cam == 0 ? model_.rig.left : model_.rig.right;
      const Eigen::Vector2d s = (cam == 0 ? left : right).col(i);
      const double Z = (c.cam_T_world.row(2).head<3>().dot(p)) + c.cam_T_world(2, 3);
      if (!(Z > 0)) return false;
      const double fx = c.K(0, 0), fy = c.K(1, 1);
      const double x = (s.x() - c.K(0, 2)) / fx, y = (s.y() - c.K(1, 2)) / fy;
      Eigen::Matrix<double, 2, 3> L;
      L << fx / Z, 0, -fx * x / Z, 0, fy / Z, -fy * y / Z;
      J.middleRows(4 * i + 2 * cam, 2) = L * c.cam_T_world.topLeftCorner<3, 3>() * Jp;
    }
  }
  return true;
}

bool BroydenImageJacobian::jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right,
                                    Eigen::MatrixXd& J) {
  // Secants over the path since the last update, once it is min_step long: per-period steps shrink with the
  // error, and a secant over a step shorter than noise / |J| would be mostly noise.
  stackFeatures(left, right, s_);
  if (!has_prev_) {
    s_prev_ = s_;
    q_prev_ = q;
    has_prev_ = true;
  } else if ((q - q_prev_).norm() >= options_.min_step && broyden_.update(s_ - s_prev_, q - q_prev_)) {
    s_prev_ = s_;
    q_prev_ = q;
  }
  J = broyden_.jacobian();
  return true;
}

bool BroydenImageJacobian::renew(const Vector6& q) {
  if (!probe_ || renewals_ >= max_renewals_) return false;
  broyden_ = BroydenJacobian(probe_(q), options_);
  has_prev_ = false;
  ++renewals_;
  return true;
}

ArmWorld ArmWorld::of(const std::string& name, std::vector<Eigen::Vector3d> markers, double sigma_px) {
  ArmWorld w;
  w.arm = armByName(name);
  w.rig = StereoRig::facingFlange(w.arm);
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

ServoLoop closeArmLoop(const ArmWorld& world, ArmImageJacobian& jac, const LoopSettings& st, const Vector6& q0,
                       const ArmGoal& goal, Random& rng) {
  const Eigen::Matrix2Xd &gl = goal.measured_left, &gr = goal.measured_right, &tl = goal.left, &tr = goal.right;
  st.law.validate();
  ServoLoop loop;
  loop.gain = st.law.lambda;
  loop.adaptive = st.law.adaptive;
  const Eigen::Index m = static_cast<Eigen::Index>(world.markers.size());
  Eigen::MatrixXd J(4 * m, 6);
  Eigen::VectorXd e(4 * m), s, s_goal, s_ref(4 * m), e_law(4 * m);
  Eigen::VectorXd dq_ff = Eigen::VectorXd::Zero(6);
  stackFeatures(gl, gr, s_goal);
  Eigen::Matrix2Xd lm, rm;
  const Eigen::VectorXd q_min = st.limits.min, q_max = st.limits.max;
  Vector6 q = q0;
  const double slowest = st.law.adaptive ? st.law.lambda_inf : st.law.lambda;
  const int window = std::max(1, static_cast<int>(std::ceil(3.0 / (slowest * st.dt))));
  int window_start = 0;  // stall detection restarts after a renewal
  for (int k = 0;; ++k) {
    ServoSample smp;
    smp.t = k * st.dt;
    smp.q = q;
    smp.dq.setZero();
    const bool visible = world.observe(q, rng, smp.left, smp.right, lm, rm);
    stackFeatures(lm, rm, s);
    e = s - s_goal;
    smp.error_px = std::sqrt(e.squaredNorm() / double(2 * m));
    const bool on_reference = st.reference && st.reference(smp.t, s_ref, dq_ff);
    if (on_reference) {
      e_law = s - s_ref;
      window_start = k;
      loop.planned = true;
    }
    const bool stalled = !on_reference && k - window >= window_start &&
                         smp.error_px > (1.0 - st.stall_decrease) * loop.samples[static_cast<std::size_t>(k - window)].error_px;
    bool renewed = false;
    if (stalled && smp.error_px >= st.stop_px && smp.t < st.max_time_s && (renewed = jac.renew(q))) {
      window_start = k;
      ++loop.renewals;
    }
    bool stop = true;
    if (!visible) {
      loop.features_lost = true;
      loop.stop_reason = "features lost: a marker left a camera's image";
    } else if (!std::isfinite(smp.error_px) || smp.error_px > st.diverged_px) {
      loop.diverged = true;
      loop.stop_reason = "diverged: image error above " + std::to_string(st.diverged_px) + " px";
    } else if (!on_reference && smp.error_px < st.stop_px) {
      loop.converged = true;
      loop.stop_reason = "converged";
    } else if (smp.t >= st.max_time_s) {
      loop.stop_reason = "time limit";
    } else if (stalled && !renewed) {
      const bool at_limit = loop.last_limiting_joint >= 0 && loop.samples.back().limited;
      loop.stop_reason = at_limit ? "stalled against the limit of joint " + std::to_string(loop.last_limiting_joint + 1) +
                                        " (the command pushes it beyond)"
                                  : "stalled away from the goal (a local minimum of the image error: J+ e = 0 with e != 0)";
    } else if (!jac.jacobian(q, lm, rm, J)) {
      loop.diverged = true;
      loop.stop_reason = "no Jacobian: a marker is at infinity or behind a camera of the controller's model";
    } else {
      stop = false;
      const projective::ServoCommand c =
          on_reference ? projective::projectiveServoLaw(st.law, J, e_law, q, st.dt, q_min, q_max, dq_ff)
                       : projective::projectiveServoLaw(st.law, J, e, q, st.dt, q_min, q_max);
      smp.dq = c.dq;
      smp.condition = c.condition;
      loop.joint_limit_events += c.limited_by_joint;
      smp.limited = c.limited_by_joint;
      if (c.limited_by_joint) loop.last_limiting_joint = c.limiting_joint;
      loop.singular_events += c.rank < 6 || c.condition > st.singular_condition;
      loop.max_condition = std::max(loop.max_condition, c.condition);
    }
    loop.samples.push_back(smp);
    if (stop) break;
    q += smp.dq * st.dt;
  }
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
    for (Eigen::Index i = 0; i < m; ++i) {
      loop.max_path_deviation_px =
          std::max({loop.max_path_deviation_px, segmentDistance(p.left.col(i), first.left.col(i), tl.col(i)),
                    segmentDistance(p.right.col(i), first.right.col(i), tr.col(i))});
    }
  return loop;
}

}  // namespace uvs::sim
