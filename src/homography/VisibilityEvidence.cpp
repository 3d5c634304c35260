#include "uvs/homography/VisibilityEvidence.h"
#include "uvs/common/Skew.h"
#include "uvs/common/TangentBasis.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace uvs::homography {

namespace {

// M⁻¹ scaled by sigma², when M is determined: false when its LDLT fails or a pivot vanishes against the largest.
template <int N>
bool scaledInverse(const Eigen::Matrix<double, N, N>& information, double sigma, Eigen::Matrix<double, N, N>& cov) {
  const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(information);
  const auto d = ldlt.vectorD();
  if (ldlt.info() != Eigen::Success || !(d.minCoeff() > 1e-12 * std::max(1.0, d.maxCoeff()))) return false;
  cov = (sigma * sigma) * ldlt.solve(Eigen::Matrix<double, N, N>::Identity());
  return true;
}

// d pi(p) / d p at p (2 x 3); p.z() != 0.
Eigen::Matrix<double, 2, 3> projectionJacobian(const Vector3d& p) {
  Eigen::Matrix<double, 2, 3> d;
  d << 1 / p.z(), 0, -p.x() / (p.z() * p.z()), 0, 1 / p.z(), -p.y() / (p.z() * p.z());
  return d;
}

// One point's transfer Jacobians at candidate c: J = d pi(H(theta) m*) / d theta (2 x 8) and
// A = d pi(H m*) / d m* (2 x 2).
struct PointJacobians {
  Eigen::Matrix<double, 2, 8> J;
  Eigen::Matrix2d A, W;  ///< W = (I + A Aᵀ)⁻¹, the residual's information in units of 1 / sigma²
};

// Candidate c's transfer, linearised: at() gives a point's Jacobians, false when the point maps to infinity.
class CandidateLinearisation {
 public:
  explicit CandidateLinearisation(const Solution& c)
      : c_(c),
        n_(c.n.norm() > 0.5 ? c.n : Vector3d::UnitZ()),  // a pure rotation has no normal: any will do
        B_(common::tangentBasis(n_)),
        H_(c.R + c.t * n_.transpose()) {}

  bool at(const Eigen::Vector2d& m_star, PointJacobians& out) const {
    const Vector3d ms = m_star.homogeneous();
    const Vector3d p = H_ * ms;
    if (!(std::abs(p.z()) > 1e-12)) return false;
    Eigen::Matrix<double, 3, 8> dp;
    dp.leftCols<3>() = -common::skew(c_.R * ms);                  // d p / d omega
    dp.middleCols<3>(3) = n_.dot(ms) * Matrix3d::Identity();      // d p / d delta_t
    dp.rightCols<2>() = c_.t * (B_.transpose() * ms).transpose();  // d p / d delta_n
    const Eigen::Matrix<double, 2, 3> dpi = projectionJacobian(p);
    out.J.noalias() = dpi * dp;
    out.A.noalias() = dpi * H_.leftCols<2>();
    out.W = (Eigen::Matrix2d::Identity() + out.A * out.A.transpose()).inverse();
    return true;
  }

 private:
  const Solution& c_;
  Vector3d n_;
  Eigen::Matrix<double, 3, 2> B_;
  Matrix3d H_;
};

}  // namespace

Eigen::Matrix2d transferJacobian(const Matrix3d& H, const Eigen::Vector2d& m_star) {
  const Vector3d p = H * m_star.homogeneous();
  if (!(std::abs(p.z()) > 1e-12)) return Eigen::Matrix2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return projectionJacobian(p) * H.leftCols<2>();
}

bool candidateInformation(const Solution& c, const Matrix2Xd& m_star, Matrix8d& information) {
  const CandidateLinearisation lin(c);
  information.setZero();
  PointJacobians pj;
  for (Eigen::Index j = 0; j < m_star.cols(); ++j) {
    if (!lin.at(m_star.col(j), pj)) return false;
    information.noalias() += pj.J.transpose() * pj.W * pj.J;
  }
  return true;
}

bool candidateCovariance(const Matrix8d& information, double sigma, Matrix8d& cov) {
  return scaledInverse<8>(information, sigma, cov);
}

double expectedMinimumOfNormals(int k) {
  if (k <= 1) return 0.0;
  // E[max of k] = ∫ x k φ(x) Φ(x)^(k-1) dx on [-12, 12] (trapezoid, 4800 steps), once per k up to 512.
  static const std::vector<double> table = [] {
    std::vector<double> t(513, 0.0);
    const int steps = 4800;
    const double a = -12.0, h = 24.0 / steps;
    for (int kk = 2; kk <= 512; ++kk) {
      double sum = 0.0;
      for (int i = 0; i <= steps; ++i) {
        const double x = a + i * h;
        const double phi = std::exp(-0.5 * x * x) / std::sqrt(2.0 * EIGEN_PI);
        const double Phi = 0.5 * std::erfc(-x / std::sqrt(2.0));
        const double f = x * kk * phi * std::pow(Phi, kk - 1);
        sum += (i == 0 || i == steps ? 0.5 : 1.0) * f;
      }
      t[static_cast<std::size_t>(kk)] = -sum * h;
    }
    return t;
  }();
  return table[static_cast<std::size_t>(std::min(k, 512))];
}

namespace {

// What every constraint of candidate c shares (its normal in both frames, their tangent bases, its
// linearisation), so that a margin over 2n constraints computes it once and each point's Jacobians once.
class ConstraintModel {
 public:
  explicit ConstraintModel(const Solution& c)
      : c_(c), Rn_(c.R * c.n), B_(common::tangentBasis(c.n)), RB_(c.R * B_), lin_(c) {}

  // pj: the point's transfer Jacobians (nullptr when it maps to infinity: no correlation term).
  ConstraintEvidence evidence(const Eigen::Vector2d& bearing_point, const PointJacobians* pj, bool reference,
                              double sigma, const Matrix8d* cov) const {
    const Vector3d mb = bearing_point.homogeneous();
    const double len = mb.norm();
    const Vector3d u = mb / len;
    const Vector3d& normal = reference ? c_.n : Rn_;
    ConstraintEvidence out;
    out.g = normal.dot(u);
    if (sigma == 0.0 || !cov) {
      out.sd = sigma == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
      return out;
    }
    Eigen::Matrix<double, 8, 1> grad = Eigen::Matrix<double, 8, 1>::Zero();
    if (reference) {
      grad.tail<2>() = B_.transpose() * u;
    } else {
      grad.head<3>() = Rn_.cross(u);
      grad.tail<2>() = RB_.transpose() * u;
    }
    // The bearing's own noise: d g / d m_xy = (normal_xy - g u_xy) / len. The same pixels moved the candidate:
    // Cov(theta, eps_j) = Sigma_theta J_jᵀ W_j, and Cov(theta, eps*_j) = -Sigma_theta J_jᵀ W_j A_j.
    const Eigen::Vector2d dm = (normal.head<2>() - out.g * u.head<2>()) / len;
    double cross = 0.0;
    if (pj) {
      const Eigen::Matrix<double, 8, 2> K = *cov * pj->J.transpose() * pj->W;
      cross = reference ? -grad.dot(K * (pj->A * dm)) : grad.dot(K * dm);
    }
    out.sd = std::sqrt(std::max(grad.dot(*cov * grad) + sigma * sigma * dm.squaredNorm() + 2.0 * cross, 1e-300));
    return out;
  }

  // The point's Jacobians into pj, or nullptr when there is no noise term to correlate or it maps to infinity.
  const PointJacobians* jacobians(const Eigen::Vector2d& m_star, double sigma, const Matrix8d* cov,
                                  PointJacobians& pj) const {
    return sigma != 0.0 && cov && lin_.at(m_star, pj) ? &pj : nullptr;
  }

 private:
  const Solution& c_;
  Vector3d Rn_;
  Eigen::Matrix<double, 3, 2> B_, RB_;
  CandidateLinearisation lin_;
};

}  // namespace

ConstraintEvidence visibilityConstraint(const Solution& c, const Matrix2Xd& m_star, const Matrix2Xd& m, Eigen::Index j,
                                        bool reference, double sigma, const Matrix8d* cov) {
  const ConstraintModel model(c);
  PointJacobians pj;
  return model.evidence((reference ? m_star : m).col(j), model.jacobians(m_star.col(j), sigma, cov, pj), reference,
                        sigma, cov);
}

VisibilityMargin visibilityMargin(const Solution& c, const Matrix2Xd& m_star, const Matrix2Xd& m, double sigma,
                                  const Matrix8d* cov) {
  VisibilityMargin out;
  if (sigma != 0.0 && !cov) return out;
  const ConstraintModel model(c);
  PointJacobians pj;
  for (Eigen::Index j = 0; j < m_star.cols(); ++j) {
    const PointJacobians* jac = model.jacobians(m_star.col(j), sigma, cov, pj);
    for (const bool reference : {true, false}) {
      const ConstraintEvidence e = model.evidence((reference ? m_star : m).col(j), jac, reference, sigma, cov);
      const double z = sigma == 0.0 ? (e.g > 0 ? std::numeric_limits<double>::infinity()
                                               : -std::numeric_limits<double>::infinity())
                                    : e.g / e.sd;
      if (z < kNearBorder) ++out.near_border;
      if (z < out.z || out.point < 0) {
        out.z = z;
        out.g = e.g;
        out.point = static_cast<int>(j);
        out.reference = reference;
      }
    }
  }
  out.z_corrected = std::isfinite(out.z) ? out.z - expectedMinimumOfNormals(out.near_border) : out.z;
  return out;
}

double taskSigma(const Matrix8d& information, double sigma) {
  Eigen::Matrix<double, 6, 6> cov;
  if (!scaledInverse<6>(information.topLeftCorner<6, 6>(), sigma, cov)) return std::numeric_limits<double>::infinity();
  return std::sqrt(std::max(0.0, cov.block<3, 3>(3, 3).trace() + cov.block<3, 3>(0, 0).trace() / 4.0));
}

bool CusumTest::add(double z) {
  if (z < std::numeric_limits<double>::infinity()) S = std::max(0.0, S + (-z) - drift);  // +inf, NaN: no evidence
  return S >= threshold;
}

FalseSolutionDetector::FalseSolutionDetector(double threshold, double drift, bool revise) : revise_(revise) {
  a_.threshold = b_.threshold = threshold;
  a_.drift = b_.drift = drift;
}

void FalseSolutionDetector::reset() {
  a_.reset();
  b_.reset();
  true_ = k_ = k_first_ = -1;
  revisions_ = 0;
}

void FalseSolutionDetector::impose(int iteration, int believed_true) {
  if (k_ < 0) k_ = k_first_ = iteration;
  true_ = believed_true;
}

FalseSolutionDetector::Event FalseSolutionDetector::add(int iteration, double z_a, double z_b) {
  const bool a_false = a_.add(z_a), b_false = b_.add(z_b);
  if (true_ < 0) {
    if (a_false == b_false) return Event::none;  // no evidence, or against both: stay with the mean
    true_ = a_false ? 1 : 0;
    k_ = k_first_ = iteration;
    return Event::decided;
  }
  const CusumTest& believed = true_ == 0 ? a_ : b_;
  const CusumTest& other = true_ == 0 ? b_ : a_;
  if (revise_ && believed.S >= believed.threshold && believed.S > other.S) {
    true_ = 1 - true_;
    k_ = iteration;
    ++revisions_;
    return Event::revised;
  }
  return Event::none;
}

}  // namespace uvs::homography
