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
// dead zone; then the obstacles; then, with separation, the pairs i < j: at
// each w (their distance there), or with `chords` after every w, one row per
// interval [w_k, w_k+1] and pair (the distance of the chord of their pixel
// difference to the origin, which sees a crossing between samples; the
// optimiser's form). kind/index/other/sample say what each row is.
class MarginEvaluator {
 public:
  MarginEvaluator(const PlanningProblem& pb, std::vector<double> grid, bool chords = false)
      : pb_(pb), grid_(std::move(grid)), chords_(chords && grid_.size() >= 2) {
    const int n = static_cast<int>(pb.points.cols());
    const bool separation = pb.min_separation_px > 0;
    auto pairs = [&](int sample) {
      for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b) push(4, a, sample, b);
    };
    for (std::size_t j = 0; j < grid_.size(); ++j) {
      const int sample = static_cast<int>(j);
      for (int i = 0; i < n; ++i) {
        push(0, i, sample);
        if (pb.image_constraint)
          for (int s = 0; s < 4; ++s) push(1, i, sample);
        if (pb.dead_zone) push(2, i, sample);
      }
      for (std::size_t o = 0; o < pb.obstacles.size(); ++o) push(3, static_cast<int>(o), sample);
      if (separation && !chords_) pairs(sample);
    }
    if (separation && chords_)
      for (std::size_t j = 0; j + 1 < grid_.size(); ++j) pairs(static_cast<int>(j));
    const std::size_t stored = separation ? static_cast<std::size_t>(n) * (chords_ ? grid_.size() : 1) : 0;
    feature_.resize(stored);
  }
  std::size_t rows() const { return kind_.size(); }
  int kind(std::size_t r) const { return kind_[r]; }
  int index(std::size_t r) const { return index_[r]; }
  int other(std::size_t r) const { return other_[r]; }
  /// The w of row r (the start of its interval for a chord row).
  double w(std::size_t r) const { return grid_[static_cast<std::size_t>(sample_[r])]; }

  // g: normalised margins (rows()); G: gradients (rows() x nQ) if non-null; raw margins if raw non-null.
  void evaluate(const PolynomialPath& path, double* g, Eigen::MatrixXd* G, double* raw) {
    const int n = static_cast<int>(pb_.points.cols());
    const int nq = path.parameterCount();
    JX_.resize(3, nq);
    Jcone_.resize(nq);
    Jd_.resize(3, nq);
    Jp_.resize(2, nq);
    const camera::CentralCamera& cam = *pb_.camera;
    const double L = pb_.length_scale, P = pb_.pixel_scale;
    const double W = cam.width(), H = cam.height();
    std::size_t r = 0;
    auto put = [&](double rawv, double scale, const auto& grad) {
      g[r] = rawv / scale;
      if (raw) raw[r] = rawv;
      if (G) G->row(static_cast<Eigen::Index>(r)) = grad / scale;
      ++r;
    };
    const bool separation = pb_.min_separation_px > 0;
    for (std::size_t j = 0; j < grid_.size(); ++j) {
      const double w = grid_[j];
      path.frame(w, frame_);
      for (int i = 0; i < n; ++i) {
        Eigen::Vector3d X;
        Eigen::Ref<Eigen::MatrixXd> JXr(JX_);
        if (!path.pointInCamera(frame_, pb_.points.col(i), X, G ? &JXr : nullptr)) {
          X = Eigen::Vector3d(0, 0, -1e3 * L);  // degenerate rotation: report as badly violated
          JX_.setZero();
        }
        const double depth = coneRow(X, G != nullptr);
        put(depth, L, Jcone_);
        Feature* f = separation ? &feature_[(chords_ ? j * static_cast<std::size_t>(n) : 0) + static_cast<std::size_t>(i)] : nullptr;
        if (f) {
          f->depth = depth;
          if (G) f->Jdepth = Jcone_;
          f->projected = false;
        }
        if (pb_.image_constraint || pb_.dead_zone || separation) {
          Eigen::Vector2d q;
          Eigen::Matrix<double, 2, 3> Jq;
          const bool ok = cam.project(X, q, G ? &Jq : nullptr);
          if (ok) {
            const Eigen::Vector2d p = q + noiseTerm(pb_.eps_start, pb_.eps_goal, i, w);
            if (G) Jp_.noalias() = Jq * JX_;
            if (f) {
              f->projected = true;
              f->pixel = p;
              if (G) f->Jpixel = Jp_;
              imageRadius(X, i, G != nullptr, *f);
            }
            imageRows(p, W, H, put);
          } else {
            // Not projectable: every image margin reads as the depth margin minus one scale unit.
            const int k = (pb_.image_constraint ? 4 : 0) + (pb_.dead_zone ? 1 : 0);
            for (int s = 0; s < k; ++s) put((depth / L - 1.0) * P, P, Jcone_ * (P / L));
          }
        }
      }
      obstacleRows(path, G != nullptr, put);
      if (separation && !chords_) pairRows(0, 0, G != nullptr, put);
    }
    if (separation && chords_)
      for (std::size_t j = 0; j + 1 < grid_.size(); ++j) pairRows(j, j + 1, G != nullptr, put);
  }

 private:
  // One feature at one sample: what the separation rows need.
  struct Feature {
    Eigen::Vector2d pixel;
    Eigen::MatrixXd Jpixel;
    double radius = 0, depth = 0;
    Eigen::RowVectorXd Jradius, Jdepth;
    bool projected = false;
  };
  Feature& feature(std::size_t sample, std::size_t i) {
    return feature_[(chords_ ? sample * static_cast<std::size_t>(pb_.points.cols()) : 0) + i];
  }

  // The depth row of point X (camera frame): its view-cone margin minus min_depth, and with gradients its row
  // d/dQ into Jcone_ (JX_ = dX/dQ). The paper's cone reads Z itself.
  double coneRow(const Eigen::Vector3d& X, bool gradients) {
    if (pb_.view_cone == kFrontCone) {
      if (gradients) Jcone_ = JX_.row(2);
      return X.z() - pb_.min_depth;
    }
    Eigen::RowVector3d dc;
    const double c = viewConeMargin(X, pb_.view_cone, gradients ? &dc : nullptr);
    if (gradients) Jcone_.noalias() = dc * JX_;
    return c - pb_.min_depth;
  }

  // The image rows (4 sides) and the dead-zone row of a projected pixel p, whose gradient is Jp_ (W x H: the
  // image's size).
  template <typename Put>
  void imageRows(const Eigen::Vector2d& p, double W, double H, const Put& put) {
    const double P = pb_.pixel_scale, M = pb_.image_margin_px;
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
  }

  // The obstacle rows at the current frame_ (its centre's distance to each obstacle minus its radius); with
  // gradients, Jd_ is d(centre)/dQ.
  template <typename Put>
  void obstacleRows(const PolynomialPath& path, bool gradients, const Put& put) {
    const double L = pb_.length_scale;
    if (gradients && !pb_.obstacles.empty()) {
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

  // The rows of every pair between the features stored at samples k0 and k1: the chord's distance to the
  // origin (k0 == k1: the distance at that sample) minus the larger radii and the gap. The gradient of the
  // chord distance is that of the distance at its nearest point, the parameter t held (envelope theorem).
  template <typename Put>
  void pairRows(std::size_t k0, std::size_t k1, bool gradients, const Put& put) {
    const double S = pb_.separation_scale_px, L = pb_.length_scale;
    const std::size_t n = static_cast<std::size_t>(pb_.points.cols());
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = a + 1; b < n; ++b) {
        const Feature* ends[4] = {&feature(k0, a), &feature(k0, b), &feature(k1, a), &feature(k1, b)};
        const Feature* hidden = nullptr;
        for (const Feature* e : ends)
          if (!e->projected && (!hidden || e->depth < hidden->depth)) hidden = e;
        if (hidden) {
          // A feature not projectable: the pair reads as its depth margin minus one scale unit.
          put((hidden->depth / L - 1.0) * S, S, hidden->Jdepth * (S / L));
          continue;
        }
        const Eigen::Vector2d r0 = ends[0]->pixel - ends[1]->pixel, r1 = ends[2]->pixel - ends[3]->pixel;
        const Eigen::Vector2d e = r1 - r0;
        const double t = e.squaredNorm() > 0 ? std::clamp(-r0.dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
        const Eigen::Vector2d c = r0 + t * e;
        const double dist = c.norm();
        const Eigen::Vector2d u = dist > 0 ? Eigen::Vector2d(c / dist) : Eigen::Vector2d(1, 0);
        const double s0 = ends[0]->radius + ends[1]->radius, s1 = ends[2]->radius + ends[3]->radius;
        const bool later = s1 > s0;
        if (gradients) {
          Jpair_.noalias() = ((1 - t) * u.transpose()) * (ends[0]->Jpixel - ends[1]->Jpixel);
          Jpair_.noalias() += (t * u.transpose()) * (ends[2]->Jpixel - ends[3]->Jpixel);
          Jpair_ -= later ? ends[2]->Jradius + ends[3]->Jradius : ends[0]->Jradius + ends[1]->Jradius;
        }
        put(dist - std::max(s0, s1) - pb_.separationRequired(Eigen::Index(a), Eigen::Index(b)), S, Jpair_);
      }
  }

  // ρ_i = r_i imageScale(X) (r_i f̄ / (Z + ξ |X|) for the unified model) and, with gradients, its row
  // dρ/dQ = r_i d imageScale/dX JX_.
  void imageRadius(const Eigen::Vector3d& X, int i, bool gradients, Feature& f) {
    const double r = pb_.feature_radius.size() > 0 ? pb_.feature_radius(i) : 0.0;
    if (r == 0.0) {
      f.radius = 0.0;
      if (gradients) f.Jradius.setZero(JX_.cols());
      return;
    }
    Eigen::RowVector3d dscale;
    f.radius = r * pb_.camera->imageScale(X, gradients ? &dscale : nullptr);
    if (gradients) f.Jradius.noalias() = (r * dscale) * JX_;
  }

  void push(int kind, int index, int sample, int other = -1) {
    kind_.push_back(kind);
    index_.push_back(index);
    sample_.push_back(sample);
    other_.push_back(other);
  }

  const PlanningProblem& pb_;
  std::vector<double> grid_;
  bool chords_;
  std::vector<int> kind_, index_, sample_, other_;
  Eigen::MatrixXd JX_, Jd_, Jp_;
  Eigen::RowVectorXd Jcone_;
  PolynomialPath::Frame frame_;
  std::vector<Feature> feature_;  // separation: per sample (chords) or the current one, per feature
  Eigen::RowVectorXd Jpair_;
};

constexpr int kKinds = 5;
const char* const kKindNames[kKinds] = {"depth", "image", "dead_zone", "obstacle", "separation"};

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
  if (!(view_cone >= kFrontCone && view_cone <= EIGEN_PI)) bad("PlanningProblem: view_cone must be in [pi/2, pi]");
  for (const auto& o : obstacles)
    if (!o.centre.allFinite() || !(o.radius > 0)) bad("PlanningProblem: an obstacle needs a finite centre and radius > 0");
  if (dead_zone && !(dead_zone->radius_px > 0)) bad("PlanningProblem: dead_zone.radius_px must be > 0");
  if (!(min_separation_px >= 0) || !std::isfinite(min_separation_px)) bad("PlanningProblem: min_separation_px must be finite and >= 0");
  if (!(separation_scale_px > 0) || !std::isfinite(separation_scale_px)) bad("PlanningProblem: separation_scale_px must be finite and > 0");
  if (feature_radius.size() != 0 && feature_radius.size() != points.cols())
    bad("PlanningProblem: feature_radius needs one entry per point (or none)");
  if (feature_radius.size() != 0 && !(feature_radius.array() >= 0).all()) bad("PlanningProblem: feature_radius must be >= 0");
  if (pair_separation_px.size() != 0 && (pair_separation_px.rows() != points.cols() || pair_separation_px.cols() != points.cols()))
    bad("PlanningProblem: pair_separation_px must be n x n (or empty)");
  if (pair_separation_px.size() != 0 && pair_separation_px.hasNaN()) bad("PlanningProblem: pair_separation_px has NaN");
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

namespace {

// The certified separation (Planner.h, "Separation"): on every interval of the grid, the chord distance of
// the pair's pixel difference to the origin, minus the chord's interpolation error and the radii's bound.
// Lowers `best` where the bound is below it; intervals with a feature not projectable are left to the depth
// and image margins, which fail there.
void separationBound(const PlanningProblem& pb, const PolynomialPath& path, const std::vector<double>& grid,
                     Margin& best) {
  const int n = static_cast<int>(pb.points.cols());
  const std::size_t K = grid.size();
  Eigen::MatrixXd px(2 * n, static_cast<Eigen::Index>(K)), radius(n, static_cast<Eigen::Index>(K));
  std::vector<bool> ok(K, true);
  PolynomialPath::Frame frame;
  for (std::size_t k = 0; k < K; ++k) {
    path.frame(grid[k], frame);
    for (int i = 0; i < n && ok[k]; ++i) {
      Eigen::Vector3d X;
      Eigen::Vector2d p;
      if (!path.pointInCamera(frame, pb.points.col(i), X, nullptr) || !pb.camera->project(X, p)) {
        ok[k] = false;
        break;
      }
      px.block<2, 1>(2 * i, static_cast<Eigen::Index>(k)) = p + noiseTerm(pb.eps_start, pb.eps_goal, i, grid[k]);
      radius(i, static_cast<Eigen::Index>(k)) = pb.feature_radius.size() > 0 ? featureImageRadius(*pb.camera, pb.feature_radius(i), X) : 0.0;
    }
  }
  const double S = pb.separation_scale_px;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      auto r = [&](std::size_t k) -> Eigen::Vector2d {
        return px.block<2, 1>(2 * a, static_cast<Eigen::Index>(k)) - px.block<2, 1>(2 * b, static_cast<Eigen::Index>(k));
      };
      auto sum = [&](std::size_t k) {
        return radius(a, static_cast<Eigen::Index>(k)) + radius(b, static_cast<Eigen::Index>(k));
      };
      // Second differences |x(k+1) - 2 x(k) + x(k-1)| of r and of the radii's sum; 0 next to a gap. At the
      // ends, where the central difference does not exist, extrapolated from the two nearest (a one-sided
      // estimate misses a curvature that grows towards the end: found by an independent numerical check).
      auto central = [&](std::size_t k, bool radii) {
        if (k == 0 || k + 1 >= K || !ok[k - 1] || !ok[k] || !ok[k + 1]) return 0.0;
        return radii ? std::abs(sum(k + 1) - 2.0 * sum(k) + sum(k - 1)) : (r(k + 1) - 2.0 * r(k) + r(k - 1)).norm();
      };
      auto second = [&](std::size_t k, bool radii) {
        if (K < 4) return central(k, radii);
        if (k == 0) return central(1, radii) + std::abs(central(1, radii) - central(2, radii));
        if (k + 1 >= K) return central(K - 2, radii) + std::abs(central(K - 2, radii) - central(K - 3, radii));
        return central(k, radii);
      };
      for (std::size_t k = 0; k + 1 < K; ++k) {
        if (!ok[k] || !ok[k + 1]) continue;
        const Eigen::Vector2d r0 = r(k), r1 = r(k + 1), e = r1 - r0;
        const double t = e.squaredNorm() > 0 ? std::clamp(-r0.dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
        const double chord = (r0 + t * e).norm();
        const double curvature = 2.0 * std::max(second(k, false), second(k + 1, false)) / 8.0;
        const double s0 = sum(k), s1 = sum(k + 1);
        // The radii's sum on the interval: its larger end, its change, and its own interpolation error.
        const double radii = std::max(s0, s1) + std::abs(s1 - s0) + 2.0 * std::max(second(k, true), second(k + 1, true)) / 8.0;
        const double rawv = chord - curvature - radii - pb.separationRequired(a, b);
        if (rawv / S < best.normalised)
          best = {"separation", rawv, rawv / S, grid[k] + t * (grid[k + 1] - grid[k]), a, b};
      }
    }
}

}  // namespace

double featureImageRadius(const camera::CentralCamera& camera, double r, const Eigen::Vector3d& X) {
  return r * camera.imageScale(X);
}

double featureRadiusFromImage(const camera::CentralCamera& camera, double radius_px, const Eigen::Vector3d& X) {
  const double scale = camera.imageScale(X);
  return scale > 0 ? radius_px / scale : 0.0;
}

Eigen::MatrixXd separationAtEnds(const PlanningProblem& problem) {
  PlanningProblem pb = problem;
  const Eigen::Index n = pb.points.cols();
  pb.min_separation_px = 1.0;  // any gap: the rows are the gaps less it
  pb.pair_separation_px.resize(0, 0);
  Eigen::MatrixXd gaps = Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::infinity());
  // The ends do not depend on the path: the straight one.
  const PolynomialPath straight(1, 1, pb.R_goal, pb.d_goal);
  MarginEvaluator ev(pb, {0.0, 1.0});
  std::vector<double> g(ev.rows()), raw(ev.rows());
  ev.evaluate(straight, g.data(), nullptr, raw.data());
  for (std::size_t r = 0; r < ev.rows(); ++r)
    if (ev.kind(r) == 4 && ev.other(r) >= 0) {
      double& gap = gaps(ev.index(r), ev.other(r));
      gap = std::min(gap, raw[r] + pb.min_separation_px);
    }
  return gaps;
}

std::string Margin::subject() const {
  const std::string i = std::to_string(index + 1);
  if (kind == "separation") return "separation of points " + i + " and " + std::to_string(other.value_or(-1) + 1);
  if (kind == "obstacle") return "obstacle " + i;
  return kind + " of point " + i;
}

namespace {

// Between two samples of w, h apart, a margin with c' Lipschitz dips below both by at most h² max|c''| / 8;
// h² max|c''| is estimated, as the separation's bound does (Planner.h), by twice the largest second difference
// of any point's depth rows (kind 0, in sample order): exact for a quadratic, a factor of 2 over it for
// curvature spread over two cells (a sharp V-shaped minimum between samples can exceed it: an estimate from
// the samples, not a proof).
double coneDip(const MarginEvaluator& ev, const std::vector<double>& raw, std::size_t samples, int n) {
  std::vector<std::vector<double>> rows(static_cast<std::size_t>(n));
  for (std::size_t r = 0; r < ev.rows(); ++r)
    if (ev.kind(r) == 0) rows[static_cast<std::size_t>(ev.index(r))].push_back(raw[r]);
  double dip = 0.0;
  for (const auto& c : rows)
    for (std::size_t k = 1; k + 1 < c.size() && c.size() == samples; ++k)
      dip = std::max(dip, std::abs(c[k + 1] - 2.0 * c[k] + c[k - 1]));
  return 2.0 * dip / 8.0;
}

}  // namespace

double viewConeMargin(const Eigen::Vector3d& X, double a, Eigen::RowVector3d* d_dX) {
  if (a == kFrontCone) {
    if (d_dX) *d_dX << 0.0, 0.0, 1.0;
    return X.z();
  }
  // |X| sin(a − θ) while the nearest point of the cone's surface is off its apex (a − θ < π/2), θ the angle
  // from the axis; |X| (the apex) nearer the axis. The two meet with the same gradient.
  const double rho = std::hypot(X.x(), X.y()), theta = std::atan2(rho, X.z());
  if (a - theta >= 0.5 * EIGEN_PI) {
    const double r = X.norm();
    if (d_dX) {
      if (r > 0) *d_dX = X.transpose() / r;
      else d_dX->setZero();
    }
    return r;
  }
  const double s = std::sin(a), c = std::cos(a);
  if (d_dX) {
    if (rho > 0) *d_dX << -c * X.x() / rho, -c * X.y() / rho, s;
    else *d_dX << 0.0, 0.0, s;
  }
  return s * X.z() - c * rho;
}

double viewConeOf(const camera::CentralCamera& camera) { return std::max(kFrontCone, camera.maxIncidence()); }

Certificate certify(const PlanningProblem& pb, const PolynomialPath& path, int samples) {
  std::vector<double> grid(static_cast<std::size_t>(samples) + 1);
  for (int j = 0; j <= samples; ++j) grid[static_cast<std::size_t>(j)] = static_cast<double>(j) / samples;
  MarginEvaluator ev(pb, grid);
  std::vector<double> g(ev.rows()), raw(ev.rows());
  ev.evaluate(path, g.data(), nullptr, raw.data());

  const double inf = std::numeric_limits<double>::infinity();
  Margin best[kKinds];
  for (int k = 0; k < kKinds; ++k) best[k] = {kKindNames[k], inf, inf, 0.0, -1, -1};
  for (std::size_t r = 0; r < ev.rows(); ++r) {
    const int k = ev.kind(r);
    if (g[r] < best[k].normalised)
      best[k] = {kKindNames[k], raw[r], g[r], ev.w(r), ev.index(r),
                 ev.other(r) >= 0 ? std::optional<int>(ev.other(r)) : std::nullopt};
  }
  if (pb.min_separation_px > 0) separationBound(pb, path, grid, best[4]);
  // Exact minima of the polynomial margins: the depth Z is rational in w; a wider cone's margin is not, and
  // is bounded between the samples by their second differences instead (coneDip).
  if (pb.view_cone == kFrontCone) {
    for (int i = 0; i < pb.points.cols(); ++i) {
      poly::Poly num, den;
      path.depthPolynomials(pb.points.col(i), num, den);
      const poly::Extremum e = poly::minimumRational(num, den);
      const double rawv = e.value - pb.min_depth;
      if (rawv / pb.length_scale < best[0].normalised) best[0] = {"depth", rawv, rawv / pb.length_scale, e.w, i, std::nullopt};
    }
  } else if (best[0].index >= 0) {
    best[0].raw -= coneDip(ev, raw, grid.size(), static_cast<int>(pb.points.cols()));
    best[0].normalised = best[0].raw / pb.length_scale;
  }
  for (std::size_t o = 0; o < pb.obstacles.size(); ++o) {
    const poly::Extremum e = poly::minimum(path.distanceSquaredPolynomial(pb.obstacles[o].centre));
    const double rawv = std::sqrt(std::max(0.0, e.value)) - pb.obstacles[o].radius;
    if (rawv / pb.length_scale < best[3].normalised)
      best[3] = {"obstacle", rawv, rawv / pb.length_scale, e.w, static_cast<int>(o), std::nullopt};
  }
  Certificate c;
  c.samples = samples + 1;
  c.G = inf;
  for (int k = 0; k < kKinds; ++k) {
    if (best[k].index < 0) continue;
    c.margins.push_back(best[k]);
    c.G = std::min(c.G, best[k].normalised);
  }
  return c;
}

namespace {
PlanResult planOnGrid(const PlanningProblem& pb, const PlannerOptions& opt);
}  // namespace

PlanResult plan(const PlanningProblem& pb, const PlannerOptions& opt) {
  PlanResult r = planOnGrid(pb, opt);
  // A pair's images move by many pixels between the optimiser's samples, and its separation rows are chords
  // there: when a pair's gap is what stops the plan, the optimiser's grid is refined once (twice the samples,
  // and the certificate's grid with them) before declining.
  if (r.feasible || r.algorithm == "none" || r.certificate.margins.empty() || r.certificate.worst().kind != "separation" ||
      opt.samples >= 96)
    return r;
  PlannerOptions finer = opt;
  finer.samples = 2 * opt.samples;
  PlanResult f = planOnGrid(pb, finer);
  PlanResult& kept = f.certificate.G > r.certificate.G ? f : r;
  kept.evaluations = r.evaluations + f.evaluations;
  kept.time_ms = r.time_ms + f.time_ms;
  std::vector<DegreeAttempt> attempts = r.attempts;
  attempts.insert(attempts.end(), f.attempts.begin(), f.attempts.end());
  kept.attempts = std::move(attempts);
  return kept;
}

namespace {

// Seconds since t0 on the steady clock.
double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A margin of `current` violated at w = 0 or w = 1: true, and `best` says which (with `current` and its
// certificate on certify_samples), for no path can change it.
bool violatedAtEnds(const PlanningProblem& pb, const PolynomialPath& current, int certify_samples, PlanResult& best) {
  MarginEvaluator ends(pb, {0.0, 1.0});
  std::vector<double> g(ends.rows());
  ends.evaluate(current, g.data(), nullptr, nullptr);
  const auto worst = std::min_element(g.begin(), g.end());
  if (*worst <= 0.0) {
    const std::size_t r = static_cast<std::size_t>(worst - g.begin());
    const bool at_goal = ends.w(r) == 1.0;
    best.path = current;
    best.certificate = certify(pb, current, certify_samples);
    const int kind = ends.kind(r);
    const std::string whose = kind == 3   ? "obstacle " + std::to_string(ends.index(r) + 1)
                              : kind == 4 ? "points " + std::to_string(ends.index(r) + 1) + " and " + std::to_string(ends.other(r) + 1)
                                          : "point " + std::to_string(ends.index(r) + 1);
    best.status = std::string("infeasible: the ") + kKindNames[kind] + " constraint of " + whose +
                  " is violated at w = " + (at_goal ? "1" : "0") + " (the " + (at_goal ? "goal" : "start") +
                  " image), which no path can change";
    best.algorithm = "none";
    return true;
  }
  return false;
}

// The optimiser at degrees (sigma, tau) from each start (the warm path nudged, then side-stepped by `offsets`),
// MMA where SLSQP fails; the best outcome, kept_algorithm the algorithm that found it (t0: the planner's start,
// for its time budget).
RunOutcome bestOfStarts(const PlanningProblem& pb, const PlannerOptions& opt, int sigma, int tau, PolynomialPath& path,
                        MarginEvaluator& ev, const Eigen::VectorXd& warm, const Eigen::Vector3d (&offsets)[5],
                        std::chrono::steady_clock::time_point t0, int& evaluations, std::string& kept_algorithm) {
  auto elapsed = [&] { return secondsSince(t0); };
  RunOutcome kept;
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
  return kept;
}

PlanResult planOnGrid(const PlanningProblem& pb, const PlannerOptions& opt) {
  pb.validate();
  opt.validate();
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return secondsSince(t0); };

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
  if (violatedAtEnds(pb, current, certify_samples, best)) {
    best.time_ms = 1e3 * elapsed();
    return best;
  }
  Eigen::VectorXd warm = current.parameters();
  for (int sigma = opt.sigma, tau = opt.tau;; sigma = std::min(sigma + 1, opt.max_sigma), tau = std::min(tau + 1, opt.max_tau)) {
    PolynomialPath path = current.elevated(sigma, tau);
    warm = path.parameters();
    MarginEvaluator ev(pb, grid, true);
    RunOutcome kept;
    std::string kept_algorithm = toString(opt.algorithm);
    int evaluations = 0;
    if (path.parameterCount() > 0) {
      kept = bestOfStarts(pb, opt, sigma, tau, path, ev, warm, offsets, t0, evaluations, kept_algorithm);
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
}  // namespace

void marginsOnGrid(const PlanningProblem& pb, const PolynomialPath& path, const std::vector<double>& grid,
                   Eigen::VectorXd& g, Eigen::MatrixXd* G) {
  MarginEvaluator ev(pb, grid, true);
  g.resize(static_cast<Eigen::Index>(ev.rows()));
  if (G) G->resize(static_cast<Eigen::Index>(ev.rows()), path.parameterCount());
  ev.evaluate(path, g.data(), G, nullptr);
}

bool plannedPixel(const PlanningProblem& pb, const PolynomialPath& path, int i, double w, Eigen::Vector2d& p) {
  Eigen::Vector3d X;
  Eigen::Vector2d q;
  if (!path.pointInCamera(pb.points.col(i), w, X) || !pb.camera->project(X, q)) return false;
  p = q + noiseTerm(pb.eps_start, pb.eps_goal, i, w);
  return true;
}

bool plannedVirtualPixel(const PlanningProblem& pb, const PolynomialPath& path, int i, double w, Eigen::Vector2d& p) {
  Eigen::Vector3d X;
  if (!path.pointInCamera(pb.points.col(i), w, X) || !(X.z() > 0)) return false;
  p = pb.camera->normalizedToPixel(Eigen::Vector2d(X.x() / X.z(), X.y() / X.z())) +
      noiseTerm(pb.eps_virtual_start, pb.eps_virtual_goal, i, w);
  return true;
}

}  // namespace uvs::planning
