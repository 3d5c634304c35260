#pragma once
/// \file ArmInterfaces.h
/// The two seams of an eye-to-hand arm servo, in the form a real cell can implement:
/// - Plant: a JointVelocityArm reads its joints and takes a joint-velocity command held for one period
///   (a simulated arm integrates it; a real arm's driver sends it, e.g. vpRobotViper850::setVelocity in
///   vpRobot::JOINT_STATE).
/// - Measurement: a StereoPointSource gives the pixels of the flange's markers in both cameras of the rig
///   at the current instant (geometric projection in simulation; a detector on the two cameras' frames).
///   A real source also paces the loop: measure() returns when both frames have been processed.
/// Units: joints in rad, joint velocities in rad/s, pixels.

#include <Eigen/Core>

#include <limits>

#include <functional>

namespace uvs::arm {

using Vector6 = Eigen::Matrix<double, 6, 1>;

/// World pose of the flange (4x4, wMf) at a configuration: the forward kinematics a metric
/// controller believes.
using ArmForward = std::function<Eigen::Matrix4d(const Vector6&)>;

/// Joint ranges (rad).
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

class StereoPointSource {
 public:
  virtual ~StereoPointSource() = default;
  /// Pixels of the markers now, 2 x m in the left and right images, in the model's marker order. False when
  /// a marker could not be measured (behind a camera, outside an image, not detected).
  virtual bool measure(Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right) = 0;
};

}  // namespace uvs::arm
