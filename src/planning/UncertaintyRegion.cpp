// The estimate's joint uncertainty region (TwoViewPlanner.h): its dimensions and radius, the scene at a point of
// it, the hypotheses the certificate checks, the rivals' own estimates; and the normal and chi-square quantiles.
#include "uvs/planning/TwoViewPlanner.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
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
    const camera::CentralCamera::Intrinsics K = e.problem.camera->intrinsics();
    r.intrinsics_sigma[0] = u.focal_sigma_rel * K.fx;
    r.intrinsics_sigma[1] = u.focal_sigma_rel * K.fy;
    r.intrinsics_sigma[2] = r.intrinsics_sigma[3] = u.principal_sigma_px;
  }
  r.radius = std::sqrt(chiSquareQuantile(r.k, confidenceLevel(u.confidence_sigma)));
  return r;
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
    const camera::CentralCamera::Intrinsics K = e.problem.camera->intrinsics();
    double q[4] = {K.fx, K.fy, K.cx, K.cy};
    for (int j = 0; j < 4; ++j) q[j] += r.intrinsics_sigma[j] * z(r.intrinsics_dim + j);
    if (!(q[0] > 0) || !(q[1] > 0)) return false;
    cam.emplace(std::shared_ptr<const camera::CentralCamera>(e.problem.camera->withIntrinsics({q[0], q[1], q[2], q[3]})));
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
  if (obs != &e.bearings) {
    base = geometry::refineTwoView(relifted, ba.R, ba.d, ba.points, refit);
    if (!base.ok()) return false;
    base.d_basis = ba.d_basis;  // the tangent space of the estimate's covariance
  }
  const Eigen::Matrix<double, 5, 1> delta = r.L_pose * z.head<5>();
  Eigen::Matrix3d R = base.R;
  Eigen::Vector3d d = base.d;
  Eigen::Matrix3Xd points = base.points;
  if (delta.squaredNorm() > 0) {
    geometry::retractPose(base, delta, R, d);
    if (!std::isfinite(geometry::costAtPose(*obs, R, d, base.points, points))) return false;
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
