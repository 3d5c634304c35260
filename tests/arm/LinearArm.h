#pragma once
// Test plants of the arm servo: stacked features linear in the joints, s(q) = s0 + A q, and a Jacobian held
// fixed (the exact A, or a wrong one).
#include <Eigen/Core>

#include <random>

#include "uvs/arm/ImageJacobians.h"

namespace uvs::test {

using arm::Vector6;

struct LinearWorld {
  Eigen::MatrixXd A;
  Eigen::VectorXd s0;
  /// `markers` markers x 2 cameras; A ~ N(0, 100²) per entry, s0 ~ 300 + N(0, 100²), from `seed`.
  LinearWorld(int markers, unsigned seed) : A(4 * markers, 6), s0(4 * markers) {
    std::mt19937 g(seed);
    std::normal_distribution<double> n(0.0, 100.0);
    for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = n(g);
    for (Eigen::Index i = 0; i < s0.size(); ++i) s0(i) = 300 + n(g);
  }
  void pixels(const Vector6& q, Eigen::Matrix2Xd& l, Eigen::Matrix2Xd& r) const { arm::unstackFeatures(s0 + A * q, l, r); }
};

class FixedJacobian final : public arm::ArmImageJacobian {
 public:
  explicit FixedJacobian(Eigen::MatrixXd J) : J_(std::move(J)) {}
  bool jacobian(const Vector6&, const Eigen::Matrix2Xd&, const Eigen::Matrix2Xd&, Eigen::MatrixXd& J) override {
    J = J_;
    return true;
  }

 private:
  Eigen::MatrixXd J_;
};

}  // namespace uvs::test
