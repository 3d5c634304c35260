// Steps 1-4 of TwoViewPlanner.h: the relative pose, the scene and the planning problem of two images.
#include "uvs/planning/TwoViewPlanner.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "TwoViewInternal.h"

namespace uvs::planning {

using common::Status;
using common::StatusCode;
using detail::angleBetweenDeg;
using detail::chiSquareHalfQuantile;
using detail::require;
using detail::scaleFrom;

namespace detail {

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

}  // namespace detail

namespace {

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / EIGEN_PI; }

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
      const common::Result<Eigen::Vector3d> bi = geometry::triangulateBearings(obs.s0.col(i), obs.s1.col(i), c.R, d);
      good[static_cast<std::size_t>(i)] = bi.ok();
      if (bi) {
        ranges.push_back(bi->norm());
        b0.col(i) = *bi;
      }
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

// The model bundle adjustment from every free minimum (`best`, then `others`; fit_of: each one's fit, -1 if
// none) and from each view's resection; `why` says why the last failed start failed.
std::vector<geometry::ModelTwoViewResult> modelFits(const geometry::BearingObservations& obs,
                                                    const Eigen::Matrix3Xd& model,
                                                    const geometry::TwoViewBundleResult& best,
                                                    const std::vector<geometry::TwoViewBundleResult>& others,
                                                    std::vector<int>& fit_of, std::string& why) {
  std::vector<geometry::ModelTwoViewResult> fits;
  std::vector<const geometry::TwoViewBundleResult*> starts = {&best};
  for (const auto& m : others) starts.push_back(&m);
  for (const auto* m : starts) {
    fit_of.push_back(-1);
    const common::Result<geometry::ModelPose> start = geometry::modelPoseFromReconstruction(model, m->d, m->points);
    if (!start) continue;
    geometry::ModelTwoViewResult f = geometry::refineTwoViewWithModel(obs, model, start->Ro, start->to, m->R, start->t);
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
  return fits;
}

// The fits' basins, by cost: `basins` holds the first (lowest) fit of each (indices into fits), basin_of
// (sized to fits) each fit's basin (index into `basins`).
void modelBasins(const std::vector<geometry::ModelTwoViewResult>& fits, std::vector<std::size_t>& basins,
                 std::vector<std::size_t>& basin_of) {
  std::vector<std::size_t> order(fits.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return fits[a].final_cost < fits[b].final_cost; });
  for (std::size_t k : order) {
    std::size_t b = 0;
    for (; b < basins.size(); ++b) {
      const auto& m = fits[basins[b]];
      if (angleDeg(fits[k].R.transpose() * m.R) < 0.5 && angleDeg(fits[k].Ro.transpose() * m.Ro) < 0.5) break;
    }
    if (b == basins.size()) basins.push_back(k);
    basin_of[k] = b;
  }
}

// What became of the free adjustment's rival minima (for a plane, the other decomposition), into e.removed:
// those with no valid fit and those whose fit converges to the best (fit_of, basin_of: of modelFits and
// modelBasins).
void sayWhatBecameOfRivals(const std::vector<geometry::TwoViewBundleResult>& others, const std::vector<int>& fit_of,
                           const std::vector<std::size_t>& basin_of, TwoViewEstimate& e) {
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
}

// Step 3c, with a known object: the model bundle adjustment from every free minimum (the best's and each
// distinct other's, the object placed on its points by the best similarity) and from each view's resection. The lowest cost replaces the
// free estimate; the others within ½χ²₁₂(p) of it (the likelihood-ratio test over the model's 12 dofs) are the
// rivals. No fit at all (the model and the images disagree everywhere): the free estimate stays, said so.
void refineWithModel(const geometry::BearingObservations& obs, const std::vector<geometry::TwoViewBundleResult>& others,
                     const TwoViewPlannerOptions& options, TwoViewEstimate& e) {
  const Eigen::Matrix3Xd& model = e.scale_source.object_points;
  std::vector<int> fit_of;  // per free start (the best, then `others`): its fit, -1 if none
  std::string why = "no start";
  std::vector<geometry::ModelTwoViewResult> fits = modelFits(obs, model, e.bundle, others, fit_of, why);
  if (fits.empty()) {
    e.removed.push_back("the model bundle adjustment (" + why + "): the free points' estimate is kept");
    return;
  }
  // The distinct fits, by cost; each fit's basin (index into `basins`).
  std::vector<std::size_t> basins;  // indices into fits
  std::vector<std::size_t> basin_of(fits.size());
  modelBasins(fits, basins, basin_of);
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
  sayWhatBecameOfRivals(others, fit_of, basin_of, e);
  e.model = best;
  e.bundle = summaryOf(best, model);
  e.model_rivals.assign(kept.begin() + 1, kept.end());
  e.rival_minima.clear();
  for (const auto& r : e.model_rivals) e.rival_minima.push_back(summaryOf(r, model));
}

// The two views as the linear step sees them: the virtual plane's coordinates (the paper's route) when every
// point has them, else the unit bearings (a point beyond 90 deg off the axis; TwoView.h's bearing functions).
struct LinearViews {
  const Eigen::Matrix2Xd& m0;
  const Eigen::Matrix2Xd& m1;
  bool on_plane = true;
  Eigen::Matrix3Xd s0, s1;  // the bearings, when !on_plane

  common::Result<geometry::RelativePose> relativePose(const geometry::TwoViewOptions& to) const {
    return on_plane ? geometry::estimateRelativePose(m0, m1, to) : geometry::estimateRelativePoseFromBearings(s0, s1, to);
  }
  std::vector<geometry::PlaneDecomposition> planes() const {
    return on_plane ? geometry::homographyDecompositions(m0, m1) : geometry::homographyDecompositionsFromBearings(s0, s1);
  }
  std::vector<geometry::RelativePose> essentials(const geometry::TwoViewOptions& to) const {
    return on_plane ? geometry::essentialCandidates(m0, m1, to) : geometry::essentialCandidatesFromBearings(s0, s1);
  }
  // The points in frame 0 for the pose (R, d); on the bearings a point behind either camera is NaN.
  Eigen::Matrix3Xd triangulate(const Eigen::Matrix3d& R, const Eigen::Vector3d& d) const {
    if (on_plane) return geometry::triangulate(m0, m1, R, d);
    Eigen::Matrix3Xd b(3, s0.cols());
    for (Eigen::Index i = 0; i < s0.cols(); ++i) {
      const common::Result<Eigen::Vector3d> bi = geometry::triangulateBearings(s0.col(i), s1.col(i), R, d);
      b.col(i) = bi ? *bi : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    }
    return b;
  }
};

LinearViews linearViews(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& p0, const Eigen::Matrix2Xd& p1,
                        const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1, bool on_plane) {
  LinearViews v{m0, m1, on_plane, {}, {}};
  if (on_plane) return v;
  v.s0.resize(3, p0.cols());
  v.s1.resize(3, p0.cols());
  for (Eigen::Index i = 0; i < p0.cols(); ++i) {
    Eigen::Vector3d a, b;
    camera.lift(p0.col(i), a);  // liftToVirtualPlane has checked that both lift
    camera.lift(p1.col(i), b);
    v.s0.col(i) = a;
    v.s1.col(i) = b;
  }
  return v;
}

// The starts of the bundle adjustment, and e.planar from the homography: the linear pose, the homography's
// decompositions, and (no linear pose, an essential-matrix one, or a plane) the essential-matrix candidates
// and the rotation search's basins.
std::vector<geometry::RelativePose> poseStarts(const LinearViews& views, const geometry::TwoViewOptions& to,
                                               bool have_linear, const geometry::BearingObservations& obs,
                                               TwoViewEstimate& e) {
  std::vector<geometry::RelativePose> starts;
  if (have_linear) starts.push_back(e.linear);
  const std::vector<geometry::PlaneDecomposition> planes = views.planes();
  e.planar = !planes.empty() && (to.method == geometry::PoseMethod::homography ||
                                 (to.method == geometry::PoseMethod::automatic &&
                                  planes.front().transfer_rms * to.focal_px < to.planar_threshold_px));  // rad x px/rad
  // Every decomposition that puts every point in front starts it too, planar or not (a wide-angle view of a
  // plane can transfer beyond the threshold; for a scene off a plane they are poor starts, and lose).
  for (const auto& p : planes)
    if (p.in_front == obs.s0.cols() || (p.in_front > 0 && (e.planar || !have_linear))) starts.push_back(p.pose);
  if (!have_linear || e.linear.source == geometry::PoseSource::essential || e.planar) {
    for (const auto& c : views.essentials(to)) starts.push_back(c);
    // And the basins a global rotation search finds that RANSAC's candidates do not cover.
    std::vector<Eigen::Matrix3d> known;
    for (const auto& c : starts) known.push_back(c.R);
    for (const auto& c : geometry::rotationSearchStarts(obs.s0, obs.s1, known)) starts.push_back(c);
  }
  return starts;
}

// The distinct other minima (one per basin, the best first), of which those the data cannot rule out go to
// e.rival_minima and the others, said why, to e.removed.
std::vector<geometry::TwoViewBundleResult> distinctMinima(const std::vector<geometry::TwoViewBundleResult>& minima,
                                                          const TwoViewPlannerOptions& options, TwoViewEstimate& e) {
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
  // A plane's other decomposition is not ruled out by the likelihood ratio: both explain a plane's
  // noise-free images exactly, so their cost difference is the noise's, with no chi-square law (on OpenCV's
  // real chessboard photos it reached +22 for the true one). It is kept while it fits the images at the
  // stated noise by itself (the goodness-of-fit test the estimate passes).
  const bool planar = e.planar || coplanar(e.bundle.points, 0.01);
  const auto fitsAlone = [&](const geometry::TwoViewBundleResult& m) {  // as goodnessOfFit tests the best
    const int dof = m.residuals - 5 - 3 * static_cast<int>(m.points.cols());
    return dof > 0 && m.final_cost <= chiSquareHalfQuantile(dof, options.uncertainty);
  };
  for (const auto& m : distinct) {
    char why[200];
    if (m.final_cost <= e.bundle.final_cost + delta || (planar && coplanar(m.points, 0.01) && fitsAlone(m))) {
      e.rival_minima.push_back(m);
      continue;
    }
    std::snprintf(why, sizeof why, "a minimum %.1f deg from the best, cost +%.3g above it (the data rule it out beyond %.3g)",
                  angleDeg(m.R.transpose() * e.bundle.R), m.final_cost - e.bundle.final_cost, delta);
    e.removed.push_back(why);
  }
  return distinct;
}

// The stated normal keeps the minimum nearest it (and its model fit); the other planes go to e.removed.
void keepStatedPlane(const geometry::TwoViewOptions& to, TwoViewEstimate& e) {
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

// Step 3b: the bundle adjustment from every start; the rival minima the data cannot rule out. A planar scene
// starts from every decomposition of its homography (its two-fold ambiguity); when the linear route found no
// pose (no decomposition puts every point in front), the decompositions, the essential-matrix candidates and
// the rotation search start it instead.
Status refinePose(const camera::CentralCamera& camera, const LinearViews& views, const geometry::TwoViewOptions& to,
                  const TwoViewPlannerOptions& options, bool have_linear, TwoViewEstimate& e) {
  const auto lifted = geometry::bearingsFromPixels(camera, e.pixels_now, e.pixels_goal, options.pixel_sigma_px);
  if (!lifted) return Status::failure(lifted.status().code, "pose refinement failed: " + lifted.status().message);
  const geometry::BearingObservations& obs = *lifted;
  const std::vector<geometry::RelativePose> starts = poseStarts(views, to, have_linear, obs, e);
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
  // The rival minima (and the minima ruled out, said why).
  const std::vector<geometry::TwoViewBundleResult> distinct = distinctMinima(minima, options, e);
  if (use_model && !e.model) refineWithModel(obs, distinct, options, e);
  // Planar too when the refined points lie on a plane (RMS distance below 1 % of their median range).
  if (!e.planar) e.planar = coplanar(e.bundle.points, 0.01);
  if (e.planar) {
    e.plane_normals.push_back(planeFit(e.bundle.points).normal);
    for (const auto& r : e.rival_minima) e.plane_normals.push_back(planeFit(r.points).normal);
    // The stated normal keeps the minimum nearest it.
    if (options.plane_normal_known && !e.rival_minima.empty()) keepStatedPlane(to, e);
  }
  e.pose.R = e.bundle.R;
  e.pose.d = e.bundle.d;
  e.pose.source = have_linear ? e.linear.source : geometry::PoseSource::rotation_search;
  return Status::success();
}

// Step 1: the pixels lifted with the camera and re-projected onto the virtual plane, into m0 and m1 (2 x n
// each), the paper's route. A point the camera sees behind its image plane (beyond 90 deg off the axis: a
// wide fisheye or catadioptric view) has no virtual-plane image: its columns are NaN and on_plane is false,
// and the linear step runs on the bearings instead. Fails for a pixel the camera does not lift at all.
Status liftToVirtualPlane(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& p0, const Eigen::Matrix2Xd& p1,
                          Eigen::Matrix2Xd& m0, Eigen::Matrix2Xd& m1, bool& on_plane) {
  const Eigen::Index n = p0.cols();
  on_plane = true;
  for (Eigen::Index i = 0; i < n; ++i)
    for (int view = 0; view < 2; ++view) {
      const Eigen::Vector2d p = (view == 0 ? p0 : p1).col(i);
      Eigen::Vector2d m;
      Eigen::Vector3d s;
      if (!camera.toVirtualPlane(p, m)) {
        if (!camera.lift(p, s))
          return Status::failure(StatusCode::outside_domain, "point " + std::to_string(i + 1) + " does not lift in the " +
                                                                 std::string(view == 0 ? "current" : "goal") + " view (outside the " +
                                                                 camera.model() + " model's domain)");
        m.setConstant(std::numeric_limits<double>::quiet_NaN());
        on_plane = false;
      }
      (view == 0 ? m0 : m1).col(i) = m;
    }
  return Status::success();
}

// The planning problem of the metric reconstruction b with the estimate's pose and `scale`, into e.problem:
// camera, points, goal, scales and the noise terms; fails for a point that either camera cannot project. A
// point with no virtual-plane image (m NaN, or behind a reconstructed image plane) has no virtual noise term.
Status problemOfReconstruction(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& p0,
                               const Eigen::Matrix2Xd& p1, const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1,
                               const Eigen::Matrix3Xd& b, double scale, TwoViewEstimate& e) {
  const Eigen::Index n = p0.cols();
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
  // The paper's view cone (every point in front of the image plane) when both views show every point well in
  // front of it; when either sees one behind it or within 2 deg of it (measured or reconstructed: the noise can
  // put a point just beyond 90 deg on either side), that constraint fails or nearly fails at the path's end,
  // and the model's projectable cone replaces it (Planner.h, view_cone).
  const Eigen::Matrix3Xd b1 = e.pose.R.transpose() * (b.colwise() - pb.d_goal);
  // Measured: a virtual-plane point m (NaN behind) is 2 deg from the image plane where |m| = tan 88 deg.
  const double kMaxTan2 = std::pow(std::tan(88.0 * EIGEN_PI / 180.0), 2);
  const auto wellInFront = [&](const Eigen::Matrix2Xd& m) { return (m.colwise().squaredNorm().array() < kMaxTan2).all(); };
  const bool in_front = (b.row(2).array() > 0).all() && (b1.row(2).array() > 0).all() && wellInFront(m0) && wellInFront(m1);
  pb.view_cone = in_front ? kFrontCone : viewConeOf(camera);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d X0 = b.col(i), X1 = b1.col(i);
    Eigen::Vector2d q0, q1;
    if (!camera.project(X0, q0) || !camera.project(X1, q1) || !(viewConeMargin(X0, pb.view_cone) > 0) ||
        !(viewConeMargin(X1, pb.view_cone) > 0))
      return Status::failure(StatusCode::degenerate,
                             "reconstructed point " + std::to_string(i + 1) + " is not in view of both cameras");
    pb.eps_start.col(i) = q0 - p0.col(i);
    pb.eps_goal.col(i) = q1 - p1.col(i);
    const bool v0 = m0.col(i).allFinite() && X0.z() > 0, v1 = m1.col(i).allFinite() && X1.z() > 0;
    pb.eps_virtual_start.col(i) = v0 ? Eigen::Vector2d(camera.normalizedToPixel(X0.hnormalized()) - camera.normalizedToPixel(m0.col(i)))
                                     : Eigen::Vector2d::Zero();
    pb.eps_virtual_goal.col(i) = v1 ? Eigen::Vector2d(camera.normalizedToPixel(X1.hnormalized()) - camera.normalizedToPixel(m1.col(i)))
                                    : Eigen::Vector2d::Zero();
  }
  return Status::success();
}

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

void TwoViewPlannerOptions::validate() const {
  two_view.validate();
  require(std::isfinite(pixel_sigma_px) && pixel_sigma_px > 0, "TwoViewPlannerOptions::pixel_sigma_px: must be > 0");
  planner.validate();
  uncertainty.validate();
}

namespace {

// Steps 1-4 with the camera's intrinsics held.
TwoViewEstimate estimateWith(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& p0,
                             const Eigen::Matrix2Xd& p1, const ScaleSource& scale_source,
                             const TwoViewPlannerOptions& options) {
  const Eigen::Index n = p0.cols();
  TwoViewEstimate e(camera);
  e.scale_source = scale_source;
  e.pixels_now = p0;
  e.pixels_goal = p1;
  auto fail = [&](StatusCode code, std::string why) {
    e.status = Status::failure(code, std::move(why));
    return e;
  };
  // 1. Lift with the camera and re-project onto the virtual plane (or, a point beyond 90 deg, keep the bearings).
  Eigen::Matrix2Xd m0(2, n), m1(2, n);
  bool on_plane = true;
  const Status lifted = liftToVirtualPlane(camera, p0, p1, m0, m1, on_plane);
  if (!lifted.ok()) return fail(lifted.code, lifted.message);
  const LinearViews views = linearViews(camera, p0, p1, m0, m1, on_plane);
  // 2. Relative pose and reconstruction on the virtual plane (or the bearings).
  geometry::TwoViewOptions to = options.two_view;
  to.focal_px = camera.intrinsics().fx;
  const auto pose = views.relativePose(to);
  // A linear route that finds no pose with every point in front is not the end when the bundle adjustment
  // follows: it starts from every decomposition and candidate instead (refinePose). Bad input is.
  const bool fallback = !pose && pose.status().code == StatusCode::degenerate && options.bundle_adjustment &&
                        pose.status().message.find("collinear") == std::string::npos;
  if (!pose && !fallback) return fail(pose.status().code, "pose estimation failed: " + pose.status().message);
  if (pose) e.linear = e.pose = *pose;
  Eigen::Matrix3Xd b;
  if (pose) b = views.triangulate(pose->R, pose->d);
  // 3. The bundle adjustment on the sphere.
  if (options.bundle_adjustment) {
    const Status refined = refinePose(camera, views, to, options, bool(pose), e);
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
  const Status planned = problemOfReconstruction(camera, p0, p1, m0, m1, b, scale, e);
  if (!planned.ok()) return fail(planned.code, planned.message);
  return e;
}

bool calibrating(const TwoViewEstimate& e, const TwoViewPlannerOptions& options) {
  const UncertaintyOptions& u = options.uncertainty;
  return e.ok() && options.bundle_adjustment && !e.model && e.bundle.ok() && u.estimate_intrinsics &&
         (u.focal_sigma_rel > 0 || u.principal_sigma_px > 0);
}

}  // namespace

TwoViewEstimate estimateTwoView(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& p0,
                                const Eigen::Matrix2Xd& p1, const ScaleSource& scale_source,
                                const TwoViewPlannerOptions& options) {
  options.validate();
  scale_source.validate();
  const Eigen::Index n = p0.cols();
  require(p1.cols() == n && n >= 4, "estimateTwoView: the two images need the same points, at least 4");
  require(scale_source.kind != ScaleSource::Kind::known_object || scale_source.object_points.cols() == n,
          "estimateTwoView: ScaleSource::object_points: one per image point");
  TwoViewEstimate e = estimateWith(camera, p0, p1, scale_source, options);
  if (!calibrating(e, options)) return e;
  // The intrinsics estimated with the pose under the calibration's prior, then steps 1-4 again with them (the
  // linear route, the starts and the rival minima of the estimated camera).
  const UncertaintyOptions& u = options.uncertainty;
  const geometry::IntrinsicsPrior prior = geometry::IntrinsicsPrior::of(camera, u.focal_sigma_rel, u.principal_sigma_px);
  const geometry::TwoViewCalibration c = geometry::calibrateTwoView(camera, p0, p1, options.pixel_sigma_px, prior, e.bundle);
  if (!c.ok()) {
    e.removed.push_back("the intrinsics' estimation (" + c.status.message + "): held at the camera's");
    return e;
  }
  const Eigen::Vector4d& q = c.intrinsics;
  TwoViewEstimate f = estimateWith(*camera.withIntrinsics({q(0), q(1), q(2), q(3)}), p0, p1, scale_source, options);
  if (!f.ok() || !f.bundle.ok()) {
    e.removed.push_back("the estimate with the estimated intrinsics (" + f.status.message + "): held at the camera's");
    return e;
  }
  f.calibration = CalibrationEstimate{prior, q, c.covariance, c.data_information, c.priorMahalanobis2(), c.iterations};
  return f;
}

}  // namespace uvs::planning
