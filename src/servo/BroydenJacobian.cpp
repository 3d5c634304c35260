#include "uvs/servo/BroydenJacobian.h"

#include <stdexcept>
#include <string>

namespace uvs::servo {

void BroydenOptions::validate() const {
  if (!(min_step >= 0)) throw std::invalid_argument("BroydenOptions: 'min_step' must be >= 0");
  if (!(weight > 0 && weight <= 1)) throw std::invalid_argument("BroydenOptions: 'weight' must be in (0, 1]");
}

BroydenJacobian::BroydenJacobian(Eigen::MatrixXd J0, BroydenOptions options)
    : J_(std::move(J0)), r_(J_.rows()), options_(options) {
  options_.validate();
  if (J_.size() == 0) throw std::invalid_argument("BroydenJacobian: the initial Jacobian is empty");
  if (!J_.allFinite()) throw std::invalid_argument("BroydenJacobian: the initial Jacobian is not finite");
}

bool BroydenJacobian::update(const Eigen::VectorXd& ds, const Eigen::VectorXd& dq) {
  if (ds.size() != J_.rows() || dq.size() != J_.cols())
    throw std::invalid_argument("BroydenJacobian::update: sizes " + std::to_string(ds.size()) + ", " +
                                std::to_string(dq.size()) + " do not match a " + std::to_string(J_.rows()) + " x " +
                                std::to_string(J_.cols()) + " Jacobian");
  const double n2 = dq.squaredNorm();
  if (!(n2 >= options_.min_step * options_.min_step) || n2 == 0.0 || !ds.allFinite() || !dq.allFinite()) return false;
  r_.noalias() = ds - J_ * dq;
  J_.noalias() += (options_.weight / n2) * r_ * dq.transpose();
  ++updates_;
  return true;
}

Eigen::MatrixXd initialFromProbes(const Eigen::VectorXd& s0, const Eigen::MatrixXd& s_probes, const Eigen::VectorXd& steps) {
  if (s_probes.rows() != s0.size() || s_probes.cols() != steps.size() || steps.size() == 0)
    throw std::invalid_argument("initialFromProbes: expected one probe column per step, each as long as s0");
  Eigen::MatrixXd J(s0.size(), steps.size());
  for (Eigen::Index j = 0; j < steps.size(); ++j) {
    if (!(steps(j) != 0.0)) throw std::invalid_argument("initialFromProbes: probe step " + std::to_string(j) + " is zero");
    J.col(j) = (s_probes.col(j) - s0) / steps(j);
  }
  return J;
}

}  // namespace uvs::servo
