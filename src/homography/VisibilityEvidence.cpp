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

using PointJacobians = TransferJacobians;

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

common::Result<Matrix8d> candidateInformation(const Solution& c, const Matrix2Xd& m_star) {
  const CandidateLinearisation lin(c);
  Matrix8d information = Matrix8d::Zero();
  PointJacobians pj;
  for (Eigen::Index j = 0; j < m_star.cols(); ++j) {
    if (!lin.at(m_star.col(j), pj))
      return common::Status::failure(common::StatusCode::outside_domain,
                                     "point " + std::to_string(j + 1) + " maps to infinity");
    information.noalias() += pj.J.transpose() * pj.W * pj.J;
  }
  return information;
}

common::Result<Matrix8d> candidateCovariance(const Matrix8d& information, double sigma) {
  Matrix8d cov;
  if (!scaledInverse<8>(information, sigma, cov))
    return common::Status::failure(common::StatusCode::degenerate, "the points do not determine the candidate");
  return cov;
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

  const CandidateLinearisation& linearisation() const { return lin_; }

  // What the gradients of the constraints touch of theta = (omega, delta_t, delta_n): omega (the current
  // image's constraints) and delta_n (both), indices 0-2 and 6-7. The covariance's rows there (5 x 8) and its
  // block there (5 x 5), for pairEvidence.
  static constexpr int kTouched[5] = {0, 1, 2, 6, 7};
  static void touchedBlocks(const Matrix8d& cov, Eigen::Matrix<double, 5, 8>& rows, Eigen::Matrix<double, 5, 5>& block) {
    for (int r = 0; r < 5; ++r) rows.row(r) = cov.row(kTouched[r]);
    for (int c = 0; c < 5; ++c) block.col(c) = rows.col(kTouched[c]);
  }

  // evidence() of both of point j's constraints (reference, then current) with its Jacobians pj and the
  // covariance's touched rows and block: the same quantities from the gradients' non-zero entries only
  // (the reference constraint's gradient is zero but in delta_n, the current one's in delta_t), about half the
  // products of the dense form.
  void pairEvidence(const Eigen::Vector2d& m_star_j, const Eigen::Vector2d& m_j, const PointJacobians& pj, double sigma,
                    const Eigen::Matrix<double, 5, 8>& rows, const Eigen::Matrix<double, 5, 5>& block,
                    ConstraintEvidence out[2]) const {
    const Eigen::Matrix<double, 8, 2> JW = pj.J.transpose() * pj.W;
    const Eigen::Matrix<double, 5, 2> K = rows * JW;  // the touched rows of Sigma_theta J_jᵀ W_j
    {  // reference: g = n ᵀ u*, gradient (0, 0, Bᵀ u*)
      const Vector3d mb = m_star_j.homogeneous();
      const double len = mb.norm();
      const Vector3d u = mb / len;
      out[0].g = c_.n.dot(u);
      const Eigen::Vector2d gn = B_.transpose() * u;
      const Eigen::Vector2d dm = (c_.n.head<2>() - out[0].g * u.head<2>()) / len;
      const double var = gn.dot(block.bottomRightCorner<2, 2>() * gn);
      const double cross = -gn.dot(K.bottomRows<2>() * (pj.A * dm));
      out[0].sd = std::sqrt(std::max(var + sigma * sigma * dm.squaredNorm() + 2.0 * cross, 1e-300));
    }
    {  // current: g = (R n)ᵀ u, gradient ((R n) x u, 0, (R B)ᵀ u)
      const Vector3d mb = m_j.homogeneous();
      const double len = mb.norm();
      const Vector3d u = mb / len;
      out[1].g = Rn_.dot(u);
      Eigen::Matrix<double, 5, 1> grad;
      grad.head<3>() = Rn_.cross(u);
      grad.tail<2>() = RB_.transpose() * u;
      const Eigen::Vector2d dm = (Rn_.head<2>() - out[1].g * u.head<2>()) / len;
      const double var = grad.dot(block * grad);
      const double cross = grad.dot(K * dm);
      out[1].sd = std::sqrt(std::max(var + sigma * sigma * dm.squaredNorm() + 2.0 * cross, 1e-300));
    }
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
      if (z < out.z || !out.point) {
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

bool candidateEvidence(const Solution& c, const Matrix2Xd& m_star, const Matrix2Xd& m, double sigma,
                       std::vector<TransferJacobians>& work, Matrix8d& information, Matrix8d& cov,
                       VisibilityMargin& margin) {
  const ConstraintModel model(c);
  const Eigen::Index n = m_star.cols();
  if (static_cast<Eigen::Index>(work.size()) < n) work.resize(static_cast<std::size_t>(n));
  // candidateInformation and candidateCovariance, the Jacobians kept.
  bool determined = false;
  if (sigma > 0) {
    information.setZero();
    determined = true;
    for (Eigen::Index j = 0; j < n && determined; ++j) {
      PointJacobians& pj = work[static_cast<std::size_t>(j)];
      if (!model.linearisation().at(m_star.col(j), pj)) determined = false;
      else information.noalias() += pj.J.transpose() * pj.W * pj.J;
    }
    determined = determined && scaledInverse<8>(information, sigma, cov);
  }
  // visibilityMargin with them (a point that maps to infinity leaves the information undetermined: no
  // covariance, no correlation terms).
  margin = VisibilityMargin();
  if (sigma != 0.0 && !determined) return determined;
  Eigen::Matrix<double, 5, 8> rows;
  Eigen::Matrix<double, 5, 5> block;
  if (determined) ConstraintModel::touchedBlocks(cov, rows, block);
  ConstraintEvidence e[2];
  for (Eigen::Index j = 0; j < n; ++j) {
    if (determined) {
      model.pairEvidence(m_star.col(j), m.col(j), work[static_cast<std::size_t>(j)], sigma, rows, block, e);
    } else {  // no noise: the signs alone
      e[0] = model.evidence(m_star.col(j), nullptr, true, sigma, nullptr);
      e[1] = model.evidence(m.col(j), nullptr, false, sigma, nullptr);
    }
    for (int k = 0; k < 2; ++k) {
      const double z = sigma == 0.0 ? (e[k].g > 0 ? std::numeric_limits<double>::infinity()
                                                  : -std::numeric_limits<double>::infinity())
                                    : e[k].g / e[k].sd;
      if (z < kNearBorder) ++margin.near_border;
      if (z < margin.z || !margin.point) {
        margin.z = z;
        margin.g = e[k].g;
        margin.point = static_cast<int>(j);
        margin.reference = k == 0;
      }
    }
  }
  margin.z_corrected = std::isfinite(margin.z) ? margin.z - expectedMinimumOfNormals(margin.near_border) : margin.z;
  return determined;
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

void FalseSolutionDetectorOptions::validate() const {
  if (!(threshold >= 0) || !std::isfinite(threshold))
    throw std::invalid_argument("FalseSolutionDetectorOptions: 'threshold' must be finite and >= 0");
  if (!(drift >= 0) || !std::isfinite(drift))
    throw std::invalid_argument("FalseSolutionDetectorOptions: 'drift' must be finite and >= 0");
}

FalseSolutionDetector::FalseSolutionDetector(const FalseSolutionDetectorOptions& options) : revise_(options.revise) {
  options.validate();
  a_.threshold = b_.threshold = options.threshold;
  a_.drift = b_.drift = options.drift;
}

void FalseSolutionDetector::reset() {
  a_.reset();
  b_.reset();
  true_.reset();
  k_.reset();
  k_first_.reset();
  revisions_ = 0;
}

void FalseSolutionDetector::impose(int iteration, int believed_true) {
  if (!k_) k_ = k_first_ = iteration;
  true_ = believed_true;
}

FalseSolutionDetector::Event FalseSolutionDetector::add(int iteration, double z_a, double z_b) {
  const bool a_false = a_.add(z_a), b_false = b_.add(z_b);
  if (!true_) {
    if (a_false == b_false) return Event::none;  // no evidence, or against both: stay with the mean
    true_ = a_false ? 1 : 0;
    k_ = k_first_ = iteration;
    return Event::decided;
  }
  const CusumTest& believed = *true_ == 0 ? a_ : b_;
  const CusumTest& other = *true_ == 0 ? b_ : a_;
  if (revise_ && believed.S >= believed.threshold && believed.S > other.S) {
    true_ = 1 - *true_;
    k_ = iteration;
    ++revisions_;
    return Event::revised;
  }
  return Event::none;
}

}  // namespace uvs::homography
