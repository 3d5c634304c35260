#include "uvs/sim/ArmSimulation.h"
#include "uvs/common/Skew.h"

#include <Eigen/Geometry>

#include <visp3/robot/vpViper850.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

namespace uvs::sim {

namespace {
Eigen::Matrix4d dh(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  Eigen::Matrix4d T;
  T << ct, -st * ca, st * sa, a * ct, st, ct * ca, -ct * sa, a * st, 0, sa, ca, d, 0, 0, 0, 1;
  return T;
}
}  // namespace

DhArm DhArm::puma560() {
  DhArm arm;
  arm.d = {0.0, 0.0, 0.15005, 0.4318, 0.0, 0.0};
  arm.a = {0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0};
  arm.alpha = {EIGEN_PI / 2, 0.0, -EIGEN_PI / 2, EIGEN_PI / 2, -EIGEN_PI / 2, 0.0};
  arm.theta_offset = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  return arm;
}

Eigen::Matrix4d DhArm::forward(const Eigen::Matrix<double, 6, 1>& q) const {
  Eigen::Matrix4d T = wMb;
  for (int i = 0; i < 6; ++i) T = T * dh(theta_offset[i] + q(i), d[i], a[i], alpha[i]);
  return T;
}

std::vector<Eigen::Matrix4d> DhArm::twistsAt(const Eigen::Matrix<double, 6, 1>& q) const {
  std::vector<Eigen::Matrix4d> out;
  Eigen::Matrix4d T = wMb;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d w = T.block<3, 1>(0, 2), c = T.block<3, 1>(0, 3);
    Eigen::Matrix4d tw = Eigen::Matrix4d::Zero();
    tw.topLeftCorner<3, 3>() = common::skew(w);
    tw.topRightCorner<3, 1>() = -common::skew(w) * c;
    out.push_back(tw);
    T = T * dh(theta_offset[i] + q(i), d[i], a[i], alpha[i]);
  }
  return out;
}

camera::StereoRig rigLookingAt(const Eigen::Vector3d& target) {
  auto look = [&](const Eigen::Vector3d& eye) {
    const Eigen::Vector3d z = (target - eye).normalized();
    Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
    if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
    x.normalize();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix3d R;  // rows: camera axes in the world
    R.row(0) = x;
    R.row(1) = y;
    R.row(2) = z;
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = R;
    T.topRightCorner<3, 1>() = -R * eye;
    return T;
  };
  camera::StereoRig rig;
  rig.left.K << 900, 0, 330, 0, 880, 250, 0, 0, 1;
  rig.right.K << 780, 0, 310, 0, 790, 235, 0, 0, 1;
  rig.left.cMw = look(target + Eigen::Vector3d(1.6, -0.25, 0.3));
  rig.right.cMw = look(target + Eigen::Vector3d(1.6, 0.25, 0.3));
  return rig;
}

camera::StereoRig rigFacingFlange(const ArmForward& arm) {
  return rigLookingAt(arm(Eigen::Matrix<double, 6, 1>::Zero()).block<3, 1>(0, 3));
}

std::vector<Eigen::Vector3d> plateMarkers() {
  // Tilted 45 deg about the flange's x axis: a plate perpendicular to joint 6 would only turn in its own
  // plane, leaving joint 6's operator unobservable off that plane.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(EIGEN_PI / 4, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : {Eigen::Vector3d(-0.05, -0.05, 0), Eigen::Vector3d(0.05, -0.05, 0), Eigen::Vector3d(0.05, 0.05, 0),
                        Eigen::Vector3d(-0.05, 0.05, 0)})
    out.push_back(R * p + Eigen::Vector3d(0, 0, 0.08));
  return out;
}

namespace {
// vpViper850 with its Denavit-Hartenberg lengths scaled (they are protected members of vpViper).
class ScaledViper850 : public vpViper850 {
 public:
  explicit ScaledViper850(const std::array<double, 6>& e) {
    a1 *= 1 + e[0];
    d1 *= 1 + e[1];
    a2 *= 1 + e[2];
    a3 *= 1 + e[3];
    d4 *= 1 + e[4];
    d6 *= 1 + e[5];
  }
};

ArmForward viperForward(const std::array<double, 6>& errors) {
  return [robot = std::make_shared<const ScaledViper850>(errors)](const Eigen::Matrix<double, 6, 1>& q) {
    vpColVector qv(6);
    for (unsigned i = 0; i < 6; ++i) qv[i] = q(static_cast<Eigen::Index>(i));
    vpHomogeneousMatrix fMe;
    robot->get_fMe(qv, fMe);
    Eigen::Matrix4d T;
    for (unsigned r = 0; r < 4; ++r)
      for (unsigned c = 0; c < 4; ++c) T(r, c) = fMe[r][c];
    return T;
  };
}

}  // namespace

const char* toString(ArmKind kind) {
  switch (kind) {
    case ArmKind::puma560: return "puma560";
    case ArmKind::viper850: return "viper850";
  }
  return "unknown";
}

ArmForward armOf(ArmKind kind) { return armWithLengthErrors(kind, {}); }

ArmForward armWithLengthErrors(ArmKind kind, const std::array<double, 6>& e) {
  if (kind == ArmKind::puma560) {
    DhArm arm = DhArm::puma560();
    arm.a[1] *= 1 + e[0];
    arm.a[2] *= 1 + e[1];
    arm.d[2] *= 1 + e[2];
    arm.d[3] *= 1 + e[3];
    return forwardOf(arm);
  }
  return viperForward(e);
}

TrialSpec defaultTrials(ArmKind arm) {
  TrialSpec t;
  if (arm == ArmKind::puma560) return t;
  {
    t.base_q << -30, -30, -25, -30, -30, -30;
    t.base_q *= EIGEN_PI / 180;
    t.step = 10 * EIGEN_PI / 180;
    return t;
  }
}

JointLimits jointLimitsOf(ArmKind kind) {
  JointLimits l;
  if (kind == ArmKind::puma560) {
    l.min << -160, -45, -225, -110, -100, -266;
    l.max << 160, 225, 45, 170, 100, 266;
    l.min *= EIGEN_PI / 180;
    l.max *= EIGEN_PI / 180;
    return l;
  }
  {
    const vpViper850 robot;
    const vpColVector lo = robot.getJointMin(), hi = robot.getJointMax();
    for (unsigned i = 0; i < 6; ++i) {
      l.min(i) = lo[i];
      l.max(i) = hi[i];
    }
    return l;
  }
}

StereoPixels markerPixels(const ArmForward& arm, const camera::StereoRig& rig, const std::vector<Eigen::Vector3d>& markers,
                          const Eigen::Matrix<double, 6, 1>& q) {
  return markerPixelsAtPose(arm(q), rig, markers);
}

StereoPixels markerPixelsAtPose(const Eigen::Matrix4d& T, const camera::StereoRig& rig,
                                const std::vector<Eigen::Vector3d>& markers) {
  const Eigen::Index m = static_cast<Eigen::Index>(markers.size());
  StereoPixels out;
  Eigen::Matrix2Xd& left = out.left;
  Eigen::Matrix2Xd& right = out.right;
  left.resize(2, m);
  right.resize(2, m);
  bool& all = out.in_front;
  const Eigen::Vector2d nan = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Vector3d X = (T * markers[static_cast<std::size_t>(k)].homogeneous()).head<3>();
    Eigen::Vector2d a, b;
    const bool in_left = rig.left.project(X, a), in_right = rig.right.project(X, b);
    left.col(k) = in_left ? a : nan;
    right.col(k) = in_right ? b : nan;
    all = all && in_left && in_right;
  }
  return out;
}

projective::CalibrationData simulateTrials(const ArmForward& arm, const camera::StereoRig& rig, const std::vector<Eigen::Vector3d>& markers,
                                           const TrialSpec& spec, Random& rng) {
  projective::CalibrationData data;
  for (int j = 0; j < 6; ++j) {
    projective::TrialMotion t;
    t.joint = j;
    Eigen::Matrix<double, 6, 1> q = spec.base_q;
    for (int i = 0; i < j; ++i) q(i) = 0.0;
    t.q_start = q;
    for (int k = 0; k < spec.positions; ++k) {
      Eigen::Matrix<double, 6, 1> qk = q;
      qk(j) = q(j) + k * spec.step;
      t.angles.push_back(qk(j));
      Eigen::Matrix2Xd l, r;
      {  // the noise-free pixels
        const auto pixels = markerPixels(arm, rig, markers, qk);
        l = pixels.left;
        r = pixels.right;
      }
      for (Eigen::Index c = 0; c < l.cols(); ++c) {
        l.col(c) += spec.sigma_px * Eigen::Vector2d(rng.gaussian(), rng.gaussian());
        r.col(c) += spec.sigma_px * Eigen::Vector2d(rng.gaussian(), rng.gaussian());
      }
      t.left.push_back(l);
      t.right.push_back(r);
    }
    data.trials.push_back(std::move(t));
  }
  for (int c = 0, tries = 0; c < spec.configurations && tries < 100 * spec.configurations; ++tries) {
    Eigen::Matrix<double, 6, 1> q;
    for (int i = 0; i < 6; ++i) q(i) = rng.uniform(-1.0, 1.0) * spec.configuration_range;
    projective::Configuration g;
    bool visible = false;
    {  // the noise-free pixels
      const auto pixels = markerPixels(arm, rig, markers, q);
      g.left = pixels.left;
      g.right = pixels.right;
      visible = pixels.in_front;
    }
    for (Eigen::Index k = 0; visible && k < g.left.cols(); ++k)
      visible = rig.left.inImage(g.left.col(k)) && rig.right.inImage(g.right.col(k));
    if (!visible) continue;
    for (Eigen::Index k = 0; k < g.left.cols(); ++k) {
      g.left.col(k) += spec.sigma_px * Eigen::Vector2d(rng.gaussian(), rng.gaussian());
      g.right.col(k) += spec.sigma_px * Eigen::Vector2d(rng.gaussian(), rng.gaussian());
    }
    g.q = q;
    data.configurations.push_back(std::move(g));
    ++c;
  }
  return data;
}

}  // namespace uvs::sim
