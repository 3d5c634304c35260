#include "uvs/planning/TwoViewPlanner.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace uvs::planning {

using common::Status;
using common::StatusCode;

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / EIGEN_PI; }

double normalQuantile(double p);

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

// Two-view bundle adjustment on the unit sphere from every candidate pose (the RANSAC solutions, the linear
// refits and the rotation search); the lowest cost wins. Points that a candidate cannot triangulate start on
// their bearing at the median range of the others.
geometry::TwoViewBundleResult refineOnSphere(const geometry::BearingObservations& obs,
                                             const std::vector<geometry::RelativePose>& candidates,
                                             std::vector<geometry::TwoViewBundleResult>& all) {
  geometry::TwoViewBundleResult best;
  best.status = Status::failure(StatusCode::invalid_input, "no candidate pose");
  const Eigen::Index n = obs.s0.cols();
  for (const auto& c : candidates) {
    const Eigen::Vector3d d = c.d.normalized();
    Eigen::Matrix3Xd b0(3, n);
    std::vector<double> ranges;
    std::vector<bool> good(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Vector3d bi;
      good[static_cast<std::size_t>(i)] = geometry::triangulateBearings(obs.s0.col(i), obs.s1.col(i), c.R, d, bi);
      if (good[static_cast<std::size_t>(i)]) ranges.push_back(bi.norm());
      b0.col(i) = bi;
    }
    std::sort(ranges.begin(), ranges.end());
    const double r = ranges.empty() ? 1.0 : ranges[ranges.size() / 2];
    for (Eigen::Index i = 0; i < n; ++i)
      if (!good[static_cast<std::size_t>(i)]) b0.col(i) = r * obs.s0.col(i);
    geometry::TwoViewBundleResult res = geometry::refineTwoView(obs, c.R, d, b0);
    if (res.ok()) all.push_back(res);
    if (res.ok() && (!best.ok() || res.final_cost < best.final_cost)) best = res;
    if (!best.ok() && !res.ok()) best.status = res.status;
  }
  return best;
}

// The plane fitted to points b (least squares): its unit normal, away from camera 0, and the points' RMS
// distance from it.
struct PlaneFit {
  Eigen::Vector3d normal;
  double rms = 0.0;
};
PlaneFit planeFit(const Eigen::Matrix3Xd& b) {
  const Eigen::Vector3d mean = b.rowwise().mean();
  const Eigen::Matrix3Xd c = b.colwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c * c.transpose());
  const Eigen::Vector3d n = es.eigenvectors().col(0);
  return {n.dot(mean) < 0 ? Eigen::Vector3d(-n) : n, std::sqrt(std::max(0.0, es.eigenvalues()(0)) / double(b.cols()))};
}

// The points' RMS distance from their least-squares plane below `fraction` of their median range.
bool coplanar(const Eigen::Matrix3Xd& b, double fraction) {
  if (b.cols() < 4) return false;
  std::vector<double> ranges;
  for (Eigen::Index i = 0; i < b.cols(); ++i) ranges.push_back(b.col(i).norm());
  std::nth_element(ranges.begin(), ranges.begin() + ranges.size() / 2, ranges.end());
  return planeFit(b).rms < fraction * ranges[ranges.size() / 2];
}

// Metres per unit of |d| from the scale source, for a reconstruction with |d| = 1: a known object's size over
// the points', the robot's measured |d|, or 1.
double scaleFrom(const ScaleSource& source, const Eigen::Matrix3Xd& points) {
  if (source.kind == ScaleSource::Kind::robot_motion) return source.baseline_m;
  if (source.kind != ScaleSource::Kind::known_object) return 1.0;
  const Eigen::Matrix3Xd bc = points.colwise() - points.rowwise().mean();
  const Eigen::Matrix3Xd tc = source.object_points.colwise() - source.object_points.rowwise().mean();
  return std::sqrt(tc.squaredNorm() / bc.squaredNorm());
}

double angleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / EIGEN_PI;
}

// The model fit stated as the free adjustment states its results: R, d = t/|t|, the points in units of |d|,
// the relative pose's covariance.
geometry::TwoViewBundleResult summaryOf(const geometry::ModelTwoViewResult& f, const Eigen::Matrix3Xd& model) {
  geometry::TwoViewBundleResult r;
  r.status = f.status;
  const double s = f.t.norm();
  r.R = f.R;
  r.d = f.t / s;
  r.points = f.pointsInView0(model) / s;
  r.initial_cost = f.initial_cost;
  r.final_cost = f.final_cost;
  r.residuals = f.residuals;
  r.covariance_ok = f.covariance_ok;
  if (f.covariance_ok) r.covariance = f.relativePoseCovariance();
  r.d_basis = common::tangentBasis(r.d);
  return r;
}

double chiSquareHalfQuantile(int k, const UncertaintyOptions& u) {
  return 0.5 * chiSquareQuantile(k, confidenceLevel(u.confidence_sigma));
}

// Step 3c, with a known object: the model bundle adjustment from every free minimum (the best's and each
// distinct other's, the object placed on its points by the best similarity) and from each view's resection. The lowest cost replaces the
// free estimate; the others within ½χ²₁₂(p) of it (the likelihood-ratio test over the model's 12 dofs) are the
// rivals. No fit at all (the model and the images disagree everywhere): the free estimate stays, said so.
void refineWithModel(const geometry::BearingObservations& obs, const std::vector<geometry::TwoViewBundleResult>& others,
                     const TwoViewPlannerOptions& options, TwoViewEstimate& e) {
  const Eigen::Matrix3Xd& model = e.scale_source.object_points;
  std::vector<geometry::ModelTwoViewResult> fits;
  std::vector<int> fit_of;  // per free start (the best, then `others`): its fit, -1 if none
  std::vector<const geometry::TwoViewBundleResult*> starts = {&e.bundle};
  for (const auto& m : others) starts.push_back(&m);
  std::string why = "no start";
  for (const auto* m : starts) {
    Eigen::Matrix3d Ro;
    Eigen::Vector3d to, t;
    fit_of.push_back(-1);
    if (!geometry::modelPoseFromReconstruction(model, m->d, m->points, Ro, to, t)) continue;
    geometry::ModelTwoViewResult f = geometry::refineTwoViewWithModel(obs, model, Ro, to, m->R, t);
    if (!f.ok()) {
      why = f.status.message;
      continue;
    }
    fit_of.back() = static_cast<int>(fits.size());
    fits.push_back(f);
  }
  // And from each view's own resection of the object (for a plane, each view's two-fold ambiguity): starts
  // that do not depend on the two-view geometry having found the true basin.
  for (const auto& st : geometry::modelResectionStarts(obs, model)) {
    geometry::ModelTwoViewResult f = geometry::refineTwoViewWithModel(obs, model, st.Ro, st.to, st.R, st.t);
    if (f.ok()) fits.push_back(f);
    else why = f.status.message;
  }
  if (fits.empty()) {
    e.removed.push_back("the model bundle adjustment (" + why + "): the free points' estimate is kept");
    return;
  }
  // The distinct fits, by cost; each fit's basin (index into `basins`).
  std::vector<std::size_t> order(fits.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return fits[a].final_cost < fits[b].final_cost; });
  std::vector<std::size_t> basins;  // indices into fits
  std::vector<std::size_t> basin_of(fits.size());
  for (std::size_t k : order) {
    std::size_t b = 0;
    for (; b < basins.size(); ++b) {
      const auto& m = fits[basins[b]];
      if (angleDeg(fits[k].R.transpose() * m.R) < 0.5 && angleDeg(fits[k].Ro.transpose() * m.Ro) < 0.5) break;
    }
    if (b == basins.size()) basins.push_back(k);
    basin_of[k] = b;
  }
  const double delta = chiSquareHalfQuantile(12, options.uncertainty);
  const geometry::ModelTwoViewResult& best = fits[basins.front()];
  std::vector<geometry::ModelTwoViewResult> kept = {best};
  for (std::size_t b = 1; b < basins.size(); ++b) {
    const auto& f = fits[basins[b]];
    if (f.final_cost <= best.final_cost + delta) {
      kept.push_back(f);
      continue;
    }
    char text[240];
    std::snprintf(text, sizeof text, "a model fit %.1f deg from the best (the object turned %.1f deg), cost +%.3g above "
                  "it (the data rule it out beyond %.3g)", angleDeg(f.R.transpose() * best.R),
                  angleDeg(f.Ro.transpose() * best.Ro), f.final_cost - best.final_cost, delta);
    e.removed.push_back(text);
  }
  // What became of the free adjustment's rival minima (for a plane, the other decomposition).
  for (std::size_t k = 0; k < e.rival_minima.size(); ++k) {
    char text[240];
    const auto& m = e.rival_minima[k];
    auto it = std::find_if(others.begin(), others.end(), [&](const auto& o) { return angleDeg(o.R.transpose() * m.R) < 1e-9; });
    const int f = it == others.end() ? -1 : fit_of[1 + static_cast<std::size_t>(it - others.begin())];
    if (f < 0)
      std::snprintf(text, sizeof text, "the free points' rival minimum %zu (%.1f deg from their best): no valid fit of "
                    "the object's model from it", k + 1, angleDeg(m.R.transpose() * e.bundle.R));
    else if (basin_of[static_cast<std::size_t>(f)] == 0)
      std::snprintf(text, sizeof text, "the free points' rival minimum %zu (%.1f deg from their best): with the object's "
                    "model it is no minimum of its own (its fit converges to the best)", k + 1,
                    angleDeg(m.R.transpose() * e.bundle.R));
    else
      continue;  // a kept rival, or said above
    e.removed.push_back(text);
  }
  e.model = best;
  e.bundle = summaryOf(best, model);
  e.model_rivals.assign(kept.begin() + 1, kept.end());
  e.rival_minima.clear();
  for (const auto& r : e.model_rivals) e.rival_minima.push_back(summaryOf(r, model));
}

// Step 3b: the bundle adjustment from every start; the rival minima the data cannot rule out. A planar scene
// starts from every decomposition of its homography (its two-fold ambiguity); when the linear route found no
// pose (no decomposition puts every point in front), the decompositions, the essential-matrix candidates and
// the rotation search start it instead.
Status refinePose(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1,
                  const geometry::TwoViewOptions& to, const TwoViewPlannerOptions& options, bool have_linear,
                  TwoViewEstimate& e) {
  const auto lifted = geometry::bearingsFromPixels(camera, e.pixels_now, e.pixels_goal, options.pixel_sigma_px);
  if (!lifted) return Status::failure(lifted.status().code, "pose refinement failed: " + lifted.status().message);
  const geometry::BearingObservations& obs = *lifted;
  std::vector<geometry::RelativePose> starts;
  if (have_linear) starts.push_back(e.linear);
  const std::vector<geometry::PlaneDecomposition> planes = geometry::homographyDecompositions(m0, m1);
  e.planar = !planes.empty() && (to.method == geometry::PoseMethod::homography ||
                                 (to.method == geometry::PoseMethod::automatic &&
                                  planes.front().transfer_rms * to.focal_px < to.planar_threshold_px));  // rad x px/rad
  // Every decomposition that puts every point in front starts it too, planar or not (a wide-angle view of a
  // plane can transfer beyond the threshold; for a scene off a plane they are poor starts, and lose).
  for (const auto& p : planes)
    if (p.in_front == m0.cols() || (p.in_front > 0 && (e.planar || !have_linear))) starts.push_back(p.pose);
  if (!have_linear || e.linear.source == geometry::PoseSource::essential || e.planar) {
    for (const auto& c : geometry::essentialCandidates(m0, m1, to)) starts.push_back(c);
    // And the basins a global rotation search finds that RANSAC's candidates do not cover.
    std::vector<Eigen::Matrix3d> known;
    for (const auto& c : starts) known.push_back(c.R);
    for (const auto& c : geometry::rotationSearchStarts(obs.s0, obs.s1, known)) starts.push_back(c);
  }
  if (starts.empty()) return Status::failure(StatusCode::degenerate, "no start for the pose refinement");
  std::vector<geometry::TwoViewBundleResult> minima;
  e.bundle = refineOnSphere(obs, starts, minima);
  e.bearings = obs;
  const bool use_model = e.scale_source.kind == ScaleSource::Kind::known_object && options.model_adjustment;
  if (!e.bundle.ok() && use_model) {
    // No free minimum: the object's model from each view's own resection may still explain the images.
    const std::string free = e.bundle.status.message;
    refineWithModel(obs, {}, options, e);
    if (!e.model)
      return Status::failure(e.bundle.status.code, "pose refinement failed: " + free + "; nor does the object's model fit");
    e.removed.push_back("the free points' bundle adjustment: " + free + " (the object's model fitted from each view's "
                        "resection instead)");
  }
  if (!e.bundle.ok()) return Status::failure(e.bundle.status.code, "pose refinement failed: " + e.bundle.status.message);
  // Other minima the data cannot rule out at the stated confidence (cost within half the chi-square
  // quantile of 5 pose dofs: the likelihood-ratio test of the two minima) are rival truths the plan must also
  // be safe for.
  const double delta = chiSquareHalfQuantile(5, options.uncertainty);
  std::vector<geometry::TwoViewBundleResult> distinct;  // one per basin, the best first
  for (const auto& m : minima) {
    bool known = angleDeg(m.R.transpose() * e.bundle.R) < 0.5 && std::acos(std::clamp(m.d.dot(e.bundle.d), -1.0, 1.0)) < 0.01;
    for (const auto& r : distinct) known = known || angleDeg(m.R.transpose() * r.R) < 0.5;
    if (!known) distinct.push_back(m);
  }
  for (const auto& m : distinct) {
    char why[200];
    if (m.final_cost <= e.bundle.final_cost + delta) {
      e.rival_minima.push_back(m);
      continue;
    }
    std::snprintf(why, sizeof why, "a minimum %.1f deg from the best, cost +%.3g above it (the data rule it out beyond %.3g)",
                  angleDeg(m.R.transpose() * e.bundle.R), m.final_cost - e.bundle.final_cost, delta);
    e.removed.push_back(why);
  }
  if (use_model && !e.model) refineWithModel(obs, distinct, options, e);
  // Planar too when the refined points lie on a plane (RMS distance below 1 % of their median range).
  if (!e.planar) e.planar = coplanar(e.bundle.points, 0.01);
  if (e.planar) {
    e.plane_normals.push_back(planeFit(e.bundle.points).normal);
    for (const auto& r : e.rival_minima) e.plane_normals.push_back(planeFit(r.points).normal);
    if (options.plane_normal_known && !e.rival_minima.empty()) {
      // The stated normal keeps the minimum nearest it.
      std::size_t keep = 0;
      for (std::size_t k = 1; k < e.plane_normals.size(); ++k)
        if (angleBetweenDeg(e.plane_normals[k], to.plane_normal_prior) <
            angleBetweenDeg(e.plane_normals[keep], to.plane_normal_prior))
          keep = k;
      std::vector<geometry::TwoViewBundleResult> all = {e.bundle};
      all.insert(all.end(), e.rival_minima.begin(), e.rival_minima.end());
      if (e.model) {
        std::vector<geometry::ModelTwoViewResult> fits = {*e.model};
        fits.insert(fits.end(), e.model_rivals.begin(), e.model_rivals.end());
        e.model = fits[keep];
        e.model_rivals.clear();
      }
      for (std::size_t k = 0; k < all.size(); ++k) {
        if (k == keep) continue;
        char why[200];
        std::snprintf(why, sizeof why, "the plane with normal %.1f deg from the stated one (the kept one's: %.1f deg)",
                      angleBetweenDeg(e.plane_normals[k], to.plane_normal_prior),
                      angleBetweenDeg(e.plane_normals[keep], to.plane_normal_prior));
        e.removed.push_back(why);
      }
      e.bundle = all[keep];
      e.plane_normals = {e.plane_normals[keep]};
      e.rival_minima.clear();
    }
  }
  e.pose.R = e.bundle.R;
  e.pose.d = e.bundle.d;
  e.pose.source = have_linear ? e.linear.source : geometry::PoseSource::rotation_search;
  return Status::success();
}

// Φ⁻¹(p) by bisection on erfc (p in (0, 1)): exact to 1e-12, no table.
double normalQuantile(double p) {
  double lo = -40, hi = 40;
  for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// A point of the uncertainty region, whitened: δ = L z. The dimensions: the pose (5, the bundle adjustment's
// tangent space), the scale (robot motion: relative, sigma e / sqrt 3), and px, py, u0, v0 (calibration).
struct Region {
  int k = 0;
  int pose_dims = 5;       // 5: the free adjustment's relative pose; 12: the model's two poses
  Eigen::MatrixXd L_pose;  // Σ_pose = L Lᵀ
  int scale_dim = -1;
  double scale_sigma = 0.0;                // relative
  int intrinsics_dim = -1;                 // first of px, py, u0, v0 (consecutive)
  double intrinsics_sigma[4] = {0, 0, 0, 0};
  double radius = 0.0;                     // c: the joint chi-square radius at the stated confidence
};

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

Status declined(std::string why) { return Status::failure(StatusCode::declined, std::move(why)); }

}  // namespace

ScaleSource ScaleSource::robotMotion(double baseline_m, double relative_error) {
  ScaleSource s;
  s.kind = Kind::robot_motion;
  s.baseline_m = baseline_m;
  s.relative_error = relative_error;
  return s;
}

ScaleSource ScaleSource::knownObject(Eigen::Matrix3Xd points) {
  ScaleSource s;
  s.kind = Kind::known_object;
  s.object_points = std::move(points);
  return s;
}

void ScaleSource::validate() const {
  if (kind == Kind::robot_motion) {
    require(std::isfinite(baseline_m) && baseline_m > 0, "ScaleSource::baseline_m: must be > 0");
    require(relative_error >= 0 && relative_error < 1, "ScaleSource::relative_error: must be in [0, 1)");
  }
  if (kind == Kind::known_object)
    require(object_points.cols() >= 2 && object_points.allFinite(),
            "ScaleSource::object_points: needs at least 2 finite points");
}

const char* toString(ScaleSource::Kind kind) {
  switch (kind) {
    case ScaleSource::Kind::none: return "none";
    case ScaleSource::Kind::robot_motion: return "robot_motion";
    case ScaleSource::Kind::known_object: return "known_object";
  }
  return "unknown";
}

void TwoViewPlanConstraints::validate() const {
  for (const auto& o : obstacles)
    require(o.centre.allFinite() && std::isfinite(o.radius) && o.radius > 0,
            "TwoViewPlanConstraints::obstacles: each needs a finite centre and a radius > 0");
  if (dead_zone)
    require(dead_zone->centre_px.allFinite() && dead_zone->radius_px > 0,
            "TwoViewPlanConstraints::dead_zone: needs a finite centre and a radius > 0");
  require(std::isfinite(image_margin_px) && image_margin_px >= 0, "TwoViewPlanConstraints::image_margin_px: must be >= 0");
  require(std::isfinite(min_depth) && min_depth >= 0, "TwoViewPlanConstraints::min_depth: must be >= 0");
  require(std::isfinite(min_separation_px) && min_separation_px >= 0,
          "TwoViewPlanConstraints::min_separation_px: must be >= 0");
  for (double r : feature_radius_px)
    require(std::isfinite(r) && r >= 0, "TwoViewPlanConstraints::feature_radius_px: each must be finite and >= 0");
}

void UncertaintyOptions::validate() const {
  require(std::isfinite(confidence_sigma) && confidence_sigma > 0, "UncertaintyOptions::confidence_sigma: must be > 0");
  require(rounds >= 0, "UncertaintyOptions::rounds: must be >= 0");
  require(std::isfinite(clearance_margin) && clearance_margin >= 0, "UncertaintyOptions::clearance_margin: must be >= 0");
  require(std::isfinite(focal_sigma_rel) && focal_sigma_rel >= 0 && focal_sigma_rel < 0.5,
          "UncertaintyOptions::focal_sigma_rel: must be in [0, 0.5)");
  require(std::isfinite(principal_sigma_px) && principal_sigma_px >= 0,
          "UncertaintyOptions::principal_sigma_px: must be >= 0");
}

void TwoViewPlannerOptions::validate() const {
  two_view.validate();
  require(std::isfinite(pixel_sigma_px) && pixel_sigma_px > 0, "TwoViewPlannerOptions::pixel_sigma_px: must be > 0");
  planner.validate();
  uncertainty.validate();
}

PlannedImageReference TwoViewPlan::reference(double duration_s) const& {
  return PlannedImageReference(problem, plan.path, duration_s, metres_per_unit);
}

TwoViewEstimate estimateTwoView(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& p0,
                                const Eigen::Matrix2Xd& p1, const ScaleSource& scale_source,
                                const TwoViewPlannerOptions& options) {
  options.validate();
  scale_source.validate();
  const Eigen::Index n = p0.cols();
  require(p1.cols() == n && n >= 4, "estimateTwoView: the two images need the same points, at least 4");
  require(scale_source.kind != ScaleSource::Kind::known_object || scale_source.object_points.cols() == n,
          "estimateTwoView: ScaleSource::object_points: one per image point");
  TwoViewEstimate e(camera);
  e.scale_source = scale_source;
  e.pixels_now = p0;
  e.pixels_goal = p1;
  auto fail = [&](StatusCode code, std::string why) {
    e.status = Status::failure(code, std::move(why));
    return e;
  };
  // 1. Lift with the camera and re-project onto the virtual plane.
  Eigen::Matrix2Xd m0(2, n), m1(2, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Vector2d a, b;
    if (!camera.toVirtualPlane(p0.col(i), a) || !camera.toVirtualPlane(p1.col(i), b))
      return fail(StatusCode::outside_domain, "point " + std::to_string(i + 1) +
                                                  " is behind a camera (not re-projectable onto the virtual plane): "
                                                  "the views cannot be related");
    m0.col(i) = a;
    m1.col(i) = b;
  }
  // 2. Relative pose and reconstruction on the virtual plane.
  geometry::TwoViewOptions to = options.two_view;
  to.focal_px = camera.intrinsics().fx;
  const auto pose = geometry::estimateRelativePose(m0, m1, to);
  // A linear route that finds no pose with every point in front is not the end when the bundle adjustment
  // follows: it starts from every decomposition and candidate instead (refinePose). Bad input is.
  const bool fallback = !pose && pose.status().code == StatusCode::degenerate && options.bundle_adjustment &&
                        pose.status().message.find("collinear") == std::string::npos;
  if (!pose && !fallback) return fail(pose.status().code, "pose estimation failed: " + pose.status().message);
  if (pose) e.linear = e.pose = *pose;
  Eigen::Matrix3Xd b;
  if (pose) b = geometry::triangulate(m0, m1, pose->R, pose->d);
  // 3. The bundle adjustment on the sphere.
  if (options.bundle_adjustment) {
    const Status refined = refinePose(camera, m0, m1, to, options, bool(pose), e);
    if (!refined.ok()) {
      e.status = pose ? refined
                      : Status::failure(refined.code, "pose estimation failed: " + pose.status().message +
                                                          "; from every other start: " + refined.message);
      return e;
    }
    if (!pose) {
      e.linear = e.pose;
      e.removed.push_back("the linear route: " + pose.status().message + " (the bundle adjustment started from "
                          "every decomposition and candidate instead)");
    }
    b = e.bundle.points;
  }
  // 4. The metric scale (the estimate has |d| = 1): from the robot's measured motion, a known object, or none.
  const double scale = scaleFrom(scale_source, b);
  e.scale = scale;
  b *= scale;

  // The planning problem.
  PlanningProblem& pb = e.problem;
  pb.camera = camera;
  pb.points = b;
  pb.R_goal = e.pose.R;
  pb.d_goal = e.pose.d * scale;
  pb.length_scale = pb.d_goal.norm();
  pb.pixel_scale = 0.5 * std::min(camera.width(), camera.height());
  // Noise terms (eq. 13): model image of the reconstruction minus the measured image.
  pb.eps_start.resize(2, n);
  pb.eps_goal.resize(2, n);
  pb.eps_virtual_start.resize(2, n);
  pb.eps_virtual_goal.resize(2, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d X0 = b.col(i), X1 = e.pose.R.transpose() * (b.col(i) - pb.d_goal);
    Eigen::Vector2d q0, q1;
    if (!camera.project(X0, q0) || !camera.project(X1, q1) || !(X0.z() > 0) || !(X1.z() > 0))
      return fail(StatusCode::degenerate,
                  "reconstructed point " + std::to_string(i + 1) + " is not in front of both cameras");
    pb.eps_start.col(i) = q0 - p0.col(i);
    pb.eps_goal.col(i) = q1 - p1.col(i);
    pb.eps_virtual_start.col(i) = camera.normalizedToPixel(X0.hnormalized()) - camera.normalizedToPixel(m0.col(i));
    pb.eps_virtual_goal.col(i) = camera.normalizedToPixel(X1.hnormalized()) - camera.normalizedToPixel(m1.col(i));
  }
  return e;
}

PlanningProblem problemOf(const TwoViewEstimate& e, const TwoViewPlanConstraints& constraints) {
  PlanningProblem pb = e.problem;
  pb.obstacles = constraints.obstacles;
  pb.dead_zone = constraints.dead_zone;
  pb.image_margin_px = constraints.image_margin_px;
  pb.min_depth = constraints.min_depth;
  pb.min_separation_px = constraints.min_separation_px;
  if (!constraints.feature_radius_px.empty()) {
    require(static_cast<Eigen::Index>(constraints.feature_radius_px.size()) == pb.points.cols(),
            "TwoViewPlanConstraints::feature_radius_px: needs one radius per point (or none)");
    // The radius whose image radius at the start is the measured one (Planner.h).
    pb.feature_radius.resize(pb.points.cols());
    for (Eigen::Index i = 0; i < pb.points.cols(); ++i)
      pb.feature_radius(i) = featureRadiusFromImage(*pb.camera, constraints.feature_radius_px[static_cast<std::size_t>(i)],
                                                    pb.points.col(i));
  }
  if (pb.min_separation_px > 0 && constraints.separation_from_images) {
    constexpr double kBelowMeasured = 0.5;  // px: the certified margin the measured ends keep
    const Eigen::Index n = pb.points.cols();
    const Eigen::MatrixXd gaps = separationAtEnds(pb);
    Eigen::MatrixXd required = Eigen::MatrixXd::Constant(n, n, pb.min_separation_px);
    bool any = false;
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = i + 1; j < n; ++j)
        if (std::isfinite(gaps(i, j)) && gaps(i, j) - kBelowMeasured < pb.min_separation_px) {
          required(i, j) = gaps(i, j) - kBelowMeasured;
          any = true;
        }
    if (any) pb.pair_separation_px = required;
  }
  return pb;
}

double confidenceLevel(double sigmas) { return std::erf(sigmas / std::sqrt(2.0)); }

double chiSquareQuantile(int k, double p) {
  require(k >= 1 && p > 0 && p < 1, "chiSquareQuantile: needs k >= 1 and p in (0, 1)");
  const double z = normalQuantile(p), a = 2.0 / (9.0 * k);
  return k * std::pow(std::max(0.0, 1 - a + z * std::sqrt(a)), 3);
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

namespace {

// The certificate of one path over the region: every margin's linearised worst case over the joint
// ellipsoid, g0 - c |Lᵀ∇g| (the gradient by central differences at ±1 sigma of each whitened dimension,
// hypotheses 1..2k), the nonlinear margins at each binding worst-case point z* = -c b/|b| (appended to
// `hyps`), and every other hypothesis' margins.
RobustMargin certifyInRegion(const PlanningProblem& pb, const PolynomialPath& path, const TwoViewEstimate& e,
                             const TwoViewPlannerOptions& options, const Region& r, std::size_t base_count,
                             std::vector<SceneHypothesis>& hyps) {
  constexpr int kSamples = 51;
  hyps.resize(base_count);
  RobustMargin m;
  std::vector<Eigen::Matrix2Xd> pixels;
  if (!plannedPixelsAt(pb, path, kSamples, pixels)) {
    m.resected = false;
    m.failed_hypothesis = 0;
    return m;
  }
  std::vector<HypothesisMargins> g(base_count);
  for (std::size_t h = 0; h < base_count; ++h) {
    g[h] = marginsUnderHypothesis(pb, pixels, hyps[h]);
    m.merge(marginOf(g[h], static_cast<int>(h)));
  }
  if (!m.resected) return m;
  // The linearised worst cases, for the clearance of each obstacle and for the depth of the points.
  auto worstCase = [&](auto field, bool per_column) {
    const Eigen::MatrixXd& G0 = field(g[0]);
    if (G0.size() == 0) return;
    std::vector<Eigen::MatrixXd> B(static_cast<std::size_t>(r.k));
    Eigen::MatrixXd norm2 = Eigen::MatrixXd::Zero(G0.rows(), G0.cols());
    for (int l = 0; l < r.k; ++l) {
      const bool plus = hyps[static_cast<std::size_t>(1 + 2 * l)].fitted,
                 minus = hyps[static_cast<std::size_t>(2 + 2 * l)].fitted;
      // Central, or one-sided where one side could not be fitted (no side: the dimension counts as unknown,
      // its gradient as large as the largest other).
      B[static_cast<std::size_t>(l)] = plus && minus ? Eigen::MatrixXd(0.5 * (field(g[1 + 2 * l]) - field(g[2 + 2 * l])))
                                       : plus        ? Eigen::MatrixXd(field(g[1 + 2 * l]) - G0)
                                       : minus       ? Eigen::MatrixXd(G0 - field(g[2 + 2 * l]))
                                                     : Eigen::MatrixXd(Eigen::MatrixXd::Constant(G0.rows(), G0.cols(), 1e3));
      norm2 += B[static_cast<std::size_t>(l)].cwiseAbs2();
    }
    const Eigen::MatrixXd worst = G0 - r.radius * norm2.cwiseSqrt();
    for (Eigen::Index col = 0; col < (per_column ? G0.cols() : 1); ++col) {
      Eigen::Index s, c;
      const double v = per_column ? worst.col(col).minCoeff(&s) : worst.minCoeff(&s, &c);
      if (per_column) c = col;
      Eigen::VectorXd b(r.k);
      for (int l = 0; l < r.k; ++l) b(l) = B[static_cast<std::size_t>(l)](s, c);
      const double w = double(s) / (kSamples - 1);
      char label[160];
      std::snprintf(label, sizeof label, "worst case of the %d-dof region (radius %.2f) for %s %d at w = %.2f", r.k,
                    r.radius, per_column ? "obstacle" : "point", int(c) + 1, w);
      SceneHypothesis hs = hyps.front();
      const Eigen::VectorXd z = b.norm() > 0 ? Eigen::VectorXd(-r.radius * b / b.norm()) : Eigen::VectorXd::Zero(r.k);
      const bool built = sceneAt(e, options, r, z, label, hs);
      hs.label = label;
      const int index = static_cast<int>(hyps.size());
      hyps.push_back(hs);
      RobustMargin lin;
      if (per_column) {
        lin.clearance = v;
        lin.obstacle = static_cast<int>(c);
        lin.clearance_hypothesis = index;
        lin.clearance_w = w;
      } else {
        lin.depth = v;
        lin.point = static_cast<int>(c);
        lin.depth_hypothesis = index;
        lin.depth_w = w;
      }
      m.merge(lin);
      if (!built) {  // the data admit no scene at the worst-case point: count it as unsafe
        RobustMargin fail;
        fail.resected = false;
        fail.failed_hypothesis = index;
        fail.failed_w = w;
        m.merge(fail);
        continue;
      }
      m.merge(marginOf(marginsUnderHypothesis(pb, pixels, hs), index));
    }
  };
  worstCase([](const HypothesisMargins& h) -> const Eigen::MatrixXd& { return h.clearance; }, true);
  worstCase([](const HypothesisMargins& h) -> const Eigen::MatrixXd& { return h.depth; }, false);
  return m;
}

}  // namespace

TwoViewPlan planFromEstimate(TwoViewEstimate estimate, const TwoViewPlanConstraints& constraints,
                             const TwoViewPlannerOptions& options) {
  options.validate();
  constraints.validate();
  TwoViewPlan out(estimate.problem.camera);
  out.estimate = std::move(estimate);
  const TwoViewEstimate& e = out.estimate;
  if (!e.ok()) {
    out.status = e.status;
    return out;
  }
  out.problem = problemOf(e, constraints);
  // 5. Plan.
  out.plan = plan(out.problem, options.planner);
  if (!out.plan.feasible) {
    const Margin& m = out.plan.certificate.worst();
    char why[240];
    std::snprintf(why, sizeof why, "no feasible plan: the %s margin stays negative (%.3g at w = %.2f, %s)",
                  m.kind.c_str(), m.raw, m.w, m.subject().c_str());
    out.status = Status::failure(StatusCode::infeasible, why);
    return out;
  }
  const UncertaintyOptions& u = options.uncertainty;
  if (!u.enabled) return out;
  // Keep the plan only if it is safe for every scene the estimate's uncertainty allows.
  const geometry::TwoViewBundleResult& ba = e.bundle;
  char sigmas[160];
  std::snprintf(sigmas, sizeof sigmas, "rotation %g-sigma %.2g deg, translation direction %g-sigma %.2g deg",
                u.confidence_sigma, u.confidence_sigma * ba.rotationSigma() * kDegPerRad, u.confidence_sigma,
                u.confidence_sigma * ba.directionSigma() * kDegPerRad);
  out.uncertainty = sigmas;
  if (!ba.ok() || !ba.covariance_ok) {
    out.status = declined("the images do not determine the relative pose (its covariance is singular)");
    return out;
  }
  // Goodness of fit: the minimum's cost against the chi-square quantile of its residual dofs at the same
  // confidence (Wilson-Hilferty); above it, no pose explains the images at the stated noise (a wrong basin,
  // a mismatched point, a noise model that does not hold), and the covariance means nothing.
  const double dof = ba.residuals - (e.model ? 12.0 : 5.0 + 3.0 * double(ba.points.cols()));
  const double z = normalQuantile(confidenceLevel(u.confidence_sigma));  // one-sided, at the same p
  const double q = dof * std::pow(1 - 2 / (9 * dof) + z * std::sqrt(2 / (9 * dof)), 3);
  if (dof > 0 && 2 * ba.final_cost > q) {
    char why[200];
    std::snprintf(why, sizeof why, "the images fit no relative pose at the stated noise: chi-square %.3g for %g dofs "
                  "(%g-sigma bound %.3g)", 2 * ba.final_cost, dof, u.confidence_sigma, q);
    out.status = declined(why);
    return out;
  }
  // One region per minimum the data allow: the best's, and each rival's with its own covariance (for a plane,
  // the other decomposition). The path must be safe over all of them.
  struct RegionCheck {
    explicit RegionCheck(TwoViewEstimate e) : estimate(std::move(e)) {}
    TwoViewEstimate estimate;
    Region region;
    std::vector<SceneHypothesis> hypotheses;
    std::size_t base = 0;
    std::string prefix;
  };
  std::vector<RegionCheck> checks;
  checks.emplace_back(e);
  checks.back().region = regionOf(e, u);
  checks.back().hypotheses = hypothesesOf(e, options);
  for (std::size_t k = 0; k < e.rival_minima.size(); ++k) {
    if (!e.rival_minima[k].covariance_ok) continue;
    RegionCheck c(rivalEstimate(e, k));
    c.prefix = "rival minimum " + std::to_string(k + 1) + ": ";
    c.region = regionOf(c.estimate, u);
    c.hypotheses = hypothesesOf(c.estimate, options);
    checks.push_back(std::move(c));
  }
  for (auto& c : checks) c.base = c.hypotheses.size();
  const Region& region = checks.front().region;
  out.region_dimensions = region.k;
  out.region_radius = region.radius;
  {
    char joint[120];
    std::snprintf(joint, sizeof joint, "; the joint %d-dof region at %.4g %% (radius %.2f)", region.k,
                  100 * confidenceLevel(u.confidence_sigma), region.radius);
    out.uncertainty += joint;
  }
  // Certify; while not safe, plan again with the obstacle that failed grown by its deficit (and the depth bound
  // raised), up to `rounds` times. Still unsafe: declined, naming the hypothesis and the margin.
  PlanningProblem inflated = out.problem;
  for (int round = 0;; ++round) {
    out.hypotheses.clear();
    out.certificate = RobustMargin{};
    for (auto& c : checks) {
      RobustMargin m = certifyInRegion(out.problem, out.plan.path, c.estimate, options, c.region, c.base, c.hypotheses);
      const int offset = static_cast<int>(out.hypotheses.size());
      for (int* h : {&m.clearance_hypothesis, &m.depth_hypothesis, &m.failed_hypothesis})
        if (*h >= 0) *h += offset;
      out.certificate.merge(m);
      for (const auto& h : c.hypotheses) {
        out.hypotheses.push_back(h);
        out.hypotheses.back().label = c.prefix + h.label;
      }
    }
    out.replans = round;
    if (out.certificate.safe(u.clearance_margin)) return out;
    if (round == u.rounds) break;
    const double margin = u.clearance_margin;
    if (out.certificate.resected && out.certificate.clearance <= margin && out.certificate.obstacle >= 0)
      inflated.obstacles[static_cast<std::size_t>(out.certificate.obstacle)].radius += 2 * margin - out.certificate.clearance;
    if (out.certificate.resected && out.certificate.depth <= 0) inflated.min_depth += margin - out.certificate.depth;
    const PlanResult again = plan(inflated, options.planner);
    if (!again.feasible) break;
    out.plan = again;
  }
  // For a plane with more than one decomposition kept: the ambiguity, said first.
  if (e.planar && e.plane_normals.size() > 1) {
    double widest = 0;
    for (std::size_t a = 0; a < e.plane_normals.size(); ++a)
      for (std::size_t b = a + 1; b < e.plane_normals.size(); ++b)
        widest = std::max(widest, angleBetweenDeg(e.plane_normals[a], e.plane_normals[b]));
    char planes[160];
    std::snprintf(planes, sizeof planes, "%zu planes explain the images (normals up to %.1f deg apart), the path must "
                  "be safe under each; ", e.plane_normals.size(), widest);
    out.uncertainty = planes + out.uncertainty;
  }
  char why[640];
  const RobustMargin& m = out.certificate;
  auto label = [&](int h) { return h >= 0 ? out.hypotheses[static_cast<std::size_t>(h)].label : std::string("?"); };
  if (!m.resected)
    std::snprintf(why, sizeof why, "%s: the planned images cannot be shown by any camera pose under '%s' (w = %.2f)",
                  out.uncertainty.c_str(), label(m.failed_hypothesis).c_str(), m.failed_w);
  else if (m.clearance <= u.clearance_margin)
    std::snprintf(why, sizeof why, "%s: no path keeps obstacle %d clear by %.3g m (clearance %.3g m at w = %.2f under '%s')",
                  out.uncertainty.c_str(), m.obstacle + 1, u.clearance_margin, m.clearance, m.clearance_w,
                  label(m.clearance_hypothesis).c_str());
  else
    std::snprintf(why, sizeof why, "%s: no path keeps point %d in front of the camera (depth %.3g at w = %.2f under '%s')",
                  out.uncertainty.c_str(), m.point + 1, m.depth, m.depth_w, label(m.depth_hypothesis).c_str());
  out.status = declined(why);
  return out;
}

TwoViewPlan planFromImages(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& pixels_now,
                           const Eigen::Matrix2Xd& pixels_goal, const ScaleSource& scale,
                           const TwoViewPlanConstraints& constraints, const TwoViewPlannerOptions& options) {
  return planFromEstimate(estimateTwoView(camera, pixels_now, pixels_goal, scale, options), constraints, options);
}

}  // namespace uvs::planning
