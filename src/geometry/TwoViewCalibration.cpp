// The pinhole part estimated with the two-view geometry under its prior (TwoViewCalibration.h).
#include "uvs/geometry/TwoViewCalibration.h"

#include <Eigen/QR>
#include <Eigen/SVD>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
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

// The reduced information I_data and gradient g of q at a bundle adjustment's solution (TwoViewCalibration.h):
// I_data = J_qᵀ (I − Π) J_q and g = J_qᵀ (I − Π) r, Π the projector onto the range of J_x, the Schur complement
// computed without forming J_xᵀ J_x. Each point enters only its own 4 residual rows: its 4 x 3 block is
// projected out of its rows (its SVD's left vectors, singular values below 1e-10 of the block's largest left
// out: along them the point moves no residual), then the pose's 5 columns, so projected, by a QR. A point far
// beyond the others (no parallax, or pushed out by the adjustment: 1e5 baselines in drawn set-ups) squares to a
// J_xᵀ J_x singular to machine precision, where its own block's SVD still resolves its range (an independent
// review measured this route within 2e-8 of 60-digit arithmetic at every depth, the squared one off by O(1)
// beyond 1e6 baselines). False when the projected pose columns are rank-deficient (the pose not determined).
bool reducedNormalEquations(const AtIntrinsics& a, const Eigen::MatrixXd& Jq, Eigen::Matrix4d& info, Eigen::Vector4d& g) {
  const TwoViewLinearisation lin = lineariseTwoView(a.bearings, a.bundle.R, a.bundle.d, a.bundle.points);
  const Eigen::Index n = a.bundle.points.cols();
  Eigen::MatrixXd A(4 * n, 10);  // the rows' pose columns, J_q and r, with each point's block projected out
  A << lin.J.leftCols<5>(), Jq, lin.r;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::JacobiSVD<Eigen::Matrix<double, 4, 3>> svd(lin.J.block<4, 3>(4 * i, 5 + 3 * i), Eigen::ComputeFullU);
    const Eigen::Vector3d sv = svd.singularValues();
    for (int k = 0; k < 3; ++k) {
      if (!(sv(k) > 1e-10 * sv(0))) continue;
      const Eigen::Vector4d u = svd.matrixU().col(k);
      A.middleRows<4>(4 * i) -= u * (u.transpose() * A.middleRows<4>(4 * i));
    }
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A.leftCols<5>());
  if (qr.rank() < 5) return false;
  // The rest of J_q and r orthogonal to the projected pose columns: (I − Q Qᵀ) [J_q r].
  Eigen::MatrixXd rest = qr.householderQ().adjoint() * A.rightCols<5>();
  rest.topRows<5>().setZero();
  info = rest.leftCols<4>().transpose() * rest.leftCols<4>();
  info = 0.5 * (info + info.transpose()).eval();
  g = rest.leftCols<4>().transpose() * rest.col(4);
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
