#pragma once
/// \file ArmServo.h
/// The simulated side of `uvs projective servo`: the true arm, rig and markers (ArmWorld), the simulated
/// plant (SimulatedArm: integrates the joint velocities at a fixed period) and measurement
/// (GeometricStereoSource: projection with noise), a believed miscalibrated metric model for the classical
/// baseline, and closeArmLoop, which wires a controller of uvs::arm to them and scores the run against the
/// truth. The controllers themselves are library code (uvs/arm/ArmServoController.h).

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
MetricArmModel miscalibratedModel(const std::string& arm, const StereoRig& rig, const std::vector<Eigen::Vector3d>& markers,
                                  const Miscalibration& m, double level, std::uint64_t pattern_seed);

/// The simulated world of one closed loop: the true arm and rig, the markers, and the noise.
struct ArmWorld {
  ArmForward arm;
  StereoRig rig;
  std::vector<Eigen::Vector3d> markers;
  double sigma_px = 0.0;
  /// armByName(arm), its rigFacingFlange, the markers and the noise. \throws for an unknown arm.
  static ArmWorld of(const std::string& arm, std::vector<Eigen::Vector3d> markers, double sigma_px);
  /// Noise-free and measured pixels at q (measured = noise-free + N(0, sigma²) per coordinate). False when
  /// a marker is behind a camera or outside its image (the features are lost).
  bool observe(const Vector6& q, Random& rng, Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right, Eigen::Matrix2Xd& left_meas,
               Eigen::Matrix2Xd& right_meas) const;
  /// The same with the flange at a given world pose.
  bool observeAtPose(const Eigen::Matrix4d& world_T_flange, Random& rng, Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right,
                     Eigen::Matrix2Xd& left_meas, Eigen::Matrix2Xd& right_meas) const;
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
    return world_.observe(arm_.joints(), rng_, truth_left_, truth_right_, left, right);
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

struct ServoSample {
  double t = 0;
  Vector6 q, dq;
  Eigen::Matrix2Xd left, right;  ///< noise-free marker pixels
  double error_px = 0;           ///< RMS over the markers of the measured 2D error, both cameras
  double condition = 0;          ///< of the Jacobian used
  bool limited = false;          ///< a joint limit scaled this period's command
};

struct ServoLoop {
  std::string controller;  ///< "projective", "metric-ibvs", "broyden"
  double gain = 0;
  bool adaptive = false;
  bool converged = false, diverged = false;
  bool planned = false;         ///< servoed along a reference before the goal
  bool features_lost = false;   ///< a marker left a camera's image (or went behind it)
  std::string stop_reason;
  double final_error_left_px = 0, final_error_right_px = 0;
  std::optional<double> final_joint_error_rad;  ///< absent for a goal given as a pose
  double final_tool_error_m = 0, final_tool_error_deg = 0;
  double fitted_rate = 0;       ///< -d log(error)/dt fitted on the decay between 50 % and 1 % of the start, 1/s
  double max_path_deviation_px = 0;  ///< of the noise-free marker images from their straight start-goal segments
  int joint_limit_events = 0;   ///< periods whose command a joint limit scaled
  int last_limiting_joint = -1; ///< 0-based, of the last such period
  int singular_events = 0;      ///< periods with cond(J) above the settings' threshold or a rank-deficient J
  double max_condition = 0;
  int renewals = 0;             ///< Jacobians renewed after a stall (Broyden: probe rounds after the first)
  std::vector<ServoSample> samples;
};

/// The goal of a loop: the images the controller servos to (measured once, teach-by-showing) and the ground
/// truth used only for the reported errors: the flange pose, its noise-free images, and the configuration
/// when the goal was shown at one (absent for a goal given as a pose).
struct ArmGoal {
  Eigen::Matrix4d tool_pose = Eigen::Matrix4d::Identity();
  std::optional<Vector6> q;
  Eigen::Matrix2Xd left, right;                    ///< noise-free
  Eigen::Matrix2Xd measured_left, measured_right;  ///< what the controller has
};

/// Runs one loop from q0 to the goal images with the controller of uvs::arm (Jacobian `jac`, an optional
/// moving reference) on the simulated arm, and scores it against the truth.
ServoLoop closeArmLoop(const ArmWorld& world, ArmImageJacobian& jac, const arm::ArmServoSettings& settings,
                       const Vector6& q0, const ArmGoal& goal, Random& rng, arm::ArmReference* reference = nullptr);

/// Six probe moves of `step` rad, one joint at a time from q0 (and back), measured with the world's noise;
/// the initial Broyden Jacobian.
Eigen::MatrixXd probeJacobian(const ArmWorld& world, const Vector6& q0, double step, Random& rng);

}  // namespace uvs::sim
