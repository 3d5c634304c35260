#pragma once
/// \file ServoLoop.h
/// One closed loop of `uvs projective servo`: a controller of uvs::arm wired to the simulated arm and its
/// stereo rig (uvs/sim/ArmWorld.h), with the truth it is scored against.

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "experiments/common/Config.h"
#include "experiments/projective/StereoImaging.h"
#include "uvs/arm/ArmServoController.h"
#include "uvs/sim/ArmWorld.h"

namespace uvs::experiments {

using Vector6 = Eigen::Matrix<double, 6, 1>;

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
  bool features_lost = false;   ///< the source reported a marker lost (left an image, went behind a camera, or hidden)
  /// The truth, read from the joints whatever the (faulty) source reported, the stop's braking included: the
  /// first time a marker's true pixel left a camera's image or went behind it, and the marker (0-based).
  std::optional<double> out_of_view_t;
  int out_of_view_marker = -1;
  int braking_periods = 0;      ///< zero-velocity periods after the loop until the drive was at rest, each checked
  bool left_joint_range = false;  ///< the truth: the arm went outside its joint ranges (a violation)
  bool rank_lost = false;       ///< stopped safely: the markers measured no longer determined the command
  /// With faults: what the loop met (FaultsConfig::toJson, and the counts of the source, plant and controller).
  nlohmann::json faults;
  std::string stop_reason;
  double final_error_left_px = 0, final_error_right_px = 0;
  std::optional<double> final_joint_error_rad;  ///< absent for a goal given as a pose
  double final_tool_error_m = 0, final_tool_error_deg = 0;
  double fitted_rate = 0;       ///< -d log(error)/dt fitted on the decay between 50 % and 1 % of the start, 1/s
  double max_path_deviation_px = 0;  ///< of the noise-free marker images from their straight start-goal segments
  int joint_limit_events = 0;   ///< periods whose command a joint limit scaled
  int singular_events = 0;      ///< periods with cond(J) above the settings' threshold or a rank-deficient J
  double max_condition = 0;
  int renewals = 0;             ///< Jacobians renewed after a stall (Broyden: probe rounds after the first)
  std::vector<ServoSample> samples;
  StereoImagingOutcome imaging; ///< used = false for geometric loops
};

/// A loop measured on rendered images (StereoImaging): the scenario's measurement, the seed of its frames'
/// noise, the flange poses that size the dots (start, goal), and where the recorded loop streams its media.
struct ArmImaging {
  const MeasurementConfig* config = nullptr;
  std::uint64_t seed = 0;
  std::vector<Eigen::Matrix4d> views;
  std::array<std::filesystem::path, 2> videos, frames;  ///< empty: not recorded
  Eigen::Matrix2Xd desired_left, desired_right;         ///< drawn on the frames (real pixels)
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
/// moving reference) on the simulated arm, and scores it against the truth. With `imaging` the rig measures
/// on rendered images (the world's pixel noise is then not added: the images have their own).
/// With `faults` (any()), the measurement goes through a FaultyStereoSource and the arm is a FaultyArm, both
/// drawn from fault_seed; the settings are the controller's (sim::configureForFaults).
ServoLoop closeArmLoop(const sim::ArmWorld& world, arm::ArmImageJacobian& jac, const arm::ArmServoSettings& settings,
                       const Vector6& q0, const ArmGoal& goal, sim::Random& rng, arm::ArmReference* reference = nullptr,
                       const ArmImaging* imaging = nullptr, const FaultsConfig* faults = nullptr,
                       std::uint64_t fault_seed = 0);


}  // namespace uvs::experiments
