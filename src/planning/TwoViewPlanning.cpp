// Step 5 of TwoViewPlanner.h: the estimate's problem with the constraints, the plan, its certificate over the
// uncertainty region of every minimum the data allow, the re-plans with grown obstacles, and the decline.
#include "uvs/planning/TwoViewPlanner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "TwoViewInternal.h"

namespace uvs::planning {

using common::Status;
using common::StatusCode;
using detail::angleBetweenDeg;
using detail::chiSquareHalfQuantile;
using detail::Region;
using detail::regionOf;
using detail::require;
using detail::sceneAt;

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

Status declined(std::string why) { return Status::failure(StatusCode::declined, std::move(why)); }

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
  const common::Result<std::vector<Eigen::Matrix2Xd>> planned = plannedPixelsAt(pb, path, kSamples);
  if (!planned) {
    m.resected = false;
    m.failed_hypothesis = 0;
    return m;
  }
  const std::vector<Eigen::Matrix2Xd>& pixels = *planned;
  std::vector<HypothesisMargins> g(base_count);
  for (std::size_t h = 0; h < base_count; ++h) {
    g[h] = marginsUnderHypothesis(pb, pixels, hyps[h]);
    m.merge(marginOf(g[h], static_cast<int>(h)));
  }
  if (!m.resected) return m;
  // The linearised worst cases, for the clearance of each obstacle and for the depth of the points per unit
  // of their distance (RobustMargin::depth: linearised in metres, a far point's depth, about 1/parallax, had
  // a gradient larger than itself at thousands of baselines, and the worst case put the point behind the
  // start camera, which sees it).
  auto worstCase = [&](auto field, bool per_column) {
    // The field under the estimate and its 2k difference hypotheses, once each.
    std::vector<Eigen::MatrixXd> F(std::min(g.size(), static_cast<std::size_t>(1 + 2 * r.k)));
    for (std::size_t h = 0; h < F.size(); ++h) F[h] = field(g[h]);
    const Eigen::MatrixXd& G0 = F[0];
    if (G0.size() == 0) return;
    std::vector<Eigen::MatrixXd> B(static_cast<std::size_t>(r.k));
    Eigen::MatrixXd norm2 = Eigen::MatrixXd::Zero(G0.rows(), G0.cols());
    for (int l = 0; l < r.k; ++l) {
      const bool plus = hyps[static_cast<std::size_t>(1 + 2 * l)].fitted,
                 minus = hyps[static_cast<std::size_t>(2 + 2 * l)].fitted;
      // Central, or one-sided where one side could not be fitted (no side: the dimension counts as unknown,
      // its gradient as large as the largest other).
      B[static_cast<std::size_t>(l)] = plus && minus ? Eigen::MatrixXd(0.5 * (F[1 + 2 * l] - F[2 + 2 * l]))
                                       : plus        ? Eigen::MatrixXd(F[1 + 2 * l] - G0)
                                       : minus       ? Eigen::MatrixXd(G0 - F[2 + 2 * l])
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
        lin.depth_range = g[0].range(s, c);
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
  worstCase([](const HypothesisMargins& h) -> Eigen::MatrixXd { return h.clearance; }, true);
  worstCase([](const HypothesisMargins& h) -> Eigen::MatrixXd { return h.depthPerDistance(); }, false);
  return m;
}

// The nominal plan's failure: the margin that stays negative, where and whose.
Status infeasibleStatus(const PlanResult& nominal) {
  const Margin& m = nominal.certificate.worst();
  char why[240];
  std::snprintf(why, sizeof why, "no feasible plan: the %s margin stays negative (%.3g at w = %.2f, %s)",
                m.kind.c_str(), m.raw, m.w, m.subject().c_str());
  return Status::failure(StatusCode::infeasible, why);
}

// The estimate's uncertainty in words: the c-sigma bounds of its rotation and of its translation direction.
std::string sigmasOf(const geometry::TwoViewBundleResult& ba, const UncertaintyOptions& u) {
  char sigmas[160];
  std::snprintf(sigmas, sizeof sigmas, "rotation %g-sigma %.2g deg, translation direction %g-sigma %.2g deg",
                u.confidence_sigma, u.confidence_sigma * ba.rotationSigma() * kDegPerRad, u.confidence_sigma,
                u.confidence_sigma * ba.directionSigma() * kDegPerRad);
  return sigmas;
}

// Goodness of fit: the minimum's cost against the chi-square quantile of its residual dofs at the same
// confidence (Wilson-Hilferty); above it, no pose explains the images at the stated noise (a wrong basin,
// a mismatched point, a noise model that does not hold), and the covariance means nothing. Success, or
// declined saying so.
Status goodnessOfFit(const TwoViewEstimate& e, const UncertaintyOptions& u) {
  const geometry::TwoViewBundleResult& ba = e.bundle;
  const int dof = ba.residuals - (e.model ? 12 : 5 + 3 * static_cast<int>(ba.points.cols()));
  if (dof <= 0) return Status::success();
  const double q = 2 * chiSquareHalfQuantile(dof, u);  // χ²_dof at the same confidence (Wilson-Hilferty)
  // With the intrinsics estimated, the prior's residuals count too (4 of them, for 4 more unknowns: the same
  // dofs): a camera far outside its stated prior fails the test with the images.
  const double chi2 = 2 * ba.final_cost + (e.calibration ? e.calibration->prior_mahalanobis2 : 0.0);
  if (chi2 > q) {
    char why[200];
    std::snprintf(why, sizeof why, "the images fit no relative pose at the stated noise%s: chi-square %.3g for %g dofs "
                  "(%g-sigma bound %.3g)", e.calibration ? " and calibration" : "", chi2, static_cast<double>(dof), u.confidence_sigma, q);
    return declined(why);
  }
  return Status::success();
}

// One region the path must be safe over: a minimum's estimate, its region and hypotheses (the first `base`
// of them before the worst-case points the certificate adds), and the prefix of their labels.
struct RegionCheck {
  explicit RegionCheck(TwoViewEstimate e) : estimate(std::move(e)) {}
  TwoViewEstimate estimate;
  Region region;
  std::vector<SceneHypothesis> hypotheses;
  std::size_t base = 0;
  std::string prefix;
};

// One region per minimum the data allow: the best's, and each rival's with its own covariance (for a plane,
// the other decomposition). The path must be safe over all of them.
std::vector<RegionCheck> regionChecks(const TwoViewEstimate& e, const TwoViewPlannerOptions& options) {
  const UncertaintyOptions& u = options.uncertainty;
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
  return checks;
}

// The certificate of out.plan's path over every region, into out.certificate, and the hypotheses it checked
// (each labelled with its region's prefix) into out.hypotheses.
void certifyOverRegions(TwoViewPlan& out, std::vector<RegionCheck>& checks, const TwoViewPlannerOptions& options) {
  out.hypotheses.clear();
  out.certificate = RobustMargin{};
  for (auto& c : checks) {
    RobustMargin m = certifyInRegion(out.problem, out.plan.path, c.estimate, options, c.region, c.base, c.hypotheses);
    const int offset = static_cast<int>(out.hypotheses.size());
    for (std::optional<int>* h : {&m.clearance_hypothesis, &m.depth_hypothesis, &m.failed_hypothesis})
      if (*h) **h += offset;
    out.certificate.merge(m);
    for (const auto& h : c.hypotheses) {
      out.hypotheses.push_back(h);
      out.hypotheses.back().label = c.prefix + h.label;
    }
  }
}

// Certify; while not safe, plan again with the obstacle that failed grown by its deficit (and the depth bound
// raised), up to `rounds` times. True when out's plan is safe; false when still unsafe (or no re-plan is
// feasible), out holding the last certificate.
bool certifyAndReplan(TwoViewPlan& out, std::vector<RegionCheck>& checks, const TwoViewPlannerOptions& options) {
  const UncertaintyOptions& u = options.uncertainty;
  PlanningProblem inflated = out.problem;
  for (int round = 0;; ++round) {
    certifyOverRegions(out, checks, options);
    out.replans = round;
    if (out.certificate.safe(u.clearance_margin)) return true;
    if (round == u.rounds) break;
    const double margin = u.clearance_margin;
    if (out.certificate.resected && out.certificate.clearance <= margin && out.certificate.obstacle)
      inflated.obstacles[static_cast<std::size_t>(*out.certificate.obstacle)].radius += 2 * margin - out.certificate.clearance;
    // The depth's deficit as a length at the point's distance, at most one planning unit's worth (a far
    // point's deficit is in its direction, which no raised bound on depth buys).
    if (out.certificate.resected && out.certificate.depth <= 0)
      inflated.min_depth += margin - out.certificate.depth * std::min(out.certificate.depth_range, 1.0);
    const PlanResult again = plan(inflated, options.planner);
    if (!again.feasible) break;
    out.plan = again;
  }
  return false;
}

// Still unsafe: declined, naming the hypothesis and the margin, after the uncertainty in words (for a plane
// with more than one decomposition kept, the ambiguity first).
void declineUnsafe(TwoViewPlan& out, const UncertaintyOptions& u) {
  const TwoViewEstimate& e = out.estimate;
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
  auto label = [&](const std::optional<int>& h) {
    return h ? out.hypotheses[static_cast<std::size_t>(*h)].label : std::string("?");
  };
  if (!m.resected)
    std::snprintf(why, sizeof why, "%s: the planned images cannot be shown by any camera pose under '%s' (w = %.2f)",
                  out.uncertainty.c_str(), label(m.failed_hypothesis).c_str(), m.failed_w);
  else if (m.clearance <= u.clearance_margin)
    std::snprintf(why, sizeof why, "%s: no path keeps obstacle %d clear by %.3g m (clearance %.3g m at w = %.2f under '%s')",
                  out.uncertainty.c_str(), m.obstacle.value_or(-1) + 1, u.clearance_margin, m.clearance, m.clearance_w,
                  label(m.clearance_hypothesis).c_str());
  else
    std::snprintf(why, sizeof why, "%s: no path keeps point %d in front of the camera (depth %.3g of its distance at w = %.2f under '%s')",
                  out.uncertainty.c_str(), m.point.value_or(-1) + 1, m.depth, m.depth_w, label(m.depth_hypothesis).c_str());
  out.status = declined(why);
}

}  // namespace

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

PlannedImageReference TwoViewPlan::reference(double duration_s) const& {
  return PlannedImageReference(problem, plan.path, duration_s, metres_per_unit);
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
    out.status = infeasibleStatus(out.plan);
    return out;
  }
  const UncertaintyOptions& u = options.uncertainty;
  if (!u.enabled) return out;
  // Keep the plan only if it is safe for every scene the estimate's uncertainty allows.
  const geometry::TwoViewBundleResult& ba = e.bundle;
  out.uncertainty = sigmasOf(ba, u);
  if (!ba.ok() || !ba.covariance_ok) {
    out.status = declined("the images do not determine the relative pose (its covariance is singular)");
    return out;
  }
  // Goodness of fit (the chi-square test of the minimum's cost at the same confidence).
  const Status fit = goodnessOfFit(e, u);
  if (!fit.ok()) {
    out.status = fit;
    return out;
  }
  // One region per minimum the data allow; the path must be safe over all of them.
  std::vector<RegionCheck> checks = regionChecks(e, options);
  const Region& region = checks.front().region;
  out.region_dimensions = region.k;
  out.region_radius = region.radius;
  {
    char joint[120];
    std::snprintf(joint, sizeof joint, "; the joint %d-dof region at %.4g %% (radius %.2f)", region.k,
                  100 * confidenceLevel(u.confidence_sigma), region.radius);
    out.uncertainty += joint;
  }
  // Certify, re-planning with grown obstacles; still unsafe: declined, naming the hypothesis and the margin.
  if (certifyAndReplan(out, checks, options)) return out;
  declineUnsafe(out, u);
  return out;
}

TwoViewPlan planFromImages(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& pixels_now,
                           const Eigen::Matrix2Xd& pixels_goal, const ScaleSource& scale,
                           const TwoViewPlanConstraints& constraints, const TwoViewPlannerOptions& options) {
  return planFromEstimate(estimateTwoView(camera, pixels_now, pixels_goal, scale, options), constraints, options);
}

}  // namespace uvs::planning
