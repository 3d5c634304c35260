// The arm servo's fault handling (ArmServoSettings: delay compensation, robust weighting, the rest of the
// markers, the drives' limits) against plants and sources whose faults are known: every check compares with
// a twin that is told the truth, or with the undelayed loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "uvs/arm/ArmServoController.h"
#include "LinearArm.h"
#include "uvs/sim/Faults.h"

namespace {

using uvs::arm::ArmServoController;
using uvs::arm::ArmServoSettings;
using uvs::servo::Stop;
using uvs::arm::StereoMeasurement;
using uvs::arm::Vector6;

constexpr int kMarkers = 3;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// Stacked features linear in the joints: 3 markers x 2 cameras, 12 rows.
struct LinearWorld : uvs::test::LinearWorld {
  LinearWorld() : uvs::test::LinearWorld(kMarkers, 5) {}
  StereoMeasurement frame(const Vector6& q) const {
    StereoMeasurement f;
    pixels(q, f.left, f.right);
    return f;
  }
  double error(const Vector6& q, const Vector6& q_goal) const { return (A * (q - q_goal)).norm(); }
};
using uvs::test::FixedJacobian;

// The arm's drive: its delay and acceleration limit (rad/s², 0: none).
uvs::sim::ActuationFaults drive(int delay_periods, double max_joint_acceleration) {
  uvs::sim::ActuationFaults f;
  f.delay_periods = delay_periods;
  f.max_joint_acceleration = max_joint_acceleration;
  return f;
}

// Measures the linear world at the arm's joints now.
class Source final : public uvs::arm::StereoPointSource {
 public:
  Source(const LinearWorld& w, uvs::arm::JointVelocityArm& arm) : w_(w), arm_(arm) {}
  bool measure(Eigen::Matrix2Xd& l, Eigen::Matrix2Xd& r) override {
    w_.pixels(arm_.joints(), l, r);
    return true;
  }

 private:
  const LinearWorld& w_;
  uvs::arm::JointVelocityArm& arm_;
};

const Vector6 kGoal = (Vector6() << 0.1, -0.2, 0.15, 0.3, -0.1, 0.05).finished();

ArmServoSettings settings(double gain) {
  ArmServoSettings st;
  st.law.lambda = gain;
  st.dt = 0.02;
  st.max_time_s = 30;
  st.stop_px = 1e-6;
  st.limits.min = Vector6::Constant(-10);
  st.limits.max = Vector6::Constant(10);
  return st;
}

struct Goal {
  Eigen::Matrix2Xd left, right;
  explicit Goal(const LinearWorld& w, const Vector6& q = kGoal) { w.pixels(q, left, right); }
};

// The true error of every period of a loop through the given faults (latency, actuation delay).
std::vector<double> trueErrors(const LinearWorld& w, const ArmServoSettings& st, int latency, int delay) {
  const Goal goal(w);
  FixedJacobian jac(w.A);
  ArmServoController controller(jac, st, goal.left, goal.right);
  uvs::sim::FaultyArm arm(Vector6::Zero(), st.dt, drive(delay, 0.0));
  Source clean(w, arm);
  uvs::sim::MeasurementFaults faults;
  faults.latency_periods = latency;
  uvs::sim::FaultyStereoSource source(clean, faults, st.dt, 1);
  std::vector<double> errors;
  uvs::arm::runArmLoop(arm, source, controller, [&](const uvs::arm::ArmPeriod& p) { errors.push_back(w.error(p.q, kGoal)); });
  return errors;
}

}  // namespace

TEST(ArmFaultHandling, TheDelayCompensatedLoopIsTheUndelayedOneShiftedByTheActuationDelay) {
  // With the joints read now and an exact Jacobian, the Smith predictor on the features is exact: the command
  // computed at k acts at k + D on the joints it was computed for, so q(k + D) of the delayed loop is q(k) of
  // the undelayed one, at any latency.
  const LinearWorld w;
  ArmServoSettings st = settings(15.0);  // lambda dt = 0.3: unstable for the plain loop at 5 periods of delay
  const int L = 3, D = 2;
  st.faults.actuation_delay_periods = D;
  const std::vector<double> undelayed = trueErrors(w, settings(15.0), 0, 0);
  const std::vector<double> compensated = trueErrors(w, st, L, D);
  ASSERT_GT(undelayed.size(), 20u);
  const double e0 = undelayed.front();
  for (std::size_t k = 0; k + D < compensated.size() && k < undelayed.size(); ++k)
    EXPECT_NEAR(compensated[k + D], undelayed[k], 1e-9 * e0) << k;
  for (int k = 0; k <= D; ++k) EXPECT_NEAR(compensated[static_cast<std::size_t>(k)], e0, 1e-12 * e0);

  // The plain controller at the same gain and delays: lambda dt = 0.3 is beyond 2 sin(pi / (2 (2 * 5 + 1)))
  // = 0.28, the stability bound of e(k+1) = e(k) - a e(k - 5): it overshoots past its start, and the stall
  // guard stops it there (3 time constants without a decrease).
  ArmServoSettings plain = st;
  plain.faults.compensate_delay = false;
  plain.max_time_s = 3;
  const std::vector<double> uncompensated = trueErrors(w, plain, L, D);
  EXPECT_LT(compensated.size(), 150u);  // converged to 1e-6 px within 3 s
  EXPECT_GT(*std::max_element(uncompensated.begin(), uncompensated.end()), e0);
  EXPECT_GT(uncompensated.back(), 0.5 * e0);
}

TEST(ArmFaultHandling, ARobustControllerRejectsAConstructedOutlierAndKeepsTheNominalCommandWithoutOne) {
  const LinearWorld w;
  const Goal goal(w);
  ArmServoSettings st = settings(1.0);
  st.faults.robust = true;
  FixedJacobian jac(w.A);
  ArmServoController robust(jac, st, goal.left, goal.right), twin(jac, st, goal.left, goal.right);
  ArmServoController plain(jac, settings(1.0), goal.left, goal.right);
  const Vector6 q0 = Vector6::Zero();
  const Vector6 dq0 = robust.update(0.0, q0, w.frame(q0)).dq;
  twin.update(0.0, q0, w.frame(q0));
  plain.update(0.0, q0, w.frame(q0));
  const Vector6 q1 = q0 + st.dt * dq0;

  // Without outliers: every weight 1 and the plain controller's command.
  const StereoMeasurement clean = w.frame(q1);
  ArmServoController robust_clean = robust;
  const Vector6 nominal = robust_clean.update(st.dt, q1, clean).dq;
  EXPECT_EQ(robust_clean.weights().minCoeff(), 1.0);
  EXPECT_LT((nominal - plain.update(st.dt, q1, clean).dq).norm(), 1e-12 * nominal.norm());

  // A 30 px wrong detection of marker 2 in the right image: rejected, and the command is the twin's, told
  // that the point is not measured.
  StereoMeasurement wrong = clean, told = clean;
  wrong.right.col(1) += Eigen::Vector2d(18.0, -24.0);
  told.right.col(1).setConstant(kNaN);
  told.lost_right = {1};
  const Vector6 dq = robust.update(st.dt, q1, wrong).dq;
  EXPECT_EQ(robust.weights()(1, 1), 0.0);
  EXPECT_EQ(robust.rejectedPoints(), 1);
  EXPECT_LT((dq - twin.update(st.dt, q1, told).dq).norm(), 1e-9 * dq.norm());
  // The plain controller fed the outlier is off by much more.
  ArmServoController plain_wrong = plain;
  EXPECT_GT((plain_wrong.update(st.dt, q1, wrong).dq - dq).norm(), 1e-3 * dq.norm());
}

TEST(ArmFaultHandling, ASwapOfTwoMarkersInOneImageIsExchangedBack) {
  const LinearWorld w;
  const Goal goal(w);
  ArmServoSettings st = settings(1.0);
  st.faults.robust = true;
  FixedJacobian jac(w.A);
  ArmServoController robust(jac, st, goal.left, goal.right), plain(jac, settings(1.0), goal.left, goal.right);
  const Vector6 q0 = Vector6::Zero();
  const Vector6 dq0 = robust.update(0.0, q0, w.frame(q0)).dq;
  plain.update(0.0, q0, w.frame(q0));
  const Vector6 q1 = q0 + st.dt * dq0;
  StereoMeasurement swapped = w.frame(q1);
  swapped.left.col(0).swap(swapped.left.col(2));
  const Vector6 dq = robust.update(st.dt, q1, swapped).dq;
  EXPECT_EQ(robust.swapsDetected(), 1);
  EXPECT_EQ(robust.weights().minCoeff(), 1.0);
  EXPECT_LT((dq - plain.update(st.dt, q1, w.frame(q1)).dq).norm(), 1e-9 * dq.norm());
}

TEST(ArmFaultHandling, TheAccelerationLimitScalesTheChangeOfTheCommandAsAWhole) {
  const LinearWorld w;
  const Goal goal(w);
  ArmServoSettings st = settings(2.0);
  st.max_joint_acceleration = 0.5;
  FixedJacobian jac(w.A);
  ArmServoController limited(jac, st, goal.left, goal.right), free(jac, settings(2.0), goal.left, goal.right);
  Vector6 q = Vector6::Zero(), last = Vector6::Zero();
  int scaled = 0;
  for (int k = 0; k < 200; ++k) {
    const StereoMeasurement f = w.frame(q);
    const Vector6 dq = limited.update(k * st.dt, q, f).dq, wanted = free.update(k * st.dt, q, f).dq;
    const Vector6 change = dq - last, wanted_change = wanted - last;
    // change = s * wanted change, 0 < s <= 1: the direction of the change is kept, and it is within a dt.
    const double s = change.dot(wanted_change) / wanted_change.squaredNorm();
    EXPECT_GT(s, 0.0) << k;
    EXPECT_LE(s, 1.0 + 1e-12) << k;
    EXPECT_LT((change - s * wanted_change).norm(), 1e-12 * (1.0 + wanted_change.norm())) << k;
    EXPECT_LE(change.lpNorm<Eigen::Infinity>(), st.max_joint_acceleration * st.dt * (1 + 1e-12)) << k;
    scaled += s < 1.0 - 1e-9;
    last = dq;
    q += st.dt * dq;
  }
  EXPECT_GT(scaled, 5);
  EXPECT_EQ(limited.accelerationLimitedPeriods(), scaled);
}

TEST(ArmFaultHandling, AJointHeadingForItsLimitBrakesInTimeWithinTheDrivesAcceleration) {
  // The goal lies beyond joint 1's range: the servo drives it towards the limit at speed. The drives clip
  // each joint's change to a dt; the controller that knows a brakes in time and never makes them clip.
  const LinearWorld w;
  const Vector6 beyond = (Vector6() << 0.8, -0.2, 0.15, 0.3, -0.1, 0.05).finished();
  const Goal goal(w, beyond);
  const double a = 2.0;
  for (bool told : {true, false}) {
    ArmServoSettings st = settings(3.0);
    st.limits.max(0) = 0.3;
    st.max_time_s = 4;
    st.law.max_joint_speed = 1.0;
    if (told) st.max_joint_acceleration = a;
    FixedJacobian jac(w.A);
    ArmServoController controller(jac, st, goal.left, goal.right);
    uvs::sim::FaultyArm arm(Vector6::Zero(), st.dt, drive(0, a));
    Source source(w, arm);
    double highest = -1;
    uvs::arm::runArmLoop(arm, source, controller, [&](const uvs::arm::ArmPeriod& p) { highest = std::max(highest, p.q(0)); });
    highest = std::max(highest, arm.joints()(0));
    if (told) {
      EXPECT_LE(highest, 0.3 + 1e-12);
      EXPECT_GT(highest, 0.29);  // it got there
      EXPECT_EQ(arm.clippedPeriods(), 0);
    } else {
      EXPECT_GT(highest, 0.3 + 1e-3);  // the law lands it on the limit in one period; the drive cannot stop
      EXPECT_GT(arm.clippedPeriods(), 0);
    }
  }
}

TEST(ArmFaultHandling, AnOccludedMarkerLeavesTheTaskToTheOthersAndTwoStopItSafelyNamingThem) {
  const LinearWorld w;
  const Goal goal(w);
  for (int hidden : {1, 2}) {
    ArmServoSettings st = settings(2.0);
    FixedJacobian jac(w.A);
    ArmServoController controller(jac, st, goal.left, goal.right);
    uvs::sim::FaultyArm arm(Vector6::Zero(), st.dt, drive(0, 0.0));
    Source clean(w, arm);
    uvs::sim::MeasurementFaults faults;
    for (int m = 0; m < hidden; ++m) faults.occlusions.push_back({m + 1, 0.5, 1.5});  // markers 2 (and 3), 1 s
    uvs::sim::FaultyStereoSource source(clean, faults, st.dt, 1);
    Vector6 last_command = Vector6::Constant(1.0);
    const uvs::arm::ArmLoopEnd end = uvs::arm::runArmLoop(arm, source, controller, [&](const uvs::arm::ArmPeriod& p) {
      last_command = p.step.dq;
    });
    if (hidden == 1) {
      EXPECT_EQ(end.status.stop, Stop::converged) << end.status.message;
      EXPECT_LT(w.error(arm.joints(), kGoal), 1e-5);
      EXPECT_GT(end.periods * st.dt, 1.5);  // it went on through the occlusion
    } else {
      EXPECT_EQ(end.status.stop, Stop::rank_lost) << end.status.message;
      EXPECT_NE(end.status.message.find("left: 2, 3; right: 2, 3"), std::string::npos) << end.status.message;
      EXPECT_EQ(end.periods, 26);  // the first period of the occlusion, t = 0.5 s
      EXPECT_EQ(last_command, Vector6::Zero());
    }
  }
}

TEST(FaultyStereoSource, DelaysBothImagesTogetherSwapsWithinAnImageAndHidesAMarkerFromBoth) {
  const LinearWorld w;
  uvs::sim::FaultyArm arm(Vector6::Zero(), 0.02, drive(0, 0.0));
  Source clean(w, arm);
  uvs::sim::MeasurementFaults faults;
  faults.latency_periods = 2;
  faults.swap_rate = 1.0;
  faults.occlusions.push_back({2, 0.1, 0.2});
  uvs::sim::FaultyStereoSource source(clean, faults, 0.02, 9);
  const Vector6 dq = Vector6::Constant(0.5);
  std::vector<Eigen::VectorXd> truth;
  for (int k = 0; k < 15; ++k) {
    Eigen::Matrix2Xd l, r;
    w.pixels(arm.joints(), l, r);
    Eigen::VectorXd s;
    uvs::arm::stackFeatures(l, r, s);
    truth.push_back(s);
    StereoMeasurement f;
    ASSERT_TRUE(source.measureFrame(f));
    const int taken = std::max(0, k - 2);
    EXPECT_EQ(f.age_periods, k - taken) << k;
    Eigen::Matrix2Xd tl, tr;
    uvs::arm::unstackFeatures(truth[static_cast<std::size_t>(taken)], tl, tr);
    const bool hidden = taken * 0.02 >= 0.1 && taken * 0.02 < 0.2;  // as the source times its frames
    EXPECT_EQ(f.lost_left.size(), hidden ? 1u : 0u) << k;
    EXPECT_EQ(f.lost_right.size(), hidden ? 1u : 0u) << k;
    // Each image holds its own markers (one pair swapped, or a hidden one NaN): the same set of columns.
    for (const auto& [got, want] : {std::pair{&f.left, &tl}, std::pair{&f.right, &tr}})
      for (Eigen::Index i = 0; i < kMarkers; ++i) {
        if (!got->col(i).allFinite()) {
          EXPECT_TRUE(hidden && i == 2) << k;
          continue;
        }
        double nearest = 1e300;
        for (Eigen::Index j = 0; j < kMarkers; ++j) nearest = std::min(nearest, (got->col(i) - want->col(j)).norm());
        EXPECT_LT(nearest, 1e-9) << k << " " << i;
      }
    arm.setJointVelocity(dq);
  }
  EXPECT_EQ(source.faults().swaps(), 15);
}

TEST(ArmFaultHandling, AMarkerListedAsLostIsNotUsedWhateverItsPixels) {
  // A source that lists a marker as lost but leaves stale pixels in its columns: the controller goes by the
  // list, as it does by NaN columns.
  const LinearWorld w;
  const Goal goal(w);
  const ArmServoSettings st = settings(1.0);
  FixedJacobian jac(w.A);
  ArmServoController listed(jac, st, goal.left, goal.right), nan(jac, st, goal.left, goal.right);
  const Vector6 q = Vector6::Constant(0.05);
  StereoMeasurement stale = w.frame(q), hidden = w.frame(q);
  listed.update(0.0, Vector6::Zero(), w.frame(Vector6::Zero()));
  nan.update(0.0, Vector6::Zero(), w.frame(Vector6::Zero()));
  stale.left.col(2) += Eigen::Vector2d(40.0, 0.0);
  stale.lost_left = {2};
  hidden.left.col(2).setConstant(kNaN);
  const Vector6 a = listed.update(st.dt, q, stale).dq, b = nan.update(st.dt, q, hidden).dq;
  EXPECT_EQ(listed.weights()(2, 0), 0.0);
  EXPECT_LT((a - b).norm(), 1e-12 * b.norm());
}
