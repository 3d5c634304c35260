// A user's program: the main job of uvs (Shen, Chesi, Hung 2010) on a robot and a tracker that the program
// defines. Two measured images in, a certified plan or a decline out, then the planned image trajectory
// tracked by the unified IBVS controller.
//
// MyRobot stands for the driver of your cell: it implements uvs::servo::EyeInHandRobot (applyTwist, and
// odometry if it has it; a ViSP robot is wrapped by uvs::servo::VpRobotAdapter instead); here a free-flying
// camera integrated by the exponential map, whose odometry gives the distance it moved (the metric scale of
// the plan). MyTracker stands for your feature
// tracker: the pixels of the same points, in the same order, in every image (here the pips of five dice
// projected by a fisheye camera, xi = 1, with ±1 px of noise). The planner and the controller are given only
// an estimate of the camera's intrinsics, the two images, the robot's measured motion and the obstacle.
//
// Usage: plan_my_robot       exit 0 when the camera reached the goal image and kept clear of the obstacle;
//                            1 when the plan was declined or the goal not reached (the reason is printed).
#include <uvs/camera/UnifiedCamera.h>
#include <uvs/planning/TwoViewPlanner.h>
#include <uvs/servo/EyeInHandLoop.h>
#include <uvs/servo/IbvsController.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <vector>

namespace {

// Your robot: a camera on a six-axis cell, commanded by a twist in its own frame.
class MyRobot final : public uvs::servo::EyeInHandRobot {
 public:
  explicit MyRobot(const vpHomogeneousMatrix& wMc) : wMc_(wMc) {}
  void applyTwist(const uvs::common::Vector6d& v, double dt) override {
    const vpColVector twist({v(0), v(1), v(2), v(3), v(4), v(5)});
    wMc_ = wMc_ * vpExponentialMap::direct(twist, dt);  // a real driver sends v and returns
  }
  /// The camera's pose in the robot's world frame, from the robot's joint readings.
  std::optional<Eigen::Matrix4d> odometry() const override {
    Eigen::Matrix4d T;
    for (unsigned i = 0; i < 4; ++i)
      for (unsigned j = 0; j < 4; ++j) T(i, j) = wMc_[i][j];
    return T;
  }
  /// Moves to a pose (to take the goal image) and back, as a teach pendant would.
  void moveTo(const vpHomogeneousMatrix& wMc) { wMc_ = wMc; }
  const vpHomogeneousMatrix& pose() const { return wMc_; }
  Eigen::Vector3d centre() const { return {wMc_[0][3], wMc_[1][3], wMc_[2][3]}; }

 private:
  vpHomogeneousMatrix wMc_;
};

// Your tracker: the pixels of the target's points in the current image (uniform noise of ±1 px).
class MyTracker final : public uvs::servo::PointSource {
 public:
  MyTracker(const uvs::camera::UnifiedCamera& camera, std::vector<Eigen::Vector3d> points, const MyRobot& robot)
      : camera_(camera), points_(std::move(points)), robot_(robot) {}
  bool measure(uvs::servo::PointMeasurement& out) override {
    const vpHomogeneousMatrix cMw = robot_.pose().inverse();
    out.pixels.resize(2, static_cast<Eigen::Index>(points_.size()));
    out.lost.clear();
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const vpColVector X = cMw * vpColVector({points_[i].x(), points_[i].y(), points_[i].z(), 1.0});
      Eigen::Vector2d p;
      if (!camera_.project(Eigen::Vector3d(X[0], X[1], X[2]), p) || !camera_.isInsideImage(p))
        out.lost.push_back(static_cast<int>(i));  // not seen: the loop stops, naming the point
      out.pixels.col(static_cast<Eigen::Index>(i)) = p + Eigen::Vector2d(noise_(rng_), noise_(rng_));
    }
    return out.lost.empty();
  }

 private:
  uvs::camera::UnifiedCamera camera_;
  std::vector<Eigen::Vector3d> points_;
  const MyRobot& robot_;
  std::mt19937_64 rng_{7};
  std::uniform_real_distribution<double> noise_{-1.0, 1.0};
};

// The pips of five dice, about 0.4 m in front of the start camera (metres; your tracker does not need them,
// the program's simulated camera does).
std::vector<Eigen::Vector3d> dicePips() {
  return {{-0.1, 0.06, 0.335},        {0.0683, 0.056, 0.3213},    {0.0946, 0.084, 0.3117},
          {0.0032, -0.059, 0.4098},   {0.0139, -0.045, 0.4008},   {0.0247, -0.031, 0.3918},
          {-0.1087, -0.104, 0.4796},  {-0.0947, -0.104, 0.4554},  {-0.1087, -0.076, 0.4796},
          {-0.0947, -0.076, 0.4554},  {0.0729, -0.074, 0.4594},   {0.0778, -0.074, 0.4319},
          {0.0754, -0.06, 0.4457},    {0.0729, -0.046, 0.4594},   {0.0778, -0.046, 0.4319}};
}

}  // namespace

int main() {
  // The real camera (which only the simulated tracker uses) and your calibration of it (an estimate).
  const uvs::camera::UnifiedCamera real_camera(400, 400, 400, 300, 1.0, 800, 600);
  const uvs::camera::UnifiedCamera camera(412, 390, 405, 302, 1.0, 800, 600);
  const double dt = 0.02;
  const vpHomogeneousMatrix start;                                         // wMc at the start (the world frame c0)
  const vpHomogeneousMatrix goal(-0.22, 0.0, 0.60, 0.0, 2.1991, 0.0);     // wMc where the goal image was taught
  MyRobot robot(start);
  MyTracker tracker(real_camera, dicePips(), robot);

  // 1. Two measured images: teach the goal by showing (the robot goes there and back, measuring its motion).
  uvs::servo::PointMeasurement now, at_goal;
  if (!tracker.measure(now)) return 2;
  robot.moveTo(goal);
  if (!tracker.measure(at_goal)) return 2;
  const double baseline_m = robot.odometry()->topRightCorner<3, 1>().norm();  // the robot's odometry
  robot.moveTo(start);

  // 2. Plan or decline: an obstacle (a sphere of 6 cm safe radius) on the straight path, in the start camera's frame.
  uvs::planning::TwoViewPlanConstraints constraints;
  constraints.obstacles.push_back({Eigen::Vector3d(-0.11, 0.0, 0.30), 0.06});
  uvs::planning::TwoViewPlannerOptions options;
  options.pixel_sigma_px = 1.0 / std::sqrt(3.0);  // uniform ±1 px
  const uvs::planning::TwoViewPlan plan = uvs::planning::planFromImages(
      camera, now.pixels, at_goal.pixels, uvs::planning::ScaleSource::robotMotion(baseline_m, 0.01), constraints,
      options);
  if (!plan.planned()) {
    std::printf("plan_my_robot: %s: %s\n", uvs::common::toString(plan.status.code), plan.status.message.c_str());
    return 1;
  }
  std::printf("plan_my_robot: planned (degrees %d, %d; margin G = %.3f), certified under %zu hypotheses "
              "(%s; clearance %.3f m)\n",
              plan.plan.path.sigma(), plan.plan.path.tau(), plan.plan.certificate.G, plan.hypotheses.size(),
              plan.uncertainty.c_str(), plan.certificate.clearance);

  // 3. Track the planned image trajectory for 8 s, then regulate to the goal image.
  const uvs::planning::PlannedImageReference reference = plan.reference(8.0);
  uvs::servo::IbvsControllerOptions control;
  control.law.lambda = 5.0;
  control.convergence_px = 0.5 + 1.25 * std::sqrt(2.0 / 3.0);  // the measured error's floor under ±1 px noise
  control.dt = dt;  // the control period, given once: the loop runs at it
  uvs::servo::IbvsController controller(camera, reference, control);
  uvs::servo::EyeInHandLoopLimits limits;
  limits.max_time_s = 14.0;
  double clearance = std::numeric_limits<double>::infinity();
  const uvs::servo::EyeInHandLoopEnd end =
      uvs::servo::runEyeInHandLoop(robot, tracker, controller, limits, [&](const uvs::servo::EyeInHandPeriod&) {
        clearance = std::min(clearance, (robot.centre() - Eigen::Vector3d(-0.11, 0.0, 0.30)).norm() - 0.06);
      });
  const vpHomogeneousMatrix error = robot.pose().inverse() * goal;
  std::printf("plan_my_robot: %s after %d commands (%.2f s); image error %.3g px; %.1f mm from the goal; "
              "closest to the obstacle's safe sphere %.3f m\n",
              uvs::servo::toString(end.stop), end.iterations, end.t, controller.errorPx(),
              1000.0 * error.getTranslationVector().frobeniusNorm(), clearance);
  return end.stop == uvs::servo::LoopStop::converged && clearance > 0 ? 0 : 1;
}
