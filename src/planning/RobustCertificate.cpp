#include "uvs/planning/RobustCertificate.h"
#include "uvs/common/Skew.h"
#include "uvs/common/TangentBasis.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace uvs::planning {

void ResectionOptions::validate() const {
  if (max_iterations < 1) throw std::invalid_argument("ResectionOptions: 'max_iterations' must be >= 1");
}

namespace {

// The resection's cost: the tangent-plane residuals of the bearings, with its gradient and Gauss-Newton
// matrix at a pose.
class ResectionCost {
 public:
  ResectionCost(const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& bearings)
      : points_(points), E1_(3, points.cols()), E2_(3, points.cols()) {
    // The tangent bases of the observed bearings, once per call.
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      const Eigen::Matrix<double, 3, 2> B = common::tangentBasis(bearings.col(i));
      E1_.col(i) = B.col(0);
      E2_.col(i) = B.col(1);
    }
  }
  // Cost, gradient and Gauss-Newton matrix at (R, c) into (Hk, gk); false if a point is on the camera centre.
  bool evaluate(const Eigen::Matrix3d& Rk, const Eigen::Vector3d& ck, Eigen::Matrix<double, 6, 6>& Hk,
                Eigen::Matrix<double, 6, 1>& gk, double& cost) const {
    cost = 0.0;
    Hk.setZero();
    gk.setZero();
    for (Eigen::Index i = 0; i < points_.cols(); ++i) {
      // X = Rᵀ(b - c); r = Bᵀ X/|X|; perturbation R ← R exp([δθ]×), c ← c + δc.
      const Eigen::Vector3d X = Rk.transpose() * (points_.col(i) - ck);
      const double rho = X.norm();
      if (!(rho > 1e-9)) return false;
      const Eigen::Vector3d u = X / rho;
      const Eigen::Vector2d r(E1_.col(i).dot(u), E2_.col(i).dot(u));
      cost += r.squaredNorm();
      // Row k of J: m_k = (e_k - r_k u) / rho = e_kᵀ (I - u uᵀ) / rho, then d X / dδθ = [X]× (m·(X × δθ) =
      // (m × X)·δθ) and d X / dδc = -Rᵀ (m·(-Rᵀ δc) = -(R m)·δc).
      Eigen::Matrix<double, 2, 6> J;
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector3d m = ((k == 0 ? E1_.col(i) : E2_.col(i)) - r(k) * u) / rho;
        J.block<1, 3>(k, 0) = m.cross(X).transpose();
        J.block<1, 3>(k, 3) = -(Rk * m).transpose();
      }
      Hk.noalias() += J.transpose() * J;
      gk.noalias() += J.transpose() * r;
    }
    return std::isfinite(cost);
  }

 private:
  const Eigen::Matrix3Xd& points_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> E1_, E2_;
};

// The error left after a last step of length s when the steps shrink linearly by q: s q / (1 - q) (at least s;
// infinite for q near 1 or above).
double errorLeft(double s, double q) {
  return q < 0.999 ? s * std::max(1.0, q / (1 - q)) : std::numeric_limits<double>::infinity();
}

}  // namespace

common::Result<CameraPose> resectFromBearings(const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& bearings,
                                              const CameraPose& start, const ResectionOptions& options) {
  using common::Status;
  using common::StatusCode;
  options.validate();
  const int iterations = options.max_iterations;
  Eigen::Matrix3d R = start.R;
  Eigen::Vector3d c = start.c;
  const auto pose = [&R, &c]() -> common::Result<CameraPose> {
    if (!R.allFinite() || !c.allFinite()) return Status::failure(StatusCode::not_converged, "the resection diverged");
    return CameraPose{R, c};
  };
  const ResectionCost problem(points, bearings);
  Eigen::Matrix<double, 6, 6> H, H_trial, H_probe;
  Eigen::Matrix<double, 6, 1> g, g_trial, g_probe;
  auto evaluate = [&problem](const Eigen::Matrix3d& Rk, const Eigen::Vector3d& ck, Eigen::Matrix<double, 6, 6>& Hk,
                             Eigen::Matrix<double, 6, 1>& gk, double& cost) { return problem.evaluate(Rk, ck, Hk, gk, cost); };
  // (R, c) moved by a step (δθ, δc) of the perturbation R ← R exp([δθ]×), c ← c + δc.
  auto moved = [](const Eigen::Matrix3d& Rk, const Eigen::Vector3d& ck, const Eigen::Matrix<double, 6, 1>& step,
                  Eigen::Matrix3d& Rn, Eigen::Vector3d& cn) {
    const Eigen::Vector3d dtheta = step.head<3>();
    Rn = dtheta.norm() > 0 ? Eigen::Matrix3d(Rk * Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()).toRotationMatrix()) : Rk;
    cn = ck + step.tail<3>();
  };
  // Levenberg-Marquardt on the Gauss-Newton matrix JᵀJ while it converges fast. A scene that explains the
  // planned images only approximately leaves residuals whose curvature JᵀJ misses (Σ r ∇²r): Gauss-Newton
  // then oscillates across one direction and creeps along another (a step shrinking by 0.976 a step on an
  // audited scene, 600 steps for 1e-6). There the full Hessian takes over, by forward differences of the
  // analytic gradient (6 more evaluations a step, its second-order convergence worth them).
  double cost = 0.0, lambda = 1e-9, last_step = std::numeric_limits<double>::infinity(), rate = 0.0;
  bool newton = false, fresh = false;  // the full Hessian in use; computed at the current pose
  Eigen::Matrix3d Rn;
  Eigen::Vector3d cn;
  if (!evaluate(R, c, H, g, cost)) return Status::failure(StatusCode::degenerate, "a point is on the camera centre");
  // The full Hessian at (R, c): the gradient's forward differences, symmetrised (the exponential map adds an
  // antisymmetric ½[g_θ]× to the differences, which the symmetrisation removes).
  Eigen::Matrix<double, 6, 6> Hn;
  auto hessian = [&]() {
    constexpr double h = 1e-6;
    double unused = 0.0;
    for (int j = 0; j < 6; ++j) {
      moved(R, c, h * Eigen::Matrix<double, 6, 1>::Unit(j), Rn, cn);
      if (!evaluate(Rn, cn, H_probe, g_probe, unused)) return false;
      Hn.col(j) = (g_probe - g) / h;
    }
    Hn = (0.5 * (Hn + Hn.transpose())).eval();
    return Hn.allFinite();
  };
  for (int it = 0; it < iterations; ++it) {
    if (newton && !fresh) {
      fresh = hessian();
      if (!fresh) newton = false;
    }
    // Marquardt's scaling by JᵀJ's diagonal, for either matrix; where the full Hessian plus that damping is
    // not positive definite (far from the minimum), this step is Gauss-Newton's.
    const auto damped = [&](const Eigen::Matrix<double, 6, 6>& M) {
      Eigen::Matrix<double, 6, 6> A = M;
      A.diagonal() += lambda * H.diagonal();
      A.diagonal().array() += 1e-12;
      return Eigen::LDLT<Eigen::Matrix<double, 6, 6>>(A);
    };
    Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt = damped(newton ? Hn : H);
    if (newton && !(ldlt.info() == Eigen::Success && (ldlt.vectorD().array() > 0).all())) ldlt = damped(H);
    const Eigen::Matrix<double, 6, 1> step = -ldlt.solve(g);
    if (!step.allFinite()) return Status::failure(StatusCode::not_converged, "the resection diverged");
    moved(R, c, step, Rn, cn);
    double cost_new = 0.0;
    // The trial point's derivatives come with its cost: an accepted step needs no second pass.
    if (evaluate(Rn, cn, H_trial, g_trial, cost_new) && cost_new <= cost) {
      R = Rn;
      c = cn;
      fresh = false;
      // The ratio of two undamped steps estimates a linear rate q (without one, q is taken as 1/2); the error
      // left after a step s is then about s q / (1 - q): converged under 1e-6 (rad, planning units), far
      // under any clearance. A damped step's length says nothing of the error left: no stop on it.
      const bool undamped = lambda <= 1e-6;
      rate = std::isfinite(last_step) && last_step > 0 ? step.norm() / last_step : 0.5;
      last_step = undamped ? step.norm() : std::numeric_limits<double>::infinity();
      if (rate > 0.5) newton = true;
      if ((undamped && errorLeft(last_step, rate) < 1e-6) || cost - cost_new <= 1e-16 * (1 + cost)) return pose();
      cost = cost_new;
      H = H_trial;
      g = g_trial;
      lambda = std::max(1e-9, lambda / 10);
    } else {
      newton = true;
      lambda = std::max(10 * lambda, 1e-9);
      // No step, however damped, lowers the cost: (R, c) is a minimum to round-off.
      if (lambda > 1e8) return pose();
    }
  }
  // Not converged within the iterations: the pose is kept if the error left is below 1e-5 (rad, planning
  // units), still far under the clearance margin the certificate asks for.
  if (!(errorLeft(last_step, rate) < 1e-5))
    return Status::failure(StatusCode::not_converged, "the resection did not converge in " + std::to_string(iterations) +
                                                          " iterations");
  return pose();
}

void RobustMargin::merge(const RobustMargin& o) {
  if (o.clearance < clearance) {
    clearance = o.clearance;
    obstacle = o.obstacle;
    clearance_hypothesis = o.clearance_hypothesis;
    clearance_w = o.clearance_w;
  }
  if (o.depth < depth) {
    depth = o.depth;
    point = o.point;
    depth_hypothesis = o.depth_hypothesis;
    depth_w = o.depth_w;
    depth_range = o.depth_range;
  }
  if (!o.resected && resected) {
    resected = false;
    failed_hypothesis = o.failed_hypothesis;
    failed_w = o.failed_w;
  }
}

common::Result<std::vector<Eigen::Matrix2Xd>> plannedPixelsAt(const PlanningProblem& pb, const PolynomialPath& path,
                                                              int samples) {
  if (samples < 2) throw std::invalid_argument("plannedPixelsAt: samples must be >= 2");
  const Eigen::Index n = pb.points.cols();
  std::vector<Eigen::Matrix2Xd> pixels(static_cast<std::size_t>(samples), Eigen::Matrix2Xd(2, n));
  for (int k = 0; k < samples; ++k)
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Vector2d p;
      const double w = double(k) / (samples - 1);
      if (!plannedPixel(pb, path, static_cast<int>(i), w, p))
        return common::Status::failure(common::StatusCode::outside_domain,
                                       "point " + std::to_string(i + 1) + " is not projectable at w = " + std::to_string(w));
      pixels[static_cast<std::size_t>(k)].col(i) = p;
    }
  return pixels;
}

HypothesisMargins marginsUnderHypothesis(const PlanningProblem& pb, const std::vector<Eigen::Matrix2Xd>& pixels,
                                         const SceneHypothesis& hyp) {
  const int samples = static_cast<int>(pixels.size());
  const Eigen::Index n = pb.points.cols();
  HypothesisMargins out;
  out.clearance.resize(samples, static_cast<Eigen::Index>(pb.obstacles.size()));
  out.depth.resize(samples, n);
  out.range.resize(samples, n);
  Eigen::Matrix3Xd bearings(3, n);
  CameraPose pose;  // each sample's resection starts from the last one's
  const camera::CentralCamera& cam = hyp.camera ? **hyp.camera : *pb.camera;
  for (int k = 0; k < samples; ++k) {
    const double w = samples > 1 ? double(k) / (samples - 1) : 0.0;
    bool lifted = true;
    for (Eigen::Index i = 0; i < n && lifted; ++i) {
      Eigen::Vector3d s;
      lifted = cam.lift(pixels[static_cast<std::size_t>(k)].col(i), s);
      if (lifted) bearings.col(i) = s;
    }
    const common::Result<CameraPose> resected =
        lifted ? resectFromBearings(hyp.points, bearings, pose)
               : common::Result<CameraPose>(common::Status::failure(common::StatusCode::outside_domain, "not liftable"));
    if (!resected) {
      out.resected = false;
      out.failed_w = w;
      return out;
    }
    pose = *resected;
    const Eigen::Matrix3d& R = pose.R;
    const Eigen::Vector3d& c = pose.c;
    for (std::size_t j = 0; j < pb.obstacles.size(); ++j)
      out.clearance(k, static_cast<Eigen::Index>(j)) = (c - pb.obstacles[j].centre).norm() - pb.obstacles[j].radius;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d X = R.transpose() * (hyp.points.col(i) - c);
      out.depth(k, i) = viewConeMargin(X, pb.view_cone) - pb.min_depth;
      out.range(k, i) = X.norm();
    }
  }
  return out;
}

RobustMargin marginOf(const HypothesisMargins& h, int hypothesis) {
  RobustMargin m;
  if (!h.resected) {
    m.resected = false;
    m.failed_hypothesis = hypothesis;
    m.failed_w = h.failed_w;
    return m;
  }
  const int samples = static_cast<int>(h.depth.rows());
  auto wOf = [&](Eigen::Index k) { return samples > 1 ? double(k) / (samples - 1) : 0.0; };
  Eigen::Index k = 0, j = 0;
  if (h.clearance.size() > 0) {
    m.clearance = h.clearance.minCoeff(&k, &j);
    m.obstacle = static_cast<int>(j);
    m.clearance_hypothesis = hypothesis;
    m.clearance_w = wOf(k);
  }
  if (h.depth.size() > 0) {
    if (h.range.rows() != h.depth.rows() || h.range.cols() != h.depth.cols())
      throw std::invalid_argument("marginOf: the depths and the ranges disagree in size");
    // The depth per unit distance (RobustMargin::depth). Between two samples of w it can dip below both, by at
    // most h²/8 max|f''| for the sample spacing h: each point's largest second difference (an estimate of
    // h² max|f''|), over 8, is taken off its own minimum (another point's curve bounds only its own dip).
    const Eigen::MatrixXd f = h.depthPerDistance();
    m.depth = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < f.cols(); ++i) {
      double dip = 0.0;
      for (Eigen::Index r = 1; r + 1 < f.rows(); ++r)
        dip = std::max(dip, std::abs(f(r + 1, i) - 2.0 * f(r, i) + f(r - 1, i)));
      const double lowest = f.col(i).minCoeff(&k) - dip / 8.0;
      if (lowest < m.depth) {
        m.depth = lowest;
        m.point = static_cast<int>(i);
        m.depth_w = wOf(k);
        m.depth_range = h.range(k, i);
      }
    }
    m.depth_hypothesis = hypothesis;
  }
  return m;
}

RobustMargin certifyUnderHypotheses(const PlanningProblem& pb, const PolynomialPath& path,
                                    const std::vector<SceneHypothesis>& hypotheses, int samples) {
  if (samples < 2) throw std::invalid_argument("certifyUnderHypotheses: samples must be >= 2");
  RobustMargin m;
  const common::Result<std::vector<Eigen::Matrix2Xd>> pixels = plannedPixelsAt(pb, path, samples);
  if (!pixels) {
    m.resected = false;
    return m;
  }
  for (std::size_t h = 0; h < hypotheses.size(); ++h)
    m.merge(marginOf(marginsUnderHypothesis(pb, *pixels, hypotheses[h]), static_cast<int>(h)));
  return m;
}

}  // namespace uvs::planning
