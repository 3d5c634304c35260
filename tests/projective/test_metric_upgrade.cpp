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

namespace {

// Noisy operators (each entry perturbed by 1e-3 of the operator's norm, in a first random frame), then the
// same operators in six other random frames: with the frame normalisation the invariants agree to 1e-7 deg
// and 1e-9 of the ratio in every frame; solved once in each frame, as before, they differ by far more.
TEST(MetricUpgrade, TheSameNoisyOperatorsGiveTheSameAnswerInEveryFrame) {
  const std::vector<Eigen::Matrix4d> twists = uvs::sim::DhArm::puma560().twistsAtZero();
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<Eigen::Matrix4d> noisy = operatorsIn(randomFrame(rng), twists, {0, 1, 2, 3, 4, 5});
  for (auto& H : noisy) H += 1e-3 * H.norm() / 4 * Eigen::Matrix4d::NullaryExpr([&] { return n01(rng); });
  uvs::projective::MetricUpgradeOptions once;
  once.normalise_frame = false;
  const MetricUpgrade reference = metricUpgrade(noisy);
  ASSERT_TRUE(reference.ok()) << reference.status.message;
  EXPECT_GT(reference.normalisation_passes, 1);
  EXPECT_LT(reference.normalisation_passes, 30);
  double spread_once = 0;
  std::vector<double> first_once;
  for (int f = 0; f < 6; ++f) {
    const Eigen::Matrix4d G = randomFrame(rng);
    std::vector<Eigen::Matrix4d> moved;
    for (const auto& H : noisy) moved.push_back(G * H * G.inverse());
    const MetricUpgrade up = metricUpgrade(moved), single = metricUpgrade(moved, once);
    ASSERT_TRUE(up.ok() && single.ok()) << f << ": " << up.status.message << single.status.message;
    for (std::size_t i = 0; i < 5; ++i) {
      EXPECT_NEAR(up.invariants.angle_deg[i], reference.invariants.angle_deg[i], 1e-7) << f << " " << i;
      EXPECT_NEAR(up.invariants.distance_ratio[i], reference.invariants.distance_ratio[i], 1e-9) << f << " " << i;
      if (f == 0) first_once.push_back(single.invariants.angle_deg[i]);
      spread_once = std::max(spread_once, std::abs(single.invariants.angle_deg[i] - first_once[i]));
    }
  }
  EXPECT_GT(spread_once, 0.05);  // deg: the single solve depends on the frame
}

}  // namespace

namespace {

// Accuracy: operators perturbed in the metric frame (1e-3 of their norm per entry), seen in random
// projective frames. Normalised, the RMS error of the axis angles is that of solving in the metric frame
// itself (measured over 200 draws: 0.024 deg against 0.023; 0.071 against 0.069 at 3e-3), where the single
// solve in the random frame gives 0.26 deg (0.94 at 3e-3; here, over 40 draws, 0.034 against 0.023).
TEST(MetricUpgrade, NormalisedIsAsAccurateAsSolvingInTheMetricFrame) {
  const std::vector<Eigen::Matrix4d> twists = uvs::sim::DhArm::puma560().twistsAtZero();
  const double angles[5] = {90, 0, 90, 90, 90};
  std::mt19937_64 rng(21);
  std::normal_distribution<double> n01(0.0, 1.0);
  uvs::projective::MetricUpgradeOptions once;
  once.normalise_frame = false;
  double e_normalised = 0, e_once = 0, e_metric = 0;
  for (int draw = 0; draw < 40; ++draw) {
    const Eigen::Matrix4d G = randomFrame(rng);
    std::vector<Eigen::Matrix4d> metric, seen;
    for (Eigen::Matrix4d T : twists) {
      T += 1e-3 * T.norm() / 4 * Eigen::Matrix4d::NullaryExpr([&] { return n01(rng); });
      metric.push_back(T);
      seen.push_back(G * T * G.inverse());
    }
    const MetricUpgrade a = metricUpgrade(seen), b = metricUpgrade(seen, once), c = metricUpgrade(metric, once);
    ASSERT_TRUE(a.ok() && b.ok() && c.ok()) << draw << ": " << a.status.message << b.status.message;
    for (std::size_t i = 0; i < 5; ++i) {
      e_normalised += std::pow(a.invariants.angle_deg[i] - angles[i], 2);
      e_once += std::pow(b.invariants.angle_deg[i] - angles[i], 2);
      e_metric += std::pow(c.invariants.angle_deg[i] - angles[i], 2);
    }
  }
  EXPECT_LT(std::sqrt(e_normalised), 1.2 * std::sqrt(e_metric));
  EXPECT_LT(std::sqrt(e_normalised), std::sqrt(e_once));  // heavy-tailed: a few bad frames make the 0.26 above
}

}  // namespace
