#pragma once
/// \file ArmInterfaces.h
/// The two seams of an eye-to-hand arm servo, in the form a real cell can implement:
/// - Plant: a JointVelocityArm reads its joints and takes a joint-velocity command held for one period
///   (a simulated arm integrates it; a real arm's driver sends it, e.g. vpRobotViper850::setVelocity in
///   vpRobot::JOINT_STATE).
/// - Measurement: a StereoPointSource gives the pixels of the flange's markers in both cameras of the rig
///   at the current instant (geometric projection in simulation; a detector on the two cameras' frames).
///   A real source also paces the loop: measure() returns when both frames have been processed.
///   A source that timestamps its frames, or finds only some markers, gives a StereoMeasurement instead
///   (measureFrame): the frame's age and the markers it lacks, which the controller then handles
///   (ArmServoSettings: delay compensation from the joint readings, robust weighting, the rest of the markers).
/// Units: joints in rad, joint velocities in rad/s, pixels.

#include <Eigen/Core>

#include <functional>
#include <limits>
#include <vector>

namespace uvs::arm {

using Vector6 = Eigen::Matrix<double, 6, 1>;

/// World pose of the flange (4x4, wMf) at a configuration: the forward kinematics a metric
/// controller believes.
using ArmForward = std::function<Eigen::Matrix4d(const Vector6&)>;

/// Joint ranges (rad); the default is none (every joint unbounded).
struct JointLimits {
  Vector6 min = Vector6::Constant(-std::numeric_limits<double>::infinity());
  Vector6 max = Vector6::Constant(std::numeric_limits<double>::infinity());
  bool contains(const Vector6& q) const { return (q.array() >= min.array()).all() && (q.array() <= max.array()).all(); }
  /// \throws std::invalid_argument naming the joint whose range is empty or NaN.
  void validate() const;
};

class JointVelocityArm {
 public:
  virtual ~JointVelocityArm() = default;
  /// The joint reading now (rad).
  virtual Vector6 joints() = 0;
  /// Commands joint velocities (rad/s), held until the next command.
  virtual void setJointVelocity(const Vector6& dq) = 0;
};

/// One stereo frame as a controller receives it.
struct StereoMeasurement {
  Eigen::Matrix2Xd left, right;  ///< 2 x m, the model's marker order; NaN columns where a marker was not measured
  /// 0-based markers not measured in each image (hidden, not detected): not used, whatever their columns hold.
  std::vector<int> lost_left, lost_right;
  /// Control periods between the instant both images were taken and now: the latency (exposure, transfer,
  /// processing), plus the periods since when frames were dropped. 0 for a source that measures when asked.
  int age_periods = 0;
  bool fresh = true;  ///< false: no new frame came this period (the last one again, its age counted on)
};

class StereoPointSource {
 public:
  virtual ~StereoPointSource() = default;
  /// Pixels of the markers now, 2 x m in the left and right images, in the model's marker order. False when
  /// a marker could not be measured (behind a camera, outside an image, not detected).
  virtual bool measure(Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right) = 0;
  /// The frame with its age and the markers it lacks. False when the frame cannot be used at all (the loop
  /// then stops as features_lost). The default is measure() at age 0, every marker or none.
  virtual bool measureFrame(StereoMeasurement& out) {
    out.lost_left.clear();
    out.lost_right.clear();
    out.age_periods = 0;
    out.fresh = true;
    return measure(out.left, out.right);
  }
};

}  // namespace uvs::arm
