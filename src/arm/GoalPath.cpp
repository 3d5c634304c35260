#include "uvs/arm/GoalPath.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace uvs::arm {

using common::Status;
using common::StatusCode;

namespace {

// The predicted markers' distances inside their images: left and right of each marker in turn.
void marginsInside(const Eigen::VectorXd& s, const camera::StereoRig& sizes, Eigen::VectorXd& d) {
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    const camera::PosedCamera& cam = i % 2 ? sizes.right : sizes.left;
    d(i) = std::min({s(2 * i), s(2 * i + 1), cam.width - s(2 * i), cam.height - s(2 * i + 1)});
  }
}

// Before moving: along the path, the model's predicted images keep every marker inside both images (the
// controller knows the image sizes, not the calibration) by margin_px, or by half its margin at the nearer
// end of the path when that is smaller.
Status checkPathInView(PlannedGoalPath& path, Eigen::Index markers, const camera::StereoRig& sizes,
                       const GoalPathOptions& o) {
  Eigen::VectorXd s(4 * markers), dq(6), d(2 * markers), d0(2 * markers), d1(2 * markers);
  const int n = o.samples;
  char b[260];
  auto sample = [&](int k, double& t) {
    t = path.duration() * k / n * (1 - 1e-12);
    return path.at(t, s, dq);
  };
  double t = 0.0;
  for (int k : {0, n}) {
    if (!sample(k, t)) {
      std::snprintf(b, sizeof b, "the model puts a marker behind a camera at t = %g s of the path", t);
      return Status::failure(StatusCode::declined, b);
    }
    marginsInside(s, sizes, k == 0 ? d0 : d1);
  }
  for (int k = 0; k <= n; ++k) {
    if (!sample(k, t)) {
      std::snprintf(b, sizeof b, "the model puts a marker behind a camera at t = %g s of the path", t);
      return Status::failure(StatusCode::declined, b);
    }
    marginsInside(s, sizes, d);
    for (Eigen::Index i = 0; i < d.size(); ++i) {
      const double required = std::max(0.0, std::min(o.margin_px, 0.5 * (k < n / 2 ? d0(i) : d1(i))));
      if (!(d(i) >= required)) {
        std::snprintf(b, sizeof b,
                      "the model predicts marker %d at (%.1f, %.1f) px in the %s image at t = %.2f s of the %.2f s "
                      "path, %.2f px inside its border (%.2f px needed)",
                      int(i / 2) + 1, s(2 * i), s(2 * i + 1), i % 2 ? "right" : "left", t, path.duration(), d(i),
                      required);
        return Status::failure(StatusCode::declined, b);
      }
    }
  }
  return Status::success();
}

}  // namespace

void GoalPathOptions::validate() const {
  if (!(max_joint_speed >= 0) || !std::isfinite(max_joint_speed))
    throw std::invalid_argument("GoalPathOptions::max_joint_speed: must be finite and >= 0");
  if (!(duration_s >= 0) || !std::isfinite(duration_s))
    throw std::invalid_argument("GoalPathOptions::duration_s: must be finite and >= 0");
  if (!(margin_px >= 0) || !std::isfinite(margin_px))
    throw std::invalid_argument("GoalPathOptions::margin_px: must be finite and >= 0");
  if (samples < 2) throw std::invalid_argument("GoalPathOptions::samples: must be >= 2");
  inverse.validate();
}

GoalPathPlan planGoalPath(const projective::ProjectiveModel& model, const Eigen::Matrix2Xd& goal_left,
                          const Eigen::Matrix2Xd& goal_right, const Vector6& q_start, const JointLimits& limits,
                          const camera::StereoRig& image_sizes, const GoalPathOptions& options) {
  options.validate();
  limits.validate();
  GoalPathPlan out;
  out.goal = projective::imageInverseKinematics(model, goal_left, goal_right, q_start, limits.min, limits.max,
                                                options.inverse);
  if (!out.goal.ok()) {
    out.status = out.goal.status;
    return out;
  }
  const Vector6 q_goal = out.goal.q;
  out.duration_s = plannedPathDuration(q_start, q_goal, options.max_joint_speed, options.duration_s);
  out.path.emplace(model, q_start, q_goal, out.duration_s);
  out.status = checkPathInView(*out.path, model.markers.cols(), image_sizes, options);
  return out;
}

}  // namespace uvs::arm
