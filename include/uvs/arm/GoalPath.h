#pragma once
/// \file GoalPath.h
/// The projective servo's planned goal path as one library call (Ruf et al. 1999, eq. 18 and 25, planned
/// instead of direct): from the goal images alone, the goal configuration by the projective model's image
/// inverse kinematics; a joint quintic from the start to it; and, before anything moves, the check that the
/// model's predicted marker images stay inside both cameras' images along the whole path.
///
/// \code
/// uvs::arm::GoalPathOptions options;
/// options.max_joint_speed = 0.5;
/// const uvs::arm::GoalPathPlan plan =
///     uvs::arm::planGoalPath(model, goal_left, goal_right, q_start, limits, image_sizes, options);
/// if (!plan.planned()) return refuse(plan.status.message);     // infeasible or declined: nothing moved
/// uvs::arm::ArmServoController controller(jac, settings, goal_left, goal_right, &*plan.path);
/// \endcode

#include <Eigen/Core>

#include <optional>

#include "uvs/arm/ArmInterfaces.h"
#include "uvs/arm/ArmServoController.h"
#include "uvs/camera/PinholeCamera.h"
#include "uvs/common/Status.h"
#include "uvs/projective/ProjectiveServo.h"

namespace uvs::arm {

struct GoalPathOptions {
  double max_joint_speed = 0.0;  ///< rad/s the path is timed for (0: none, 0.5 rad/s assumed); >= 0
  double duration_s = 0.0;       ///< requested duration (0: from the speed, plannedPathDuration); >= 0
  /// Every predicted marker stays this far inside both images (px), or half its margin at the nearer end of
  /// the path when that is smaller (a marker the set-up itself puts near a border; never less than inside).
  double margin_px = 5.0;
  int samples = 200;             ///< points of the path checked (>= 2)
  projective::ImageInverseOptions inverse;  ///< the goal configuration's search
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

struct GoalPathPlan {
  /// ok: a path to follow; infeasible: no configuration shows the goal images (the inverse's status);
  /// declined: the model predicts a marker behind a camera or outside an image along the path (named).
  common::Status status;
  projective::ImageInverseResult goal;  ///< the goal configuration estimated from the goal images
  double duration_s = 0.0;
  std::optional<PlannedGoalPath> path;  ///< the reference the controller follows (refers to the model)
  bool planned() const { return status.ok(); }
};

/// See the file comment. `model` must outlive the plan's path. \throws std::invalid_argument for sizes that
/// do not match the model, empty joint ranges or invalid options.
GoalPathPlan planGoalPath(const projective::ProjectiveModel& model, const Eigen::Matrix2Xd& goal_left,
                          const Eigen::Matrix2Xd& goal_right, const Vector6& q_start, const JointLimits& limits,
                          const camera::StereoRig& image_sizes, const GoalPathOptions& options = {});
GoalPathPlan planGoalPath(const projective::ProjectiveModel&&, const Eigen::Matrix2Xd&, const Eigen::Matrix2Xd&,
                          const Vector6&, const JointLimits&, const camera::StereoRig&,
                          const GoalPathOptions& = {}) = delete;

}  // namespace uvs::arm
