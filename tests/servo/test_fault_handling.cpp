// What the IBVS controller does with the faults of real loops, each against a twin controller that is told
// the truth: a constructed outlier rejected (the command of the task without it), the nominal command kept
// without outliers, a swap exchanged back, the acceleration limit keeping the direction of the change; and
// the simulated faults themselves (sim/Faults.h): latency and frame age, dropped frames, wrong detections in
// their stated range, reproducible draws, the plant's actuation delay and per-axis limits.
#include "uvs/servo/IbvsController.h"

#include <gtest/gtest.h>
#include <visp3/robot/vpSimulatorCamera.h>

#include <cmath>
#include <vector>

#include "uvs/sim/Faults.h"
#include "uvs/sim/SimulatedCamera.h"

namespace {

using namespace uvs;
using common::Vector6d;

const camera::UnifiedCamera kCam(400, 400, 400, 300, 1.0, 800, 600);

Eigen::Matrix3Xd scene() {
  Eigen::Matrix3Xd w(3, 8);
  w << -0.1, 0.1, 0.1, -0.1, -0.05, 0.05, 0.05, -0.05,  //
      -0.1, -0.1, 0.1, 0.1, -0.05, -0.05, 0.05, 0.05,    //
      0, 0, 0, 0, 0.1, 0.1, 0.1, 0.1;
  return w;
}

// A camera 0.7 m from the target, turned and shifted, servoed to 0.4 m in front of it.
struct Rig {
  Eigen::Matrix3Xd points = scene();
  vpSimulatorCamera robot;
  sim::Random rng{1};
  sim::ProjectedPointSource source{kCam, points, robot, sim::PixelNoise{}, rng, 0.0, true};
  Eigen::Matrix2Xd desired;
  Eigen::VectorXd rho;
  Rig() {
    sim::configureSimulatedCamera(robot, 0.04, vpHomogeneousMatrix(0.06, -0.04, -0.7, 0.1, -0.15, 0.2));
    const vpHomogeneousMatrix cdMw = vpHomogeneousMatrix(0, 0, -0.4, 0, 0, 0).inverse();
    desired.resize(2, points.cols());
    rho.resize(points.cols());
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      const Eigen::Vector3d X = sim::transformPoint(cdMw, points.col(i));
      Eigen::Vector2d p;
      kCam.project(X, p);
      desired.col(i) = p;
      rho(i) = X.norm();
    }
  }
  servo::PointMeasurement measure() {
    servo::PointMeasurement m;
    EXPECT_TRUE(source.measure(m));
    return m;
  }
  void send(const Vector6d& v) {
    vpColVector c(6);
    for (unsigned j = 0; j < 6; ++j) c[j] = v(j);
    robot.setVelocity(vpRobot::CAMERA_FRAME, c);
  }
};

double relative(const Vector6d& a, const Vector6d& b) { return (a - b).norm() / std::max(b.norm(), 1e-12); }

servo::IbvsControllerOptions robustOptions() {
  servo::IbvsControllerOptions o;
  o.faults.robust = true;
  return o;
}

TEST(FaultHandling, RobustWeightsRejectAConstructedOutlierAndKeepTheNominalAnswerWithout) {
  Rig rig;
  const servo::FixedImageReference reference(kCam, rig.desired, rig.rho);
  servo::IbvsController robust(kCam, reference, robustOptions()), plain(kCam, reference, {});
  Vector6d v, w;
  servo::PointMeasurement m = rig.measure();
  ASSERT_TRUE(robust.update(0.0, m, v).running());
  ASSERT_TRUE(plain.update(0.0, m, w).running());
  EXPECT_LT(relative(v, w), 1e-12);  // no prediction yet: every weight 1
  rig.send(v);
  // Without outliers: every weight near 1, the nominal command.
  m = rig.measure();
  ASSERT_TRUE(robust.update(0.04, m, v).running());
  ASSERT_TRUE(plain.update(0.04, m, w).running());
  EXPECT_GT(robust.weights().minCoeff(), 0.99);
  EXPECT_LT(relative(v, w), 1e-3);
  rig.send(v);
  // Point 3 detected 30 px away: rejected, the command that of the task without it.
  m = rig.measure();
  servo::PointMeasurement wrong = m, without = m;
  wrong.pixels.col(2) += Eigen::Vector2d(24, -18);
  without.lost = {2};
  ASSERT_TRUE(robust.update(0.08, wrong, v).running());
  ASSERT_TRUE(plain.update(0.08, without, w).running());
  EXPECT_EQ(robust.weights()(2), 0.0);
  EXPECT_EQ(robust.rejectedFeatures(), 1);
  EXPECT_GT((robust.weights().array() > 0.99).count(), 6);
  EXPECT_LT(relative(v, w), 1e-3);
  // The plain controller fed the wrong detection commands something else (the test can tell).
  servo::IbvsController fooled(kCam, reference, {});
  Vector6d f;
  fooled.update(0.08, wrong, f);
  EXPECT_GT(relative(f, w), 1e-2);
}

TEST(FaultHandling, AWrongFirstFrameCostsOneMoreFrameNotTheFeature) {
  Rig rig;
  const servo::FixedImageReference reference(kCam, rig.desired, rig.rho);
  servo::IbvsController robust(kCam, reference, robustOptions());
  Vector6d v;
  std::vector<double> weight;
  for (int k = 0; k < 4; ++k) {
    servo::PointMeasurement m = rig.measure();
    if (k == 0) m.pixels.col(2) += Eigen::Vector2d(30, 20);  // accepted: nothing to compare it with yet
    ASSERT_TRUE(robust.update(0.04 * k, m, v).running());
    weight.push_back(robust.weights()(2));
    rig.send(v);
  }
  EXPECT_EQ(weight[1], 0.0);  // the right detection, far from the wrong frame's prediction
  EXPECT_GT(weight[2], 0.99);  // and back: it matches the prediction from its own last measurement
  EXPECT_GT(weight[3], 0.99);
  EXPECT_EQ(robust.rejectedFeatures(), 1);
}

TEST(FaultHandling, ASwapIsDetectedAndExchangedBack) {
  Rig rig;
  const servo::FixedImageReference reference(kCam, rig.desired, rig.rho);
  servo::IbvsController robust(kCam, reference, robustOptions()), plain(kCam, reference, {});
  Vector6d v, w;
  for (int k = 0; k < 3; ++k) {
    servo::PointMeasurement m = rig.measure();
    servo::PointMeasurement swapped = m;
    if (k == 2) swapped.pixels.col(4).swap(swapped.pixels.col(5));  // two of the nearer square
    ASSERT_TRUE(robust.update(0.04 * k, swapped, v).running());
    ASSERT_TRUE(plain.update(0.04 * k, m, w).running());
    rig.send(v);
  }
  EXPECT_EQ(robust.swapsDetected(), 1);
  EXPECT_EQ(robust.rejectedFeatures(), 0);
  EXPECT_GT(robust.weights().minCoeff(), 0.99);
  EXPECT_LT(relative(v, w), 1e-3);
}

TEST(FaultHandling, TheAccelerationLimitScalesTheChangeAsAWhole) {
  Rig rig;
  const servo::FixedImageReference reference(kCam, rig.desired, rig.rho);
  servo::IbvsControllerOptions limited;
  limited.max_linear_acceleration = 0.05;   // m/s²: 2 mm/s a period
  limited.max_angular_acceleration = 0.1;   // rad/s²
  servo::IbvsController controller(kCam, reference, limited), twin(kCam, reference, {});
  Vector6d v, free, previous = Vector6d::Zero();
  int scaled = 0;
  for (int k = 0; k < 30; ++k) {
    const servo::PointMeasurement m = rig.measure();
    ASSERT_TRUE(controller.update(0.04 * k, m, v).running());
    ASSERT_TRUE(twin.update(0.04 * k, m, free).running());
    const Vector6d change = v - previous, wanted = free - previous;
    EXPECT_LE(change.head<3>().norm(), 0.05 * 0.04 * (1 + 1e-9));
    EXPECT_LE(change.tail<3>().norm(), 0.1 * 0.04 * (1 + 1e-9));
    // change = s (free - previous), 0 < s <= 1: the direction kept.
    const double s = change.dot(wanted) / wanted.squaredNorm();
    EXPECT_GT(s, 0.0);
    EXPECT_LE(s, 1.0 + 1e-12);
    EXPECT_LT((change - s * wanted).norm(), 1e-12 * wanted.norm());
    if (s < 1 - 1e-9) ++scaled;
    previous = v;
    rig.send(v);
  }
  EXPECT_GT(scaled, 20);  // the limit was active
}

// A source that measures pixels (k, k) at period k, for every point.
class Counter final : public servo::PointSource {
 public:
  bool measure(servo::PointMeasurement& out) override {
    out.pixels.setConstant(2, 3, double(k_++));
    out.lost.clear();
    return true;
  }

 private:
  int k_ = 0;
};

TEST(SimulatedFaults, LatencyDropsAndWrongDetectionsAreWhatTheyState) {
  {
    Counter inner;
    sim::MeasurementFaults f;
    f.latency_periods = 3;
    sim::FaultyPointSource source(inner, f, 0.04, 1);
    for (int k = 0; k < 10; ++k) {
      servo::PointMeasurement m;
      ASSERT_TRUE(source.measure(m));
      EXPECT_EQ(m.pixels(0, 0), std::max(0, k - 3)) << k;
      EXPECT_EQ(m.age_periods, std::min(k, 3)) << k;
      EXPECT_TRUE(m.fresh);
    }
  }
  {
    Counter inner;
    sim::MeasurementFaults f;
    f.drop_rate = 0.3;
    sim::FaultyPointSource source(inner, f, 0.04, 2);
    double last = -1;
    int age = 0, drops = 0;
    for (int k = 0; k < 2000; ++k) {
      servo::PointMeasurement m;
      source.measure(m);
      if (m.fresh) {
        EXPECT_EQ(m.pixels(0, 0), k);
        EXPECT_EQ(m.age_periods, 0);
        age = 0;
      } else {
        ++drops;
        EXPECT_EQ(m.pixels(0, 0), last);  // the last frame again, never a jump
        EXPECT_EQ(m.age_periods, ++age);
      }
      last = m.pixels(0, 0);
    }
    EXPECT_EQ(drops, source.dropped());
    EXPECT_NEAR(drops / 2000.0, 0.3, 0.04);
  }
  {
    Counter a, b;
    sim::MeasurementFaults f;
    f.outlier_rate = 0.1;
    f.swap_rate = 0.0;
    sim::FaultyPointSource one(a, f, 0.04, 7), two(b, f, 0.04, 7);
    int wrong = 0;
    for (int k = 0; k < 500; ++k) {
      servo::PointMeasurement m, n;
      one.measure(m);
      two.measure(n);
      EXPECT_EQ((m.pixels - n.pixels).norm(), 0.0);  // the same seed, the same faults
      for (int i = 0; i < 3; ++i) {
        const double d = (m.pixels.col(i) - Eigen::Vector2d(k, k)).norm();
        if (d > 0) {
          ++wrong;
          EXPECT_GE(d, 20.0 - 1e-9);
          EXPECT_LE(d, 50.0 + 1e-9);
        }
      }
    }
    EXPECT_EQ(wrong, one.outliers());
    EXPECT_NEAR(wrong / 1500.0, 0.1, 0.03);
  }
}

// A drive two periods late with 0.5 m/s² per axis, and a camera at the origin sampled at 0.04 s.
sim::ActuationFaults lateDrive() {
  sim::ActuationFaults drive;
  drive.delay_periods = 2;
  drive.max_linear_acceleration = 0.5;
  return drive;
}

void startAt(sim::FaultySimulatorCamera& robot) {
  sim::configureSimulatedCamera(robot, 0.04, vpHomogeneousMatrix());
  robot.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
}

TEST(SimulatedFaults, ThePlantActsLateAndClipsEachAxis) {
  sim::FaultySimulatorCamera robot(lateDrive());
  startAt(robot);
  vpColVector v(6, 0.0);
  v[0] = 0.1;  // m/s, asked at once: 0.02 m/s a period at 0.5 m/s²
  std::vector<double> x;
  for (int k = 0; k < 8; ++k) {
    robot.setVelocity(vpRobot::CAMERA_FRAME, v);
    x.push_back(robot.getPosition()[0][3]);
  }
  EXPECT_EQ(x[0], 0.0);
  EXPECT_EQ(x[1], 0.0);  // two periods late
  EXPECT_NEAR(x[2], 0.02 * 0.04, 1e-12);
  EXPECT_NEAR(x[3] - x[2], 0.04 * 0.04, 1e-12);
  EXPECT_NEAR(x[7] - x[6], 0.1 * 0.04, 1e-12);  // the speed reached after 5 periods
  EXPECT_EQ(robot.clippedPeriods(), 4);
}

// The stop: a zero command sent at full speed acts two periods late and then sheds 0.02 m/s a period, so the
// camera moves on for 2 + 5 periods and covers the delay's distance plus v²/2a (less the discrete step's
// half-period); atRest() turns true at the first period in which nothing acts or is queued.
TEST(SimulatedFaults, AZeroCommandReachesRestAfterTheDelayAndTheBrakingAndAtRestSaysWhen) {
  sim::FaultySimulatorCamera robot(lateDrive());
  startAt(robot);
  EXPECT_TRUE(robot.atRest());
  vpColVector v(6, 0.0);
  v[0] = 0.1;
  for (int k = 0; k < 10; ++k) robot.setVelocity(vpRobot::CAMERA_FRAME, v);  // at full speed, 2 more queued
  EXPECT_FALSE(robot.atRest());
  const double x0 = robot.getPosition()[0][3];
  int moving = 0;
  for (int k = 0; k < 50 && !robot.atRest(); ++k) {
    robot.setVelocity(vpRobot::CAMERA_FRAME, vpColVector(6, 0.0));
    ++moving;
  }
  EXPECT_TRUE(robot.atRest());
  // 2 periods of the queued full speed, then 0.08, 0.06, 0.04, 0.02 and 0 m/s.
  EXPECT_EQ(moving, 2 + 5);
  EXPECT_NEAR(robot.getPosition()[0][3] - x0, 0.04 * (0.1 + 0.1 + 0.08 + 0.06 + 0.04 + 0.02), 1e-12);
  const double x1 = robot.getPosition()[0][3];
  robot.setVelocity(vpRobot::CAMERA_FRAME, vpColVector(6, 0.0));
  EXPECT_EQ(robot.getPosition()[0][3], x1);  // at rest: it does not move again
}

}  // namespace
