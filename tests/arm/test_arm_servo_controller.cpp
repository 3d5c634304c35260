// uvs::arm::ArmServoController and runArmLoop on plants written here: the exponential decay of the error
// with an exact Jacobian, the stall of a wrong one, the features-lost stop, and the planned goal path's
// reference (the model's predicted images along the joint quintic, its feed-forward the quintic's derivative).
#include "uvs/arm/ArmServoController.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../projective/ServoBench.h"
#include "LinearArm.h"
#include "uvs/projective/ProjectiveKinematics.h"

namespace {

using uvs::arm::Vector6;

// A "camera pair" whose stacked features are linear in the joints (2 markers x 2 cameras).
struct LinearWorld : uvs::test::LinearWorld {
  LinearWorld() : uvs::test::LinearWorld(2, 3) {}
};
using uvs::test::FixedJacobian;

class Arm final : public uvs::arm::JointVelocityArm {
 public:
  Arm(Vector6 q, double dt) : q_(std::move(q)), dt_(dt) {}
  Vector6 joints() override { return q_; }
  void setJointVelocity(const Vector6& dq) override {
    q_ += dq * dt_;
    last_ = dq;
  }
  Vector6 q_, last_ = Vector6::Constant(1.0);
  double dt_;
};

class Source final : public uvs::arm::StereoPointSource {
 public:
  Source(const LinearWorld& w, Arm& arm) : w_(w), arm_(arm) {}
  bool measure(Eigen::Matrix2Xd& l, Eigen::Matrix2Xd& r) override {
    w_.pixels(arm_.q_, l, r);
    return ++calls_ <= fail_after_;
  }
  int fail_after_ = 1 << 30, calls_ = 0;

 private:
  const LinearWorld& w_;
  Arm& arm_;
};

uvs::arm::ArmServoSettings settings(double gain) {
  uvs::arm::ArmServoSettings st;
  st.law.lambda = gain;
  st.dt = 0.02;
  st.max_time_s = 60;
  st.stop_px = 1e-3;
  st.limits.min = Vector6::Constant(-10);
  st.limits.max = Vector6::Constant(10);
  return st;
}

TEST(ArmServoController, ExactJacobianDecaysTheErrorByOneMinusGainDtPerPeriod) {
  const LinearWorld w;
  const Vector6 q_goal = (Vector6() << 0.1, -0.2, 0.15, 0.3, -0.1, 0.05).finished();
  Eigen::Matrix2Xd gl, gr;
  w.pixels(q_goal, gl, gr);
  FixedJacobian jac(w.A);
  const uvs::arm::ArmServoSettings st = settings(2.0);
  uvs::arm::ArmServoController controller(jac, st, gl, gr);
  Arm arm(Vector6::Zero(), st.dt);
  Source source(w, arm);
  std::vector<double> errors;
  const uvs::arm::ArmLoopEnd end = uvs::arm::runArmLoop(arm, source, controller, [&](const uvs::arm::ArmPeriod& p) {
    errors.push_back(p.step.error_px);
  });
  ASSERT_EQ(end.status.stop, uvs::servo::Stop::converged) << end.status.message;
  for (std::size_t k = 1; k < errors.size(); ++k) EXPECT_NEAR(errors[k] / errors[k - 1], 1.0 - 2.0 * st.dt, 1e-9) << k;
  EXPECT_LT((arm.q_ - q_goal).norm(), 1e-5);
  EXPECT_EQ(arm.last_, Vector6::Zero());  // stopped with zero velocities
  EXPECT_EQ(end.periods, static_cast<int>(errors.size()));
}

TEST(ArmServoController, AWrongJacobianStallsAndSaysSo) {
  const LinearWorld w;
  const Vector6 q_goal = (Vector6() << 0.1, -0.2, 0.15, 0.3, -0.1, 0.05).finished();
  Eigen::Matrix2Xd gl, gr;
  w.pixels(q_goal, gl, gr);
  Eigen::MatrixXd wrong = w.A;
  wrong.col(0).setZero();  // the controller cannot see joint 1: the error along it never decreases
  FixedJacobian jac(wrong);
  const uvs::arm::ArmServoSettings st = settings(1.0);
  uvs::arm::ArmServoController controller(jac, st, gl, gr);
  Arm arm(Vector6::Zero(), st.dt);
  Source source(w, arm);
  const uvs::arm::ArmLoopEnd end = uvs::arm::runArmLoop(arm, source, controller);
  EXPECT_EQ(end.status.stop, uvs::servo::Stop::stalled) << end.status.message;
  EXPECT_NE(end.status.message.find("local minimum"), std::string::npos) << end.status.message;
  EXPECT_LT(end.periods * st.dt, 10.0);  // found within a few time constants, not at the time limit
}

TEST(ArmServoController, AFailedMeasurementStopsAsFeaturesLost) {
  const LinearWorld w;
  Eigen::Matrix2Xd gl, gr;
  w.pixels(Vector6::Constant(0.1), gl, gr);
  FixedJacobian jac(w.A);
  const uvs::arm::ArmServoSettings st = settings(1.0);
  uvs::arm::ArmServoController controller(jac, st, gl, gr);
  Arm arm(Vector6::Zero(), st.dt);
  Source source(w, arm);
  source.fail_after_ = 7;
  const uvs::arm::ArmLoopEnd end = uvs::arm::runArmLoop(arm, source, controller);
  EXPECT_EQ(end.status.stop, uvs::servo::Stop::features_lost);
  EXPECT_EQ(end.periods, 8);
}

TEST(PlannedGoalPath, FollowsTheModelsImagesAlongTheQuinticWithItsDerivativeAsFeedForward) {
  const auto& b = uvs::test::bench();
  const Vector6 q0 = (Vector6() << 0.1, -0.5, 0.6, 0.2, 0.4, 0.3).finished();
  const Vector6 q1 = (Vector6() << -0.2, -0.3, 0.8, 0.5, 0.1, 0.2).finished();
  const double T = 3.0;
  uvs::arm::PlannedGoalPath path(b.model, q0, q1, T);
  const Eigen::Index m = b.model.markers.cols();
  Eigen::VectorXd s(4 * m), s_p(4 * m), s_m(4 * m), ff(6), ff_p(6), ff_m(6);
  auto quintic = [&](double t) {
    const double u = t / T;
    return Vector6(q0 + u * u * u * (10 - 15 * u + 6 * u * u) * (q1 - q0));
  };
  for (double t : {0.4, 1.5, 2.7}) {
    ASSERT_TRUE(path.at(t, s, ff));
    // The target is the model's prediction at the quintic's configuration.
    uvs::projective::ProjectiveData ws(b.model);
    uvs::projective::forwardKinematics(b.model, ws, Eigen::VectorXd(quintic(t)));
    for (Eigen::Index k = 0; k < m; ++k) {
      Eigen::Vector2d l, r;
      ASSERT_TRUE(uvs::projective::predictMarker(b.model, ws, static_cast<int>(k), l, r));
      EXPECT_LT((s.segment<2>(4 * k) - l).norm(), 1e-9);
      EXPECT_LT((s.segment<2>(4 * k + 2) - r).norm(), 1e-9);
    }
    // The feed-forward is dq/dt of the quintic (central differences).
    const double h = 1e-5;
    const Vector6 fd = (quintic(t + h) - quintic(t - h)) / (2 * h);
    EXPECT_LT((Vector6(ff) - fd).norm(), 1e-7 * (1 + fd.norm())) << t;
  }
  EXPECT_FALSE(path.at(T, s, ff));  // the reference has ended: the goal images take over
  EXPECT_THROW(uvs::arm::PlannedGoalPath(b.model, q0, q1, 0.0), std::invalid_argument);
}

TEST(PlannedGoalPath, DurationFollowsTheSpeedLimitOrTheRequest) {
  const Vector6 q0 = Vector6::Zero(), q1 = (Vector6() << 0, 0, 1.2, 0, 0, 0).finished();
  // The quintic's peak speed is 1.875 |dq|/T; it is held at half the limit.
  EXPECT_DOUBLE_EQ(uvs::arm::plannedPathDuration(q0, q1, 1.0, 0.0), 1.875 * 1.2 / 0.5);
  EXPECT_DOUBLE_EQ(uvs::arm::plannedPathDuration(q0, q0, 1.0, 0.0), 2.0);
  EXPECT_DOUBLE_EQ(uvs::arm::plannedPathDuration(q0, q1, 1.0, 7.5), 7.5);
}

}  // namespace
