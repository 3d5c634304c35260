// The motor-image Jacobian against finite differences and its scale
// invariance; the projective joint-velocity law in closed loop on the
// simulated arm: convergence to the goal images and configuration, the
// exponential rate set by the gain, joint limits, singular configurations.
#include "uvs/projective/ProjectiveServo.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <random>

#include "ServoBench.h"

namespace {

using namespace uvs::projective;
using namespace uvs::sim;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using uvs::test::Bench;
using uvs::test::bench;

TEST(MotorImageJacobian, MatchesFiniteDifferencesAndIgnoresTheScaleOfM) {
  const Bench& b = bench();
  ProjectiveData ws(b.model);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd Q(6);
    for (int i = 0; i < 6; ++i) Q(i) = u(rng);
    forwardKinematics(b.model, ws, Q);
    for (int k = 0; k < 4; ++k) {
      const Vector4d M0 = b.model.markers.col(k), M = displacement(ws) * M0;
      Eigen::Matrix<double, 2, Eigen::Dynamic> J, Jp, J2, Jp2;
      ASSERT_TRUE(motorImageJacobian(b.model, ws, M, J, Jp));
      ASSERT_TRUE(motorImageJacobian(b.model, ws, 3.7 * M, J2, Jp2));
      EXPECT_LT((J - J2).norm(), 1e-9 * J.norm());
      EXPECT_LT((Jp - Jp2).norm(), 1e-9 * Jp.norm());
      ProjectiveData wp(b.model);
      const double h = 1e-6;
      for (int i = 0; i < 6; ++i) {
        Eigen::VectorXd qp = Q, qm = Q;
        qp(i) += h;
        qm(i) -= h;
        Eigen::Vector2d lp, rp, lm, rm;
        forwardKinematics(b.model, wp, qp);
        predictMarker(b.model, wp, k, lp, rp);
        forwardKinematics(b.model, wp, qm);
        predictMarker(b.model, wp, k, lm, rm);
        EXPECT_LT(((lp - lm) / (2 * h) - J.col(i)).norm(), 1e-4 * (1 + J.col(i).norm())) << trial << " " << i;
        EXPECT_LT(((rp - rm) / (2 * h) - Jp.col(i)).norm(), 1e-4 * (1 + Jp.col(i).norm())) << trial << " " << i;
      }
    }
  }
}

struct LoopResult {
  std::vector<double> error;  // RMS image error (px) per iteration
  Vector6 q;
  double max_speed = 0.0;
  bool inside_limits = true;
};

// Teach by showing: the goal is the markers' images at q_goal; the controller sees images, joint readings
// and the model only.
LoopResult servo(const Vector6& q0, const Vector6& q_goal, const ProjectiveServoOptions& o, int iterations,
                 const Eigen::VectorXd& q_min = {}, const Eigen::VectorXd& q_max = {}) {
  const Bench& b = bench();
  const double dt = 0.02;
  Eigen::Matrix2Xd gl, gr;
  {  // the noise-free pixels
    const auto pixels = markerPixels(forwardOf(b.arm), b.rig, b.markers, q_goal);
    gl = pixels.left;
    gr = pixels.right;
  }
  ProjectiveData ws(b.model);
  LoopResult out;
  Vector6 q = q0;
  const int m = static_cast<int>(b.markers.size());
  Eigen::MatrixXd J(4 * m, 6);
  Eigen::VectorXd e(4 * m);
  for (int k = 0; k < iterations; ++k) {
    Eigen::Matrix2Xd l, r;
    {  // the noise-free pixels
      const auto pixels = markerPixels(forwardOf(b.arm), b.rig, b.markers, q);
      l = pixels.left;
      r = pixels.right;
    }
    forwardKinematics(b.model, ws, q);
    for (int i = 0; i < m; ++i) {
      const Vector4d M = triangulate(b.model.P, b.model.Pp, l.col(i), r.col(i));  // current reconstruction
      Eigen::Matrix<double, 2, Eigen::Dynamic> Jl, Jr;
      EXPECT_TRUE(motorImageJacobian(b.model, ws, M, Jl, Jr));
      J.middleRows(4 * i, 2) = Jl;
      J.middleRows(4 * i + 2, 2) = Jr;
      e.segment<2>(4 * i) = l.col(i) - gl.col(i);
      e.segment<2>(4 * i + 2) = r.col(i) - gr.col(i);
    }
    out.error.push_back(std::sqrt(e.squaredNorm() / (2 * m)));
    const ServoCommand c = projectiveServoLaw(o, J, e, q, dt, q_min, q_max);
    out.max_speed = std::max(out.max_speed, c.dq.lpNorm<Eigen::Infinity>());
    q += c.dq * dt;
    if (q_min.size() == 6)
      for (int i = 0; i < 6; ++i) out.inside_limits &= q(i) >= q_min(i) - 1e-12 && q(i) <= q_max(i) + 1e-12;
  }
  out.q = q;
  return out;
}

TEST(ProjectiveServo, ConvergesToTheGoalImagesAndConfiguration) {
  Vector6 q0, qg;
  q0 << 0.3, -0.5, 0.4, 0.6, -0.4, 0.5;
  qg << 0.15, -0.4, 0.5, 0.4, -0.25, 0.3;  // 9-14 deg per joint; from much farther, image-space
                                            // control can stop in a local minimum (seen at 6 px)
  ProjectiveServoOptions o;
  o.lambda = 1.0;
  o.max_joint_speed = 1.0;  // a large initial error would otherwise command jumps no arm makes
  const LoopResult r = servo(q0, qg, o, 1500);
  EXPECT_GT(r.error.front(), 30.0);
  EXPECT_LT(r.error.back(), 1e-6);
  EXPECT_LT((r.q - qg).norm(), 1e-6);
}

TEST(ProjectiveServo, ExponentialRateMatchesTheGain) {
  Vector6 q0, qg;
  q0 << 0.05, -0.3, 0.55, 0.3, 0.45, 0.35;
  qg << 0.0, -0.3, 0.6, 0.3, 0.5, 0.4;
  for (double lambda : {0.2, 0.5, 1.0}) {
    ProjectiveServoOptions o;
    o.lambda = lambda;
    const LoopResult r = servo(q0, qg, o, 200);
    // Slope of log(error) over the linear regime, per second (dt = 0.02): -ln(1 - lambda dt)/dt ~ lambda.
    const double slope = (std::log(r.error[150]) - std::log(r.error[50])) / (100 * 0.02);
    const double expected = std::log(1.0 - lambda * 0.02) / 0.02;
    EXPECT_NEAR(slope, expected, 0.1 * std::abs(expected)) << lambda;
  }
}

TEST(ProjectiveServo, JointLimitsAreNeverExceeded) {
  Vector6 q0, qg;
  q0 << 0.3, -0.5, 0.4, 0.6, -0.4, 0.5;
  qg << -0.2, -0.1, 0.8, -0.3, 0.3, -0.4;
  Eigen::VectorXd qmin(6), qmax(6);
  qmin << -0.1, -0.6, 0.3, -0.5, -0.5, -0.5;  // the goal's joint 1 (-0.2) is out of reach
  qmax << 0.4, 0.0, 0.9, 0.7, 0.4, 0.6;
  ProjectiveServoOptions o;
  o.lambda = 1.0;
  o.max_joint_speed = 0.5;
  const LoopResult r = servo(q0, qg, o, 600, qmin, qmax);
  EXPECT_TRUE(r.inside_limits);
  EXPECT_LE(r.max_speed, 0.5 + 1e-12);
}

TEST(ProjectiveServo, SingularConfigurationsGiveBoundedVelocities) {
  // q5 = 0 aligns joints 4 and 6 of the PUMA: its Jacobian loses rank.
  Vector6 q0, qg;
  q0 << 0.1, -0.3, 0.6, 0.2, 1e-9, 0.3;
  qg << 0.1, -0.3, 0.6, 0.4, 0.1, 0.5;
  ProjectiveServoOptions o;
  o.lambda = 1.0;
  o.damping = 5.0;  // pixels per radian scale: about 1 % of J's largest singular value
  const LoopResult r = servo(q0, qg, o, 300);
  EXPECT_LT(r.max_speed, 5.0);
  EXPECT_LT(r.error.back(), r.error.front());
}

TEST(ProjectiveServo, AdaptiveGainAndOptionChecks) {
  ProjectiveServoOptions o;
  o.adaptive = true;
  o.lambda = 1.0;
  o.lambda_inf = 0.2;
  const Eigen::MatrixXd J = Eigen::MatrixXd::Identity(6, 6);
  const auto small = projectiveServoLaw(o, J, Eigen::VectorXd::Constant(6, 1e-6), Eigen::VectorXd::Zero(6), 0.02, {}, {});
  const auto large = projectiveServoLaw(o, J, Eigen::VectorXd::Constant(6, 100.0), Eigen::VectorXd::Zero(6), 0.02, {}, {});
  EXPECT_NEAR(small.gain, 1.0, 1e-4);
  EXPECT_NEAR(large.gain, 0.2, 1e-6);
  o.lambda_inf = 2.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

TEST(ProjectiveServo, NullSpaceTaskCentresTheJointsWithoutMovingTheImage) {
  // One marker: 4 rows of rank 3, so three joint directions leave its images still.
  const Bench& b = bench();
  ProjectiveData ws(b.model);
  Eigen::VectorXd q(6), qmin(6), qmax(6);
  q << 0.3, -0.5, 0.4, 0.6, -0.4, 0.5;
  qmin << -1, -1, -1, -1, -1, -1;
  qmax << 0.5, 0.5, 0.5, 0.7, 0.5, 0.6;  // q sits near several upper limits
  forwardKinematics(b.model, ws, q);
  const Vector4d M = displacement(ws) * b.model.markers.col(0);
  Eigen::Matrix<double, 2, Eigen::Dynamic> Jl, Jr;
  ASSERT_TRUE(motorImageJacobian(b.model, ws, M, Jl, Jr));
  Eigen::MatrixXd J(4, 6);
  J << Jl, Jr;
  ProjectiveServoOptions o;
  o.limit_avoidance = 1.0;
  const Eigen::VectorXd e = Eigen::Vector4d(3.0, -2.0, 2.5, -1.0);
  const ServoCommand with = projectiveServoLaw(o, J, e, q, 0.02, qmin, qmax);
  o.limit_avoidance = 0.0;
  const ServoCommand without = projectiveServoLaw(o, J, e, q, 0.02, qmin, qmax);
  EXPECT_EQ(with.rank, 3);
  const Eigen::VectorXd extra = with.dq - without.dq;
  EXPECT_GT(extra.norm(), 1e-3);
  EXPECT_LT((J * extra).norm(), 1e-9 * J.norm() * extra.norm());  // no image motion, to first order
  const Eigen::ArrayXd range = (qmax - qmin).array();
  const Eigen::VectorXd grad = ((q - 0.5 * (qmin + qmax)).array() / (range * range)).matrix();
  EXPECT_LT(grad.dot(extra), 0.0);  // h decreases: the joints move toward the middle of their ranges
  // Without limits there is no secondary task.
  o.limit_avoidance = 1.0;
  EXPECT_LT((projectiveServoLaw(o, J, e, q, 0.02, {}, {}).dq - without.dq).norm(), 1e-12);
}

TEST(ImageInverseKinematics, RecoversTheConfigurationNearestTheReadingFromImagesAlone) {
  const Bench& b = bench();
  const uvs::arm::JointLimits lim = uvs::sim::jointLimitsOf(uvs::sim::ArmKind::puma560);
  const Eigen::VectorXd qmin = lim.min, qmax = lim.max;
  Random rng(21);
  for (int trial = 0; trial < 5; ++trial) {
    Vector6 q;
    for (int i = 0; i < 6; ++i) q(i) = rng.uniform(-0.6, 0.6);
    q(1) = rng.uniform(-0.6, 0.2);
    Eigen::Matrix2Xd l, r;
    {  // the noise-free pixels
      const auto pixels = markerPixels(forwardOf(b.arm), b.rig, b.markers, q);
      l = pixels.left;
      r = pixels.right;
    }
    // The reading is far from the goal: only the random starts can find it.
    Vector6 q0 = q;
    q0(0) += 0.5;
    q0(4) -= 0.5;
    q0(5) += 0.9;
    ImageInverseOptions o;
    o.seed = 5 + trial;
    const ImageInverseResult res = imageInverseKinematics(b.model, l, r, q0, qmin, qmax, o);
    ASSERT_TRUE(res.ok()) << res.status.message;
    EXPECT_LT(res.rms_px, 1e-5) << trial;
    EXPECT_GE(res.solutions, 1);
    // Every configuration it calls equally good gives the same images; the true one is the nearest to q0.
    EXPECT_LT((res.q - q).norm(), 1e-5) << trial << ": " << res.q.transpose() << " vs " << q.transpose();
  }
}

TEST(ImageInverseKinematics, ReportsImagesNoConfigurationExplainsAndBadInput) {
  const Bench& b = bench();
  const uvs::arm::JointLimits lim = uvs::sim::jointLimitsOf(uvs::sim::ArmKind::puma560);
  Vector6 q = Vector6::Constant(0.2);
  Eigen::Matrix2Xd l, r;
  {  // the noise-free pixels
    const auto pixels = markerPixels(forwardOf(b.arm), b.rig, b.markers, q);
    l = pixels.left;
    r = pixels.right;
  }
  r.row(1).array() += 40.0;  // no 3D points project there in both cameras
  r(0, 0) += 25.0;
  const ImageInverseResult res = imageInverseKinematics(b.model, l, r, q, lim.min, lim.max);
  EXPECT_FALSE(res.ok());
  EXPECT_NE(res.status.message.find("not reachable by the model"), std::string::npos) << res.status.message;
  EXPECT_THROW(imageInverseKinematics(b.model, l.leftCols(3), r, q, lim.min, lim.max), std::invalid_argument);
  EXPECT_THROW(imageInverseKinematics(b.model, l, r, q, lim.max, lim.min), std::invalid_argument);
  ImageInverseOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(imageInverseKinematics(b.model, l, r, q, lim.min, lim.max, bad), std::invalid_argument);
}

TEST(ProjectiveServo, ClampHoldsAJointOnItsLimitAndLetsTheOthersWork) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd J(16, 6);
  Eigen::VectorXd e(16);
  for (int i = 0; i < 16; ++i) {
    e(i) = 20 * nd(rng);
    for (int j = 0; j < 6; ++j) J(i, j) = 500 * nd(rng);
  }
  ProjectiveServoOptions o;
  o.lambda = 1.0;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6), qmin = Eigen::VectorXd::Constant(6, -1.0), qmax = Eigen::VectorXd::Constant(6, 1.0);
  const ServoCommand free = projectiveServoLaw(o, J, e, q, 0.02, {}, {});
  // Put the joint that moves most just short of the limit it moves toward.
  Eigen::Index k;
  free.dq.cwiseAbs().maxCoeff(&k);
  const double dt = 0.02;
  if (free.dq(k) > 0) q(k) = qmax(k) - 0.3 * free.dq(k) * dt;
  else q(k) = qmin(k) - 0.3 * free.dq(k) * dt;
  const ServoCommand clamp = projectiveServoLaw(o, J, e, q, dt, qmin, qmax);
  o.joint_limits = ProjectiveServoOptions::JointLimitMode::scale;
  const ServoCommand scale = projectiveServoLaw(o, J, e, q, dt, qmin, qmax);
  for (const ServoCommand* c : {&clamp, &scale}) {
    EXPECT_TRUE(c->limited_by_joint);
    EXPECT_EQ(c->limiting_joint, static_cast<int>(k));
    const Eigen::VectorXd next = q + c->dq * dt;
    EXPECT_TRUE((next.array() >= qmin.array() - 1e-12).all() && (next.array() <= qmax.array() + 1e-12).all());
  }
  EXPECT_NEAR(q(k) + clamp.dq(k) * dt, free.dq(k) > 0 ? qmax(k) : qmin(k), 1e-12);  // onto the limit
  // The clamped command is the least-squares best with that joint held: better than shrinking everything.
  const double r_clamp = (J * clamp.dq + e).norm(), r_scale = (J * scale.dq + e).norm();
  EXPECT_LT(r_clamp, r_scale);
  Eigen::MatrixXd Jf = J;
  Jf.col(k).setZero();
  const Eigen::VectorXd rhs = -e - J.col(k) * clamp.dq(k);
  const Eigen::VectorXd best = Jf.completeOrthogonalDecomposition().solve(rhs);
  Eigen::VectorXd expect = best;
  expect(k) = clamp.dq(k);
  EXPECT_LT((clamp.dq - expect).norm(), 1e-9 * expect.norm());
}

}  // namespace
