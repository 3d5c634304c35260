#pragma once
/// \file ArmServo.h
/// The closed loops of `uvs projective servo` and the image Jacobians they
/// servo with. One loop, three Jacobians, so that a reader sees what the
/// projective model buys:
/// - ProjectiveImageJacobian: the motor-image Jacobian of the calibrated
///   projective model at the joint reading and the current triangulation
///   (Ruf et al., eq. 19-24); no metric knowledge at all.
/// - MetricImageJacobian: classical eye-to-hand IBVS. The point Jacobian
///   of a metric arm model (finite differences of its forward kinematics)
///   mapped to the image by the pinhole interaction matrix
///   K₂ [[1/Z, 0, −x/Z], [0, 1/Z, −y/Z]] R_cw, with x, y from the measured
///   pixels and the believed intrinsics and Z from the believed model.
///   Built from a *miscalibrated* camera and arm (miscalibratedModel).
/// - BroydenImageJacobian: no model; six exploratory joint moves give the
///   initial Jacobian, which the Broyden rank-one update then corrects after
///   every executed step.
///
/// Rows of every Jacobian and of the error: (u_i, v_i, u'_i, v'_i) per marker
/// i, left then right camera, pixels; columns: joints, radians.

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uvs/control/BroydenJacobian.h"
#include "uvs/projective/ProjectiveServo.h"
#include "uvs/sim/ArmSimulation.h"

namespace uvs::sim {

using Vector6 = Eigen::Matrix<double, 6, 1>;

/// What a controller builds each period from the joint reading and the measured marker pixels.
class ArmImageJacobian {
 public:
  virtual ~ArmImageJacobian() = default;
  /// J (4m x 6). False when this model gives no Jacobian here (a point at infinity or behind a camera).
  virtual bool jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right,
                        Eigen::MatrixXd& J) = 0;
  /// Called when the error has stalled away from the goal; true if the Jacobian was renewed (the loop goes on).
  virtual bool renew(const Vector6& /*q*/) { return false; }
};

class ProjectiveImageJacobian final : public ArmImageJacobian {
 public:
  explicit ProjectiveImageJacobian(const projective::ProjectiveModel& model) : model_(model), ws_(model) {}
  bool jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right, Eigen::MatrixXd& J) override;

 private:
  const projective::ProjectiveModel& model_;
  projective::ProjectiveData ws_;
  Eigen::Matrix<double, 2, Eigen::Dynamic> Jl_, Jr_;
};

/// What a classical controller believes about the arm, the rig and the markers.
struct MetricArmModel {
  ArmForward arm;
  StereoRig rig;
  std::vector<Eigen::Vector3d> markers;  ///< in the flange frame
};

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

class MetricImageJacobian final : public ArmImageJacobian {
 public:
  explicit MetricImageJacobian(MetricArmModel model) : model_(std::move(model)) {}
  bool jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right, Eigen::MatrixXd& J) override;

 private:
  MetricArmModel model_;
};

/// The secants span the path since the last update, once it is options.min_step long.
/// With redundant features (4m > 6) a wrong estimate has false equilibria, e ⊥ range(Ĵ) with e ≠ 0, where the
/// steps, and with them the updates, die out; the usual remedy is to probe again, which renew() does (at most
/// max_renewals times) when a probe function is given.
class BroydenImageJacobian final : public ArmImageJacobian {
 public:
  using Probe = std::function<Eigen::MatrixXd(const Vector6& q)>;
  /// J0 from the probe moves (see probeJacobian); the first call's q and pixels start the secants.
  BroydenImageJacobian(Eigen::MatrixXd J0, BroydenOptions options, Probe probe = {}, int max_renewals = 5)
      : broyden_(std::move(J0), options), options_(options), probe_(std::move(probe)), max_renewals_(max_renewals) {}
  bool jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right, Eigen::MatrixXd& J) override;
  bool renew(const Vector6& q) override;

 private:
  BroydenJacobian broyden_;
  BroydenOptions options_;
  Probe probe_;
  int max_renewals_ = 0, renewals_ = 0;
  Eigen::VectorXd s_prev_, s_;
  Vector6 q_prev_;
  bool has_prev_ = false;
};

/// Stacks (u_i, v_i, u'_i, v'_i) per marker.
void stackFeatures(const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right, Eigen::VectorXd& s);

/// The simulated world of one closed loop: the true arm and rig, the markers, and the noise.
struct ArmWorld {
  ArmForward arm;
  StereoRig rig;
  std::vector<Eigen::Vector3d> markers;
  double sigma_px = 0.0;
  /// armByName(arm), its StereoRig::facingFlange, the markers and the noise. \throws for an unknown arm.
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

struct ServoSample {
  double t = 0;
  Vector6 q, dq;
  Eigen::Matrix2Xd left, right;  ///< noise-free marker pixels
  double error_px = 0;           ///< RMS over the markers of the measured 2D error, both cameras
  double condition = 0;          ///< of the Jacobian used
  bool limited = false;          ///< a joint limit scaled this period's command
};

struct LoopSettings {
  projective::ProjectiveServoOptions law;
  double dt = 0.02, max_time_s = 120.0;
  double stop_px = 0.05;  ///< converged when the measured RMS error falls below this
  double diverged_px = 1e4;     ///< stopped as diverged above this (or when a marker leaves a camera's front)
  double singular_condition = 1e3;
  /// Stalled: the error fell by less than 10 % over 3 time constants (3 / the smallest gain) while above stop_px.
  double stall_decrease = 0.1;
  JointLimits limits;
  /// Optional moving target: for t before its end, reference(t, s_ref, dq_ff) gives the image target
  /// (stacked as the features) and the joint feed-forward, and returns true; the loop servos on
  /// s - s_ref(t) and adds dq_ff. After it, the target is the goal images. Stalls are only looked for
  /// after the reference has ended.
  std::function<bool(double t, Eigen::VectorXd& s_ref, Eigen::VectorXd& dq_ff)> reference;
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

/// Runs one loop from q0 to the goal images, with `jac` as the controller's Jacobian.
ServoLoop closeArmLoop(const ArmWorld& world, ArmImageJacobian& jac, const LoopSettings& settings, const Vector6& q0,
                       const ArmGoal& goal, Random& rng);

/// Six probe moves of `step` rad, one joint at a time from q0 (and back), measured with the world's noise;
/// the initial Broyden Jacobian.
Eigen::MatrixXd probeJacobian(const ArmWorld& world, const Vector6& q0, double step, Random& rng);

}  // namespace uvs::sim
