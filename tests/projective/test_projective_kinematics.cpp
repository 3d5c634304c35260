// Projective kinematics against a simulated PUMA 560 and stereo rig: the
// projective forward model predicts the metric arm's images exactly, and the
// operators at a configuration are the conjugated metric twists there.
#include "uvs/projective/ProjectiveKinematics.h"

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <random>

#include "uvs/sim/ArmSimulation.h"

namespace {

using namespace uvs;

using namespace uvs::projective;
using uvs::sim::DhArm;
using uvs::camera::StereoRig;
using uvs::sim::rigLookingAt;
using Vector6 = Eigen::Matrix<double, 6, 1>;

Vector6 randomQ(std::mt19937_64& rng, double range) {
  std::uniform_real_distribution<double> u(-range, range);
  Vector6 q;
  for (int i = 0; i < 6; ++i) q(i) = u(rng);
  return q;
}

Eigen::Vector3d apply(const Eigen::Matrix4d& T, const Eigen::Vector3d& X) { return (T * X.homogeneous()).head<3>(); }

TEST(DhArm, ProductOfExponentialsEqualsTheDhChain) {
  const DhArm arm = DhArm::puma560();
  const auto twists = arm.twistsAtZero();
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const Vector6 q = randomQ(rng, 2.0);
    Eigen::Matrix4d poe = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 6; ++i) poe = poe * (q(i) * twists[static_cast<std::size_t>(i)]).exp();
    EXPECT_LT((poe * arm.forward(Vector6::Zero()) - arm.forward(q)).norm(), 1e-12) << trial;
  }
}

struct ArmRig {
  DhArm arm = DhArm::puma560();
  camera::StereoRig rig;
  ProjectiveModel model;
  Eigen::Matrix4d G;  // metric world -> projective reconstruction, M ∝ G X
};

// A projective model from ground truth, through the rig's own reconstruction frame.
ArmRig makeArmRig() {
  ArmRig s;
  s.arm.wMb.block<3, 1>(0, 3) = Eigen::Vector3d(0.0, 0.0, 0.0);
  const Eigen::Vector3d target = apply(s.arm.forward(Vector6::Zero()), Eigen::Vector3d::Zero());
  s.rig = rigLookingAt(target);
  // Correspondences: markers at many random configurations.
  std::mt19937_64 rng(2);
  const auto markers = uvs::sim::plateMarkers();
  std::vector<Eigen::Vector3d> X;
  for (int c = 0; c < 10; ++c) {
    const Eigen::Matrix4d T = s.arm.forward(randomQ(rng, 0.5));
    for (const auto& m : markers) X.push_back(apply(T, m));
  }
  Eigen::Matrix2Xd x(2, static_cast<Eigen::Index>(X.size())), xp = x;
  for (std::size_t i = 0; i < X.size(); ++i) {
    Eigen::Vector2d a, b;
    EXPECT_TRUE(s.rig.left.project(X[i], a) && s.rig.right.project(X[i], b));
    x.col(static_cast<Eigen::Index>(i)) = a;
    xp.col(static_cast<Eigen::Index>(i)) = b;
  }
  const auto F = fundamentalMatrix(x, xp);
  EXPECT_TRUE(F);
  canonicalCameras(*F, s.model.P, s.model.Pp);
  Eigen::Matrix4Xd M(4, x.cols()), W(4, x.cols());
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    M.col(i) = triangulate(s.model.P, s.model.Pp, x.col(i), xp.col(i));
    W.col(i) = X[static_cast<std::size_t>(i)].homogeneous();
  }
  s.G = *spaceHomography(M, W);
  for (const auto& tw : s.arm.twistsAtZero()) s.model.operators.push_back(s.G * tw * s.G.inverse());
  s.model.markers.resize(4, static_cast<Eigen::Index>(markers.size()));
  const Eigen::Matrix4d T0 = s.arm.forward(Vector6::Zero());
  for (std::size_t k = 0; k < markers.size(); ++k)
    s.model.markers.col(static_cast<Eigen::Index>(k)) = s.G * apply(T0, markers[k]).homogeneous();
  return s;
}

TEST(ProjectiveKinematics, ForwardModelPredictsTheMetricArmsImages) {
  const ArmRig s = makeArmRig();
  ProjectiveData data(s.model);
  std::mt19937_64 rng(3);
  const auto markers = uvs::sim::plateMarkers();
  for (int trial = 0; trial < 100; ++trial) {
    const Vector6 q = randomQ(rng, 0.6);
    forwardKinematics(s.model, data, q);
    const Eigen::Matrix4d T = s.arm.forward(q);
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector2d l, r, lt, rt;
      ASSERT_TRUE(predictMarker(s.model, data, k, l, r));
      ASSERT_TRUE(s.rig.left.project(apply(T, markers[static_cast<std::size_t>(k)]), lt));
      ASSERT_TRUE(s.rig.right.project(apply(T, markers[static_cast<std::size_t>(k)]), rt));
      EXPECT_LT((l - lt).norm(), 1e-5) << trial;
      EXPECT_LT((r - rt).norm(), 1e-5) << trial;
    }
  }
}

TEST(ProjectiveKinematics, OperatorsAtAConfigurationAreTheConjugatedTwistsThere) {
  const ArmRig s = makeArmRig();
  ProjectiveData data(s.model);
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector6 q = randomQ(rng, 1.0);
    forwardKinematics(s.model, data, q);
    const auto twists = s.arm.twistsAt(q);
    for (int i = 0; i < 6; ++i) {
      const Eigen::Matrix4d expected = s.G * twists[static_cast<std::size_t>(i)] * s.G.inverse();
      const Eigen::Matrix4d& got = data.operators_at_q[static_cast<std::size_t>(i)];
      EXPECT_LT((got - expected).norm(), 1e-7 * expected.norm()) << trial << " joint " << i;
      EXPECT_LT((got * got * got + got).norm(), 1e-7 * (1 + got.norm() * got.norm() * got.norm()));
    }
  }
}

}  // namespace
