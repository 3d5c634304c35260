#pragma once
/// \file VisibilityEvidence.h
/// How strongly a decomposition candidate violates the visibility constraint, against what the pixel noise
/// can produce, and the sequential test that turns it into a decision (HomographyServo's switching mode).
///
/// ## The normalised margin
/// A candidate (R, t, n) is visible when every constraint n ᵀ m̂*_j > 0 and (R n)ᵀ m̂_j > 0 holds (m̂ the unit
/// bearing of the normalised point). Noise moves the constraints through the candidate: the images give
/// H = R + t nᵀ up to noise, and (R, t, n) move with it. To first order, with the candidate's local
/// coordinates theta = (omega, delta_t, delta_n) (R <- exp([omega]x) R, t <- t + delta_t, n <- n + B delta_n,
/// B a basis of the tangent plane at n: 8 numbers, H's 8 degrees of freedom), both images carrying noise
/// sigma per normalised coordinate (m̃* = m* + eps*, m̃ = m + eps), the transfer residual of point j is
///   r_j = m̃_j - pi(H(theta) m̃*_j) = eps_j - A_j eps*_j - J_j delta_theta,
///   A_j = d pi(H m*) / d m*_j (2 x 2),  J_j = d pi(H(theta) m*_j) / d theta (2 x 8),
/// of covariance sigma² (I + A_j A_jᵀ): the reference image's noise is magnified by the transfer (A ~ 2 I when
/// the current view is twice closer than the reference, ~ I/2 twice farther). The first-order covariance of
/// theta estimated from all points is then
///   Sigma_theta = sigma² M⁻¹,  M = sum_j J_jᵀ W_j J_j,  W_j = (I + A_j A_jᵀ)⁻¹
/// (2 sigma² (Jᵀ J)⁻¹ when A = I), and the pixels that moved the candidate are those of the bearings:
/// delta_theta = M⁻¹ sum_j J_jᵀ W_j (eps_j - A_j eps*_j) correlates with each bearing's own noise. The
/// standard deviation of a constraint g = normal(theta)ᵀ m̂ is
///   var g = ∇gᵀ Sigma_theta ∇g + sigma² |d g/d m|² + 2 ∇gᵀ Cov(theta, eps) d g/d m,
///   Cov(theta, eps_j) = Sigma_theta J_jᵀ W_j,  Cov(theta, eps*_j) = -Sigma_theta J_jᵀ W_j A_j,
/// and the margin of the candidate is
///   z = min_j  g_j / sd(g_j)   over the 2n constraints g_j,
/// so z < 0 is a violation and -z says by how many standard deviations. As t -> 0 the normal is
/// unobservable: M loses rank, the standard deviations grow, and z says nothing, as it should.
/// tests/homography/test_visibility_evidence.cpp checks Sigma_theta and every sd(g_j) against a Monte Carlo
/// of the DLT on noisy images at closer, equal and farther views.
///
/// ## The sequential test
/// Page's one-sided CUSUM per candidate, S <- max(0, S + (-z) - drift), crosses `threshold` when the
/// violations are persistently beyond noise: a single noisy iteration with z = -2 adds 1.5 with the default
/// drift 0.5 and threshold 5 (at least four iterations of z = -2, or one of z = -5.5). For a candidate
/// exactly on the border (z ~ N(0, 1)) the mean number of iterations to a false alarm is about 900 (Page
/// 1954, with h = 5, k = 0.5), far beyond a servo run, while a real violation (z falling steadily below -1)
/// is found within a few iterations of becoming significant. z is a minimum over 2n constraints: with k of
/// them on the border it drifts by E[min of k N(0, 1)] (-0.56, -1.03, -1.42 for k = 2, 4, 8) and the false
/// alarm came after 38, 10 and 6 iterations; the test accumulates z minus that expectation (z_corrected). Without noise, z is huge at the first
/// violation and the test decides there, as the paper's rule does.

#include <Eigen/Core>

#include <limits>
#include <optional>
#include <vector>

#include "uvs/common/Status.h"
#include "uvs/homography/Homography.h"

namespace uvs::homography {

using Matrix8d = Eigen::Matrix<double, 8, 8>;

/// A = d pi(H m*) / d m* (2 x 2), the transfer's image Jacobian at m*: how the reference image's noise reaches
/// the current one. NaN when m* maps to infinity.
Eigen::Matrix2d transferJacobian(const Matrix3d& H, const Eigen::Vector2d& m_star);
/// The information M = sum_j J_jᵀ (I + A_j A_jᵀ)⁻¹ J_j of theta = (omega, delta_t, delta_n) of candidate c, in
/// units of 1 / sigma² (see above). Fails (outside_domain) when a point maps to infinity.
common::Result<Matrix8d> candidateInformation(const Solution& c, const Matrix2Xd& m_star);
/// First-order covariance sigma² M⁻¹ of theta, noise `sigma` per normalised coordinate in both images.
/// Fails (degenerate) when the points do not determine theta (rank-deficient M, e.g. t = 0 leaves n free).
common::Result<Matrix8d> candidateCovariance(const Matrix8d& information, double sigma);

struct VisibilityMargin {
  double z = std::numeric_limits<double>::infinity();  ///< min_j g_j / sd(g_j); +inf when undetermined
  /// The constraints within kNearBorder standard deviations of the border (z_j < 3), and z corrected for
  /// taking the minimum of that many: z - E[min of k N(0, 1)], which a border with k constraints on it gives
  /// the mean the one-constraint CUSUM was designed for (0). The sequential test accumulates this one.
  int near_border = 0;
  double z_corrected = std::numeric_limits<double>::infinity();
  double g = 0;          ///< the raw constraint n ᵀ m̂* or (R n)ᵀ m̂ at that minimum
  std::optional<int> point;  ///< which point (0-based); none when undetermined
  bool reference = false;  ///< the constraint is in the reference image (n ᵀ m̂*), else in the current one
};

/// One visibility constraint g = n ᵀ m̂*_j (reference) or (R n)ᵀ m̂_j and its first-order standard deviation
/// (above: the candidate's covariance `cov` at noise `sigma`, the bearing's own noise and their correlation);
/// sd = 0 without noise, +inf with noise and no covariance.
struct ConstraintEvidence {
  double g = 0;
  double sd = 0;
};
ConstraintEvidence visibilityConstraint(const Solution& c, const Matrix2Xd& m_star, const Matrix2Xd& m, Eigen::Index j,
                                        bool reference, double sigma, const Matrix8d* cov);

/// The normalised visibility margin of candidate `c` (see above) with noise `sigma` per normalised
/// coordinate and `cov` its candidateCovariance at that sigma (nullptr: undetermined, z = +inf). sigma = 0
/// gives z = ±inf by the sign of the most violated constraint (cov unused).
VisibilityMargin visibilityMargin(const Solution& c, const Matrix2Xd& m_star, const Matrix2Xd& m, double sigma,
                                  const Matrix8d* cov);

/// One point's transfer Jacobians at a candidate: J = d pi(H(theta) m*) / d theta (2 x 8), A = d pi(H m*) / d m*
/// (2 x 2) and W = (I + A Aᵀ)⁻¹, the transfer residual's information in units of 1 / sigma².
struct TransferJacobians {
  Eigen::Matrix<double, 2, 8> J;
  Eigen::Matrix2d A, W;
};

/// candidateInformation, candidateCovariance and visibilityMargin of candidate `c` in one pass: each point's
/// transfer Jacobians computed once (into `work`, reused between calls: no allocation once it holds n) and
/// shared by the information and by the correlation terms of both of its constraints, whose standard
/// deviations are formed from their gradients' non-zero entries only (the reference constraint's gradient
/// lives in delta_n, the current one's in omega and delta_n). The same quantities as the three calls (equal to
/// rounding: the products are summed in another order). sigma = 0: the margin alone (information and
/// covariance untouched).
/// \return whether the points determine theta (the covariance exists).
bool candidateEvidence(const Solution& c, const Matrix2Xd& m_star, const Matrix2Xd& m, double sigma,
                       std::vector<TransferJacobians>& work, Matrix8d& information, Matrix8d& cov,
                       VisibilityMargin& margin);

/// E[min of k independent N(0, 1)] (= -E[max]; 0 for k <= 1), by quadrature, cached: -0.564 for k = 2,
/// -1.029 for 4, -1.424 for 8.
double expectedMinimumOfNormals(int k);
/// Constraints closer than this many standard deviations to the border count as on it.
constexpr double kNearBorder = 3.0;

/// The standard deviation of a candidate's task e = (t, r) (r ~ omega / 2 near the goal) with the normal
/// held (near the goal t -> 0 and n no longer acts on the images): sqrt(tr Sigma_delta_t + tr Sigma_omega / 4)
/// from the (omega, delta_t) block of the information M. +inf when even that block is singular.
double taskSigma(const Matrix8d& information, double sigma);

/// Page's one-sided CUSUM of the evidence -z that a candidate is false.
struct CusumTest {
  double drift = 0.5, threshold = 5.0;
  double S = 0;
  /// Adds one iteration's margin (+inf: no evidence, S unchanged); true when S is at or above the threshold.
  bool add(double z);
  void reset() { S = 0; }
};

/// The decision between two candidates a, b from their margins, one CUSUM each: decided when exactly one
/// test fires (the other candidate is then believed true); revised when the candidate believed true fires
/// and its statistic exceeds the other's (unless `revise` is false). threshold -> 0 with drift 0 and no
/// revision is the paper's rule: the first iteration at which the visibilities differ decides, for good.
/// The detector's tuning (HomographyServoOptions::detection holds it).
struct FalseSolutionDetectorOptions {
  double threshold = 5.0;   ///< CUSUM decision threshold h, >= 0
  double drift = 0.5;       ///< CUSUM drift k, >= 0
  bool revise = true;       ///< revise a decision that later evidence contradicts
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

class FalseSolutionDetector {
 public:
  enum class Event { none, decided, revised };
  /// \throws std::invalid_argument for bad options.
  explicit FalseSolutionDetector(const FalseSolutionDetectorOptions& options = {});
  Event add(int iteration, double z_a, double z_b);
  /// Tells the detector the truth (oracle mode): `believed_true` (0 = a, 1 = b) from `iteration` on, without a test.
  void impose(int iteration, int believed_true);
  std::optional<int> believedTrue() const { return true_; }  ///< 0 = a, 1 = b; none: undecided
  std::optional<int> decisionIteration() const { return k_; }  ///< of the decision in force
  std::optional<int> firstDecisionIteration() const { return k_first_; }
  int revisions() const { return revisions_; }
  double evidenceA() const { return a_.S; }
  double evidenceB() const { return b_.S; }
  void reset();

 private:
  CusumTest a_, b_;
  bool revise_ = true;
  std::optional<int> true_, k_, k_first_;
  int revisions_ = 0;
};

}  // namespace uvs::homography
