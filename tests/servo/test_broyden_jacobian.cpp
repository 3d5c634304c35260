// The Broyden estimator: the secant condition, what it leaves unchanged, convergence to a linear map's
// matrix under steps that span the space, the step gate, initial Jacobians from probes, bad input.
#include "uvs/servo/BroydenJacobian.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

namespace {

using namespace uvs;

using uvs::servo::BroydenJacobian;
using uvs::servo::BroydenOptions;

Eigen::MatrixXd randomMatrix(int r, int c, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd M(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) M(i, j) = n(rng);
  return M;
}

TEST(BroydenJacobian, SatisfiesTheSecantAndKeepsOrthogonalDirections) {
  std::mt19937_64 rng(3);
  const Eigen::MatrixXd J0 = randomMatrix(16, 6, rng);
  servo::BroydenJacobian b(J0);
  const Eigen::VectorXd dq = randomMatrix(6, 1, rng), ds = randomMatrix(16, 1, rng);
  ASSERT_TRUE(b.update(ds, dq));
  EXPECT_LT((b.jacobian() * dq - ds).norm(), 1e-12 * ds.norm());
  // A direction orthogonal to dq is mapped as before.
  Eigen::VectorXd w = randomMatrix(6, 1, rng);
  w -= w.dot(dq) / dq.squaredNorm() * dq;
  EXPECT_LT(((b.jacobian() - J0) * w).norm(), 1e-12 * (J0 * w).norm());
  EXPECT_EQ(b.updates(), 1);
}

TEST(BroydenJacobian, LearnsALinearMapFromSpanningSteps) {
  std::mt19937_64 rng(4);
  const Eigen::MatrixXd A = randomMatrix(16, 6, rng);
  servo::BroydenJacobian b(Eigen::MatrixXd::Zero(16, 6));
  for (int k = 0; k < 200; ++k) {
    const Eigen::VectorXd dq = randomMatrix(6, 1, rng);
    b.update(A * dq, dq);
  }
  EXPECT_LT((b.jacobian() - A).norm(), 1e-6 * A.norm());
}

TEST(BroydenJacobian, WeightedUpdateMovesPartWayAndTheStepGateHolds) {
  std::mt19937_64 rng(5);
  const Eigen::MatrixXd J0 = randomMatrix(4, 3, rng);
  servo::BroydenOptions o;
  o.weight = 0.25;
  o.min_step = 0.1;
  servo::BroydenJacobian b(J0, o);
  const Eigen::VectorXd small = Eigen::Vector3d(0.01, 0.0, 0.0), dq = Eigen::Vector3d(0.3, -0.2, 0.1);
  const Eigen::VectorXd ds = randomMatrix(4, 1, rng);
  EXPECT_FALSE(b.update(ds, small));
  EXPECT_EQ(b.jacobian(), J0);
  ASSERT_TRUE(b.update(ds, dq));
  // J dq moves a quarter of the way from J0 dq to ds.
  EXPECT_LT((b.jacobian() * dq - (J0 * dq + 0.25 * (ds - J0 * dq))).norm(), 1e-12);
  EXPECT_FALSE(b.update(Eigen::VectorXd::Constant(4, NAN), dq));
}

TEST(BroydenJacobian, InitialJacobianFromProbesIsExactForALinearMap) {
  std::mt19937_64 rng(6);
  const Eigen::MatrixXd A = randomMatrix(8, 6, rng);
  const Eigen::VectorXd s0 = randomMatrix(8, 1, rng);
  Eigen::VectorXd steps(6);
  steps << 0.01, -0.02, 0.03, 0.01, 0.05, -0.01;
  Eigen::MatrixXd probes(8, 6);
  for (int j = 0; j < 6; ++j) probes.col(j) = s0 + A.col(j) * steps(j);
  EXPECT_LT((uvs::servo::initialFromProbes(s0, probes, steps) - A).norm(), 1e-10);
  steps(2) = 0.0;
  EXPECT_THROW(uvs::servo::initialFromProbes(s0, probes, steps), std::invalid_argument);
}

TEST(BroydenJacobian, RejectsBadInput) {
  EXPECT_THROW(servo::BroydenJacobian(Eigen::MatrixXd()), std::invalid_argument);
  servo::BroydenOptions o;
  o.weight = 0.0;
  EXPECT_THROW(servo::BroydenJacobian(Eigen::MatrixXd::Identity(2, 2), o), std::invalid_argument);
  servo::BroydenJacobian b(Eigen::MatrixXd::Identity(3, 2));
  EXPECT_THROW(b.update(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(2)), std::invalid_argument);
}

}  // namespace
