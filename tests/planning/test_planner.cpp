// The planner: margin gradients, certification against brute force, feasible
// plans where the straight path fails, infeasibility reported as such.
#include "uvs/planning/Planner.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>
#include <random>

namespace {

using namespace uvs::planning;

// The seed paper's set-up in metres: desired camera at [-0.22, 0, 0.60] rotated
// 2.1991 rad about y, a cloud of points where both cameras look.
PlanningProblem paperLikeProblem(double xi = 1.0) {
  PlanningProblem pb(uvs::camera::UnifiedCamera(400, 400, 400, 300, xi, 800, 600));
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  pb.points.resize(3, 12);
  for (int i = 0; i < 12; ++i) pb.points.col(i) = Eigen::Vector3d(u(rng), u(rng), 0.45 + u(rng));
  pb.R_goal = Eigen::AngleAxisd(2.1991, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pb.d_goal = Eigen::Vector3d(-0.22, 0.0, 0.60);
  pb.obstacles.push_back({0.5 * pb.d_goal, 0.08});
  pb.length_scale = pb.d_goal.norm();
  pb.pixel_scale = 300.0;
  pb.image_margin_px = 5.0;
  return pb;
}

TEST(Planner, MarginGradientsMatchFiniteDifferences) {
  PlanningProblem pb = paperLikeProblem();
  pb.dead_zone = DeadZone{Eigen::Vector2d(400, 300), 20.0};
  pb.eps_start = Eigen::Matrix2Xd::Constant(2, pb.points.cols(), 0.7);
  pb.eps_goal = Eigen::Matrix2Xd::Constant(2, pb.points.cols(), -0.4);
  pb.min_separation_px = 3.0;  // the separation rows too, with features of a size
  pb.feature_radius = Eigen::VectorXd::LinSpaced(pb.points.cols(), 0.002, 0.006);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0.0, 0.1);
  for (int sigma : {2, 3}) {
    PolynomialPath path(sigma, sigma + 1, pb.R_goal, pb.d_goal);
    Eigen::VectorXd Q(path.parameterCount());
    for (int k = 0; k < Q.size(); ++k) Q(k) = n(rng);
    path.setParameters(Q);
    const std::vector<double> grid = {0.1, 0.35, 0.6, 0.9};
    Eigen::VectorXd g, gp, gm;
    Eigen::MatrixXd G;
    marginsOnGrid(pb, path, grid, g, &G);
    Eigen::MatrixXd N(G.rows(), G.cols());
    const double h = 1e-6;
    for (int k = 0; k < Q.size(); ++k) {
      Eigen::VectorXd Qp = Q, Qm = Q;
      Qp(k) += h;
      Qm(k) -= h;
      path.setParameters(Qp);
      marginsOnGrid(pb, path, grid, gp, nullptr);
      path.setParameters(Qm);
      marginsOnGrid(pb, path, grid, gm, nullptr);
      N.col(k) = (gp - gm) / (2 * h);
    }
    for (Eigen::Index r = 0; r < G.rows(); ++r)
      EXPECT_LT((G.row(r) - N.row(r)).norm(), 1e-5 * std::max(1.0, G.row(r).norm())) << "row " << r;
  }
}

TEST(Planner, CertifiedMarginsAgreeWithBruteForce) {
  PlanningProblem pb = paperLikeProblem();
  pb.dead_zone = DeadZone{Eigen::Vector2d(400, 300), 20.0};
  PolynomialPath path(3, 3, pb.R_goal, pb.d_goal);
  Eigen::VectorXd Q = Eigen::VectorXd::Zero(path.parameterCount());
  Q.tail(6) << 0.1, 0.2, 0.0, -0.1, 0.1, 0.05;
  path.setParameters(Q);
  const Certificate c = certify(pb, path, 500);
  std::vector<double> grid(100001);
  for (std::size_t j = 0; j < grid.size(); ++j) grid[j] = static_cast<double>(j) / 100000.0;
  Eigen::VectorXd g;
  marginsOnGrid(pb, path, grid, g, nullptr);
  const double brute = g.minCoeff();
  // Certified G is the min over a 501-point grid plus exact polynomial minima. The image margin is not
  // polynomial: between grid points it can dip by O(h²); 1e-5 here is 0.003 px. The exact kinds match the
  // brute force from below.
  EXPECT_LE(c.G - brute, 1e-5);
  EXPECT_GE(c.G - brute, -1e-9);
  for (const Margin& m : c.margins) {
    double brute_kind = 1e300;
    Eigen::VectorXd gk;
    marginsOnGrid(pb, path, grid, gk, nullptr);
    const std::size_t rows_per_w = static_cast<std::size_t>(gk.size()) / grid.size();
    const int offset = m.kind == "depth" ? 0 : m.kind == "image" ? 1 : m.kind == "dead_zone" ? 5 : -1;
    for (std::size_t j = 0; j < grid.size(); ++j) {
      const std::size_t base = j * rows_per_w;
      if (offset < 0) {
        brute_kind = std::min(brute_kind, gk(static_cast<Eigen::Index>(base + rows_per_w - 1)));
        continue;
      }
      for (int i = 0; i < pb.points.cols(); ++i)
        for (int s = 0; s < (offset == 1 ? 4 : 1); ++s)
          brute_kind = std::min(brute_kind, gk(static_cast<Eigen::Index>(base + 6 * i + offset + s)));
    }
    if (m.kind == "depth" || m.kind == "obstacle") {
      EXPECT_LE(m.normalised, brute_kind + 1e-12) << m.kind;  // exact minimum
    }
    EXPECT_NEAR(m.normalised, brute_kind, 1e-5) << m.kind;
  }
}

TEST(Planner, FindsAFeasiblePathWhereTheStraightOneCollides) {
  const PlanningProblem pb = paperLikeProblem();
  const PolynomialPath straight(2, 2, pb.R_goal, pb.d_goal);
  const Certificate cs = certify(pb, straight, 500);
  EXPECT_FALSE(cs.feasible());
  EXPECT_EQ(cs.worst().kind, "obstacle");
  const PlanResult r = plan(pb);
  EXPECT_TRUE(r.feasible) << r.status;
  EXPECT_GT(r.certificate.G, 0.0);
  EXPECT_GE(r.certificate.samples, 10 * 25);
  for (const Margin& m : r.certificate.margins) EXPECT_GT(m.raw, 0.0) << m.kind;
}

TEST(Planner, RandomFeasibleScenariosArePlannedFeasibly) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int planned = 0;
  for (int trial = 0; trial < 12; ++trial) {
    PlanningProblem pb = paperLikeProblem(trial % 2 ? 1.0 : 0.8);
    const double angle = 0.8 + 0.8 * (u(rng) + 1.0);
    pb.R_goal = Eigen::AngleAxisd(angle, Eigen::Vector3d(0.1 * u(rng), 1.0, 0.1 * u(rng)).normalized()).toRotationMatrix();
    // Desired camera on a circle around the target, looking at it.
    const Eigen::Vector3d target(0, 0, 0.45);
    pb.d_goal = target - pb.R_goal.col(2) * (0.3 + 0.1 * u(rng));
    pb.obstacles = {{0.5 * pb.d_goal + 0.01 * Eigen::Vector3d(u(rng), u(rng), u(rng)), 0.05}};
    pb.length_scale = pb.d_goal.norm();
    // Skip set-ups whose end points themselves violate a constraint: no path can fix those.
    Eigen::VectorXd ends;
    marginsOnGrid(pb, PolynomialPath(1, 1, pb.R_goal, pb.d_goal), {0.0, 1.0}, ends, nullptr);
    if (ends.minCoeff() <= 0.0) continue;
    const PlanResult r = plan(pb);
    EXPECT_TRUE(r.feasible) << "trial " << trial << " G " << r.certificate.G << " worst " << r.certificate.worst().kind;
    ++planned;
  }
  EXPECT_GE(planned, 6);
}

TEST(Planner, InfeasibleProblemsAreReportedWithTheirConstraint) {
  PlanningProblem pb = paperLikeProblem();
  pb.obstacles = {{Eigen::Vector3d(0.01, 0, 0), 0.1}};  // encloses the initial camera centre
  PlannerOptions o;
  o.max_sigma = o.max_tau = 3;
  const PlanResult r = plan(pb, o);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.certificate.worst().kind, "obstacle");
  EXPECT_NE(r.status.find("w = 0"), std::string::npos) << r.status;  // no path can help: reported at once
  EXPECT_EQ(r.evaluations, 0);

  PlanningProblem behind = paperLikeProblem();
  behind.d_goal = Eigen::Vector3d(0, 0, 1.0);  // goal beyond the points, looking away from them
  behind.R_goal = Eigen::Matrix3d::Identity();
  behind.obstacles.clear();
  const PlanResult rb = plan(behind, o);
  EXPECT_FALSE(rb.feasible);
  EXPECT_NE(rb.status.find("w = 1"), std::string::npos) << rb.status;
  bool depth_violated = false;
  for (const Margin& m : rb.certificate.margins) depth_violated |= m.kind == "depth" && m.raw < 0;
  EXPECT_TRUE(depth_violated);

  // Feasible end points, a colliding straight path and no freedom (degrees capped at 1): reported as
  // infeasible with the violated constraint.
  PlannerOptions capped;
  capped.sigma = capped.tau = capped.max_sigma = capped.max_tau = 1;
  const PlanResult rc = plan(paperLikeProblem(), capped);
  EXPECT_FALSE(rc.feasible);
  bool obstacle_violated = false;
  for (const Margin& m : rc.certificate.margins) obstacle_violated |= m.kind == "obstacle" && m.raw < 0;
  EXPECT_TRUE(obstacle_violated);
}

// Two points at different depths whose images cross on the straight path (the camera slides sideways: the
// nearer one overtakes the farther one in the image). Without the separation constraint the planned images
// meet; with it the plan keeps them apart all along, by a dense check of 20000 samples, and the certified
// separation is a lower bound of that dense minimum.
TEST(Planner, TheSeparationConstraintPreventsAConstructedCrossing) {
  PlanningProblem pb(uvs::camera::UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600));
  pb.points.resize(3, 4);
  pb.points << 0.10, 0.00, -0.15, 0.20,  //
               0.00, 0.00, 0.10, -0.10,  //
               1.00, 2.00, 1.50, 1.80;
  pb.d_goal = Eigen::Vector3d(0.3, 0.0, 0.0);
  pb.length_scale = 0.3;
  auto denseMinimum = [](const PlanningProblem& p, const PolynomialPath& path, double& w_min) {
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 20000; ++k) {
      const double w = k / 20000.0;
      Eigen::Vector2d a, b;
      EXPECT_TRUE(plannedPixel(p, path, 0, w, a) && plannedPixel(p, path, 1, w, b));
      if ((a - b).norm() < best) best = (a - b).norm(), w_min = w;
    }
    return best;
  };
  double w = 0;
  const PlanResult free = plan(pb);
  ASSERT_TRUE(free.feasible) << free.status;
  EXPECT_LT(denseMinimum(pb, free.path, w), 1.0) << "the images of points 1 and 2 should cross without the constraint";

  pb.min_separation_px = 8.0;
  const PlanResult apart = plan(pb);
  ASSERT_TRUE(apart.feasible) << apart.status;
  const double dense = denseMinimum(pb, apart.path, w);
  EXPECT_GE(dense, 8.0);
  const Certificate c = certify(pb, apart.path, 500);
  const auto sep = std::find_if(c.margins.begin(), c.margins.end(), [](const Margin& m) { return m.kind == "separation"; });
  ASSERT_NE(sep, c.margins.end());
  EXPECT_GT(sep->raw, 0.0);
  EXPECT_LE(sep->raw, dense - 8.0 + 1e-9);  // a lower bound of the truth
  EXPECT_GT(sep->raw, dense - 8.0 - 0.5);   // and a tight one

  // The bound between samples: on the straight path (a crossing) with a coarse grid whose samples straddle
  // the crossing, the certificate still sees it.
  const PolynomialPath straight(1, 1, pb.R_goal, pb.d_goal);
  for (int samples : {7, 13, 500}) {
    const Certificate s = certify(pb, straight, samples);
    EXPECT_EQ(s.worst().kind, "separation") << samples;
    EXPECT_LT(s.worst().raw, -7.0) << samples;
    EXPECT_EQ(s.worst().subject(), "separation of points 1 and 2") << samples;
  }

  // Features with a size: the discs must clear each other too, so a larger radius needs a wider berth.
  pb.min_separation_px = 5.0;
  pb.feature_radius = Eigen::VectorXd::Constant(4, 0.01);  // about 2 px at 1 m, 1 px at 2 m
  const PlanResult sized = plan(pb);
  ASSERT_TRUE(sized.feasible) << sized.status;
  double gap = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 20000; ++k) {
    const double wk = k / 20000.0;
    Eigen::Vector2d a, b;
    Eigen::Vector3d Xa, Xb;
    ASSERT_TRUE(plannedPixel(pb, sized.path, 0, wk, a) && plannedPixel(pb, sized.path, 1, wk, b));
    ASSERT_TRUE(sized.path.pointInCamera(pb.points.col(0), wk, Xa) && sized.path.pointInCamera(pb.points.col(1), wk, Xb));
    gap = std::min(gap, (a - b).norm() - 0.01 * 400 / (Xa.z() + Xa.norm()) - 0.01 * 400 / (Xb.z() + Xb.norm()));
  }
  EXPECT_GE(gap, 5.0);

  // Two points whose images coincide in the start image: no path can separate them, and the reason names them.
  pb.points.col(3) = pb.points.col(2) * 1.2;  // the same line of sight
  const PlanResult stuck = plan(pb);
  EXPECT_FALSE(stuck.feasible);
  EXPECT_NE(stuck.status.find("separation constraint of points 3 and 4 is violated at w = 0"), std::string::npos)
      << stuck.status;

  // Two points close in the start image but apart (a gap below the 5 px asked): the ends' gaps, checked
  // against the projections, and a per-pair requirement of the measured gap less 0.5 px makes the problem
  // feasible, with the pair never closer along the path than that.
  pb.points.col(3) = pb.points.col(2) * 1.2 + Eigen::Vector3d(0.04, 0.0, 0.0);
  auto discGap = [&](const PolynomialPath& path, double wk) {
    Eigen::Vector2d a, b;
    Eigen::Vector3d Xa, Xb;
    EXPECT_TRUE(plannedPixel(pb, path, 2, wk, a) && plannedPixel(pb, path, 3, wk, b));
    EXPECT_TRUE(path.pointInCamera(pb.points.col(2), wk, Xa) && path.pointInCamera(pb.points.col(3), wk, Xb));
    return (a - b).norm() - 0.01 * 400 / (Xa.z() + Xa.norm()) - 0.01 * 400 / (Xb.z() + Xb.norm());
  };
  const PolynomialPath any(1, 1, pb.R_goal, pb.d_goal);
  const double start_gap = discGap(any, 0.0), goal_gap = discGap(any, 1.0);
  ASSERT_GT(start_gap, 1.0);
  ASSERT_LT(std::min(start_gap, goal_gap), 5.0);
  const Eigen::MatrixXd gaps = separationAtEnds(pb);
  EXPECT_NEAR(gaps(2, 3), std::min(start_gap, goal_gap), 1e-9);
  EXPECT_FALSE(plan(pb).feasible);
  pb.pair_separation_px = Eigen::MatrixXd::Constant(4, 4, 5.0);
  pb.pair_separation_px(2, 3) = gaps(2, 3) - 0.5;
  const PlanResult measured = plan(pb);
  ASSERT_TRUE(measured.feasible) << measured.status;
  double closest = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 20000; ++k) closest = std::min(closest, discGap(measured.path, k / 20000.0));
  EXPECT_GE(closest, gaps(2, 3) - 0.5);
}

TEST(Planner, RaisesDegreesUntilFeasible) {
  PlannerOptions o;
  o.sigma = o.tau = 1;
  o.max_sigma = o.max_tau = 3;
  const PlanResult r = plan(paperLikeProblem(), o);
  EXPECT_TRUE(r.feasible);
  ASSERT_EQ(r.attempts.size(), 2u);
  EXPECT_EQ(r.attempts[0].sigma, 1);
  EXPECT_LT(r.attempts[0].G, 0.0);
  EXPECT_EQ(r.attempts[1].sigma, 2);
  EXPECT_GT(r.attempts[1].G, 0.0);
}

TEST(Planner, InvalidOptionsAndProblemsThrow) {
  PlannerOptions o;
  o.certify_factor = 5;
  EXPECT_THROW(plan(paperLikeProblem(), o), std::invalid_argument);
  o = {};
  o.algorithm = static_cast<PlannerAlgorithm>(42);  // not a named algorithm
  EXPECT_THROW(plan(paperLikeProblem(), o), std::invalid_argument);
  PlanningProblem pb = paperLikeProblem();
  pb.R_goal(0, 0) = 3.0;
  EXPECT_THROW(plan(pb), std::invalid_argument);
}

}  // namespace
