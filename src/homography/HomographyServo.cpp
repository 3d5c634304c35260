#include "uvs/homography/HomographyServo.h"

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
}

HomographyServo::HomographyServo(const HomographyServoOptions& options) : options_(options) { options_.validate(); }

void HomographyServo::reset() {
  k_ = 0;
  k_detect_ = true_index_ = -1;
  has_previous_ = false;
}

namespace {
double distance(const Solution& x, const Solution& y) {
  return (x.R - y.R).norm() + (x.t - y.t).norm() + (x.n - y.n).norm();
}
}  // namespace

std::pair<Solution, Solution> labelByContinuity(const std::vector<Solution>& all, const Solution& prev_a,
                                                const Solution& prev_b) {
  std::size_t ia = 0, ib = all.size() > 1 ? 1 : 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t j = 0; j < all.size(); ++j) {
      if (i == j) continue;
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
  std::string why;
  const auto H = estimateHomography(m_star, m, &why);
  if (!H) {
    ServoStep s;
    s.failure = why;
    ++k_;
    return s;
  }
  return stepFromHomography(*H, m_star, m);
}

ServoStep HomographyServo::stepFromHomography(const Matrix3d& Hraw, const Matrix2Xd& m_star, const Matrix2Xd& m) {
  ServoStep out;
  const int k = k_++;
  const std::vector<Solution> all = decompose(normalise(Hraw));
  if (all.size() == 1) {  // pure rotation: a single solution, no normal to doubt
    out.a = out.b = all.front();
    out.a_visible = out.b_visible = true;
  } else if (!has_previous_) {
    const std::vector<Solution> vis = visibleSolutions(all, m_star, m);
    if (vis.empty() || vis.size() > 2) {
      out.failure = std::to_string(vis.size()) + " decompositions pass the visibility constraint (expected 1 or 2)";
      return out;
    }
    out.a = vis[0];
    if (vis.size() == 2) {
      out.b = vis[1];
    } else {
      // The false solution already fails visibility: its partner by relations (9)-(11), with the signs
      // the decomposition gives it.
      const Solution pred = otherSolution(vis[0]);
      double best = std::numeric_limits<double>::infinity();
      for (const Solution& c : all) {
        const double d = distance(c, pred);
        if (d < best && distance(c, vis[0]) > 1e-12) {
          best = d;
          out.b = c;
        }
      }
    }
  } else {
    // Continuity: the decomposition's order is arbitrary; label by nearness to the previous pair.
    std::tie(out.a, out.b) = labelByContinuity(all, prev_a_, prev_b_);
  }
  if (all.size() > 1) {
    out.a_visible = isVisible(out.a, m_star, m);
    out.b_visible = isVisible(out.b, m_star, m);
  }
  prev_a_ = out.a;
  prev_b_ = out.b;
  has_previous_ = true;

  if (options_.mode == Mode::oracle && all.size() > 1) {
    // Told the true normal: the candidate closest to it.
    true_index_ = out.a.n.dot(options_.normal_prior.normalized()) >= out.b.n.dot(options_.normal_prior.normalized()) ? 0 : 1;
    if (k_detect_ < 0) k_detect_ = k;
  } else if (true_index_ < 0 && out.a_visible != out.b_visible) {
    true_index_ = out.a_visible ? 0 : 1;
    k_detect_ = k;
    out.detected_now = true;
  }
  out.believed_true = true_index_;

  double f = 1.0;  // weight of the false solution: 1 = plain mean
  if (true_index_ >= 0 && options_.mode == Mode::switching) f = std::exp(-options_.lambda_f * (k - k_detect_));
  if (options_.mode == Mode::oracle && true_index_ >= 0) f = 0.0;
  const Solution& tr = true_index_ == 1 ? out.b : out.a;
  const Solution& fa = true_index_ == 1 ? out.a : out.b;
  out.e = task(tr, fa, f);
  out.alpha_a = true_index_ == 1 ? f : 2.0 - f;
  out.alpha_b = 2.0 - out.alpha_a;
  if (true_index_ < 0) out.alpha_a = out.alpha_b = 1.0;
  out.v = cameraTwist(out.e, options_.lambda);
  out.ok = true;
  return out;
}

FeatureHomographyTask::FeatureHomographyTask() { init(); }

void FeatureHomographyTask::init() {
  dim_s = 6;
  nbParameters = 0;
  s.resize(6);
  s = 0.0;
}

void FeatureHomographyTask::set(const Vector6d& e) {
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
