#pragma once
/// \file ArmWorld.h
/// The simulated side of the arm servo: the true arm, rig and markers (ArmWorld), the simulated plant
/// (SimulatedArm: integrates the joint velocities at a fixed period) and measurement (GeometricStereoSource:
/// projection with noise), the believed miscalibrated metric model of the classical baseline, and the probe
/// moves of the Broyden baseline. The controllers are library code (uvs/arm/ArmServoController.h).

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uvs/arm/ArmServoController.h"
#include "uvs/arm/ImageJacobians.h"
#include "uvs/sim/ArmSimulation.h"

namespace uvs::sim {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using arm::ArmImageJacobian;
using arm::BroydenImageJacobian;
using arm::MetricArmModel;
using arm::MetricImageJacobian;
using arm::ProjectiveImageJacobian;
using arm::stackFeatures;

/// Relative or absolute errors of a believed model (fractions, degrees, metres).
struct Miscalibration {
  double intrinsics = 0.05;         ///< fx, fy scaled by 1 ± e; u0, v0 shifted by ± e u0, ± e v0
  double link_lengths = 0.03;       ///< every DH length scaled by 1 ± e
  double rig_rotation_deg = 2.0;    ///< rig pose w.r.t. the arm base: rotation about a random axis through the base
  double rig_translation_m = 0.02;  ///< and a translation in a random direction
  void validate() const;            ///< throws std::invalid_argument naming the field
};

/// The true arm, rig and markers with errors `level` x the magnitudes of `m`. The signs and
/// directions are drawn once from `pattern_seed`, so that the levels of a sweep scale one pattern.
MetricArmModel miscalibratedModel(ArmKind arm, const camera::StereoRig& rig, const std::vector<Eigen::Vector3d>& markers,
                                  const Miscalibration& m, double level, std::uint64_t pattern_seed);

/// The simulated world of one closed loop: the true arm and rig, the markers, and the noise.
struct ArmWorld {
  ArmForward arm;
  camera::StereoRig rig;
  std::vector<Eigen::Vector3d> markers;
  double sigma_px = 0.0;
  /// armOf(arm), its rigFacingFlange, the markers and the noise. \throws for an unknown arm.
  static ArmWorld of(ArmKind arm, std::vector<Eigen::Vector3d> markers, double sigma_px);
  /// What the rig sees: the noise-free pixels (truth), the measured ones (noise-free + N(0, sigma²) per
  /// coordinate), and whether every marker is in front of both cameras and inside both images (else the
  /// features are lost).
  struct Observation {
    StereoPixels truth;
    Eigen::Matrix2Xd left, right;  ///< measured
    bool visible = false;
  };
  /// At the joint configuration q.
  Observation observe(const Vector6& q, Random& rng) const;
  /// With the flange at a given world pose.
  Observation observeAtPose(const Eigen::Matrix4d& wMf, Random& rng) const;
  /// Every marker in front of both cameras and inside both images at q.
  bool sees(const Vector6& q) const;
};

/// The simulated plant: q += dq dt at every command.
class SimulatedArm final : public arm::JointVelocityArm {
 public:
  SimulatedArm(const Vector6& q0, double dt) : q_(q0), dt_(dt) {}
  Vector6 joints() override { return q_; }
  void setJointVelocity(const Vector6& dq) override { q_ += dq * dt_; }

 private:
  Vector6 q_;
  double dt_;
};

/// The simulated measurement: the world's projection of the markers at the arm's configuration, with the
/// world's noise. Lost when a marker is behind a camera or outside its image.
class GeometricStereoSource final : public arm::StereoPointSource {
 public:
  /// `world`, `arm` and `rng` must outlive the source.
  GeometricStereoSource(const ArmWorld& world, arm::JointVelocityArm& arm, Random& rng)
      : world_(world), arm_(arm), rng_(rng) {}
  bool measure(Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right) override {
    const ArmWorld::Observation o = world_.observe(arm_.joints(), rng_);
    truth_left_ = o.truth.left;
    truth_right_ = o.truth.right;
    left = o.left;
    right = o.right;
    return o.visible;
  }
  /// Noise-free pixels of the last measurement.
  const Eigen::Matrix2Xd& truthLeft() const { return truth_left_; }
  const Eigen::Matrix2Xd& truthRight() const { return truth_right_; }

 private:
  const ArmWorld& world_;
  arm::JointVelocityArm& arm_;
  Random& rng_;
  Eigen::Matrix2Xd truth_left_, truth_right_;
};

/// Six probe moves of `step` rad, one joint at a time from q0 (and back), measured with the world's noise;
/// the initial Broyden Jacobian.
Eigen::MatrixXd probeJacobian(const ArmWorld& world, const Vector6& q0, double step, Random& rng);
/// The same with any measurement of the markers at a configuration (left, right pixels): e.g. on images.
Eigen::MatrixXd probeJacobian(const std::function<void(const Vector6&, Eigen::Matrix2Xd&, Eigen::Matrix2Xd&)>& measure,
                              const Vector6& q0, double step);

}  // namespace uvs::sim
