#pragma once
/// \file VpRobotAdapter.h
/// Any ViSP robot as the plant of an eye-in-hand loop (EyeInHandLoop.h): a vpSimulatorCamera, a
/// vpRobotViper850 or vpRobotAfma6, a user's vpRobotTemplate subclass.

#include <optional>

#include "uvs/servo/EyeInHandLoop.h"

class vpRobot;

namespace uvs::servo {

/// Wraps a vpRobot (not owned; it must outlive the adapter). The robot is put in velocity control at
/// construction; applyTwist sends the twist in vpRobot::CAMERA_FRAME with setVelocity (the robot's own
/// timing: a simulator integrates over its sampling time, which its owner sets to the loop's period).
/// Odometry: the camera pose wMc of a vpSimulatorCamera (its getPosition in the reference frame); none for
/// other robots, whose end-effector pose needs their hand-eye calibration.
class VpRobotAdapter final : public EyeInHandRobot {
 public:
  explicit VpRobotAdapter(vpRobot& robot);
  void applyTwist(const common::Vector6d& v, double dt) override;
  std::optional<Eigen::Matrix4d> odometry() const override;
  vpRobot& robot() const { return robot_; }

 private:
  vpRobot& robot_;
};

}  // namespace uvs::servo
