// The estimate's joint uncertainty region (TwoViewPlanner.h): its dimensions and radius, the scene at a point of
// it, the hypotheses the certificate checks, the rivals' own estimates; and the normal and chi-square quantiles.
#include "uvs/planning/TwoViewPlanner.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "TwoViewInternal.h"

namespace uvs::planning {

using detail::chiSquareHalfQuantile;
using detail::normalQuantile;
using detail::Region;
using detail::regionOf;
using detail::require;
using detail::scaleFrom;
using detail::sceneAt;

namespace detail {

double chiSquareHalfQuantile(int k, const UncertaintyOptions& u) {
  return 0.5 * chiSquareQuantile(k, confidenceLevel(u.confidence_sigma));
}


// The region's whitening of the pose covariance (the model's 12 dofs or the free adjustment's 5), then the
// scale's and the intrinsics' dimensions, and the joint radius at the stated confidence.
Region regionOf(const TwoViewEstimate& e, const UncertaintyOptions& u) {
  Region r;
  const Eigen::MatrixXd cov = e.model ? Eigen::MatrixXd(e.model->covariance) : Eigen::MatrixXd(e.bundle.covariance);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  r.L_pose = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  r.k = r.pose_dims = static_cast<int>(cov.rows());
  const ScaleSource& s = e.scale_source;
  if (s.kind == ScaleSource::Kind::robot_motion && s.relative_error > 0) {
    r.scale_dim = r.k++;
    r.scale_sigma = s.relative_error / std::sqrt(3.0);
  }
  if (u.focal_sigma_rel > 0 || u.principal_sigma_px > 0) {
    r.intrinsics_dim = r.k;
    r.k += 4;
    const camera::CentralCamera& cam = *e.problem.camera;
    r.intrinsics << cam.fx(), cam.fy(), cam.cx(), cam.cy();
    if (e.calibration) {  // the posterior's symmetric square root (the prior's diagonal where the images add nothing)
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> ce(e.calibration->covariance);
      r.L_intrinsics = ce.eigenvectors() * ce.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * ce.eigenvectors().transpose();
    } else {
      r.L_intrinsics.diagonal() << u.focal_sigma_rel * cam.fx(), u.focal_sigma_rel * cam.fy(), u.principal_sigma_px,
          u.principal_sigma_px;
    }
  }
  r.radius = std::sqrt(chiSquareQuantile(r.k, confidenceLevel(u.confidence_sigma)));
  return r;
}

// The free bundle adjustment at the intrinsics q (the region's centre moved by L z_K), followed there from the
// estimate's along the straight path in steps of at most one sigma, each warm from the last: the minimum that
// continues the estimate's as the intrinsics move, not whichever basin one jump from it lands in (a pose 15
// deg off at intrinsics 4 sigma off has the truth's basin beside another). Its bearings are lifted with q;
// false when a step cannot be fitted.
bool refitAlong(const TwoViewEstimate& e, const TwoViewPlannerOptions& options, const Region& r,
                const Eigen::Vector4d& z_K, geometry::BearingObservations& bearings, geometry::TwoViewBundleResult& base) {
  const int steps = std::max(1, static_cast<int>(std::ceil(z_K.cwiseAbs().maxCoeff())));
  geometry::TwoViewBundleOptions refit;
  base = e.bundle;
  for (int k = 1; k <= steps; ++k) {
    const Eigen::Vector4d q = r.intrinsics + r.L_intrinsics * (z_K * (double(k) / steps));
    if (!(q(0) > 0) || !(q(1) > 0)) return false;
    const auto cam = e.problem.camera->withIntrinsics({q(0), q(1), q(2), q(3)});
    auto lifted = geometry::bearingsFromPixels(*cam, e.pixels_now, e.pixels_goal, options.pixel_sigma_px);
    if (!lifted) return false;
    bearings = std::move(*lifted);
    refit.compute_covariance = k == steps;
    base = geometry::refineTwoView(bearings, base.R, base.d, base.points, refit);
    if (!base.ok()) return false;
  }
  return true;
}

// The pose's whitening at another minimum `at` (a refit at other intrinsics), carried from the region's: the
// pose's covariance given those intrinsics is at's own, in its own tangent space (a pose that moved 15 deg
// has turned its tangent space with it, and the tightest direction's sigma can be a few hundredths of a
// degree), so L = C_at C_e⁻¹ L_e with C the Cholesky factors: L Lᵀ = Σ_at, and L = L_e at the estimate. The
// basis of δd is then at's. Without at's covariance: the region's, in the estimate's tangent space.
Eigen::Matrix<double, 5, 5> poseWhiteningAt(const TwoViewEstimate& e, const Region& r, geometry::TwoViewBundleResult& at) {
  const Eigen::LLT<Eigen::Matrix<double, 5, 5>> ce(e.bundle.covariance);
  if (at.covariance_ok && ce.info() == Eigen::Success) {
    const Eigen::LLT<Eigen::Matrix<double, 5, 5>> ca(at.covariance);
    if (ca.info() == Eigen::Success)
      return ca.matrixL() * ce.matrixL().solve(Eigen::Matrix<double, 5, 5>(r.L_pose));
  }
  at.d_basis = e.bundle.d_basis;
  return r.L_pose;
}

// The scene at z (whitened, z = 0: the estimate): the intrinsics moved (the pixels lifted again and the bundle
// adjustment redone from the estimate), the pose moved in the covariance's tangent space from there, the
// points re-optimised for that pose (the most likely scene given it), and the scale moved. False when the
// data cannot be fitted there.
bool sceneAt(const TwoViewEstimate& e, const TwoViewPlannerOptions& options, const Region& r,
             const Eigen::VectorXd& z, const std::string& label, SceneHypothesis& h) {
  const geometry::TwoViewBundleResult& ba = e.bundle;
  const geometry::BearingObservations* obs = &e.bearings;
  geometry::BearingObservations relifted;
  std::optional<camera::AnyCamera> cam;
  if (r.intrinsics_dim >= 0 && z.segment<4>(r.intrinsics_dim).squaredNorm() > 0) {
    const Eigen::Vector4d q = r.intrinsics + r.L_intrinsics * z.segment<4>(r.intrinsics_dim);
    if (!(q(0) > 0) || !(q(1) > 0)) return false;
    cam.emplace(std::shared_ptr<const camera::CentralCamera>(e.problem.camera->withIntrinsics({q(0), q(1), q(2), q(3)})));
    const auto lifted = geometry::bearingsFromPixels(**cam, e.pixels_now, e.pixels_goal, options.pixel_sigma_px);
    if (!lifted) return false;
    relifted = *lifted;
    obs = &relifted;
  }
  geometry::TwoViewBundleOptions refit;
  refit.compute_covariance = false;
  h.camera = cam;
  h.label = label;
  if (e.model) {  // the model: both poses moved from the (re-fitted) fit, the object moved with its pose
    const Eigen::Matrix3Xd& model = e.scale_source.object_points;
    geometry::ModelTwoViewResult base = *e.model;
    if (obs != &e.bearings) {
      base = geometry::refineTwoViewWithModel(*obs, model, base.Ro, base.to, base.R, base.t, refit);
      if (!base.ok()) return false;
    }
    const geometry::ModelTwoViewResult moved =
        geometry::retractModel(base, Eigen::Matrix<double, 12, 1>(r.L_pose * z.head(r.pose_dims)));
    h.points = moved.pointsInView0(model);
    h.R_goal = moved.R;
    h.d_goal = moved.t;
    return h.points.allFinite() && h.d_goal.allFinite();
  }
  geometry::TwoViewBundleResult base = ba;
  Eigen::Matrix<double, 5, 5> L = r.L_pose;
  if (obs != &e.bearings) {
    if (!refitAlong(e, options, r, z.segment<4>(r.intrinsics_dim), relifted, base)) return false;
    L = poseWhiteningAt(e, r, base);
  }
  const Eigen::Matrix<double, 5, 1> delta = L * z.head<5>();
  Eigen::Matrix3d R = base.R;
  Eigen::Vector3d d = base.d;
  Eigen::Matrix3Xd points = base.points;
  if (delta.squaredNorm() > 0) {
    geometry::retractPose(base, delta, R, d);
    if (!std::isfinite(geometry::costAtPose(*obs, R, d, base.points, points))) return false;
    // A point whose rays diverge at this pose is at infinity in front of the cameras, not at its antipode.
    geometry::keepPointsInFront(*obs, R, d, points);
  }
  const double k = e.problem.d_goal.norm() * (r.scale_dim >= 0 ? 1.0 + r.scale_sigma * z(r.scale_dim) : 1.0);
  h.points = points * k;
  h.R_goal = R;
  h.d_goal = d * k;
  return true;
}

}  // namespace detail

void UncertaintyOptions::validate() const {
  require(std::isfinite(confidence_sigma) && confidence_sigma > 0, "UncertaintyOptions::confidence_sigma: must be > 0");
  require(rounds >= 0, "UncertaintyOptions::rounds: must be >= 0");
  require(std::isfinite(clearance_margin) && clearance_margin >= 0, "UncertaintyOptions::clearance_margin: must be >= 0");
  require(std::isfinite(focal_sigma_rel) && focal_sigma_rel >= 0 && focal_sigma_rel < 0.5,
          "UncertaintyOptions::focal_sigma_rel: must be in [0, 0.5)");
  require(std::isfinite(principal_sigma_px) && principal_sigma_px >= 0,
          "UncertaintyOptions::principal_sigma_px: must be >= 0");
}



std::vector<SceneHypothesis> hypothesesOf(const TwoViewEstimate& e, const TwoViewPlannerOptions& options) {
  const geometry::TwoViewBundleResult& ba = e.bundle;
  const Region r = regionOf(e, options.uncertainty);
  std::vector<SceneHypothesis> hyps;
  SceneHypothesis h;
  // The estimate (resection reproduces the planned path: a check of the check), then ±1 sigma along each
  // whitened dimension: the points of the linearisation's central differences, themselves plausible scenes.
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(r.k);
  sceneAt(e, options, r, zero, "the estimate", h);
  hyps.push_back(h);
  static const char* kIntrinsics[] = {"px", "py", "u0", "v0"};
  for (int l = 0; l < r.k; ++l)
    for (int sign : {1, -1}) {
      Eigen::VectorXd z = zero;
      z(l) = sign;
      const std::string name = l < r.pose_dims   ? "pose " + std::to_string(l + 1)
                               : l == r.scale_dim ? std::string("scale")
                                                  : std::string(kIntrinsics[l - r.intrinsics_dim]);
      SceneHypothesis hl;
      // A side the data cannot fit is the estimate again, marked so: its central difference becomes a
      // one-sided one.
      const std::string label = name + (sign > 0 ? " +1 sigma" : " -1 sigma");
      if (!sceneAt(e, options, r, z, label, hl)) {
        hl = hyps.front();
        hl.label = label + " (not fitted: the estimate)";
        hl.fitted = false;
      }
      hyps.push_back(hl);
    }
  // What the linearisation misses: the rival minima without a covariance (those with one get a region of
  // their own, rivalEstimate), and the cost valley along the two weakest pose directions up to the joint
  // region's cost rise (½ χ²₅(p): a long, curved valley for small, far scenes).
  const double scale = e.problem.d_goal.norm();
  for (std::size_t k = 0; k < e.rival_minima.size(); ++k) {
    const auto& m = e.rival_minima[k];
    if (m.covariance_ok) continue;
    SceneHypothesis hr;
    // Each rival at its own scale (a known object's size over its own points: the model fit's |t|).
    const double rival_scale = e.scale_source.kind == ScaleSource::Kind::known_object ? scaleFrom(e.scale_source, m.points) : scale;
    hr.points = m.points * rival_scale;
    hr.R_goal = m.R;
    hr.d_goal = m.d * rival_scale;
    hr.label = "rival minimum " + std::to_string(k + 1);
    hyps.push_back(hr);
  }
  // The model's 12 dofs have no free points to slide along a valley: its region is the linearised one.
  if (e.model) return hyps;
  const double rise = chiSquareHalfQuantile(5, options.uncertainty);
  for (const auto& pb : geometry::profileValley(e.bearings, ba, rise)) {
    SceneHypothesis hv;
    hv.points = pb.points * scale;
    hv.R_goal = pb.R;
    hv.d_goal = pb.d * scale;
    char label[96];
    std::snprintf(label, sizeof label, "cost valley along direction %d%s (cost +%.2g)", pb.direction + 1,
                  pb.sign > 0 ? "+" : "-", pb.cost_increase);
    hv.label = label;
    hyps.push_back(hv);
  }
  return hyps;
}

std::optional<SceneHypothesis> sceneInRegion(const TwoViewEstimate& estimate, const TwoViewPlannerOptions& options,
                                             const Eigen::VectorXd& z) {
  require(estimate.ok() && estimate.bundle.ok() && estimate.bundle.covariance_ok,
          "sceneInRegion: needs an estimate with its bundle adjustment's covariance");
  const Region r = regionOf(estimate, options.uncertainty);
  require(z.size() == r.k, "sceneInRegion: z must have the region's dimension (pose 5, scale 1, intrinsics 4)");
  SceneHypothesis h;
  if (!sceneAt(estimate, options, r, z, "a point of the region", h)) return std::nullopt;
  return h;
}

std::optional<Eigen::VectorXd> regionCoordinatesOf(const TwoViewEstimate& e, const TwoViewPlannerOptions& options,
                                                   const TrueGeometry& truth) {
  require(e.ok() && e.bundle.ok() && e.bundle.covariance_ok,
          "regionCoordinatesOf: needs an estimate with its bundle adjustment's covariance");
  if (e.model) return std::nullopt;
  const Region r = regionOf(e, options.uncertainty);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(r.k);
  geometry::TwoViewBundleResult base = e.bundle;
  Eigen::Matrix<double, 5, 5> L = r.L_pose;
  if (r.intrinsics_dim >= 0) {
    // The intrinsics' coordinates (a held intrinsic that the truth does not share puts it outside: infinite),
    // and the bundle adjustment at the true ones, as sceneAt redoes it there.
    const Eigen::Vector4d dq = truth.intrinsics - r.intrinsics;
    const Eigen::Vector4d zq = r.L_intrinsics.completeOrthogonalDecomposition().solve(dq);
    z.segment<4>(r.intrinsics_dim) = zq;
    if ((r.L_intrinsics * zq - dq).norm() > 1e-9 * (1 + dq.norm()))
      z.segment<4>(r.intrinsics_dim).setConstant(std::numeric_limits<double>::infinity());
    geometry::BearingObservations bearings;
    if (dq.squaredNorm() > 0 && zq.allFinite()) {
      if (!detail::refitAlong(e, options, r, zq, bearings, base)) return std::nullopt;
      L = detail::poseWhiteningAt(e, r, base);
    }
  }
  // The pose's: R_true = exp([δθ]×) R, and λ d_true = d + basis δd.
  Eigen::Matrix<double, 5, 1> delta;
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(truth.R_goal * base.R.transpose()));
  delta.head<3>() = aa.angle() * aa.axis();
  Eigen::Matrix3d A;
  A << truth.d_goal.normalized(), -base.d_basis;
  const Eigen::Vector3d l = A.fullPivLu().solve(base.d);
  if (!(l(0) > 0) || !l.allFinite()) return std::nullopt;  // the truth's direction is not reachable from this side
  delta.tail<2>() = l.tail<2>();
  z.head<5>() = L.completeOrthogonalDecomposition().solve(Eigen::VectorXd(delta));
  if (r.scale_dim >= 0) z(r.scale_dim) = (truth.d_goal.norm() / e.problem.d_goal.norm() - 1.0) / r.scale_sigma;
  return z;
}

namespace {

// ½ |(q − q̃) / σ|² under the calibration prior, the held intrinsics (σ = 0) infinite unless at the mean.
double priorCost(const geometry::IntrinsicsPrior& p, const Eigen::Vector4d& q) {
  double c = 0;
  for (int j = 0; j < 4; ++j) {
    const double e = q(j) - p.mean(j);
    if (p.sigma(j) > 0) c += 0.5 * (e / p.sigma(j)) * (e / p.sigma(j));
    else if (e != 0) return std::numeric_limits<double>::infinity();
  }
  return c;
}

}  // namespace

std::optional<double> likelihoodRatioOf(const TwoViewEstimate& e, const TwoViewPlannerOptions& options,
                                        const TrueGeometry& truth) {
  require(e.ok() && e.bundle.ok(), "likelihoodRatioOf: needs an estimate with its bundle adjustment");
  if (e.model) return std::nullopt;
  const UncertaintyOptions& u = options.uncertainty;
  const Region r = regionOf(e, u);
  const geometry::BearingObservations* obs = &e.bearings;
  geometry::BearingObservations lifted;
  double prior_rise = 0;
  if (r.intrinsics_dim >= 0) {
    // The prior the estimate was made under, and the pixels lifted with the true intrinsics. Without the
    // intrinsics' estimate (held at the camera's) the estimate is not the joint minimum the ratio is measured
    // from: no ratio.
    if (!e.calibration) return std::nullopt;
    const geometry::IntrinsicsPrior& prior = e.calibration->prior;
    prior_rise = priorCost(prior, truth.intrinsics) - priorCost(prior, r.intrinsics);
    if (!std::isfinite(prior_rise)) return std::numeric_limits<double>::infinity();
    const Eigen::Vector4d& q = truth.intrinsics;
    if (!(q(0) > 0) || !(q(1) > 0)) return std::nullopt;
    auto l = geometry::bearingsFromPixels(*e.problem.camera->withIntrinsics({q(0), q(1), q(2), q(3)}), e.pixels_now,
                                          e.pixels_goal, options.pixel_sigma_px);
    if (!l.ok()) return std::nullopt;
    lifted = *l;
    obs = &lifted;
  }
  // The points re-optimised at the true pose, each started from its triangulation there (the estimate's
  // points where it fails): a truth far along the valley has its points far from the estimate's.
  const Eigen::Vector3d d = truth.d_goal.normalized();
  Eigen::Matrix3Xd start = e.bundle.points;
  for (Eigen::Index i = 0; i < start.cols(); ++i) {
    const auto b = geometry::triangulateBearings(obs->s0.col(i), obs->s1.col(i), truth.R_goal, d);
    if (b.ok()) start.col(i) = *b;
  }
  Eigen::Matrix3Xd points;
  const double cost = geometry::costAtPose(*obs, truth.R_goal, d, start, points);
  if (!std::isfinite(cost)) return std::nullopt;
  // The tangent residual vanishes at a point's antipode too: a point re-optimised behind either camera gives
  // a cost too small, and no ratio.
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    if (!(obs->s0.col(i).dot(points.col(i)) > 0) ||
        !(obs->s1.col(i).dot(truth.R_goal.transpose() * (points.col(i) - d)) > 0))
      return std::nullopt;
  double lambda = 2.0 * (cost - e.bundle.final_cost + prior_rise);
  if (r.scale_dim >= 0) {
    const double zs = (truth.d_goal.norm() / e.problem.d_goal.norm() - 1.0) / r.scale_sigma;
    lambda += zs * zs;
  }
  return lambda;
}

int regionDimensionsOf(const TwoViewEstimate& estimate, const TwoViewPlannerOptions& options) {
  return regionOf(estimate, options.uncertainty).k;
}

TwoViewEstimate rivalEstimate(const TwoViewEstimate& e, std::size_t k) {
  require(k < e.rival_minima.size(), "rivalEstimate: no such rival minimum");
  TwoViewEstimate r = e;
  r.bundle = e.rival_minima[k];
  r.rival_minima.clear();
  if (e.model) r.model = e.model_rivals[k];
  r.model_rivals.clear();
  r.pose.R = r.bundle.R;
  r.pose.d = r.bundle.d;
  const double scale = scaleFrom(e.scale_source, r.bundle.points);
  r.scale = scale;
  r.problem.points = r.bundle.points * scale;
  r.problem.R_goal = r.bundle.R;
  r.problem.d_goal = r.bundle.d * scale;
  if (e.planar && k + 1 < e.plane_normals.size()) r.plane_normals = {e.plane_normals[k + 1]};
  return r;
}

}  // namespace uvs::planning
