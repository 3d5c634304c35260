// The metric upgrade on exact operators of the PUMA 560 seen in random projective frames: the whole arm
// gives its true axis invariants in every frame; joint subsets that leave more than one invariant quadric
// ({1,2} and {4,5} intersect, {2,3} are parallel, the spherical wrist {4,5,6} meets in a point) are refused
// whatever the frame.
#include "uvs/projective/MetricUpgrade.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <random>
#include <vector>

#include "uvs/sim/ArmSimulation.h"

namespace {

using uvs::projective::metricUpgrade;
using uvs::projective::MetricUpgrade;

Eigen::Matrix4d randomFrame(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (;;) {
    Eigen::Matrix4d G = Eigen::Matrix4d::NullaryExpr([&] { return n(rng); });
    G *= std::pow(10.0, 3 * (std::uniform_real_distribution<double>(0, 1)(rng) - 0.5));  // any overall scale
    G.row(3) *= 0.2;  // far from metric: a real projective frame, not a near-similarity
    if (std::abs(G.determinant()) > 1e-3 * std::pow(G.norm(), 4) / 100) return G;
  }
}

std::vector<Eigen::Matrix4d> operatorsIn(const Eigen::Matrix4d& G, const std::vector<Eigen::Matrix4d>& twists,
                                         const std::vector<int>& joints) {
  std::vector<Eigen::Matrix4d> out;
  for (int j : joints) out.push_back(G * twists[static_cast<std::size_t>(j)] * G.inverse());
  return out;
}

TEST(MetricUpgrade, TheWholeArmGivesItsTrueInvariantsInEveryFrame) {
  const std::vector<Eigen::Matrix4d> twists = uvs::sim::DhArm::puma560().twistsAtZero();
  const double angles[5] = {90, 0, 90, 90, 90}, ratios[5] = {0, 1, 20.3 / 431.8, 0, 0};
  std::mt19937_64 rng(3);
  for (int f = 0; f < 6; ++f) {
    const MetricUpgrade up = metricUpgrade(operatorsIn(randomFrame(rng), twists, {0, 1, 2, 3, 4, 5}));
    ASSERT_TRUE(up.ok()) << f << ": " << up.status.message;
    for (int i = 0; i < 5; ++i) {
      EXPECT_NEAR(up.invariants.angle_deg[static_cast<std::size_t>(i)], angles[i], 1e-6) << f << " " << i;
      EXPECT_NEAR(up.invariants.distance_ratio[static_cast<std::size_t>(i)], ratios[i], 1e-6) << f << " " << i;
    }
  }
}

TEST(MetricUpgrade, JointSetsThatLeaveMoreThanOneQuadricAreRefusedInEveryFrame) {
  const std::vector<Eigen::Matrix4d> twists = uvs::sim::DhArm::puma560().twistsAtZero();
  std::mt19937_64 rng(4);
  for (const std::vector<int>& joints : std::vector<std::vector<int>>{{0, 1}, {3, 4}, {1, 2}, {3, 4, 5}})
    for (int f = 0; f < 5; ++f) {
      const MetricUpgrade up = metricUpgrade(operatorsIn(randomFrame(rng), twists, joints));
      EXPECT_FALSE(up.ok()) << "joints from " << joints.front() + 1 << ", frame " << f << ": accepted";
      EXPECT_EQ(up.status.code, uvs::common::StatusCode::degenerate);
      EXPECT_NE(up.status.message.find("more than one invariant quadric"), std::string::npos) << up.status.message;
    }
}

TEST(MetricUpgrade, OptionsOutOfRangeAreRefused) {
  uvs::projective::MetricUpgradeOptions o;
  o.min_gap = 1.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.null_floor = 0.0;
  EXPECT_THROW(metricUpgrade({Eigen::Matrix4d::Identity(), Eigen::Matrix4d::Identity()}, o), std::invalid_argument);
}

}  // namespace
