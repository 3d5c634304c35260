// uvs::servo::IbvsController and runEyeInHandLoop: the controller's twist against vpServo with ViSP's own
// vpFeaturePoint (an independent computation) for the three interaction choices; the feed-forward of a
// moving reference; the loop on a vpRobot written here (not ViSP's simulator), its stops and its observer.
#include "uvs/servo/IbvsController.h"

#include <gtest/gtest.h>
#include <visp3/core/vpThetaUVector.h>

#include <limits>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/robot/vpRobot.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

#include <cmath>
#include <memory>
#include <vector>

#include "uvs/servo/EyeInHandLoop.h"
#include "uvs/servo/VpRobotAdapter.h"

namespace {

using namespace uvs;

using uvs::camera::UnifiedCamera;
using uvs::common::Vector6d;

const std::vector<Eigen::Vector3d> kPoints = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0},
                                              {-0.1, 0.1, 0},  {0, 0, -0.08},  {0.05, -0.02, 0.05}};

Eigen::Vector3d inCamera(const vpHomogeneousMatrix& wMc, const Eigen::Vector3d& w_X) {
  const vpColVector X = wMc.inverse() * vpColVector({w_X.x(), w_X.y(), w_X.z(), 1.0});
  return {X[0], X[1], X[2]};
}

// Pixels and ranges of the points seen from wMc.
void look(const camera::UnifiedCamera& cam, const vpHomogeneousMatrix& wMc, Eigen::Matrix2Xd& p, Eigen::VectorXd& rho) {
  p.resize(2, static_cast<Eigen::Index>(kPoints.size()));
  rho.resize(p.cols());
  for (std::size_t i = 0; i < kPoints.size(); ++i) {
    const Eigen::Vector3d X = inCamera(wMc, kPoints[i]);
    Eigen::Vector2d q;
    ASSERT_TRUE(cam.project(X, q));
    p.col(static_cast<Eigen::Index>(i)) = q;
    rho(static_cast<Eigen::Index>(i)) = X.norm();
  }
}

TEST(IbvsController, PerspectiveTwistEqualsVpServoWithVpFeaturePointForEveryInteraction) {
  const camera::UnifiedCamera cam(500, 480, 320, 240, 0.0, 640, 480);  // xi = 0: ViSP's perspective point feature
  const vpHomogeneousMatrix wMc(0.05, -0.03, -0.7, 0.15, -0.2, 0.25), wMcd(0, 0, -0.5, 0, 0, 0);
  Eigen::Matrix2Xd p, pd;
  Eigen::VectorXd rho, rho_d;
  look(cam, wMc, p, rho);
  look(cam, wMcd, pd, rho_d);
  const uvs::servo::FixedImageReference reference(cam, pd, rho_d);
  const std::pair<uvs::servo::Interaction, vpServo::vpServoIteractionMatrixType> cases[] = {
      {uvs::servo::Interaction::current, vpServo::CURRENT},
      {uvs::servo::Interaction::desired, vpServo::DESIRED},
      {uvs::servo::Interaction::mean, vpServo::MEAN}};
  for (const auto& [mine, theirs] : cases) {
    uvs::servo::IbvsControllerOptions o;
    o.law.lambda = 0.8;
    o.interaction = mine;
    uvs::servo::IbvsController controller(cam, reference, o);
    uvs::servo::PointMeasurement m;
    m.pixels = p;
    m.ranges = rho;
    common::Vector6d v;
    ASSERT_TRUE(controller.update(0.0, m, v).running());

    std::vector<vpFeaturePoint> s(kPoints.size()), sd(kPoints.size());
    vpServo task;
    task.setServo(vpServo::EYEINHAND_CAMERA);
    task.setInteractionMatrixType(theirs, vpServo::PSEUDO_INVERSE);
    task.setLambda(0.8);
    for (std::size_t i = 0; i < kPoints.size(); ++i) {
      const Eigen::Vector3d X = inCamera(wMc, kPoints[i]), Xd = inCamera(wMcd, kPoints[i]);
      s[i].buildFrom(X.x() / X.z(), X.y() / X.z(), X.z());
      sd[i].buildFrom(Xd.x() / Xd.z(), Xd.y() / Xd.z(), Xd.z());
      task.addFeature(s[i], sd[i]);
    }
    const vpColVector v_visp = task.computeControlLaw();
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(v(j), v_visp[static_cast<unsigned>(j)], 1e-10) << int(mine) << " " << j;
  }
}

// s*(t) moving along a straight image line at constant speed; ranges fixed.
class LinearReference final : public uvs::servo::ImageReference {
 public:
  LinearReference(const camera::UnifiedCamera& cam, Eigen::Matrix2Xd p0, Eigen::Matrix2Xd p1, Eigen::VectorXd rho, double T)
      : cam_(cam), p0_(std::move(p0)), p1_(std::move(p1)), rho_(std::move(rho)), T_(T) {}
  int points() const override { return static_cast<int>(rho_.size()); }
  double endTime() const override { return T_; }
  void at(double t, uvs::servo::ImageReferenceSample& out) const override {
    const double w = std::min(1.0, t / T_);
    for (Eigen::Index i = 0; i < p0_.cols(); ++i) {
      out.pixels.col(i) = p0_.col(i) + w * (p1_.col(i) - p0_.col(i));
      out.s.segment<2>(2 * i) = cam_.pixelToNormalized(out.pixels.col(i));
      out.s_dot.segment<2>(2 * i) =
          t < T_ ? Eigen::Vector2d((p1_.col(i) - p0_.col(i)).cwiseQuotient(Eigen::Vector2d(cam_.fx(), cam_.fy())) / T_)
                 : Eigen::Vector2d::Zero();
    }
    out.rho = rho_;
    out.w = w;
  }

 private:
  const camera::UnifiedCamera& cam_;
  Eigen::Matrix2Xd p0_, p1_;
  Eigen::VectorXd rho_;
  double T_;
};

TEST(IbvsController, FeedForwardIsThePseudoInverseOfTheReferenceVelocity) {
  const camera::UnifiedCamera cam(400, 400, 400, 300, 1.0, 800, 600);
  const vpHomogeneousMatrix wMc(0.0, 0.0, -0.6, 0, 0, 0);
  Eigen::Matrix2Xd p;
  Eigen::VectorXd rho;
  look(cam, wMc, p, rho);
  const Eigen::Matrix2Xd p1 = p.colwise() + Eigen::Vector2d(20, -10);
  const LinearReference reference(cam, p, p1, rho, 2.0);
  uvs::servo::IbvsControllerOptions o;
  uvs::servo::IbvsController controller(cam, reference, o);
  uvs::servo::PointMeasurement m;
  m.pixels = p;  // on the reference at t = 0: e = 0, the twist is the feed-forward alone
  common::Vector6d v;
  ASSERT_TRUE(controller.update(0.0, m, v).running());
  // L v must reproduce ds*/dt (the points move rigidly in the image: a consistent image velocity exists
  // only approximately, so compare L v with ds*/dt in the least-squares sense: L^T (L v - ds*/dt) = 0).
  Eigen::Matrix<double, Eigen::Dynamic, 6> L(2 * p.cols(), 6);
  Eigen::VectorXd sdot(2 * p.cols());
  uvs::servo::ImageReferenceSample ref;
  ref.s.resize(2 * p.cols());
  ref.s_dot.resize(2 * p.cols());
  ref.pixels.resize(2, p.cols());
  reference.at(0.0, ref);
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    camera::UnifiedCamera::Matrix26 Li;
    ASSERT_TRUE(cam.interactionMatrix(ref.s.segment<2>(2 * i), rho(i), Li));
    L.middleRows<2>(2 * i) = Li;
  }
  const Eigen::VectorXd residual = L.transpose() * (L * v - ref.s_dot);
  EXPECT_LT(residual.norm(), 1e-12 * (L.transpose() * ref.s_dot).norm() + 1e-15);
  EXPECT_GT(v.norm(), 0.0);
  // Before the reference ends, a zero error is not convergence; after it, it is.
  m.pixels = p1;
  EXPECT_TRUE(controller.update(1.0, m, v).running());
  EXPECT_TRUE(controller.update(2.0, m, v).converged());
  EXPECT_EQ(v, common::Vector6d::Zero());
}

// A free-flying camera written from scratch on vpRobot (a user's ViSP driver), through VpRobotAdapter.
class MyCameraRobot final : public vpRobot {
 public:
  explicit MyCameraRobot(const vpHomogeneousMatrix& wMc, double dt) : wMc_(wMc), dt_(dt) {}
  void init() override {}
  void get_eJe(vpMatrix& J) override { J.eye(6); }
  void get_fJe(vpMatrix& J) override { J.eye(6); }
  void getDisplacement(const vpRobot::vpControlFrameType, vpColVector& q) override { q.resize(6, true); }
  void getPosition(const vpRobot::vpControlFrameType, vpColVector& q) override {
    q.resize(6);
    for (unsigned i = 0; i < 3; ++i) q[i] = wMc_[i][3];
  }
  void setPosition(const vpRobot::vpControlFrameType, const vpColVector&) override {}
  void setVelocity(const vpRobot::vpControlFrameType frame, const vpColVector& v) override {
    EXPECT_EQ(frame, vpRobot::CAMERA_FRAME);
    EXPECT_EQ(getRobotState(), vpRobot::STATE_VELOCITY_CONTROL);
    last_ = v;
    wMc_ = wMc_ * vpExponentialMap::direct(v, dt_);
    ++commands_;
  }
  vpHomogeneousMatrix wMc_;
  double dt_;
  vpColVector last_;
  int commands_ = 0;
};

// Pixels of the points from the robot's current pose.
class MySource final : public uvs::servo::PointSource {
 public:
  MySource(const camera::UnifiedCamera& cam, const MyCameraRobot& robot) : cam_(cam), robot_(robot) {}
  bool measure(uvs::servo::PointMeasurement& out) override {
    out.pixels.resize(2, static_cast<Eigen::Index>(kPoints.size()));
    out.ranges.resize(0);
    for (std::size_t i = 0; i < kPoints.size(); ++i) {
      Eigen::Vector2d p;
      if (!cam_.project(inCamera(robot_.wMc_, kPoints[i]), p) || !cam_.isInsideImage(p) || ++calls_ > fail_after_)
        out.lost.push_back(static_cast<int>(i));
      out.pixels.col(static_cast<Eigen::Index>(i)) = p;
    }
    return out.lost.empty();
  }
  int fail_after_ = 1 << 30;

 private:
  const camera::UnifiedCamera& cam_;
  const MyCameraRobot& robot_;
  int calls_ = 0;
};

// The desired image of the points from 0.5 m in front, as the reference of a regulation.
struct Regulation {
  camera::UnifiedCamera cam{400, 400, 400, 300, 1.0, 800, 600};
  Eigen::Matrix2Xd pd;
  Eigen::VectorXd rho_d;
  std::unique_ptr<uvs::servo::FixedImageReference> reference;
  Regulation() {
    look(cam, vpHomogeneousMatrix(0, 0, -0.5, 0, 0, 0), pd, rho_d);
    reference = std::make_unique<uvs::servo::FixedImageReference>(cam, pd, rho_d);
  }
};

TEST(EyeInHandLoop, ConvergesOnAUserWrittenRobotAndStopsItWithAZeroTwist) {
  const Regulation g;
  const camera::UnifiedCamera& cam = g.cam;
  const uvs::servo::FixedImageReference& reference = *g.reference;
  uvs::servo::IbvsControllerOptions o;
  o.law.lambda = 1.0;
  o.convergence_px = 0.01;
  uvs::servo::IbvsController controller(cam, reference, o);  // no measured ranges: those of the reference
  MyCameraRobot robot(vpHomogeneousMatrix(0.05, -0.04, -0.65, 0.1, -0.15, 0.3), 0.04);
  MySource source(cam, robot);
  uvs::servo::EyeInHandLoopLimits limits;
  limits.max_iterations = 2000;
  int periods = 0, last_k = -1;
  uvs::servo::VpRobotAdapter plant(robot);
  const uvs::servo::EyeInHandLoopEnd end = uvs::servo::runEyeInHandLoop(plant, source, controller, limits, [&](const uvs::servo::EyeInHandPeriod& p) {
    EXPECT_EQ(p.k, last_k + 1);
    EXPECT_DOUBLE_EQ(p.t, p.k * 0.04);
    last_k = p.k;
    ++periods;
  });
  EXPECT_EQ(end.stop, uvs::servo::LoopStop::converged);
  EXPECT_EQ(periods, end.last_period + 1);
  EXPECT_EQ(robot.commands_, end.iterations + 1);  // every command, then the zero twist
  EXPECT_EQ(robot.last_.frobeniusNorm(), 0.0);
  EXPECT_LT(controller.errorPx(), 0.01);
  EXPECT_NEAR(robot.wMc_[2][3], -0.5, 1e-3);
}

TEST(EyeInHandLoop, ALostPointStopsTheLoopNamingIt) {
  const Regulation g;
  const camera::UnifiedCamera& cam = g.cam;
  const uvs::servo::FixedImageReference& reference = *g.reference;
  uvs::servo::IbvsController controller(cam, reference, {});
  MyCameraRobot robot(vpHomogeneousMatrix(0.05, -0.04, -0.65, 0.1, -0.15, 0.3), 0.04);
  MySource source(cam, robot);
  source.fail_after_ = 6 * 10 + 3;  // the 4th point of the 11th measurement
  uvs::servo::EyeInHandLoopLimits limits;
  uvs::servo::VpRobotAdapter plant(robot);
  const uvs::servo::EyeInHandLoopEnd end = uvs::servo::runEyeInHandLoop(plant, source, controller, limits);
  EXPECT_EQ(end.stop, uvs::servo::LoopStop::features_lost);
  EXPECT_EQ(end.last_period, 10);
  EXPECT_EQ(end.iterations, 10);
  ASSERT_FALSE(end.lost.empty());
  EXPECT_EQ(end.lost.front(), 3);
}

// A source that hides some points for good from a given measurement on: a partial measurement (their
// pixels NaN, their indices in `lost`) that succeeds, as a detector keeping identities gives.
class HidingSource final : public uvs::servo::PointSource {
 public:
  HidingSource(const camera::UnifiedCamera& cam, const MyCameraRobot& robot, std::vector<int> hidden, int from)
      : inner_(cam, robot), hidden_(std::move(hidden)), from_(from) {}
  bool measure(uvs::servo::PointMeasurement& out) override {
    out.lost.clear();
    if (!inner_.measure(out)) return false;
    if (calls_++ >= from_)
      for (int i : hidden_) {
        out.pixels.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
        out.lost.push_back(i);
      }
    return true;
  }

 private:
  MySource inner_;
  std::vector<int> hidden_;
  int from_, calls_ = 0;
};

// A point lost for good while the four coplanar corners and a sixth point remain: the task keeps rank 6 and
// the loop converges on the others to the goal pose. With four of six points gone the task cannot hold
// 6 dof: the update fails, naming them, and the loop stops with a zero twist.
TEST(EyeInHandLoop, ContinuesOnTheMeasuredPointsWhileTheTaskHasFullRankAndStopsSafelyOtherwise) {
  const Regulation g;
  uvs::servo::IbvsControllerOptions o;
  o.law.lambda = 1.0;
  o.convergence_px = 0.01;
  {
    uvs::servo::IbvsController controller(g.cam, *g.reference, o);
    MyCameraRobot robot(vpHomogeneousMatrix(0.05, -0.04, -0.65, 0.1, -0.15, 0.3), 0.04);
    HidingSource source(g.cam, robot, {4}, 10);
    uvs::servo::EyeInHandLoopLimits limits;
    limits.max_iterations = 3000;
    uvs::servo::VpRobotAdapter plant(robot);
    const uvs::servo::EyeInHandLoopEnd end = uvs::servo::runEyeInHandLoop(plant, source, controller, limits);
    EXPECT_EQ(end.stop, uvs::servo::LoopStop::converged) << end.controller.message;
    EXPECT_EQ(controller.measuredPoints(), 5);
    const vpHomogeneousMatrix goal(0, 0, -0.5, 0, 0, 0);
    const vpHomogeneousMatrix error = goal.inverse() * robot.wMc_;
    EXPECT_LT(error.getTranslationVector().frobeniusNorm(), 1e-3);
    EXPECT_LT(vpColVector(vpThetaUVector(error.getRotationMatrix())).frobeniusNorm(), 1e-3);
  }
  {
    uvs::servo::IbvsController controller(g.cam, *g.reference, o);
    MyCameraRobot robot(vpHomogeneousMatrix(0.05, -0.04, -0.65, 0.1, -0.15, 0.3), 0.04);
    HidingSource source(g.cam, robot, {0, 2, 4, 5}, 10);
    uvs::servo::EyeInHandLoopLimits limits;
    uvs::servo::VpRobotAdapter plant(robot);
    const uvs::servo::EyeInHandLoopEnd end = uvs::servo::runEyeInHandLoop(plant, source, controller, limits);
    EXPECT_EQ(end.stop, uvs::servo::LoopStop::controller_failed);
    EXPECT_EQ(end.last_period, 10);
    EXPECT_EQ(robot.last_.frobeniusNorm(), 0.0);  // stopped
    EXPECT_EQ(end.controller.stop, uvs::servo::Stop::rank_lost);
    EXPECT_EQ(controller.failedPoint(), std::optional<int>(0));
    EXPECT_NE(end.controller.message.find("the task lost its rank: 2 of 6 points measured"), std::string::npos)
        << end.controller.message;
    EXPECT_NE(end.controller.message.find("not measured: points 1, 3, 5, 6"), std::string::npos) << end.controller.message;
  }
  {
    // Enough points, but a task conditioned worse than the limit: the same safe stop, naming the point.
    uvs::servo::IbvsControllerOptions strict = o;
    strict.max_condition = 1.5;
    uvs::servo::IbvsController controller(g.cam, *g.reference, strict);
    MyCameraRobot robot(vpHomogeneousMatrix(0.05, -0.04, -0.65, 0.1, -0.15, 0.3), 0.04);
    HidingSource source(g.cam, robot, {4}, 10);
    uvs::servo::EyeInHandLoopLimits limits;
    uvs::servo::VpRobotAdapter plant(robot);
    const uvs::servo::EyeInHandLoopEnd end = uvs::servo::runEyeInHandLoop(plant, source, controller, limits);
    EXPECT_EQ(end.stop, uvs::servo::LoopStop::controller_failed);
    EXPECT_EQ(end.last_period, 10);  // the full task ran (no limit applies to it); the partial one stopped
    EXPECT_EQ(robot.last_.frobeniusNorm(), 0.0);
    EXPECT_NE(end.controller.message.find("5 of 6 points measured, rank 6, condition"), std::string::npos)
        << end.controller.message;
    EXPECT_NE(end.controller.message.find("not measured: points 5)"), std::string::npos) << end.controller.message;
  }
}

TEST(EyeInHandLoop, StopsAtTheIterationLimitWithoutSendingTheLastCommand) {
  const Regulation g;
  const camera::UnifiedCamera& cam = g.cam;
  const uvs::servo::FixedImageReference& reference = *g.reference;
  uvs::servo::IbvsController controller(cam, reference, {});
  MyCameraRobot robot(vpHomogeneousMatrix(0.05, -0.04, -0.65, 0.1, -0.15, 0.3), 0.04);
  MySource source(cam, robot);
  uvs::servo::EyeInHandLoopLimits limits;
  limits.max_iterations = 5;
  common::Vector6d last_command = common::Vector6d::Constant(1.0);
  uvs::servo::VpRobotAdapter plant(robot);
  const uvs::servo::EyeInHandLoopEnd end = uvs::servo::runEyeInHandLoop(plant, source, controller, limits,
                                                          [&](const uvs::servo::EyeInHandPeriod& p) { last_command = p.command; });
  EXPECT_EQ(end.stop, uvs::servo::LoopStop::iteration_limit);
  EXPECT_EQ(end.iterations, 5);
  EXPECT_EQ(robot.commands_, 6);
  EXPECT_EQ(last_command, common::Vector6d::Zero());
}

TEST(IbvsController, BadOptionsAndSizesThrow) {
  const camera::UnifiedCamera cam(400, 400, 400, 300, 1.0, 800, 600);
  Eigen::Matrix2Xd pd(2, 4);
  pd << 300, 500, 500, 300, 200, 200, 400, 400;
  const uvs::servo::FixedImageReference reference(cam, pd, Eigen::Vector4d::Constant(1.0));
  uvs::servo::IbvsControllerOptions o;
  o.convergence_px = 0.0;
  EXPECT_THROW(uvs::servo::IbvsController(cam, reference, o), std::invalid_argument);
  uvs::servo::IbvsController controller(cam, reference, {});
  uvs::servo::PointMeasurement m;
  m.pixels = Eigen::Matrix2Xd::Zero(2, 3);
  common::Vector6d v;
  EXPECT_THROW(controller.update(0.0, m, v), std::invalid_argument);
  EXPECT_THROW(uvs::servo::FixedImageReference(cam, pd, Eigen::Vector3d::Ones()), std::invalid_argument);
}

}  // namespace
