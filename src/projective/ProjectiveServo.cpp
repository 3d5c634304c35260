#include "uvs/projective/ProjectiveServo.h"

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace uvs::projective {

namespace {
constexpr int kMaxJoints = 12;
}  // namespace

bool motorImageJacobian(const ProjectiveModel& model, const ProjectiveData& data, const Vector4d& M,
                        Eigen::Matrix<double, 2, Eigen::Dynamic>& J, Eigen::Matrix<double, 2, Eigen::Dynamic>& Jp) {
  const int n = model.joints();
  Eigen::Matrix<double, 4, Eigen::Dynamic> JH(4, n);
  for (int i = 0; i < n; ++i) JH.col(i) = data.operators_at_q[static_cast<std::size_t>(i)] * M;
  Eigen::Vector2d x;
  Eigen::Matrix<double, 2, 4> JP, JPp;
  if (!projectPoint(model.P, M, x, &JP) || !projectPoint(model.Pp, M, x, &JPp)) return false;
  J = JP * JH;
  Jp = JPp * JH;
  return true;
}

void ProjectiveServoOptions::validate() const {
  auto bad = [](const char* f) { throw std::invalid_argument(std::string("ProjectiveServoOptions: '") + f + "' is out of range"); };
  if (!(lambda > 0)) bad("lambda");
  if (adaptive && !(lambda_inf > 0 && lambda_inf <= lambda)) bad("lambda_inf");
  if (adaptive && !(slope > 0)) bad("slope");
  if (!(damping >= 0)) bad("damping");
  if (!(max_joint_speed >= 0)) bad("max_joint_speed");
  if (!(limit_avoidance >= 0)) bad("limit_avoidance");
}

namespace {
using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;

// x = J⁺ r through the normal equations, over the directions with sigma_i > 1e-7 sigma_max (the eigenvalues
// of JᵀJ are accurate to about 1e-16 of the largest, so sigma to about 1e-8), damped by mu²; the dropped
// directions take `null_task` (in joint space, projected onto them). Columns in `locked` are left out.
// Fixed-capacity storage: no heap allocation here.
template <class R>
SmallVector solveNormal(const Eigen::MatrixXd& J, const R& r, double mu2, const SmallVector& null_task,
                        const std::array<bool, kMaxJoints>& locked, int* rank, double* condition) {
  const Eigen::Index n = J.cols();
  Small A(n, n);
  A.noalias() = J.transpose() * J;
  SmallVector jtr(n);
  jtr.noalias() = J.transpose() * r;
  for (Eigen::Index i = 0; i < n; ++i)
    if (locked[static_cast<std::size_t>(i)]) {
      A.row(i).setZero();
      A.col(i).setZero();
      jtr(i) = 0.0;
    }
  const Eigen::SelfAdjointEigenSolver<Small> eig(A);
  const SmallVector& s2 = eig.eigenvalues();  // ascending
  const double s2_max = std::max(s2(n - 1), 0.0);
  if (condition) *condition = s2(0) > 0 ? std::sqrt(s2_max / s2(0)) : std::numeric_limits<double>::infinity();
  SmallVector y(n), g(n);
  y.noalias() = eig.eigenvectors().transpose() * jtr;
  g.noalias() = eig.eigenvectors().transpose() * null_task;
  int kept_count = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool kept = s2(i) > 1e-14 * s2_max && s2(i) > 0;
    kept_count += kept;
    y(i) = kept ? y(i) / (s2(i) + mu2) : g(i);
  }
  if (rank) *rank = kept_count;
  SmallVector x(n);
  x.noalias() = eig.eigenvectors() * y;
  return x;
}
}  // namespace

ServoCommand projectiveServoLaw(const ProjectiveServoOptions& o, const Eigen::MatrixXd& J, const Eigen::VectorXd& e,
                                const Eigen::VectorXd& q, double dt, const Eigen::VectorXd& q_min,
                                const Eigen::VectorXd& q_max, const Eigen::VectorXd& dq_ff) {
  ServoCommand c;
  const double x = e.lpNorm<Eigen::Infinity>();
  c.gain = o.lambda;
  if (o.adaptive) {
    const double d = o.lambda - o.lambda_inf;
    c.gain = d > 0 ? d * std::exp(-o.slope * x / d) + o.lambda_inf : o.lambda;
  }
  const Eigen::Index n = J.cols();
  if (n < 1 || n > kMaxJoints || e.size() != J.rows() || q.size() != n)
    throw std::invalid_argument("projectiveServoLaw: J is " + std::to_string(J.rows()) + " x " + std::to_string(n) +
                                ", e has " + std::to_string(e.size()) + " rows and q " + std::to_string(q.size()) +
                                " (at most " + std::to_string(kMaxJoints) + " joints)");
  const double mu2 = o.damping * o.damping;
  const bool limits = q_min.size() == n && q_max.size() == n;
  const bool ff = dq_ff.size() == n;
  SmallVector task = SmallVector::Zero(n);  // -k ∇h, used along J's null directions
  if (limits && o.limit_avoidance > 0)
    for (Eigen::Index i = 0; i < n; ++i) {
      const double range = q_max(i) - q_min(i);
      task(i) = -o.limit_avoidance * (q(i) - 0.5 * (q_max(i) + q_min(i))) / (range * range);
    }
  std::array<bool, kMaxJoints> locked{};
  SmallVector dq = solveNormal(J, -c.gain * e, mu2, task, locked, &c.rank, &c.condition);
  if (ff) dq += dq_ff;
  if (limits && o.joint_limits == ProjectiveServoOptions::JointLimitMode::clamp) {
    // Clamp: a joint that would cross its limit is driven exactly onto it, and the others are solved again for
    // what it no longer does: J_free dq_free = -lambda e + J dq_ff - J_locked dq_locked.
    SmallVector fixed = SmallVector::Zero(n);
    for (int round = 0; round < n; ++round) {
      bool any = false;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (locked[static_cast<std::size_t>(i)]) continue;
        const double next = q(i) + dq(i) * dt;
        if (next > q_max(i) || next < q_min(i)) {
          locked[static_cast<std::size_t>(i)] = true;
          fixed(i) = ((next > q_max(i) ? q_max(i) : q_min(i)) - q(i)) / dt;
          if (!c.limiting_joint) c.limiting_joint = static_cast<int>(i);
          any = true;
        }
      }
      if (!any) break;
      c.limited_by_joint = true;
      Eigen::VectorXd r = -c.gain * e;
      if (ff) r.noalias() += J * dq_ff;
      r.noalias() -= J * fixed;
      dq = solveNormal(J, r, mu2, SmallVector::Zero(n), locked, nullptr, nullptr);
      for (Eigen::Index i = 0; i < n; ++i)
        if (locked[static_cast<std::size_t>(i)]) dq(i) = fixed(i);
    }
  }
  double scale = 1.0;
  if (o.max_joint_speed > 0) {
    const double m = dq.lpNorm<Eigen::Infinity>();
    if (m > o.max_joint_speed) scale = o.max_joint_speed / m;
  }
  if (limits && o.joint_limits == ProjectiveServoOptions::JointLimitMode::scale) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double step = scale * dq(i) * dt;
      double f = 1.0;
      if (step > 0 && q(i) + step > q_max(i)) f = std::max(0.0, (q_max(i) - q(i)) / step);
      if (step < 0 && q(i) + step < q_min(i)) f = std::max(0.0, (q_min(i) - q(i)) / step);
      if (f < 1.0) {
        scale *= f;
        c.limited_by_joint = true;
        c.limiting_joint = static_cast<int>(i);  // later joints only scale what is left: the last one binds
      }
    }
  }
  c.dq = scale * dq;
  c.scale = scale;
  return c;
}

void ImageInverseOptions::validate() const {
  auto bad = [](const char* f) { throw std::invalid_argument(std::string("ImageInverseOptions: '") + f + "' is out of range"); };
  if (random_starts < 0) bad("random_starts");
  if (max_iterations < 1) bad("max_iterations");
  if (!(ambiguity_px >= 0)) bad("ambiguity_px");
  if (!(max_rms_px > 0)) bad("max_rms_px");
}

namespace {
// Residuals (predicted - measured) and their Jacobian at q; false if a marker projects to infinity.
bool imageResiduals(const ProjectiveModel& model, ProjectiveData& ws, const Eigen::Matrix2Xd& left,
                    const Eigen::Matrix2Xd& right, const Eigen::VectorXd& q, Eigen::VectorXd& r, Eigen::MatrixXd* J) {
  const Eigen::Index m = left.cols();
  forwardKinematics(model, ws, q);
  Eigen::Vector2d l, rr;
  Eigen::Matrix<double, 2, Eigen::Dynamic> Jl, Jr;
  for (Eigen::Index k = 0; k < m; ++k) {
    if (!predictMarker(model, ws, static_cast<int>(k), l, rr)) return false;
    r.segment<2>(4 * k) = l - left.col(k);
    r.segment<2>(4 * k + 2) = rr - right.col(k);
    if (J) {
      const Vector4d M = displacement(ws) * model.markers.col(k);
      if (!motorImageJacobian(model, ws, M, Jl, Jr)) return false;
      J->middleRows(4 * k, 2) = Jl;
      J->middleRows(4 * k + 2, 2) = Jr;
    }
  }
  return r.allFinite();
}

// \throws std::invalid_argument on sizes that do not match the model or limits with min >= max.
void checkImageInverseInput(const ProjectiveModel& model, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right,
                            const Eigen::VectorXd& q0, const Eigen::VectorXd& q_min, const Eigen::VectorXd& q_max) {
  const int n = model.joints();
  const Eigen::Index m = model.markers.cols();
  if (left.cols() != m || right.cols() != m)
    throw std::invalid_argument("imageInverseKinematics: " + std::to_string(left.cols()) + " and " +
                                std::to_string(right.cols()) + " image points for a model of " + std::to_string(m) +
                                " markers");
  if (q0.size() != n || q_min.size() != n || q_max.size() != n)
    throw std::invalid_argument("imageInverseKinematics: q0 and the limits need " + std::to_string(n) + " joints");
  if (!(q_min.array() < q_max.array()).all())
    throw std::invalid_argument("imageInverseKinematics: every q_min must be below its q_max");
}

// The fit of the joints, within [q_min, q_max], to the marker images from one start after another: the
// kinematics' workspace, the residuals and their Jacobian are kept from one solve to the next.
class ImageFit {
 public:
  ImageFit(const ProjectiveModel& model, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right,
           const Eigen::VectorXd& q_min, const Eigen::VectorXd& q_max)
      : model_(model), left_(left), right_(right), q_min_(q_min), q_max_(q_max), m_(model.markers.cols()),
        ws_(model), r_(4 * m_), r_try_(4 * m_), J_(4 * m_, model.joints()) {}

  int joints() const { return model_.joints(); }
  Eigen::VectorXd clamp(Eigen::VectorXd q) const { return Eigen::VectorXd(q.cwiseMax(q_min_).cwiseMin(q_max_)); }

  // Levenberg-Marquardt from one start q (left at the minimum); returns the RMS (px) reached, or infinity.
  double solve(Eigen::VectorXd& q, int max_iterations) {
    if (!imageResiduals(model_, ws_, left_, right_, q, r_, &J_)) return std::numeric_limits<double>::infinity();
    double cost = r_.squaredNorm(), mu = 1e-3;
    for (int it = 0; it < max_iterations; ++it) {
      const Eigen::MatrixXd A = J_.transpose() * J_;
      const Eigen::VectorXd g = J_.transpose() * r_;
      bool improved = false;
      for (int tries = 0; tries < 10 && !improved; ++tries) {
        Eigen::MatrixXd Ad = A;
        Ad.diagonal() += mu * (A.diagonal().array() + 1e-9).matrix();
        const Eigen::VectorXd q_try = clamp(q - Ad.ldlt().solve(g));
        if (imageResiduals(model_, ws_, left_, right_, q_try, r_try_, nullptr) && r_try_.squaredNorm() < cost) {
          const double gain = cost - r_try_.squaredNorm();
          q = q_try;
          cost = r_try_.squaredNorm();
          mu = std::max(mu / 3, 1e-12);
          improved = true;
          if (gain < 1e-14 * (1 + cost)) it = max_iterations;  // converged
        } else {
          mu *= 4;
        }
      }
      if (!improved || !imageResiduals(model_, ws_, left_, right_, q, r_, &J_)) break;
    }
    return std::sqrt(cost / double(2 * m_));
  }

  // The RMS (px) over the markers of the reprojection error at q, both cameras.
  double rms(const Eigen::VectorXd& q) {
    imageResiduals(model_, ws_, left_, right_, q, r_, nullptr);
    return std::sqrt(r_.squaredNorm() / double(2 * m_));
  }

 private:
  const ProjectiveModel& model_;
  const Eigen::Matrix2Xd& left_;
  const Eigen::Matrix2Xd& right_;
  const Eigen::VectorXd& q_min_;
  const Eigen::VectorXd& q_max_;
  const Eigen::Index m_;  // markers
  ProjectiveData ws_;
  Eigen::VectorXd r_, r_try_;
  Eigen::MatrixXd J_;
};

// splitmix64: a fixed sequence on every platform.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  // Uniform in [0, 1).
  double uniform() {
    state_ += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

using Minimum = std::pair<double, Eigen::VectorXd>;  // the RMS (px) reached, and where

// The minima reached from q0 and from o.random_starts seeded draws, each clamped to the limits; a start whose
// markers do not project to finite pixels gives none.
std::vector<Minimum> minimaFromStarts(ImageFit& fit, const Eigen::VectorXd& q0, const Eigen::VectorXd& q_min,
                                      const Eigen::VectorXd& q_max, const ImageInverseOptions& o) {
  const int n = fit.joints();
  std::vector<Minimum> minima;
  SplitMix64 draws(o.seed);
  for (int start = 0; start <= o.random_starts; ++start) {
    Eigen::VectorXd q = fit.clamp(q0);
    if (start > 0 && start % 2 == 1) {  // near the reading: the goal is usually within a radian or so per joint
      for (int i = 0; i < n; ++i) q(i) += 2.0 * draws.uniform() - 1.0;
      q = fit.clamp(q);
    } else if (start > 0) {  // anywhere in the ranges: the other branches of the arm
      for (int i = 0; i < n; ++i) q(i) = q_min(i) + (q_max(i) - q_min(i)) * draws.uniform();
    }
    const double rms = fit.solve(q, o.max_iterations);
    if (std::isfinite(rms)) minima.emplace_back(rms, q);
  }
  return minima;
}

// The distinct configurations (1e-3 apart) among the minima within ambiguity_px RMS of the best, in the
// minima's order.
std::vector<Eigen::VectorXd> distinctBest(const std::vector<Minimum>& minima, double ambiguity_px) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& mn : minima) best = std::min(best, mn.first);
  std::vector<Eigen::VectorXd> good;
  for (const auto& mn : minima) {
    if (mn.first > best + ambiguity_px) continue;
    bool known = false;
    for (const auto& g : good) known = known || (g - mn.second).norm() < 1e-3;
    if (!known) good.push_back(mn.second);
  }
  return good;
}
}  // namespace

ImageInverseResult imageInverseKinematics(const ProjectiveModel& model, const Eigen::Matrix2Xd& left,
                                          const Eigen::Matrix2Xd& right, const Eigen::VectorXd& q0,
                                          const Eigen::VectorXd& q_min, const Eigen::VectorXd& q_max,
                                          const ImageInverseOptions& o) {
  o.validate();
  checkImageInverseInput(model, left, right, q0, q_min, q_max);
  ImageFit fit(model, left, right, q_min, q_max);
  const std::vector<Minimum> minima = minimaFromStarts(fit, q0, q_min, q_max, o);
  ImageInverseResult res;
  if (minima.empty()) {
    res.status = common::Status::failure(common::StatusCode::not_converged,
                                         "no start gave finite predictions of the markers");
    return res;
  }
  const std::vector<Eigen::VectorXd> good = distinctBest(minima, o.ambiguity_px);
  res.solutions = static_cast<int>(good.size());
  res.q = good.front();
  for (const auto& g : good)
    if ((g - q0).norm() < (res.q - q0).norm()) res.q = g;
  res.rms_px = fit.rms(res.q);
  res.status = res.rms_px <= o.max_rms_px
                   ? common::Status::success()
                   : common::Status::failure(common::StatusCode::infeasible,
                                             "the images are not reachable by the model: best RMS " +
                                                 std::to_string(res.rms_px) + " px");
  return res;
}

}  // namespace uvs::projective
