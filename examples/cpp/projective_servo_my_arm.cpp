// A user's program: the projective servo of uvs driving an arm that the program defines, with the
// projective model calibrated by `uvs projective calibrate` (model.json) and no metric calibration at all.
//
// MyArm stands for your arm's driver: it reads the joints and takes joint velocities held for one period.
// MyStereoTracker stands for your two cameras and marker detector: it returns the markers' pixels in both
// images, in the model's marker order. Here both are played by a simulated PUMA 560 and its stereo rig
// (uvs/sim/ArmSimulation.h), the arm and rig that `uvs projective calibrate` calibrates by default.
//
// Usage: projective_servo_my_arm model.json       exit 0 when the goal images are reached.
#include <uvs/arm/ArmServoController.h>
#include <uvs/arm/ImageJacobians.h>
#include <uvs/common/Error.h>
#include <uvs/io/ProjectiveModelFile.h>
#include <uvs/sim/ArmSimulation.h>

#include <cstdio>
#include <exception>

namespace {

using uvs::arm::Vector6;

// Your arm: here the simulated PUMA 560 integrating the commanded velocities.
class MyArm final : public uvs::arm::JointVelocityArm {
 public:
  MyArm(const Vector6& q0, double dt) : q_(q0), dt_(dt) {}
  Vector6 joints() override { return q_; }
  void setJointVelocity(const Vector6& dq) override { q_ += dq * dt_; }  // a real driver sends dq and returns

 private:
  Vector6 q_;
  double dt_;
};

// Your cameras and detector: the markers' pixels in the left and right images.
class MyStereoTracker final : public uvs::arm::StereoPointSource {
 public:
  explicit MyStereoTracker(uvs::arm::JointVelocityArm& arm) : arm_(arm), rig_(uvs::sim::rigFacingFlange(forward_)) {}
  bool measure(Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right) override {
    bool seen = false;
    {  // the noise-free pixels
      const auto pixels = uvs::sim::markerPixels(forward_, rig_, markers_, arm_.joints());
      left = pixels.left;
      right = pixels.right;
      seen = pixels.in_front;
    }
    for (Eigen::Index i = 0; seen && i < left.cols(); ++i)
      seen = rig_.left.inImage(left.col(i)) && rig_.right.inImage(right.col(i));
    return seen;  // false: a marker is not seen, the loop stops
  }

 private:
  uvs::arm::JointVelocityArm& arm_;
  uvs::arm::ArmForward forward_ = uvs::sim::forwardOf(uvs::sim::DhArm::puma560());
  std::vector<Eigen::Vector3d> markers_ = uvs::sim::plateMarkers();
  uvs::camera::StereoRig rig_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: projective_servo_my_arm model.json\n");
    return 2;
  }
  try {
    const uvs::projective::ProjectiveModel model = uvs::io::loadProjectiveModel(argv[1]);
    constexpr double kDeg = EIGEN_PI / 180;
    const Vector6 start = (Vector6() << 17, -29, 23, 34, -23, 29).finished() * kDeg;
    const Vector6 goal = (Vector6() << -15, -10, 40, 50, -65, 30).finished() * kDeg;

    // Teach by showing: move the arm to the goal once and record both images.
    MyArm at_goal(goal, 0.02);
    MyStereoTracker show(at_goal);
    Eigen::Matrix2Xd goal_left, goal_right;
    if (!show.measure(goal_left, goal_right)) throw uvs::common::InputError("the markers are not seen at the goal");

    uvs::arm::ArmServoSettings settings;
    settings.dt = 0.02;
    settings.max_time_s = 60;
    settings.stop_px = 0.05;
    settings.law.lambda = 1.0;          // 1/s
    settings.law.max_joint_speed = 1.0; // rad/s
    settings.limits.min = Vector6::Constant(-3.0);
    settings.limits.max = Vector6::Constant(3.0);
    uvs::arm::ProjectiveImageJacobian jacobian(model);
    uvs::arm::ArmServoController controller(jacobian, settings, goal_left, goal_right);

    MyArm arm(start, settings.dt);
    MyStereoTracker tracker(arm);
    double error = 0;
    const uvs::arm::ArmLoopEnd end = uvs::arm::runArmLoop(  // at the controller's period, settings.dt
        arm, tracker, controller, [&](const uvs::arm::ArmPeriod& p) { error = p.step.error_px; });
    std::printf("projective_servo_my_arm: %s after %d periods (%.2f s); image error %.3g px; joint error %.3g rad\n",
                end.status.message.c_str(), end.periods, (end.periods - 1) * settings.dt, error, (arm.joints() - goal).norm());
    return end.status.stop == uvs::servo::Stop::converged ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "projective_servo_my_arm: %s\n", e.what());
    return 2;
  }
}
