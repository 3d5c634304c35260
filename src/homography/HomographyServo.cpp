#include "uvs/homography/HomographyServo.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <cmath>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <tuple>

namespace uvs::homography {

Mode modeFromString(const std::string& name) {
  if (name == "mean") return Mode::mean;
  if (name == "switching") return Mode::switching;
  if (name == "oracle") return Mode::oracle;
  throw std::invalid_argument("mode must be mean, switching or oracle (got \"" + name + "\")");
}

const char* toString(Mode m) { return m == Mode::mean ? "mean" : m == Mode::switching ? "switching" : "oracle"; }

void HomographyServoOptions::validate() const {
  if (!(lambda > 0) || !std::isfinite(lambda)) throw std::invalid_argument("HomographyServoOptions: 'lambda' must be > 0");
  if (!(lambda_f > 0) || !std::isfinite(lambda_f))
    throw std::invalid_argument("HomographyServoOptions: 'lambda_f' must be > 0");
  if (!(normal_prior.norm() > 0)) throw std::invalid_argument("HomographyServoOptions: 'normal_prior' must be non-zero");
  if (detection.sigma && !(std::isfinite(*detection.sigma) && *detection.sigma >= 0))
    throw std::invalid_argument("HomographyServoOptions: 'detection.sigma' must be finite and >= 0 (unset: estimated)");
  if (!(detection.threshold > 0) || !std::isfinite(detection.threshold))
    throw std::invalid_argument("HomographyServoOptions: 'detection.threshold' must be > 0");
  if (!(detection.drift >= 0) || !std::isfinite(detection.drift))
    throw std::invalid_argument("HomographyServoOptions: 'detection.drift' must be >= 0");
  if (!(switched_weight > 0 && switched_weight < 1))
    throw std::invalid_argument("HomographyServoOptions: 'switched_weight' must be in (0, 1)");
}

HomographyServo::HomographyServo(const HomographyServoOptions& options) : options_(options) {
  options_.validate();
  reset();
}

void HomographyServo::reset() {
  k_ = 0;
  f0_ = 1.0;
  has_previous_ = false;
  detector_ = FalseSolutionDetector(options_.detection);
  rss_ = 0;
  dof_ = 0;
  n_sum_[0] = n_sum_[1] = Vector3d::Zero();
}

namespace {
double distance(const Solution& x, const Solution& y) {
  return (x.R - y.R).norm() + (x.t - y.t).norm() + (x.n - y.n).norm();
}
}  // namespace

std::pair<Solution, Solution> labelByContinuity(const std::vector<Solution>& all, const Solution& prev_a,
                                                const Solution& prev_b) {
  std::size_t ia = 0, ib = all.size() > 1 ? 1 : 0;
  const bool pairs = all.size() == 4;  // (R_a, ±t_a, ±n_a), (R_b, ±t_b, ±n_b): one member of each
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t j = 0; j < all.size(); ++j) {
      if (i == j || (pairs && i / 2 == j / 2)) continue;
      const double c = distance(all[i], prev_a) + distance(all[j], prev_b);
      if (c < best) {
        best = c;
        ia = i;
        ib = j;
      }
    }
  return {all[ia], all[ib]};
}

ServoStep HomographyServo::step(const Matrix2Xd& m_star, const Matrix2Xd& m) {
  const auto H = estimateHomography(m_star, m);
  if (!H) {
    ServoStep s;
    s.status = H.status();
    ++k_;
    return s;
  }
  return stepFromHomography(*H, m_star, m);
}

namespace {

// Of each pair (R, ±t, ±n) of the decomposition the member whose normal faces the reference points (the
// larger sum of n ᵀ m̂*).
std::vector<Solution> facingCandidates(const std::vector<Solution>& all, const Matrix2Xd& m_star) {
  std::vector<Solution> out;
  for (std::size_t p = 0; p + 1 < all.size(); p += 2) {
    double sum = 0;
    for (Eigen::Index j = 0; j < m_star.cols(); ++j) sum += all[p].n.dot(m_star.col(j).homogeneous().normalized());
    out.push_back(all[sum >= 0 ? p : p + 1]);
  }
  return out;
}

}  // namespace

double HomographyServo::noiseSigma(const Matrix3d& H, const Matrix2Xd& m_star, const Matrix2Xd& m) {
  if (options_.detection.sigma) return *options_.detection.sigma;
  const long dof = 2 * static_cast<long>(m_star.cols()) - 8;
  if (dof <= 0) return 0.0;  // four points: the homography fits exactly, nothing to estimate from
  // The transfer residual r_j carries both images' noise, sigma² (I + A_j A_jᵀ) (VisibilityEvidence.h): its
  // whitened square sum is sigma² chi² with 2n - 8 degrees of freedom.
  for (Eigen::Index j = 0; j < m_star.cols(); ++j) {
    const Vector3d p = H * m_star.col(j).homogeneous();
    const Eigen::Vector2d r = p.hnormalized() - m.col(j);
    const Eigen::Matrix2d A = transferJacobian(H, m_star.col(j));
    const Eigen::Matrix2d S = Eigen::Matrix2d::Identity() + A * A.transpose();
    rss_ += r.dot(S.ldlt().solve(r));
  }
  dof_ += dof;
  const double sigma = std::sqrt(rss_ / double(dof_));
  // Below 1e-9 (a micro-pixel) the residuals are rounding, not noise: the exact rule of the paper.
  return sigma < 1e-9 ? 0.0 : sigma;
}

// The sequential tests and the decision they support (switching and mean modes).
void HomographyServo::decide(int k, ServoStep& out) {
  const int k_before = detector_.decisionIteration().value_or(-1);
  const auto event = detector_.add(k, out.margin_a.z_corrected, out.margin_b.z_corrected);
  out.evidence_a = detector_.evidenceA();
  out.evidence_b = detector_.evidenceB();
  if (event == FalseSolutionDetector::Event::decided) {
    f0_ = 1.0;
    out.detected_now = true;
  } else if (event == FalseSolutionDetector::Event::revised) {
    // The weights continue from where they are, towards the other candidate.
    f0_ = 2.0 - f0_ * std::exp(-options_.lambda_f * (k - k_before));
    out.revised_now = true;
  }
}

// Which solution is a and which b at this iteration (see the header): false with out.failure when the
// first decomposition does not give two candidates.
bool HomographyServo::label(const std::vector<Solution>& all, const Matrix2Xd& m_star, ServoStep& out) {
  if (all.size() == 1) {  // pure rotation: a single solution, no normal to doubt
    out.a = out.b = all.front();
    out.a_visible = out.b_visible = true;
    return true;
  }
  if (!has_previous_) {
    const std::vector<Solution> two = facingCandidates(all, m_star);
    if (two.size() != 2) {
      out.status = common::Status::failure(common::StatusCode::degenerate, "the decomposition gave " +
                                           std::to_string(two.size()) + " distinct candidates (expected 2)");
      return false;
    }
    out.a = two[0];
    out.b = two[1];
  } else {
    // Continuity: the decomposition's order is arbitrary; label by nearness to the previous pair.
    const int held = detector_.believedTrue().value_or(-1);
    if (held >= 0 && all.size() == 4 && n_sum_[held].norm() > 0) {
      // A decision in force: the believed-true candidate is the solution (of the four) whose normal is
      // nearest its label's accumulated normal, the other the member of the other pair nearest by continuity.
      const Vector3d n_ref = n_sum_[held].normalized();
      std::size_t i = 0;
      for (std::size_t c = 1; c < 4; ++c)
        if (all[c].n.dot(n_ref) > all[i].n.dot(n_ref)) i = c;
      const Solution& prev_other = held == 0 ? prev_b_ : prev_a_;
      const std::size_t p = 2 * (1 - i / 2);
      const std::size_t j = distance(all[p], prev_other) <= distance(all[p + 1], prev_other) ? p : p + 1;
      out.a = all[held == 0 ? i : j];
      out.b = all[held == 0 ? j : i];
    } else {
      std::tie(out.a, out.b) = labelByContinuity(all, prev_a_, prev_b_);
    }
  }
  n_sum_[0] += out.a.t.squaredNorm() * out.a.n;
  n_sum_[1] += out.b.t.squaredNorm() * out.b.n;
  return true;
}

// Both candidates' visibility and normalised margins; info_* receive their information M = sum Jᵀ W J
// (VisibilityEvidence.h) when there is noise.
void HomographyServo::weigh(const Matrix2Xd& m_star, const Matrix2Xd& m, ServoStep& out, Matrix8d& info_a,
                            Matrix8d& info_b) const {
  Matrix8d cov_a, cov_b;
  out.a_visible = isVisible(out.a, m_star, m);
  out.b_visible = isVisible(out.b, m_star, m);
  candidateEvidence(out.a, m_star, m, out.sigma, work_, info_a, cov_a, out.margin_a);
  candidateEvidence(out.b, m_star, m, out.sigma, work_, info_b, cov_b, out.margin_b);
}

ServoStep HomographyServo::stepFromHomography(const Matrix3d& Hraw, const Matrix2Xd& m_star, const Matrix2Xd& m) {
  ServoStep out;
  const int k = k_++;
  out.sigma = noiseSigma(Hraw, m_star, m);
  const std::vector<Solution> all = decompose(normalise(Hraw));
  if (!label(all, m_star, out)) return out;
  Matrix8d info_a, info_b;
  const bool two = all.size() > 1;
  if (two) weigh(m_star, m, out, info_a, info_b);
  prev_a_ = out.a;
  prev_b_ = out.b;
  has_previous_ = true;

  if (options_.mode == Mode::oracle && two) {
    // Told the true normal: the candidate closest to it.
    const Vector3d n = options_.normal_prior.normalized();
    detector_.impose(k, out.a.n.dot(n) >= out.b.n.dot(n) ? 0 : 1);
    f0_ = 0.0;
  } else if (two) {
    decide(k, out);
  }
  const int believed = detector_.believedTrue().value_or(-1);
  out.believed_true = detector_.believedTrue();
  const bool b_true = believed == 1;
  if (out.sigma > 0) {
    const Solution& c = b_true ? out.b : out.a;
    const Matrix8d& info = b_true ? info_b : info_a;
    if (two) {
      out.task_sigma = taskSigma(info, out.sigma);
    } else {
      const common::Result<Matrix8d> single = candidateInformation(c, m_star);
      out.task_sigma = single ? taskSigma(*single, out.sigma) : std::numeric_limits<double>::infinity();
    }
  }

  double f = 1.0;  // weight of the false solution: 1 = plain mean
  if (believed >= 0 && options_.mode == Mode::switching)
    f = f0_ * std::exp(-options_.lambda_f * (k - *detector_.decisionIteration()));
  if (options_.mode == Mode::oracle && believed >= 0) f = 0.0;
  out.switch_complete = options_.mode != Mode::switching || !two || (believed >= 0 && f < options_.switched_weight);
  out.candidate_gap = (common::Vector6d() << out.a.t - out.b.t, gibbs(out.a.R) - gibbs(out.b.R)).finished().norm();
  const Solution& tr = b_true ? out.b : out.a;
  const Solution& fa = b_true ? out.a : out.b;
  out.e = task(tr, fa, f);
  out.alpha_a = b_true ? f : 2.0 - f;
  out.alpha_b = 2.0 - out.alpha_a;
  if (believed < 0) out.alpha_a = out.alpha_b = 1.0;
  out.v = cameraTwist(out.e, options_.lambda);
  out.status = common::Status::success();
  return out;
}

FeatureHomographyTask::FeatureHomographyTask() { init(); }

void FeatureHomographyTask::init() {
  dim_s = 6;
  nbParameters = 0;
  s.resize(6);
  s = 0.0;
}

void FeatureHomographyTask::set(const common::Vector6d& e) {
  for (unsigned i = 0; i < 6; ++i) s[i] = e(static_cast<Eigen::Index>(i));
}

vpMatrix FeatureHomographyTask::interaction(unsigned int select) {
  vpMatrix L(0, 6);
  for (unsigned r = 0; r < 6; ++r) {
    if (!(FEATURE_LINE[r] & select)) continue;
    vpMatrix row(1, 6, 0.0);
    row[0][r] = -1.0;
    L.stack(row);
  }
  return L;
}

void FeatureHomographyTask::print(unsigned int) const {
  std::cout << "FeatureHomographyTask e = (" << s.t() << ")\n";
}

vpBasicFeature* FeatureHomographyTask::duplicate() const { return new FeatureHomographyTask(*this); }

}  // namespace uvs::homography
