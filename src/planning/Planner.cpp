#include "uvs/planning/Planner.h"

#include <nlopt.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <iterator>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace uvs::planning {

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

Eigen::Vector2d noiseTerm(const Eigen::Matrix2Xd& start, const Eigen::Matrix2Xd& goal, int i, double w) {
  Eigen::Vector2d e = Eigen::Vector2d::Zero();
  if (start.cols() > i) e -= (1.0 - w) * start.col(i);
  if (goal.cols() > i) e -= w * goal.col(i);
  return e;
}

// Margins g_k(w_j, Q) on a grid of w, with optional gradients. The row order
// is fixed per problem: for each w, for each point: depth, 4 image sides,
// dead zone; then the obstacles. kinds_/index_ say what each row is.
class MarginEvaluator {
 public:
  MarginEvaluator(const PlanningProblem& pb, std::vector<double> grid) : pb_(pb), grid_(std::move(grid)) {
    const int n = static_cast<int>(pb.points.cols());
    for (std::size_t j = 0; j < grid_.size(); ++j) {
      for (int i = 0; i < n; ++i) {
        push(0, i);
        if (pb.image_constraint)
          for (int s = 0; s < 4; ++s) push(1, i);
        if (pb.dead_zone) push(2, i);
      }
      for (std::size_t o = 0; o < pb.obstacles.size(); ++o) push(3, static_cast<int>(o));
    }
  }
  std::size_t rows() const { return kind_.size(); }
  int kind(std::size_t r) const { return kind_[r]; }
  int index(std::size_t r) const { return index_[r]; }

  // g: normalised margins (rows()); G: gradients (rows() x nQ) if non-null; raw margins if raw non-null.
  void evaluate(const PolynomialPath& path, double* g, Eigen::MatrixXd* G, double* raw) {
    const int n = static_cast<int>(pb_.points.cols());
    const int nq = path.parameterCount();
    JX_.resize(3, nq);
    Jd_.resize(3, nq);
    Jp_.resize(2, nq);
    const camera::UnifiedCamera& cam = pb_.camera;
    const double L = pb_.length_scale, P = pb_.pixel_scale, M = pb_.image_margin_px;
    const double W = cam.width(), H = cam.height();
    std::size_t r = 0;
    auto put = [&](double rawv, double scale, const auto& grad) {
      g[r] = rawv / scale;
      if (raw) raw[r] = rawv;
      if (G) G->row(static_cast<Eigen::Index>(r)) = grad / scale;
      ++r;
    };
    for (double w : grid_) {
      path.frame(w, frame_);
      for (int i = 0; i < n; ++i) {
        Eigen::Vector3d X;
        Eigen::Ref<Eigen::MatrixXd> JXr(JX_);
        if (!path.pointInCamera(frame_, pb_.points.col(i), X, G ? &JXr : nullptr)) {
          X = Eigen::Vector3d(0, 0, -1e3 * L);  // degenerate rotation: report as badly violated
          JX_.setZero();
        }
        const double depth = X.z() - pb_.min_depth;
        put(depth, L, JX_.row(2));
        if (pb_.image_constraint || pb_.dead_zone) {
          Eigen::Vector2d m;
          Eigen::Matrix<double, 2, 3> Jm;
          const bool ok = cam.projectNormalized(X, m, G ? &Jm : nullptr);
          if (ok) {
            const Eigen::Vector2d p = cam.normalizedToPixel(m) + noiseTerm(pb_.eps_start, pb_.eps_goal, i, w);
            if (G) {
              Jm.row(0) *= cam.px();
              Jm.row(1) *= cam.py();
              Jp_.noalias() = Jm * JX_;
            }
            if (pb_.image_constraint) {
              put(p.x() - M, P, Jp_.row(0));
              put(W - M - p.x(), P, -Jp_.row(0));
              put(p.y() - M, P, Jp_.row(1));
              put(H - M - p.y(), P, -Jp_.row(1));
            }
            if (pb_.dead_zone) {
              const Eigen::Vector2d dv = p - pb_.dead_zone->centre_px;
              const double dist = dv.norm();
              const Eigen::Vector2d u = dist > 0 ? Eigen::Vector2d(dv / dist) : Eigen::Vector2d(1, 0);
              put(dist - pb_.dead_zone->radius_px, P, u.transpose() * Jp_);
            }
          } else {
            // Not projectable: every image margin reads as the depth margin minus one scale unit.
            const int k = (pb_.image_constraint ? 4 : 0) + (pb_.dead_zone ? 1 : 0);
            for (int s = 0; s < k; ++s) put((depth / L - 1.0) * P, P, JX_.row(2) * (P / L));
          }
        }
      }
      if (G && !pb_.obstacles.empty()) {
        Jd_.setZero();
        const int off = 4 * (path.sigma() - 1);
        for (int k = 1; k < path.tau(); ++k) Jd_.block<3, 3>(0, off + 3 * (k - 1)).diagonal().setConstant(frame_.cv(k - 1));
      }
      for (const Obstacle& o : pb_.obstacles) {
        const Eigen::Vector3d c = frame_.d - o.centre;
        const double dist = c.norm();
        const Eigen::Vector3d u = dist > 0 ? Eigen::Vector3d(c / dist) : Eigen::Vector3d(1, 0, 0);
        put(dist - o.radius, L, u.transpose() * Jd_);
      }
    }
  }

 private:
  void push(int kind, int index) {
    kind_.push_back(kind);
    index_.push_back(index);
  }

  const PlanningProblem& pb_;
  std::vector<double> grid_;
  std::vector<int> kind_, index_;  // the same pattern repeats for every grid point
  Eigen::MatrixXd JX_, Jd_, Jp_;
  PolynomialPath::Frame frame_;
};

const char* const kKindNames[] = {"depth", "image", "dead_zone", "obstacle"};

struct EpigraphData {
  PolynomialPath* path;
  MarginEvaluator* evaluator;
  std::vector<double> g;
  Eigen::MatrixXd G;
  std::vector<std::size_t> active;  // rows handed to the optimiser
  int evaluations = 0;
};

// Objective -s + mu sum_k (Q_k / scale_k)²: scale 1 for quaternion coefficients, length_scale for translations.
struct ObjectiveData {
  double mu;
  std::vector<double> inv_scale2;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  const auto* d = static_cast<const ObjectiveData*>(data);
  double f = -x[n - 1];
  for (unsigned k = 0; k + 1 < n; ++k) {
    f += d->mu * d->inv_scale2[k] * x[k] * x[k];
    if (grad) grad[k] = 2.0 * d->mu * d->inv_scale2[k] * x[k];
  }
  if (grad) grad[n - 1] = -1.0;
  return f;
}

// s - g_k(Q) <= 0 for every row k.
void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<EpigraphData*>(data);
  const unsigned nq = n - 1;
  d->path->setParameters(Eigen::Map<const Eigen::VectorXd>(x, nq));
  d->evaluator->evaluate(*d->path, d->g.data(), grad ? &d->G : nullptr, nullptr);
  ++d->evaluations;
  const double s = x[nq];
  for (unsigned k = 0; k < m; ++k) {
    const std::size_t r = d->active[k];
    result[k] = s - d->g[r];
    if (grad) {
      for (unsigned j = 0; j < nq; ++j) grad[k * n + j] = -d->G(static_cast<Eigen::Index>(r), j);
      grad[k * n + nq] = 1.0;
    }
  }
}

// Rows whose margin is within `band` of the level s: the only ones that can become active nearby.
std::vector<std::size_t> screen(const std::vector<double>& g, double level, double band) {
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < g.size(); ++r)
    if (g[r] < level + band) rows.push_back(r);
  if (rows.empty()) rows.push_back(static_cast<std::size_t>(std::min_element(g.begin(), g.end()) - g.begin()));
  return rows;
}

nlopt::algorithm algorithmOf(PlannerAlgorithm a) {
  switch (a) {
    case PlannerAlgorithm::slsqp: return nlopt::LD_SLSQP;
    case PlannerAlgorithm::mma: return nlopt::LD_MMA;
    case PlannerAlgorithm::cobyla: return nlopt::LN_COBYLA;
  }
  return nlopt::LN_COBYLA;
}

}  // namespace

const char* toString(PlannerAlgorithm a) {
  switch (a) {
    case PlannerAlgorithm::slsqp: return "slsqp";
    case PlannerAlgorithm::mma: return "mma";
    case PlannerAlgorithm::cobyla: return "cobyla";
  }
  return "unknown";
}

namespace {

const char* resultName(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval_reached";
    case nlopt::FTOL_REACHED: return "ftol_reached";
    case nlopt::XTOL_REACHED: return "xtol_reached";
    case nlopt::MAXEVAL_REACHED: return "maxeval_reached";
    case nlopt::MAXTIME_REACHED: return "maxtime_reached";
    case nlopt::ROUNDOFF_LIMITED: return "roundoff_limited";
    case nlopt::FORCED_STOP: return "forced_stop";
    default: return "failure";
  }
}

struct RunOutcome {
  Eigen::VectorXd Q;
  double s = -std::numeric_limits<double>::infinity();      // min margin at Q (optimiser grid)
  double score = -std::numeric_limits<double>::infinity();  // min(s, target) - regularisation: what is maximised
  std::string status;
  bool ok = false;
};

RunOutcome runOnce(const PlanningProblem& pb, const PlannerOptions& opt, PlannerAlgorithm algorithm,
                   PolynomialPath& path, MarginEvaluator& ev, const Eigen::VectorXd& Q0, double time_left_s,
                   int& evaluations) {
  const int nq = path.parameterCount();
  const unsigned n = static_cast<unsigned>(nq + 1);
  EpigraphData data{&path, &ev, std::vector<double>(ev.rows()), Eigen::MatrixXd(ev.rows(), nq), {}};
  std::vector<double> lb(n), ub(n);
  const double bu = 3.0, bv = 10.0 * std::max(pb.length_scale, pb.d_goal.norm());
  for (int k = 0; k < nq; ++k) {
    const bool is_u = k < 4 * (path.sigma() - 1);
    lb[static_cast<std::size_t>(k)] = is_u ? -bu : -bv;
    ub[static_cast<std::size_t>(k)] = is_u ? bu : bv;
  }
  lb[n - 1] = -1e3;
  ub[n - 1] = std::isfinite(opt.margin_target) ? opt.margin_target : 1e3;
  ObjectiveData od{opt.regularisation, std::vector<double>(static_cast<std::size_t>(nq))};
  for (int k = 0; k < nq; ++k) {
    const bool is_u = k < 4 * (path.sigma() - 1);
    od.inv_scale2[static_cast<std::size_t>(k)] = is_u ? 1.0 : 1.0 / (pb.length_scale * pb.length_scale);
  }
  const auto t0 = std::chrono::steady_clock::now();

  std::vector<double> x(n);
  for (int k = 0; k < nq; ++k) x[static_cast<std::size_t>(k)] = std::clamp(Q0(k), lb[k], ub[k]);
  path.setParameters(Eigen::Map<const Eigen::VectorXd>(x.data(), nq));
  ev.evaluate(path, data.g.data(), nullptr, nullptr);
  x[n - 1] = std::clamp(*std::min_element(data.g.begin(), data.g.end()), lb[n - 1], ub[n - 1]);

  // Active-set screening: only rows within `band` of the level enter the NLP (SLSQP's cost grows fast with
  // the number of constraints); after each solve every row is checked, and rows that came close are added.
  const double band = 0.25;
  RunOutcome out;
  for (int round = 0; round < 6; ++round) {
    const double level = std::min(x[n - 1], ub[n - 1]);
    std::vector<std::size_t> rows = screen(data.g, level, band);
    if (round > 0) {
      // keep the previous active rows too, so the set only grows
      std::vector<std::size_t> merged;
      std::set_union(rows.begin(), rows.end(), data.active.begin(), data.active.end(), std::back_inserter(merged));
      if (merged.size() == data.active.size()) break;  // no new row came close: done
      rows = std::move(merged);
    }
    data.active = std::move(rows);
    nlopt::opt o(algorithmOf(algorithm), n);
    o.set_lower_bounds(lb);
    o.set_upper_bounds(ub);
    o.set_min_objective(objective, &od);
    o.add_inequality_mconstraint(constraints, &data, std::vector<double>(data.active.size(), 1e-9));
    o.set_xtol_rel(opt.xtol_rel);
    o.set_maxeval(opt.max_evaluations);
    const double left = time_left_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    o.set_maxtime(std::max(1e-3, left));
    if (opt.feasibility_only) o.set_stopval(-1e-3);  // objective <= -1e-3: every margin positive
    double f = 0.0;
    try {
      const nlopt::result r = o.optimize(x, f);
      out.status = resultName(r);
      out.ok = r > 0;
    } catch (const nlopt::roundoff_limited&) {
      out.status = "roundoff_limited";
      out.ok = true;  // x holds the best point found
    } catch (const std::exception& e) {
      out.status = std::string("failure: ") + e.what();
      out.ok = false;
    }
    path.setParameters(Eigen::Map<const Eigen::VectorXd>(x.data(), nq));
    ev.evaluate(path, data.g.data(), nullptr, nullptr);  // every row, for the next screening
    if (!out.ok) break;
  }
  evaluations += data.evaluations;
  out.Q = Eigen::Map<const Eigen::VectorXd>(x.data(), nq);
  out.s = *std::min_element(data.g.begin(), data.g.end());
  double reg = 0.0;
  for (int k = 0; k < nq; ++k) reg += od.inv_scale2[static_cast<std::size_t>(k)] * out.Q(k) * out.Q(k);
  out.score = std::min(out.s, ub[n - 1]) - opt.regularisation * reg;
  return out;
}

}  // namespace

void PlanningProblem::validate() const {
  if (points.cols() < 1) bad("PlanningProblem: needs at least one point");
  if (!points.allFinite()) bad("PlanningProblem: points must be finite");
  if (!d_goal.allFinite() || !R_goal.allFinite()) bad("PlanningProblem: the goal pose must be finite");
  if (!((R_goal.transpose() * R_goal - Eigen::Matrix3d::Identity()).norm() < 1e-6) || !(R_goal.determinant() > 0))
    bad("PlanningProblem: R_goal is not a rotation");
  if (!(length_scale > 0) || !(pixel_scale > 0)) bad("PlanningProblem: length_scale and pixel_scale must be > 0");
  if (!(image_margin_px >= 0) || !std::isfinite(image_margin_px)) bad("PlanningProblem: image_margin_px must be finite and >= 0");
  if (!(min_depth >= 0) || !std::isfinite(min_depth)) bad("PlanningProblem: min_depth must be finite and >= 0");
  for (const auto& o : obstacles)
    if (!o.centre.allFinite() || !(o.radius > 0)) bad("PlanningProblem: an obstacle needs a finite centre and radius > 0");
  if (dead_zone && !(dead_zone->radius_px > 0)) bad("PlanningProblem: dead_zone.radius_px must be > 0");
  for (const auto* e : {&eps_start, &eps_goal, &eps_virtual_start, &eps_virtual_goal})
    if (e->cols() != 0 && e->cols() != points.cols()) bad("PlanningProblem: noise terms need one column per point");
}

void PlannerOptions::validate() const {
  if (sigma < 1 || tau < 1) bad("PlannerOptions: 'sigma' and 'tau' must be >= 1");
  if (max_sigma < sigma || max_tau < tau) bad("PlannerOptions: 'max_sigma'/'max_tau' must be >= 'sigma'/'tau'");
  if (max_sigma > 12 || max_tau > 12) bad("PlannerOptions: degrees above 12 are not supported");
  if (samples < 4) bad("PlannerOptions: 'samples' must be >= 4");
  if (certify_factor < 10) bad("PlannerOptions: 'certify_factor' must be >= 10");
  if (algorithm != PlannerAlgorithm::slsqp && algorithm != PlannerAlgorithm::mma && algorithm != PlannerAlgorithm::cobyla)
    bad("PlannerOptions: 'algorithm' must be slsqp, mma or cobyla");
  if (max_evaluations < 1) bad("PlannerOptions: 'max_evaluations' must be >= 1");
  if (starts < 1 || starts > 5) bad("PlannerOptions: 'starts' must be in [1, 5]");
  if (!(max_time_s > 0)) bad("PlannerOptions: 'max_time_s' must be > 0");
  if (!(margin_target > 0)) bad("PlannerOptions: 'margin_target' must be > 0 (infinity for the pure max-min)");
  if (!(regularisation >= 0) || !std::isfinite(regularisation)) bad("PlannerOptions: 'regularisation' must be >= 0");
  if (!(xtol_rel > 0) || !std::isfinite(xtol_rel)) bad("PlannerOptions: 'xtol_rel' must be finite and > 0");
}

const Margin& Certificate::worst() const {
  return *std::min_element(margins.begin(), margins.end(),
                           [](const Margin& a, const Margin& b) { return a.normalised < b.normalised; });
}

Certificate certify(const PlanningProblem& pb, const PolynomialPath& path, int samples) {
  std::vector<double> grid(static_cast<std::size_t>(samples) + 1);
  for (int j = 0; j <= samples; ++j) grid[static_cast<std::size_t>(j)] = static_cast<double>(j) / samples;
  MarginEvaluator ev(pb, grid);
  std::vector<double> g(ev.rows()), raw(ev.rows());
  ev.evaluate(path, g.data(), nullptr, raw.data());

  const double inf = std::numeric_limits<double>::infinity();
  Margin best[4];
  for (int k = 0; k < 4; ++k) best[k] = {kKindNames[k], inf, inf, 0.0, -1};
  const std::size_t per_w = ev.rows() / grid.size();
  for (std::size_t r = 0; r < ev.rows(); ++r) {
    const int k = ev.kind(r);
    if (g[r] < best[k].normalised) best[k] = {kKindNames[k], raw[r], g[r], grid[r / per_w], ev.index(r)};
  }
  // Exact minima of the polynomial margins.
  for (int i = 0; i < pb.points.cols(); ++i) {
    poly::Poly num, den;
    path.depthPolynomials(pb.points.col(i), num, den);
    const poly::Extremum e = poly::minimumRational(num, den);
    const double rawv = e.value - pb.min_depth;
    if (rawv / pb.length_scale < best[0].normalised) best[0] = {"depth", rawv, rawv / pb.length_scale, e.w, i};
  }
  for (std::size_t o = 0; o < pb.obstacles.size(); ++o) {
    const poly::Extremum e = poly::minimum(path.distanceSquaredPolynomial(pb.obstacles[o].centre));
    const double rawv = std::sqrt(std::max(0.0, e.value)) - pb.obstacles[o].radius;
    if (rawv / pb.length_scale < best[3].normalised)
      best[3] = {"obstacle", rawv, rawv / pb.length_scale, e.w, static_cast<int>(o)};
  }
  Certificate c;
  c.samples = samples + 1;
  c.G = inf;
  for (int k = 0; k < 4; ++k) {
    if (best[k].index < 0) continue;
    c.margins.push_back(best[k]);
    c.G = std::min(c.G, best[k].normalised);
  }
  return c;
}

PlanResult plan(const PlanningProblem& pb, const PlannerOptions& opt) {
  pb.validate();
  opt.validate();
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  std::vector<double> grid(static_cast<std::size_t>(opt.samples));
  for (int j = 0; j < opt.samples; ++j) grid[static_cast<std::size_t>(j)] = (j + 1.0) / (opt.samples + 1.0);
  const int certify_samples = opt.certify_factor * (opt.samples + 1);

  // Side-stepping directions perpendicular to the straight segment.
  Eigen::Vector3d axis = pb.d_goal.norm() > 0 ? Eigen::Vector3d(pb.d_goal.normalized()) : Eigen::Vector3d::UnitZ();
  Eigen::Vector3d e1 = axis.cross(Eigen::Vector3d::UnitY());
  if (e1.norm() < 1e-6) e1 = axis.cross(Eigen::Vector3d::UnitX());
  e1.normalize();
  const Eigen::Vector3d e2 = axis.cross(e1).normalized();
  const double step = 4.0 * 0.3 * std::max(pb.d_goal.norm(), pb.length_scale);  // midpoint offset 0.3 |d|
  const Eigen::Vector3d offsets[5] = {Eigen::Vector3d::Zero(), step * e1, -step * e1, step * e2, -step * e2};

  PlanResult best;
  best.certificate.G = -std::numeric_limits<double>::infinity();
  PolynomialPath current(opt.sigma, opt.tau, pb.R_goal, pb.d_goal);

  // A margin violated at w = 0 or w = 1 does not depend on the path: infeasible, whatever the degrees.
  {
    MarginEvaluator ends(pb, {0.0, 1.0});
    std::vector<double> g(ends.rows());
    ends.evaluate(current, g.data(), nullptr, nullptr);
    const auto worst = std::min_element(g.begin(), g.end());
    if (*worst <= 0.0) {
      const std::size_t r = static_cast<std::size_t>(worst - g.begin());
      const bool at_goal = r >= ends.rows() / 2;
      best.path = current;
      best.certificate = certify(pb, current, certify_samples);
      best.status = std::string("infeasible: the ") + kKindNames[ends.kind(r)] + " constraint of " +
                    (ends.kind(r) == 3 ? "obstacle " : "point ") + std::to_string(ends.index(r) + 1) +
                    " is violated at w = " + (at_goal ? "1" : "0") + ", which no path can change";
      best.algorithm = "none";
      best.time_ms = 1e3 * elapsed();
      return best;
    }
  }
  Eigen::VectorXd warm = current.parameters();
  for (int sigma = opt.sigma, tau = opt.tau;; sigma = std::min(sigma + 1, opt.max_sigma), tau = std::min(tau + 1, opt.max_tau)) {
    PolynomialPath path = current.elevated(sigma, tau);
    warm = path.parameters();
    MarginEvaluator ev(pb, grid);
    RunOutcome kept;
    std::string kept_algorithm = toString(opt.algorithm);
    int evaluations = 0;
    if (path.parameterCount() > 0) {
      for (int s = 0; s < opt.starts; ++s) {
        Eigen::VectorXd Q0 = warm;
        if (tau >= 2) {
          // V_1 (the w coefficient of d(w)) side-steps; the first start is the warm (e.g. straight) path nudged by
          // 1 % of a side step, which breaks the symmetry of an obstacle centred on the straight segment.
          Q0.segment<3>(4 * (sigma - 1)) += s == 0 ? Eigen::Vector3d(0.01 * offsets[1]) : offsets[s];
        } else if (s > 0) {
          break;
        }
        RunOutcome r = runOnce(pb, opt, opt.algorithm, path, ev, Q0, opt.max_time_s - elapsed(), evaluations);
        if (!r.ok && opt.algorithm == PlannerAlgorithm::slsqp) {
          RunOutcome f = runOnce(pb, opt, PlannerAlgorithm::mma, path, ev, Q0, opt.max_time_s - elapsed(), evaluations);
          if (f.score > r.score) {
            r = f;
            r.status = "slsqp failed (" + r.status + "); mma: " + f.status;
            kept_algorithm = "mma";
          }
        }
        if (r.score > kept.score) kept = r;
        if (opt.feasibility_only && kept.s > 0) break;
        // The side-stepping starts are for when the straight start misses the target margin.
        if (s == 0 && kept.s >= (std::isfinite(opt.margin_target) ? opt.margin_target : 1e300) - 1e-6) break;
        if (elapsed() > opt.max_time_s) break;
      }
      path.setParameters(kept.Q);
    } else {
      kept.status = "no free parameters";
    }
    const Certificate cert = certify(pb, path, certify_samples);
    best.evaluations += evaluations;
    best.attempts.push_back({sigma, tau, cert.G, evaluations});
    if (cert.G > best.certificate.G) {
      best.path = path;
      best.certificate = cert;
      best.G_optimiser = kept.s;
      best.algorithm = path.parameterCount() > 0 ? kept_algorithm : "none";
      best.status = kept.status;
    }
    current = path;
    if (best.certificate.feasible()) break;
    if (sigma >= opt.max_sigma && tau >= opt.max_tau) break;
    if (elapsed() > opt.max_time_s) break;
  }
  best.feasible = best.certificate.feasible();
  best.time_ms = 1e3 * elapsed();
  return best;
}

void marginsOnGrid(const PlanningProblem& pb, const PolynomialPath& path, const std::vector<double>& grid,
                   Eigen::VectorXd& g, Eigen::MatrixXd* G) {
  MarginEvaluator ev(pb, grid);
  g.resize(static_cast<Eigen::Index>(ev.rows()));
  if (G) G->resize(static_cast<Eigen::Index>(ev.rows()), path.parameterCount());
  ev.evaluate(path, g.data(), G, nullptr);
}

bool plannedPixel(const PlanningProblem& pb, const PolynomialPath& path, int i, double w, Eigen::Vector2d& p) {
  Eigen::Vector3d X;
  Eigen::Vector2d q;
  if (!path.pointInCamera(pb.points.col(i), w, X) || !pb.camera.project(X, q)) return false;
  p = q + noiseTerm(pb.eps_start, pb.eps_goal, i, w);
  return true;
}

bool plannedVirtualPixel(const PlanningProblem& pb, const PolynomialPath& path, int i, double w, Eigen::Vector2d& p) {
  Eigen::Vector3d X;
  if (!path.pointInCamera(pb.points.col(i), w, X) || !(X.z() > 0)) return false;
  p = pb.camera.normalizedToPixel(Eigen::Vector2d(X.x() / X.z(), X.y() / X.z())) +
      noiseTerm(pb.eps_virtual_start, pb.eps_virtual_goal, i, w);
  return true;
}

}  // namespace uvs::planning
