#include "uvs/sim/ArmWorld.h"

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

MetricArmModel miscalibratedModel(ArmKind arm, const camera::StereoRig& rig, const std::vector<Eigen::Vector3d>& markers,
                                  const Miscalibration& mc, double level, std::uint64_t pattern_seed) {
  mc.validate();
  if (!(level >= 0)) throw std::invalid_argument("miscalibratedModel: the level must be >= 0");
  Random rng(pattern_seed);
  MetricArmModel out;
  std::array<double, 6> lengths{};
  for (double& e : lengths) e = level * mc.link_lengths * randomSign(rng);
  out.arm = armWithLengthErrors(arm, lengths);
  out.rig = rig;
  for (camera::PosedCamera* c : {&out.rig.left, &out.rig.right}) {
    const double e = level * mc.intrinsics;
    c->K(0, 0) *= 1 + e * randomSign(rng);
    c->K(1, 1) *= 1 + e * randomSign(rng);
    c->K(0, 2) *= 1 + e * randomSign(rng);
    c->K(1, 2) *= 1 + e * randomSign(rng);
  }
  // The rig's pose w.r.t. the base (the eye-to-hand calibration): cMw · δT with δT a rotation about
  // the base origin and a translation.
  const Eigen::Vector3d axis = randomUnit(rng), dir = randomUnit(rng);
  Eigen::Matrix4d dT = Eigen::Matrix4d::Identity();
  dT.topLeftCorner<3, 3>() = Eigen::AngleAxisd(level * mc.rig_rotation_deg * kDeg, axis).toRotationMatrix();
  dT.topRightCorner<3, 1>() = level * mc.rig_translation_m * dir;
  out.rig.left.cMw = out.rig.left.cMw * dT;
  out.rig.right.cMw = out.rig.right.cMw * dT;
  out.markers = markers;
  return out;
}

ArmWorld ArmWorld::of(ArmKind name, std::vector<Eigen::Vector3d> markers, double sigma_px) {
  ArmWorld w;
  w.arm = armOf(name);
  w.rig = rigFacingFlange(w.arm);
  w.markers = std::move(markers);
  w.sigma_px = sigma_px;
  return w;
}

ArmWorld::Observation ArmWorld::observe(const Vector6& q, Random& rng) const { return observeAtPose(arm(q), rng); }

bool ArmWorld::sees(const Vector6& q) const {
  const StereoPixels px = markerPixels(arm, rig, markers, q);
  bool visible = px.in_front;
  for (Eigen::Index i = 0; visible && i < px.left.cols(); ++i)
    visible = rig.left.inImage(px.left.col(i)) && rig.right.inImage(px.right.col(i));
  return visible;
}

ArmWorld::Observation ArmWorld::observeAtPose(const Eigen::Matrix4d& T, Random& rng) const {
  Observation o;
  o.truth = markerPixelsAtPose(T, rig, markers);
  const Eigen::Matrix2Xd &l = o.truth.left, &r = o.truth.right;
  bool visible = o.truth.in_front;
  o.left = l;
  o.right = r;
  for (Eigen::Index i = 0; i < l.cols(); ++i) {
    o.left.col(i) += sigma_px * Eigen::Vector2d(rng.gaussian(), rng.gaussian());
    o.right.col(i) += sigma_px * Eigen::Vector2d(rng.gaussian(), rng.gaussian());
    visible = visible && rig.left.inImage(l.col(i)) && rig.right.inImage(r.col(i));
  }
  o.visible = visible;
  return o;
}

Eigen::MatrixXd probeJacobian(const std::function<void(const Vector6&, Eigen::Matrix2Xd&, Eigen::Matrix2Xd&)>& measure,
                              const Vector6& q0, double step) {
  Eigen::Matrix2Xd lm, rm;
  measure(q0, lm, rm);
  Eigen::VectorXd s0, s;
  stackFeatures(lm, rm, s0);
  Eigen::MatrixXd probes(s0.size(), 6);
  for (int j = 0; j < 6; ++j) {
    Vector6 q = q0;
    q(j) += step;
    measure(q, lm, rm);
    stackFeatures(lm, rm, s);
    probes.col(j) = s;
  }
  return servo::initialFromProbes(s0, probes, Eigen::VectorXd::Constant(6, step));
}

Eigen::MatrixXd probeJacobian(const ArmWorld& world, const Vector6& q0, double step, Random& rng) {
  return probeJacobian(
      [&](const Vector6& q, Eigen::Matrix2Xd& lm, Eigen::Matrix2Xd& rm) {
        const ArmWorld::Observation o = world.observe(q, rng);
        lm = o.left;
        rm = o.right;
      },
      q0, step);
}

}  // namespace uvs::sim
