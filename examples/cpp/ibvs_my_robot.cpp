// A user's program: the unified IBVS controller of uvs driving a robot that the program defines.
//
// MyRobot stands for the driver of your cell: it implements the one method of uvs::servo::EyeInHandRobot,
// applyTwist (a ViSP robot, vpRobotViper850 or a vpRobotTemplate subclass, is wrapped by
// uvs::servo::VpRobotAdapter instead); here it is a free-flying camera integrated by the exponential map.
// MyTracker stands for your feature tracker: it returns the pixels of the points in a fixed order (here, their
// projection by a fisheye camera, xi = 1). Nothing else is needed: the controller sees pixels and returns a
// camera twist (v, w) in the camera frame, which the loop applies for one period (the controller's dt).
//
// Usage: ibvs_my_robot            exit 0 when the camera reached the desired image.
#include <uvs/camera/UnifiedCamera.h>
#include <uvs/servo/EyeInHandLoop.h>
#include <uvs/servo/IbvsController.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include <cstdio>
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
  const vpHomogeneousMatrix& pose() const { return wMc_; }

 private:
  vpHomogeneousMatrix wMc_;
};

// Your tracker: the pixels of the target's points in the current image.
class MyTracker final : public uvs::servo::PointSource {
 public:
  MyTracker(const uvs::camera::UnifiedCamera& camera, std::vector<Eigen::Vector3d> points, const MyRobot& robot)
      : camera_(camera), points_(std::move(points)), robot_(robot) {}
  bool measure(uvs::servo::PointMeasurement& out) override {
    const vpHomogeneousMatrix cMw = robot_.pose().inverse();
    out.pixels.resize(2, static_cast<Eigen::Index>(points_.size()));
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const vpColVector X = cMw * vpColVector({points_[i].x(), points_[i].y(), points_[i].z(), 1.0});
      Eigen::Vector2d p;
      if (!camera_.project(Eigen::Vector3d(X[0], X[1], X[2]), p) || !camera_.isInsideImage(p))
        out.lost.push_back(static_cast<int>(i));  // not seen: the loop stops, naming the point
      out.pixels.col(static_cast<Eigen::Index>(i)) = p;
    }
    return out.lost.empty();
  }

 private:
  const uvs::camera::UnifiedCamera& camera_;
  std::vector<Eigen::Vector3d> points_;
  const MyRobot& robot_;
};

}  // namespace

int main() {
  // Your camera's calibration (unified model: px, py, u0, v0, xi, image size).
  const uvs::camera::UnifiedCamera camera(400, 400, 400, 300, 1.0, 800, 600);
  const std::vector<Eigen::Vector3d> target = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}};

  // Teach by showing: the desired image, and the ranges |X| at the desired pose (an estimate is enough).
  MyRobot at_goal(vpHomogeneousMatrix(0, 0, -0.5, 0, 0, 0));
  MyTracker show(camera, target, at_goal);
  uvs::servo::PointMeasurement desired;
  if (!show.measure(desired)) return 2;
  const uvs::servo::FixedImageReference reference(camera, desired.pixels, Eigen::VectorXd::Constant(4, 0.51));

  uvs::servo::IbvsControllerOptions options;
  options.law.lambda = 0.8;             // 1/s
  options.law.max_linear_speed = 0.1;   // m/s: the whole twist is scaled down above it
  options.convergence_px = 0.05;
  options.dt = 0.04;                    // the control period (s): the loop runs at it
  uvs::servo::IbvsController controller(camera, reference, options);

  MyRobot robot(vpHomogeneousMatrix(0.08, -0.05, -0.7, 0.15, -0.2, 0.5));
  MyTracker tracker(camera, target, robot);
  uvs::servo::EyeInHandLoopLimits limits;
  limits.max_time_s = 60;
  const uvs::servo::EyeInHandLoopEnd end = uvs::servo::runEyeInHandLoop(robot, tracker, controller, limits);
  std::printf("ibvs_my_robot: %s after %d commands (%.2f s); image error %.3g px; camera at z = %.4f m\n",
              uvs::servo::toString(end.stop), end.iterations, end.t, controller.errorPx(), robot.pose()[2][3]);
  return end.stop == uvs::servo::LoopStop::converged ? 0 : 1;
}
