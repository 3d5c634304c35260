#pragma once
/// \file ServoScenario.h
/// `uvs projective servo`: the simulated arm integrates the commanded joint
/// velocities at a fixed period, the stereo rig observes the markers with
/// noise, and the controller sees only the images, the joint readings and the
/// calibrated projective model. The goal is given only by images
/// (teach-by-showing: the markers measured once, with the same noise, at the
/// goal configuration). One loop per gain, an optional adaptive-gain loop, and
/// the baselines at one gain in the same run (see ArmServo.h): classical IBVS
/// with a miscalibrated metric model (also swept over miscalibration levels)
/// and the model-free Broyden servo.
///
/// goal_path planned (the projective loops only; the baselines stay direct): the goal configuration is
/// estimated from the goal images by the model's inverse kinematics (imageInverseKinematics, from the
/// start reading), the joints follow a quintic from the start to it in path_duration_s (0: from the
/// speed limit), and the loop tracks the model's predicted images along it with joint feed-forward,
/// then regulates to the goal images. It avoids the local minima of the direct law for large motions.
///
/// Convergence: the measured RMS image error falls below convergence_px + 2 sigma_px
/// (2 sigma: the floor of the measured error at the goal, where both the
/// current and the recorded goal images carry noise of sigma per coordinate).
///
/// Schema (JSON or YAML, every key optional):
/// \code
/// name, description: string     seed: integer >= 0
/// arm: puma560 | viper850        markers: [[x, y, z], ...]   (flange frame, m; as for calibrate)
/// start_deg, goal_deg: [6 numbers]
/// goal_pose: {translation_m: [3], rotation_deg: [3]}   instead of goal_deg: the flange displaced from its
///            start pose (in the start flange frame; rotation vector theta u), the goal images reprojected
///            from it (a goal from CAD data); there is then no goal configuration and no joint error
/// joint_limits_deg: {min: [6], max: [6]}        (default: the arm's mechanical ranges)
/// gains: [numbers]                               one closed loop per gain (1/s)
/// adaptive_gain: {enabled, at_zero, at_infinity, slope_at_zero}   one more loop (vpAdaptiveGain's lambda(|e|∞))
/// control: {dt, max_time_s, convergence_px, max_joint_speed, damping, limit_avoidance, singular_condition,
///           goal_path: direct | planned, path_duration_s, joint_limits: clamp | scale}
/// noise: {sigma_px}            (geometric: the pixel noise; on images: the detection noise the stop allows for)
/// measurement: {source: geometric | images, ...}   (experiments/common/Imaging.h; dots only): images render
///            the markers as dots seen by both cameras (StereoImaging.h); every loop then runs on images
/// baselines: {gain,
///             metric_ibvs: {enabled, intrinsics_error, link_length_error, rig_rotation_error_deg,
///                           rig_translation_error_m, sweep: [levels]},
///             broyden: {enabled, probe_step_deg, min_step_deg, weight}}
/// study: {spread_deg, reach_tolerance_mm, reach_tolerance_deg}   `uvs projective study` only (ServoStudy.h)
/// faults: {latency_periods, drop_rate, outlier_rate, outlier_px: [min, max], swap_rate,
///          occlusion: [{feature (marker, 1-based), from_s, to_s}], actuation_delay_periods,
///          max_acceleration (rad/s², every joint's drive), max_joint_speed (rad/s, every joint's drive),
///          compensation}   docs/faults.md: every loop of the run meets them (the study adds the variants
///          without them and without compensation)
/// \endcode

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "experiments/common/Config.h"
#include "experiments/common/Imaging.h"
#include "uvs/io/ScenarioReader.h"
#include "uvs/projective/ProjectiveServo.h"
#include "uvs/sim/ArmWorld.h"

namespace uvs::experiments {

using Vector6 = Eigen::Matrix<double, 6, 1>;

struct ProjectiveServoScenario {
  std::string name = "ruf-martin-lamiroy-horaud-1999-servo";
  std::string description =
      "Joint-velocity servoing of the PUMA 560 from an uncalibrated stereo rig with the calibrated projective "
      "model: a 6-dof alignment of the tool given only by the markers' images at the goal.";
  std::uint64_t seed = 1;
  sim::ArmKind arm = sim::ArmKind::puma560;
  std::vector<Eigen::Vector3d> markers = sim::plateMarkers();
  /// A 0.36 m, 37 deg alignment of the tool (degrees: start 17 -29 23 34 -23 29, goal -15 -10 40 50 -65 30).
  Vector6 start = (Vector6() << 17, -29, 23, 34, -23, 29).finished() * (EIGEN_PI / 180);
  Vector6 goal = (Vector6() << -15, -10, 40, 50, -65, 30).finished() * (EIGEN_PI / 180);
  std::optional<Vector6> goal_pose;         ///< (t, theta u) in the start flange frame, m and rad; replaces goal
  std::optional<sim::JointLimits> joint_limits;  ///< unset: sim::jointLimitsOf(arm)
  std::vector<double> gains = {0.1, 0.25, 0.5, 1.0};
  bool adaptive = true;
  double adaptive_at_zero = 2.0, adaptive_at_infinity = 0.25, adaptive_slope = 0.2;
  double dt = 0.02, max_time_s = 120.0, convergence_px = 0.05, max_joint_speed = 1.0, damping = 0.0;
  double limit_avoidance = 0.0, singular_condition = 1e3;
  enum class GoalPath { direct, planned } goal_path = GoalPath::direct;
  projective::ProjectiveServoOptions::JointLimitMode joint_limit_mode =
      projective::ProjectiveServoOptions::JointLimitMode::clamp;
  double path_duration_s = 0.0;
  double sigma_px = 0.1;
  MeasurementConfig measurement;
  double baseline_gain = 0.5;
  bool metric_baseline = true;
  sim::Miscalibration miscalibration;
  std::vector<double> sweep = {0.5, 1, 2, 4, 8};
  bool broyden_baseline = true;
  double probe_step = 1.0 * EIGEN_PI / 180, broyden_min_step = 1.0 * EIGEN_PI / 180, broyden_weight = 1.0;
  /// `uvs projective study`: start = start ± spread/2 per joint, goal = start ± spread per joint; a converged
  /// loop reached the goal when the true tool error is within the tolerances.
  /// The arm's form (joints): the drives' limits are per joint.
  FaultsConfig faults = [] {
    FaultsConfig f;
    f.joints = true;
    return f;
  }();
  struct StudyRanges {
    double spread = 40.0 * EIGEN_PI / 180;  ///< rad, in (0, pi]
    double reach_tolerance_m = 0.005, reach_tolerance_deg = 2.0;
  } study;

  sim::JointLimits limits() const { return joint_limits ? *joint_limits : sim::jointLimitsOf(arm); }
  /// \throws InputError naming the file, key and problem (also a start or goal outside the joint limits).
  static ProjectiveServoScenario fromJson(const nlohmann::json& doc, const std::string& source);
  nlohmann::json toJson() const;
};

const char* toString(ProjectiveServoScenario::GoalPath path);  ///< "direct", "planned"

}  // namespace uvs::experiments
