// The pinhole part estimated with the two-view geometry under its prior (TwoViewCalibration.h).
#include "uvs/geometry/TwoViewCalibration.h"

#include <Eigen/Eigenvalues>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <vector>
#include <memory>
#include <stdexcept>
#include <string>

namespace uvs::geometry {

namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

std::unique_ptr<camera::CentralCamera> withIntrinsics(const camera::CentralCamera& camera, const Eigen::Vector4d& q) {
  return camera.withIntrinsics({q(0), q(1), q(2), q(3)});
}

// ½ |(q − q̃) / σ|² over the estimated intrinsics.
double priorCost(const IntrinsicsPrior& prior, const Eigen::Vector4d& q) {
  double c = 0;
  for (int j = 0; j < 4; ++j)
    if (prior.sigma(j) > 0) c += 0.5 * std::pow((q(j) - prior.mean(j)) / prior.sigma(j), 2);
  return c;
}

// One bundle adjustment at q, warm from `from`: the bearings and the result (not ok when either fails).
struct AtIntrinsics {
  BearingObservations bearings;
  TwoViewBundleResult bundle;
  double total = 0;  // the bundle adjustment's cost plus the prior's
};
AtIntrinsics solveAt(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& p0, const Eigen::Matrix2Xd& p1,
                     double sigma_px, const IntrinsicsPrior& prior, const Eigen::Vector4d& q,
                     const TwoViewBundleResult& from, const TwoViewBundleOptions& bundle) {
  AtIntrinsics a;
  if (!(q(0) > 0) || !(q(1) > 0) || !q.allFinite()) {
    a.bundle.status = common::Status::failure(common::StatusCode::outside_domain, "a focal length <= 0");
    return a;
  }
  const auto cam = withIntrinsics(camera, q);
  auto lifted = bearingsFromPixels(*cam, p0, p1, sigma_px);
  if (!lifted) {
    a.bundle.status = lifted.status();
    return a;
  }
  a.bearings = std::move(*lifted);
  a.bundle = refineTwoView(a.bearings, from.R, from.d, from.points, bundle);
  a.total = a.bundle.final_cost + priorCost(prior, q);
  return a;
}

// (J_xᵀ J_x)⁺ M by the bundle adjustment's block structure (the pose's 5 dofs, then each point's 3, the points
// coupled only through the pose): each point eliminated with the pseudo-inverse of its own 3 x 3 block, its
// eigenvalues below 1e-12 of the block's largest left out. A point far beyond the others (no parallax, or
// pushed out by the adjustment) has its range undetermined, singular to machine precision against the whole
// matrix's scale while its other two directions are determined; the range's null direction is orthogonal to
// J_xᵀ J_q and J_xᵀ r, so leaving it out changes neither the reduced information nor the gradient. False
// when the pose's reduced block is not positive definite (the pose not determined).
bool solvePoseAndPoints(const Eigen::MatrixXd& H, const Eigen::MatrixXd& M, Eigen::MatrixXd& X) {
  const Eigen::Index n = (H.rows() - 5) / 3;
  Eigen::Matrix<double, 5, 5> S = H.topLeftCorner<5, 5>();
  Eigen::MatrixXd m0 = M.topRows<5>();
  std::vector<Eigen::Matrix3d> Dinv(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(H.block<3, 3>(5 + 3 * i, 5 + 3 * i));
    const Eigen::Vector3d ev = es.eigenvalues();
    Eigen::Vector3d inv = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      if (ev(k) > 1e-12 * ev(2) && ev(2) > 0) inv(k) = 1.0 / ev(k);
    Dinv[static_cast<std::size_t>(i)] = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
    const Eigen::Matrix<double, 5, 3> BDinv = H.block<5, 3>(0, 5 + 3 * i) * Dinv[static_cast<std::size_t>(i)];
    S -= BDinv * H.block<3, 5>(5 + 3 * i, 0);
    m0 -= BDinv * M.middleRows<3>(5 + 3 * i);
  }
  const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(0.5 * (S + S.transpose()));
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().cwiseAbs().maxCoeff())) return false;
  X.resize(H.rows(), M.cols());
  X.topRows<5>() = ldlt.solve(m0);
  for (Eigen::Index i = 0; i < n; ++i)
    X.middleRows<3>(5 + 3 * i) = Dinv[static_cast<std::size_t>(i)] *
                                 (M.middleRows<3>(5 + 3 * i) - H.block<3, 5>(5 + 3 * i, 0) * X.topRows<5>());
  return X.allFinite();
}

// The reduced information I_data and gradient g of q at a bundle adjustment's solution (TwoViewCalibration.h),
// false when the pose is not determined (solvePoseAndPoints).
bool reducedNormalEquations(const AtIntrinsics& a, const Eigen::MatrixXd& Jq, Eigen::Matrix4d& info, Eigen::Vector4d& g) {
  const TwoViewLinearisation lin = lineariseTwoView(a.bearings, a.bundle.R, a.bundle.d, a.bundle.points);
  const Eigen::MatrixXd Hxx = lin.J.transpose() * lin.J;
  const Eigen::MatrixXd Hxq = lin.J.transpose() * Jq;
  Eigen::MatrixXd X;  // (J_xᵀ J_x)⁺ J_xᵀ J_q
  if (!solvePoseAndPoints(Hxx, Hxq, X)) return false;
  info = Jq.transpose() * Jq - Hxq.transpose() * X;
  info = 0.5 * (info + info.transpose()).eval();
  g = Jq.transpose() * lin.r - X.transpose() * (lin.J.transpose() * lin.r);
  return info.allFinite() && g.allFinite();
}

// The posterior's normal matrix I_data + P over the estimated intrinsics (the held ones: identity rows, so that
// their step is zero).
Eigen::Matrix4d posteriorNormal(const Eigen::Matrix4d& info, const IntrinsicsPrior& prior) {
  Eigen::Matrix4d N = info;
  for (int j = 0; j < 4; ++j) {
    if (prior.sigma(j) > 0) {
      N(j, j) += 1.0 / (prior.sigma(j) * prior.sigma(j));
      continue;
    }
    N.row(j).setZero();
    N.col(j).setZero();
    N(j, j) = 1.0;
  }
  return N;
}

}  // namespace

IntrinsicsPrior IntrinsicsPrior::of(const camera::CentralCamera& camera, double focal_sigma_rel, double principal_sigma_px) {
  IntrinsicsPrior p;
  p.mean << camera.fx(), camera.fy(), camera.cx(), camera.cy();
  p.sigma << focal_sigma_rel * camera.fx(), focal_sigma_rel * camera.fy(), principal_sigma_px, principal_sigma_px;
  return p;
}

void IntrinsicsPrior::validate() const {
  require(mean.allFinite() && mean(0) > 0 && mean(1) > 0, "IntrinsicsPrior::mean: finite, with focal lengths > 0");
  require(sigma.allFinite() && sigma.minCoeff() >= 0, "IntrinsicsPrior::sigma: finite and >= 0");
}

void TwoViewCalibrationOptions::validate() const {
  require(max_iterations >= 1, "TwoViewCalibrationOptions::max_iterations: must be >= 1");
  require(std::isfinite(tolerance) && tolerance > 0, "TwoViewCalibrationOptions::tolerance: must be > 0");
  bundle.validate();
}

Eigen::MatrixXd intrinsicsResidualJacobian(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& p0,
                                           const Eigen::Matrix2Xd& p1, double sigma_px) {
  require(p0.cols() == p1.cols(), "intrinsicsResidualJacobian: the views have different point counts");
  require(sigma_px > 0, "intrinsicsResidualJacobian: sigma_px must be > 0");
  Eigen::MatrixXd Jq(4 * p0.cols(), 4);
  for (Eigen::Index i = 0; i < p0.cols(); ++i) {
    Jq.block<2, 4>(4 * i, 0) = camera.intrinsicsJacobian(p0.col(i)) / sigma_px;
    Jq.block<2, 4>(4 * i + 2, 0) = camera.intrinsicsJacobian(p1.col(i)) / sigma_px;
  }
  return Jq;
}

TwoViewCalibration calibrateTwoView(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& p0,
                                    const Eigen::Matrix2Xd& p1, double sigma_px, const IntrinsicsPrior& prior,
                                    const TwoViewBundleResult& start, const TwoViewCalibrationOptions& options) {
  prior.validate();
  options.validate();
  require(p0.cols() == p1.cols() && start.points.cols() == p0.cols(),
          "calibrateTwoView: the pixels and the start's points disagree in number");
  require(sigma_px > 0, "calibrateTwoView: sigma_px must be > 0");
  TwoViewBundleOptions quiet = options.bundle;
  quiet.compute_covariance = false;
  TwoViewCalibration out;
  Eigen::Vector4d q = prior.mean;
  AtIntrinsics at = solveAt(camera, p0, p1, sigma_px, prior, q, start, quiet);
  if (!at.bundle.ok()) {
    out.status = common::Status::failure(at.bundle.status.code, "at the prior's intrinsics: " + at.bundle.status.message);
    return out;
  }
  Eigen::Matrix4d info, N;
  Eigen::Vector4d g;
  for (;;) {
    const auto cam = withIntrinsics(camera, q);
    if (!reducedNormalEquations(at, intrinsicsResidualJacobian(*cam, p0, p1, sigma_px), info, g)) {
      out.status = common::Status::failure(common::StatusCode::degenerate, "the pose and the points are not determined");
      return out;
    }
    N = posteriorNormal(info, prior);
    Eigen::Vector4d rhs = g;
    for (int j = 0; j < 4; ++j)
      rhs(j) = prior.sigma(j) > 0 ? rhs(j) + (q(j) - prior.mean(j)) / (prior.sigma(j) * prior.sigma(j)) : 0.0;
    const Eigen::Vector4d step = -N.ldlt().solve(rhs);
    double size = 0;
    for (int j = 0; j < 4; ++j)
      if (prior.sigma(j) > 0) size = std::max(size, std::abs(step(j)) / prior.sigma(j));
    if (size < options.tolerance || out.iterations >= options.max_iterations) break;
    // The step, halved while it raises the profiled cost (or fails); none taken after 6 halvings.
    bool taken = false;
    for (double t = 1.0; t > 1.0 / 64 && !taken; t *= 0.5) {
      AtIntrinsics next = solveAt(camera, p0, p1, sigma_px, prior, q + t * step, at.bundle, quiet);
      if (!next.bundle.ok() || !(next.total <= at.total + 1e-12 * std::max(1.0, at.total))) continue;
      q += t * step;
      at = std::move(next);
      taken = true;
    }
    ++out.iterations;
    if (!taken) break;
  }
  out.intrinsics = q;
  out.data_information = info;
  const Eigen::Matrix4d C = N.inverse();
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) out.covariance(a, b) = prior.sigma(a) > 0 && prior.sigma(b) > 0 ? C(a, b) : 0.0;
  out.prior_cost = priorCost(prior, q);
  out.bearings = std::move(at.bearings);
  out.bundle = refineTwoView(out.bearings, at.bundle.R, at.bundle.d, at.bundle.points, options.bundle);
  out.status = out.bundle.ok() ? common::Status::success() : out.bundle.status;
  return out;
}

}  // namespace uvs::geometry
