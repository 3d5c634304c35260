#include "uvs/planning/TwoViewPlanner.h"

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

std::string numberText(double value) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", value);
  return b;
}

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

// Step 3b: the bundle adjustment from every start; the rival minima the data cannot rule out.
Status refinePose(const camera::UnifiedCamera& camera, const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1,
                  const geometry::TwoViewOptions& to, const TwoViewPlannerOptions& options, TwoViewEstimate& e) {
  const auto lifted = geometry::bearingsFromPixels(camera, e.pixels_now, e.pixels_goal, options.pixel_sigma_px);
  if (!lifted) return Status::failure(lifted.status().code, "pose refinement failed: " + lifted.status().message);
  const geometry::BearingObservations& obs = *lifted;
  std::vector<geometry::RelativePose> starts = {e.linear};
  if (e.linear.source == geometry::PoseSource::essential) {
    for (const auto& c : geometry::essentialCandidates(m0, m1, to)) starts.push_back(c);
    // And the basins a global rotation search finds that RANSAC's candidates do not cover.
    std::vector<Eigen::Matrix3d> known;
    for (const auto& c : starts) known.push_back(c.R);
    for (const auto& c : geometry::rotationSearchStarts(obs.s0, obs.s1, known)) starts.push_back(c);
  }
  std::vector<geometry::TwoViewBundleResult> minima;
  e.bundle = refineOnSphere(obs, starts, minima);
  e.bearings = obs;
  // Other minima the data cannot rule out at the stated confidence (cost within half the chi-square
  // quantile of 5 pose dofs) are rival truths the plan must also be safe for.
  const double c = options.uncertainty.confidence_sigma, delta = 0.5 * (5.0 + 3.0 * c * std::sqrt(10.0));
  for (const auto& m : minima)
    if (m.final_cost <= e.bundle.final_cost + delta &&
        (angleDeg(m.R.transpose() * e.bundle.R) > 0.5 || std::acos(std::clamp(m.d.dot(e.bundle.d), -1.0, 1.0)) > 0.01)) {
      bool known = false;
      for (const auto& r : e.rival_minima) known = known || angleDeg(m.R.transpose() * r.R) < 0.5;
      if (!known) e.rival_minima.push_back(m);
    }
  if (!e.bundle.ok()) return Status::failure(e.bundle.status.code, "pose refinement failed: " + e.bundle.status.message);
  e.pose.R = e.bundle.R;
  e.pose.d = e.bundle.d;
  return Status::success();
}

// A scene hypothesis from a pose: the points triangulated again from the bearings (the estimate's where a
// pair of rays does not meet), scaled by k.
SceneHypothesis sceneAt(const TwoViewEstimate& e, const Eigen::Matrix3d& R, const Eigen::Vector3d& d, double k,
                        const std::string& label) {
  SceneHypothesis h;
  h.points = e.bundle.points;
  for (Eigen::Index i = 0; i < e.bundle.points.cols(); ++i) {
    Eigen::Vector3d b;
    if (geometry::triangulateBearings(e.bearings.s0.col(i), e.bearings.s1.col(i), R, d, b)) h.points.col(i) = b;
  }
  h.points *= k;
  h.R_goal = R;
  h.d_goal = d * k;
  h.label = label;
  return h;
}

// The calibration's uncertainty: the intrinsics at ±c sigma one at a time (focal lengths relative, principal
// point in pixels); for each, the measured pixels lifted again, the bundle adjustment redone from the estimate,
// and the planned pixels lifted by that camera when the plan is certified.
void intrinsicsHypotheses(const TwoViewEstimate& e, const TwoViewPlannerOptions& options, double scale,
                          std::vector<SceneHypothesis>& hyps) {
  const UncertaintyOptions& u = options.uncertainty;
  if (!(u.focal_sigma_rel > 0) && !(u.principal_sigma_px > 0)) return;
  const camera::UnifiedCamera& K = e.problem.camera;
  const double c = u.confidence_sigma;
  const char* names[4] = {"px", "py", "u0", "v0"};
  for (int k = 0; k < 4; ++k)
    for (int sign : {-1, 1}) {
      double q[4] = {K.px(), K.py(), K.u0(), K.v0()};
      q[k] += sign * c * (k < 2 ? u.focal_sigma_rel * q[k] : u.principal_sigma_px);
      const camera::UnifiedCamera cam(q[0], q[1], q[2], q[3], K.xi(), K.width(), K.height());
      const auto obs = geometry::bearingsFromPixels(cam, e.pixels_now, e.pixels_goal, options.pixel_sigma_px);
      if (!obs) continue;
      geometry::TwoViewBundleOptions o;
      o.compute_covariance = false;
      const geometry::TwoViewBundleResult r = geometry::refineTwoView(*obs, e.bundle.R, e.bundle.d, e.bundle.points, o);
      if (!r.ok()) continue;
      SceneHypothesis h;
      h.points = r.points * scale;
      h.R_goal = r.R;
      h.d_goal = r.d * scale;
      h.camera = cam;
      h.label = std::string(names[k]) + (sign > 0 ? " +" : " -") + numberText(c) + " sigma";
      hyps.push_back(h);
    }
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

TwoViewEstimate estimateTwoView(const camera::UnifiedCamera& camera, const Eigen::Matrix2Xd& p0,
                                const Eigen::Matrix2Xd& p1, const ScaleSource& scale_source,
                                const TwoViewPlannerOptions& options) {
  options.validate();
  scale_source.validate();
  const Eigen::Index n = p0.cols();
  require(p1.cols() == n && n >= 4, "estimateTwoView: the two images need the same points, at least 4");
  require(scale_source.kind != ScaleSource::Kind::known_object || scale_source.object_points.cols() == n,
          "estimateTwoView: ScaleSource::object_points: one per image point");
  TwoViewEstimate e;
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
    if (!camera.normalizedToVirtualPlane(camera.pixelToNormalized(p0.col(i)), a) ||
        !camera.normalizedToVirtualPlane(camera.pixelToNormalized(p1.col(i)), b))
      return fail(StatusCode::outside_domain, "point " + std::to_string(i + 1) +
                                                  " is behind a camera (not re-projectable onto the virtual plane): "
                                                  "the views cannot be related");
    m0.col(i) = a;
    m1.col(i) = b;
  }
  // 2. Relative pose and reconstruction on the virtual plane.
  geometry::TwoViewOptions to = options.two_view;
  to.focal_px = camera.px();
  const auto pose = geometry::estimateRelativePose(m0, m1, to);
  if (!pose) return fail(pose.status().code, "pose estimation failed: " + pose.status().message);
  e.linear = e.pose = *pose;
  Eigen::Matrix3Xd b = geometry::triangulate(m0, m1, pose->R, pose->d);
  // 3. The bundle adjustment on the sphere.
  if (options.bundle_adjustment) {
    const Status refined = refinePose(camera, m0, m1, to, options, e);
    if (!refined.ok()) {
      e.status = refined;
      return e;
    }
    b = e.bundle.points;
  }
  // 4. The metric scale (the estimate has |d| = 1): from the robot's measured motion, a known object, or none.
  double scale = 1.0;
  if (scale_source.kind == ScaleSource::Kind::known_object) {
    const Eigen::Matrix3Xd bc = b.colwise() - b.rowwise().mean();
    const Eigen::Matrix3Xd tc = scale_source.object_points.colwise() - scale_source.object_points.rowwise().mean();
    scale = std::sqrt(tc.squaredNorm() / bc.squaredNorm());
  } else if (scale_source.kind == ScaleSource::Kind::robot_motion) {
    scale = scale_source.baseline_m;
  }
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
  return pb;
}

std::vector<SceneHypothesis> hypothesesOf(const TwoViewEstimate& e, const TwoViewPlannerOptions& options) {
  const geometry::TwoViewBundleResult& ba = e.bundle;
  const double c = options.uncertainty.confidence_sigma;
  const double scale = e.problem.d_goal.norm();
  std::vector<SceneHypothesis> hyps;
  hyps.push_back(sceneAt(e, ba.R, ba.d, scale, "the estimate"));  // resection reproduces the planned path
  // The profile bounds of the pose at c sigma (the cost up by c²/2 with the points re-optimised): where the
  // cost valley is curved, farther than the covariance's c sqrt(λ). And the valley of the cost along the two
  // weakest directions, every pose visited up to the same rise.
  auto add = [&](const geometry::PoseBound& pb, const std::string& kind) {
    SceneHypothesis h;
    h.points = pb.points * scale;
    h.R_goal = pb.R;
    h.d_goal = pb.d * scale;
    char label[96];
    std::snprintf(label, sizeof label, "%s %d%s (cost +%.2g)", kind.c_str(), pb.direction + 1, pb.sign > 0 ? "+" : "-",
                  pb.cost_increase);
    h.label = label;
    hyps.push_back(h);
  };
  for (const auto& pb : geometry::profileBounds(e.bearings, ba, 0.5 * c * c, c)) add(pb, "pose bound along direction");
  for (const auto& pb : geometry::profileValley(e.bearings, ba, 0.5 * c * c)) add(pb, "cost valley along direction");
  // The robot's measured |d|: uniform relative error, sigma = e / sqrt 3.
  const ScaleSource& s = e.scale_source;
  if (s.kind == ScaleSource::Kind::robot_motion && s.relative_error > 0)
    for (int sign : {-1, 1})
      hyps.push_back(sceneAt(e, ba.R, ba.d, scale * (1 + sign * c * s.relative_error / std::sqrt(3.0)),
                             std::string("scale ") + (sign > 0 ? "+" : "-") + numberText(c) + " sigma"));
  for (std::size_t k = 0; k < e.rival_minima.size(); ++k)
    hyps.push_back(sceneAt(e, e.rival_minima[k].R, e.rival_minima[k].d, scale, "rival minimum " + std::to_string(k + 1)));
  intrinsicsHypotheses(e, options, scale, hyps);
  return hyps;
}

TwoViewPlan planFromEstimate(TwoViewEstimate estimate, const TwoViewPlanConstraints& constraints,
                             const TwoViewPlannerOptions& options) {
  options.validate();
  constraints.validate();
  TwoViewPlan out;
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
    char why[200];
    std::snprintf(why, sizeof why, "no feasible plan: the %s margin stays negative (%.3g at w = %.2f, %s %d)",
                  m.kind.c_str(), m.raw, m.w, m.kind == "obstacle" ? "obstacle" : "point", m.index + 1);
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
  const double dof = ba.residuals - 5.0 - 3.0 * double(ba.points.cols()), z = u.confidence_sigma;
  const double q = dof * std::pow(1 - 2 / (9 * dof) + z * std::sqrt(2 / (9 * dof)), 3);
  if (dof > 0 && 2 * ba.final_cost > q) {
    char why[200];
    std::snprintf(why, sizeof why, "the images fit no relative pose at the stated noise: chi-square %.3g for %g dofs "
                  "(%g-sigma bound %.3g)", 2 * ba.final_cost, dof, z, q);
    out.status = declined(why);
    return out;
  }
  out.hypotheses = hypothesesOf(e, options);
  // Certify; while not safe, plan again with the obstacle that failed grown by its deficit (and the depth bound
  // raised), up to `rounds` times. Still unsafe: declined, naming the uncertainty.
  PlanningProblem inflated = out.problem;
  for (int round = 0;; ++round) {
    out.certificate = certifyUnderHypotheses(out.problem, out.plan.path, out.hypotheses);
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
  char why[320];
  const RobustMargin& m = out.certificate;
  const std::string hyp = m.hypothesis >= 0 ? out.hypotheses[static_cast<std::size_t>(m.hypothesis)].label : "?";
  if (!m.resected)
    std::snprintf(why, sizeof why, "%s: the planned images cannot be shown by any camera pose under '%s'", sigmas, hyp.c_str());
  else if (m.clearance <= u.clearance_margin)
    std::snprintf(why, sizeof why, "%s: no path keeps obstacle %d clear by %.3g m (clearance %.3g m at w = %.2f under '%s')",
                  sigmas, m.obstacle + 1, u.clearance_margin, m.clearance, m.w, hyp.c_str());
  else
    std::snprintf(why, sizeof why, "%s: no path keeps point %d in front of the camera (under '%s', w = %.2f)", sigmas,
                  m.point + 1, hyp.c_str(), m.w);
  out.status = declined(why);
  return out;
}

TwoViewPlan planFromImages(const camera::UnifiedCamera& camera, const Eigen::Matrix2Xd& pixels_now,
                           const Eigen::Matrix2Xd& pixels_goal, const ScaleSource& scale,
                           const TwoViewPlanConstraints& constraints, const TwoViewPlannerOptions& options) {
  return planFromEstimate(estimateTwoView(camera, pixels_now, pixels_goal, scale, options), constraints, options);
}

}  // namespace uvs::planning
