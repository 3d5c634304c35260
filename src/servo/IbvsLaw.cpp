#include "uvs/servo/IbvsLaw.h"

#include "uvs/servo/TwistLimits.h"

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/vs/vpServo.h>

#include <Eigen/Eigenvalues>

#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace uvs::servo {

void IbvsLawOptions::validate() const {
  auto fail = [](const char* field, double value, const char* what) {
    throw std::invalid_argument(std::string("IbvsLawOptions: '") + field + "' " + what + " (got " +
                                std::to_string(value) + ")");
  };
  if (!(lambda > 0.0) || !std::isfinite(lambda)) fail("lambda", lambda, "must be finite and > 0");
  if (!(damping >= 0.0) || !std::isfinite(damping)) fail("damping", damping, "must be finite and >= 0");
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) fail("rank_tolerance", rank_tolerance, "must be in (0, 1)");
  if (!(max_linear_speed >= 0.0)) fail("max_linear_speed", max_linear_speed, "must be >= 0 (0 = no limit)");
  if (!(max_angular_speed >= 0.0)) fail("max_angular_speed", max_angular_speed, "must be >= 0 (0 = no limit)");
}

IbvsLaw::IbvsLaw(const IbvsLawOptions& options) : options_(options) { options_.validate(); }

IbvsLawStatus IbvsLaw::compute(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 6>>& L,
                               const Eigen::Ref<const Eigen::VectorXd>& e, const Eigen::VectorXd* sdot_star,
                               common::Vector6d& v) const {
  assert(L.rows() == e.rows());
  assert(sdot_star == nullptr || sdot_star->rows() == e.rows());
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  // Normal equations: L⁺ r = V diag(1/(sigma_i² + mu²)) Vᵀ Lᵀ r over the kept directions.
  const Matrix6d A = L.transpose().lazyProduct(L);
  common::Vector6d b = -options_.lambda * L.transpose().lazyProduct(e);
  if (sdot_star) b.noalias() += L.transpose().lazyProduct(*sdot_star);

  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(A);
  const common::Vector6d& s2 = eig.eigenvalues();  // ascending, sigma_i²
  const double s2_max = std::max(s2(5), 0.0);
  const double keep = options_.rank_tolerance * options_.rank_tolerance * s2_max;
  const double mu2 = options_.damping * options_.damping;

  IbvsLawStatus status;
  const common::Vector6d c = eig.eigenvectors().transpose() * b;
  common::Vector6d y = common::Vector6d::Zero();
  for (int i = 0; i < 6; ++i) {
    if (s2(i) > keep && s2(i) > 0.0) {
      y(i) = c(i) / (s2(i) + mu2);
      ++status.rank;
    }
  }
  v.noalias() = eig.eigenvectors() * y;
  status.condition = status.rank == 6 ? std::sqrt(s2_max / s2(0)) : std::numeric_limits<double>::infinity();

  status.scale = scaleToSpeed(v, options_.max_linear_speed, options_.max_angular_speed);
  return status;
}

vpColVector feedForwardTerm(const vpServo& task, const vpColVector& sdot_star) {
  const vpMatrix Lp = task.getTaskJacobianPseudoInverse();
  if (Lp.getCols() != sdot_star.getRows())
    throw std::invalid_argument("feedForwardTerm: ds*/dt has " + std::to_string(sdot_star.getRows()) +
                                " rows but the task has dimension " + std::to_string(Lp.getCols()));
  return Lp * sdot_star;
}

}  // namespace uvs::servo
