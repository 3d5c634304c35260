// Homography decomposition and the Vargas-Malis task: ground truth, OpenCV's
// failure cases, relations (9)-(11) and (14)-(15), interaction blocks against
// finite differences, stability facts, closed loops.
#include "uvs/homography/Homography.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/vs/vpServo.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <random>

#include "uvs/homography/HomographyServo.h"

namespace {

using namespace uvs;

using namespace uvs::homography;

struct Scene {
  Solution truth;          // cMc*: X = R X* + t, plane n*ᵀX* = 1
  Matrix2Xd m_star, m;     // normalised images
};

// Points on the plane n*ᵀX* = 1 around its foot point, seen from F* and from F.
Scene makeScene(const Matrix3d& R, const Vector3d& t, const Vector3d& n, int count = 8, std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  Scene s{{R, t, n.normalized()}, Matrix2Xd(2, count), Matrix2Xd(2, count)};
  const Vector3d nn = n.normalized();
  Vector3d e1 = nn.cross(Vector3d::UnitX());
  if (e1.norm() < 0.1) e1 = nn.cross(Vector3d::UnitY());
  e1.normalize();
  const Vector3d e2 = nn.cross(e1);
  for (int i = 0; i < count; ++i) {
    const Vector3d X = nn / nn.dot(nn) + u(rng) * e1 + u(rng) * e2;  // nᵀX = 1
    const Vector3d Y = R * X + t;
    s.m_star.col(i) = X.hnormalized();
    s.m.col(i) = Y.hnormalized();
  }
  return s;
}

Matrix3d homographyOf(const Solution& s) { return s.R + s.t * s.n.transpose(); }

double solutionError(const Solution& x, const Solution& y) {
  return (x.R - y.R).norm() + (x.t - y.t).norm() + (x.n - y.n).norm();
}

// A random scene with every point in front of both cameras (both on the same side of the plane).
Scene randomScene(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (;;) {
    const Matrix3d R = Eigen::AngleAxisd(0.6 * std::abs(n(rng)), Vector3d(n(rng), n(rng), n(rng)).normalized()).toRotationMatrix();
    const Vector3d normal = Vector3d(0.3 * n(rng), 0.3 * n(rng), 1.0).normalized();
    const Vector3d t = 0.3 * Vector3d(n(rng), n(rng), 0.5 * n(rng));
    Scene sc = makeScene(R, t, normal, 8, rng());
    bool ok = nu(sc.truth) > 0.2;
    for (Eigen::Index i = 0; ok && i < sc.m.cols(); ++i) {
      const Vector3d X = sc.m_star.col(i).homogeneous() / normal.dot(sc.m_star.col(i).homogeneous());
      ok = X.z() > 0.1 && (R * X + t).z() > 0.1;
    }
    if (ok) return sc;
  }
}

TEST(Decomposition, OneVisibleSolutionIsTheTruthOnRandomScenes) {
  std::mt19937_64 rng(1);
  int two = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Scene sc = randomScene(rng);
    const double scale = 0.1 + 3.0 * std::abs(std::normal_distribution<double>(0, 1)(rng));
    const auto all = decompose(normalise(-scale * homographyOf(sc.truth)));  // arbitrary scale and sign
    ASSERT_EQ(all.size(), 4u);
    const auto vis = visibleSolutions(all, sc.m_star, sc.m);
    ASSERT_GE(vis.size(), 1u) << "trial " << trial;
    ASSERT_LE(vis.size(), 2u) << "trial " << trial;
    two += vis.size() == 2;
    double best = 1e9;
    for (const auto& v : vis) best = std::min(best, solutionError(v, sc.truth));
    EXPECT_LT(best, 1e-9) << "trial " << trial;
  }
  EXPECT_GT(two, 150);  // usually both pass; sometimes the false one already fails visibility
}

// A homography that is not normalised (the DLT's arbitrary scale and sign) is outside decompose's domain: it
// returns no non-finite solution (it had returned translations of NaN).
TEST(Decomposition, AnUnnormalisedHomographyGivesNoNonFiniteSolution) {
  std::mt19937_64 rng(2);
  int finite = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Scene sc = randomScene(rng);
    for (const double scale : {-3.7, 0.05, 12.0})
      for (const Solution& s : decompose(scale * homographyOf(sc.truth))) {
        EXPECT_TRUE(s.R.allFinite() && s.t.allFinite() && s.n.allFinite()) << "trial " << trial << " scale " << scale;
        ++finite;
      }
  }
  EXPECT_GT(finite, 0);
}

TEST(Decomposition, PureRotationTinyTranslationsAndThePlaneNormal) {
  const Matrix3d R = Eigen::AngleAxisd(0.4, Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  const Vector3d n = Vector3d(0.1, -0.2, 1.0).normalized();
  // Pure rotation: one solution, R exactly.
  const auto pure = decompose(normalise(R));
  ASSERT_EQ(pure.size(), 1u);
  EXPECT_LT((pure[0].R - R).norm(), 1e-12);
  // Tiny translations: OpenCV's 1e-3 threshold would call these pure rotations.
  for (double s : {1e-3, 1e-4, 1e-5}) {
    const Vector3d t = s * Vector3d(0.3, -0.5, 0.8).normalized();
    const Scene sc = makeScene(R, t, n);
    const auto vis = visibleSolutions(decompose(normalise(homographyOf(sc.truth))), sc.m_star, sc.m);
    ASSERT_EQ(vis.size(), 2u) << s;
    const Solution& best = solutionError(vis[0], sc.truth) < solutionError(vis[1], sc.truth) ? vis[0] : vis[1];
    EXPECT_LT((best.R - R).norm(), 1e-9) << s;
    EXPECT_LT((best.t - t).norm(), 1e-9) << s;
    // The normal is only weakly observable when t is small: its error grows like eps / |t|.
    EXPECT_LT((best.n - n).norm(), 1e-10 / s) << s;
    std::vector<cv::Mat> Rs, ts, ns;
    cv::Mat Hcv(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = homographyOf(sc.truth)(r, c);
    if (s >= 1e-3) continue;
    EXPECT_EQ(cv::decomposeHomographyMat(Hcv, cv::Mat::eye(3, 3, CV_64F), Rs, ts, ns), 1)
        << "OpenCV treats |HᵀH - I| < 1e-3 as a pure rotation";
  }
  // Camera on the plane normal (eq. 25-26): t* = Rᵀt parallel to n: t_b = -t_a, n_b = -n_a, R_b = R_a.
  const Vector3d t_on = R * (-0.4 * n);
  const Scene sc = makeScene(R, t_on, n);
  const auto all = decompose(normalise(homographyOf(sc.truth)));
  double best = 1e9;
  for (const auto& s : all) best = std::min(best, solutionError(s, sc.truth));
  EXPECT_LT(best, 1e-9);
  const Solution b = otherSolution(sc.truth);
  EXPECT_LT((b.t + sc.truth.t).norm(), 1e-12);
  EXPECT_LT((b.n + sc.truth.n).norm(), 1e-12);
  EXPECT_LT((b.R - sc.truth.R).norm(), 1e-12);
  // Here b = (R, -t, -n) is a's own opposite, which fails visibility: what passes is the truth, twice.
  for (const auto& v : visibleSolutions(all, sc.m_star, sc.m)) EXPECT_LT(solutionError(v, sc.truth), 1e-9);
}

TEST(Decomposition, DegenerateDiagonalWhereOpenCvFails) {
  // n = e1 and t*_1 = -|t*|²/2 make every diagonal entry of HᵀH - I vanish (docs/notes.md §3).
  const Matrix3d R = Eigen::AngleAxisd(0.3, Vector3d(0.2, 1.0, -0.4).normalized()).toRotationMatrix();
  const Vector3d n = Vector3d::UnitX();
  Vector3d ts(0.0, 0.3, 0.4);
  ts.x() = -(ts.squaredNorm()) / (2.0 - 0.0);  // t*_1 = -|t*|²/2 solved with t*_1² on both sides
  for (int it = 0; it < 50; ++it) ts.x() = -(ts.x() * ts.x() + 0.25) / 2.0;
  const Solution truth{R, R * ts, n};
  const Matrix3d H = homographyOf(truth);
  const Matrix3d S = H.transpose() * H - Matrix3d::Identity();
  ASSERT_LT(S.diagonal().cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_GT(S.cwiseAbs().maxCoeff(), 0.1);
  const auto all = decompose(normalise(H));
  ASSERT_EQ(all.size(), 4u);
  double best = 1e9;
  for (const auto& s : all) best = std::min(best, solutionError(s, truth));
  EXPECT_LT(best, 1e-9);
  std::vector<cv::Mat> Rs, ts_cv, ns;
  cv::Mat Hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = H(r, c);
  cv::decomposeHomographyMat(Hcv, cv::Mat::eye(3, 3, CV_64F), Rs, ts_cv, ns);
  double best_cv = 1e9;
  for (std::size_t k = 0; k < Rs.size(); ++k) {
    Solution s;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) s.R(r, c) = Rs[k].at<double>(r, c);
      s.t(r) = ts_cv[k].at<double>(r);
      s.n(r) = ns[k].at<double>(r);
    }
    const double err = solutionError(s, truth);
    best_cv = std::min(best_cv, std::isfinite(err) ? err : 1e9);
  }
  // docs/notes.md §3 suspected OpenCV fails here; on this instance it does not (its tie-break picks index 0
  // and the off-diagonal minors carry the normal). Recorded, not asserted.
  RecordProperty("opencv_best_error", std::to_string(best_cv));
}

TEST(Decomposition, NoisyHomographiesNeverGiveNaN) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const Scene sc = randomScene(rng);
    Matrix3d H = homographyOf(sc.truth);
    for (int k = 0; k < 9; ++k) H(k / 3, k % 3) += 1e-3 * n(rng);
    for (const auto& s : decompose(normalise(H))) {
      EXPECT_TRUE(s.R.allFinite() && s.t.allFinite() && s.n.allFinite()) << trial;
      EXPECT_LT((s.R.transpose() * s.R - Matrix3d::Identity()).norm(), 1e-2) << trial;
    }
  }
}

TEST(Relations, Eq9To11PredictTheOtherVisibleSolution) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Scene sc = randomScene(rng);
    const Solution& a = sc.truth;
    const Solution b = otherSolution(a);
    const auto all = decompose(normalise(homographyOf(a)));
    double best = 1e9;
    for (const auto& s : all) best = std::min(best, solutionError(s, b));
    EXPECT_LT(best, 1e-9) << trial;  // b is in the decomposition, with the same signs
    EXPECT_NEAR(rho(a), std::sqrt(a.t.squaredNorm() + 2.0 * nu(a)), 1e-12);
    EXPECT_GT(rho(a), 1.0);
    EXPECT_GT(nu(a), 0.0);
    // Eq. 11 as printed (with t_a, not Rᵀt_a).
    const Vector3d ra = gibbs(a.R), c = a.n.cross(a.t);
    const Vector3d rb = (((2.0 - a.n.dot(a.t)) * Matrix3d::Identity() + a.t * a.n.transpose() + a.n * a.t.transpose()) * ra + c) /
                        (2.0 + a.n.dot(a.t) + ra.dot(c));
    EXPECT_LT((rb - gibbs(b.R)).norm(), 1e-9) << trial;
    // The relations are symmetric: a from b.
    EXPECT_LT(solutionError(otherSolution(b), a), 1e-9) << trial;
  }
}

TEST(Relations, MeanRotationClosedFormEqualsTheGeodesicMidpointAndSlerp) {
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 200; ++trial) {
    const Scene sc = randomScene(rng);
    const Solution& a = sc.truth;
    const Solution b = otherSolution(a);
    const Matrix3d Rm = geodesic(a.R, b.R, 0.5);
    EXPECT_LT((gibbs(Rm) - meanRotationClosedForm(a)).norm(), 1e-9) << trial;
    Eigen::Quaterniond qa(a.R), qb(b.R);
    if (qa.dot(qb) < 0) qb.coeffs() = -qb.coeffs();
    EXPECT_LT((qa.slerp(0.5, qb).toRotationMatrix() - Rm).norm(), 1e-12) << trial;
    EXPECT_LT((fromGibbs(gibbs(a.R)) - a.R).norm(), 1e-12);
  }
}

// The task of a camera at cMc* (R, t) with the true normal n, from exact decompositions.
common::Vector6d taskAt(const Matrix3d& R, const Vector3d& t, const Vector3d& n) {
  const Solution a{R, t, n};
  return task(a, otherSolution(a), 1.0);
}

TEST(Interaction, BlocksMatchFiniteDifferencesOfTheTask) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Scene sc = randomScene(rng);
    const Solution& a = sc.truth;
    const common::Vector6d e = task(a, otherSolution(a), 1.0);
    const Vector3d v(nd(rng), nd(rng), nd(rng)), w(nd(rng), nd(rng), nd(rng));
    // The paper's input (v, w): dt/dt = v - [t]x w, dR/dt = [w]x R.
    // Exact flows: a pure translation moves t by h v; a pure rotation maps (R, t) to (dR R, dR t),
    // dR = exp(h [w]x), whose derivative at h = 0 is dt/dt = w x t = -[t]x w and dR/dt = [w]x R.
    auto moved = [&](const Vector3d& vv, const Vector3d& ww, double hh) {
      const Matrix3d dR = ww.norm() > 0 ? Matrix3d(Eigen::AngleAxisd(ww.norm() * hh, ww.normalized())) : Matrix3d::Identity();
      return taskAt(dR * a.R, dR * a.t + hh * vv, a.n);
    };
    const double h = 1e-6;
    // Pure translation: d e_t = L11 v.
    const common::Vector6d dv = (moved(v, Vector3d::Zero(), h) - moved(v, Vector3d::Zero(), -h)) / (2 * h);
    EXPECT_LT((dv.head<3>() - L11(a) * v).norm(), 1e-6 * (1 + v.norm())) << trial;
    // Pure rotation: d e_t = L12 w, d e_r = L22 w.
    const common::Vector6d dw = (moved(Vector3d::Zero(), w, h) - moved(Vector3d::Zero(), w, -h)) / (2 * h);
    EXPECT_LT((dw.head<3>() - L12(e) * w).norm(), 1e-6 * (1 + w.norm())) << trial;
    EXPECT_LT((dw.tail<3>() - L22(e) * w).norm(), 1e-5 * (1 + w.norm())) << trial;
  }
}

TEST(Interaction, S11EigenvaluesAreNonNegativeAndVanishOnThePlaneNormal) {
  std::mt19937_64 rng(6);
  for (int trial = 0; trial < 500; ++trial) {
    const Scene sc = randomScene(rng);
    const Matrix3d L = L11(sc.truth);
    const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(0.5 * (L + L.transpose()));
    Vector3d closed = S11EigenvaluesClosedForm(sc.truth);
    std::sort(closed.data(), closed.data() + 3);
    EXPECT_LT((eig.eigenvalues() - closed).norm(), 1e-10) << trial;
    EXPECT_GE(eig.eigenvalues()(0), -1e-12) << trial;
  }
  const Matrix3d R = Eigen::AngleAxisd(0.3, Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const Vector3d n = Vector3d(0.2, 0.1, 1.0).normalized();
  const Solution on{R, R * (-0.5 * n), n};  // eq. 25: Rᵀt/|t| = -n
  EXPECT_NEAR(S11EigenvaluesClosedForm(on)(2), 0.0, 1e-12);
}

// Kinematic closed loop of the servo from a start pose; returns the final cMc*.
struct Loop {
  Matrix3d R;
  Vector3d t;
  int detection;
  common::Vector6d e;
};

Loop closedLoop(Mode mode, const Matrix3d& R0, const Vector3d& t0, const Vector3d& n, int iterations, double sign = 1.0) {
  HomographyServoOptions o;
  o.mode = mode;
  o.normal_prior = n;
  HomographyServo servo(o);
  vpHomogeneousMatrix cMcs;
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 3; ++c) cMcs[r][c] = R0(r, c);
    cMcs[r][3] = t0(r);
  }
  const double dt = 0.1;
  common::Vector6d e = common::Vector6d::Zero();
  for (int k = 0; k < iterations; ++k) {
    Matrix3d R;
    Vector3d t;
    for (unsigned r = 0; r < 3; ++r) {
      for (unsigned c = 0; c < 3; ++c) R(r, c) = cMcs[r][c];
      t(r) = cMcs[r][3];
    }
    const Scene sc = makeScene(R, t, n, 8, 9);
    const ServoStep st = servo.step(sc.m_star, sc.m);
    if (!st.ok()) break;
    e = st.e;
    vpColVector v(6);
    for (unsigned j = 0; j < 6; ++j) v[j] = sign * st.v(j);
    cMcs = vpExponentialMap::direct(v, dt).inverse() * cMcs;  // the camera moves by exp(v dt) in its own frame
  }
  Loop out;
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 3; ++c) out.R(r, c) = cMcs[r][c];
    out.t(r) = cMcs[r][3];
  }
  out.detection = servo.detectionIteration().value_or(-1);  // -1: undecided
  out.e = e;
  return out;
}

TEST(Servo, MeanLawReachesTheEquilibriumLine) {
  const Vector3d n = Vector3d::UnitZ();
  const Matrix3d R0 = Eigen::AngleAxisd(36.0 * EIGEN_PI / 180.0, Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const Loop l = closedLoop(Mode::mean, R0, Vector3d(0.2, -0.1, 0.3), n, 400);
  EXPECT_LT(l.e.norm(), 1e-6);
  EXPECT_LT(Eigen::AngleAxisd(l.R).angle(), 1e-5);             // R = I
  EXPECT_GT(l.t.norm(), 1e-3);                                   // but t != 0 ...
  EXPECT_GT(std::abs((l.R.transpose() * l.t).normalized().dot(n)), 1.0 - 1e-6);  // ... along the normal (eq. 29)
}

TEST(Servo, SwitchingConvergesToTheGoalFromRandomStarts) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd(0.0, 1.0);
  int detected = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector3d n = Vector3d(0.2 * nd(rng), 0.2 * nd(rng), 1.0).normalized();
    const Matrix3d R0 = Eigen::AngleAxisd(0.6, Vector3d(nd(rng), nd(rng), nd(rng)).normalized()).toRotationMatrix();
    const Vector3d t0 = 0.3 * Vector3d(nd(rng), nd(rng), nd(rng));
    const Loop l = closedLoop(Mode::switching, R0, t0, n, 600);
    if (l.detection < 0) continue;  // not detectable from this start
    ++detected;
    EXPECT_LT(l.t.norm(), 1e-5) << trial;
    EXPECT_LT(Eigen::AngleAxisd(l.R).angle(), 1e-5) << trial;
  }
  EXPECT_GE(detected, 15);
}

TEST(Servo, VelocitySignIsProvenByConvergence) {
  const Vector3d n = Vector3d::UnitZ();
  const Matrix3d R0 = Eigen::AngleAxisd(0.4, Vector3d(0, 1, 0)).toRotationMatrix();
  const Vector3d t0(0.1, 0.05, 0.2);
  const Loop good = closedLoop(Mode::oracle, R0, t0, n, 300, +1.0);
  EXPECT_LT(good.t.norm(), 1e-5);
  const Loop bad = closedLoop(Mode::oracle, R0, t0, n, 30, -1.0);  // the sign as eq. 16 reads in ViSP's convention
  EXPECT_GT(bad.t.norm(), t0.norm());
}

TEST(Servo, FeatureInAVpServoGivesThePaperLaw) {
  FeatureHomographyTask s, sd;
  common::Vector6d e;
  e << 0.1, -0.2, 0.3, 0.01, 0.02, -0.03;
  s.set(e);
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(0.7);
  task.addFeature(s, sd);
  const vpColVector v = task.computeControlLaw();
  for (unsigned k = 0; k < 6; ++k) EXPECT_NEAR(v[k], 0.7 * e(k), 1e-12);
}

TEST(Servo, LabelsFollowThePhysicalSolutionsAcrossIterations) {
  // Along a smooth motion the candidate labelled 'a' keeps the same normal, whatever order the
  // decomposition returns.
  const Vector3d n = Vector3d(0.1, 0.0, 1.0).normalized();
  HomographyServo servo;
  Vector3d na_first = Vector3d::Zero();
  for (int k = 0; k < 30; ++k) {
    const double s = k / 29.0;
    const Matrix3d R = Eigen::AngleAxisd(0.5 - 0.3 * s, Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
    const Vector3d t = Vector3d(0.2, -0.1, 0.3) * (1.0 - 0.5 * s);
    const Scene sc = makeScene(R, t, n);
    const ServoStep st = servo.step(sc.m_star, sc.m);
    ASSERT_TRUE(st.ok()) << st.status.message;
    const Vector3d na = st.a.n;
    if (k == 0) na_first = na;
    const bool a_is_true = (na_first - n).norm() < 1e-6;
    EXPECT_LT(((a_is_true ? st.a.n : st.b.n) - n).norm(), 1e-6) << k;
  }
}

TEST(Servo, LabellingIsStableUnderReordering) {
  // decompose() returns two pairs (R, ±t, ±n); which pair comes first, and which sign first within a pair,
  // is arbitrary: every such order gives the same labels.
  std::mt19937_64 rng(10);
  for (int trial = 0; trial < 50; ++trial) {
    const Scene sc = randomScene(rng);
    const std::vector<Solution> all = decompose(normalise(homographyOf(sc.truth)));
    ASSERT_EQ(all.size(), 4u);
    const Solution prev_a = sc.truth, prev_b = otherSolution(sc.truth);
    const auto ref = labelByContinuity(all, prev_a, prev_b);
    for (int order = 0; order < 8; ++order) {
      const int first = order & 1, s0 = (order >> 1) & 1, s1 = (order >> 2) & 1;
      const std::vector<Solution> re = {all[2 * first + s0], all[2 * first + 1 - s0], all[2 * (1 - first) + s1],
                                        all[2 * (1 - first) + 1 - s1]};
      const auto got = labelByContinuity(re, prev_a, prev_b);
      EXPECT_LT(solutionError(got.first, ref.first), 1e-15) << order;
      EXPECT_LT(solutionError(got.second, ref.second), 1e-15) << order;
    }
    EXPECT_LT(solutionError(ref.first, sc.truth), 1e-9);
  }
}

TEST(Estimation, RobustEstimateIgnoresOutliers) {
  std::mt19937_64 rng(11);
  Scene sc = randomScene(rng);
  sc = makeScene(sc.truth.R, sc.truth.t, sc.truth.n, 30, 4);
  Matrix2Xd m = sc.m;
  for (int i = 0; i < 6; ++i) m.col(5 * i) += Eigen::Vector2d(0.05, -0.04);  // 20 % outliers
  std::vector<bool> inliers;
  const auto H = estimateHomographyRobust(sc.m_star, m, 1e-3, &inliers);
  ASSERT_TRUE(H);
  EXPECT_LT((normalise(*H) - normalise(homographyOf(sc.truth))).norm(), 1e-8);
  EXPECT_EQ(std::count(inliers.begin(), inliers.end(), true), 24);
  const auto plain = estimateHomography(sc.m_star, m);
  ASSERT_TRUE(plain);
  EXPECT_GT((normalise(*plain) - normalise(homographyOf(sc.truth))).norm(), 1e-3);
}

// On few points the robust estimate searches every four-point model and refines its consensus. With one wrong
// detection of 20-50 px among 7 points and 0.5 px of noise (a 400 px focal length) it keeps exactly the 6
// right ones (299 of 300 draws here). With two, five points are left, and three right ones and the two wrong
// ones then fit some other homography within the threshold now and then (10 constraints, 8 unknowns): no
// estimator can always tell which five are right. It keeps exactly the right five in 282 of 300 draws,
// against OpenCV's RANSAC at the same threshold 251 (its adaptive sampler stops early on so few points, and
// its four-point models are judged at the threshold their noise exceeds). Four points fit any homography:
// with one wrong point of five it refuses.
TEST(Estimation, RobustEstimateOnFewPointsFindsTheRightConsensusAndRefusesAMinimalOne) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0), r(20.0, 50.0), angle(0.0, 2 * EIGEN_PI);
  const double f = 400.0, threshold = 3.0 / f;
  std::uniform_int_distribution<int> pick(0, 6);
  const int kDraws = 300;
  int exact[3] = {0, 0, 0}, exact_cv = 0;
  for (int draw = 0; draw < 2 * kDraws; ++draw) {
    // 7 points spread over a 0.4 m square 1 m ahead (at least 8 cm apart), seen after up to 40 deg of
    // rotation and 0.1 m of translation per axis.
    std::normal_distribution<double> g(0.0, 1.0);
    const Matrix3d R = Eigen::AngleAxisd(0.7 * std::abs(u(rng)), Vector3d(g(rng), g(rng), g(rng)).normalized()).toRotationMatrix();
    const Vector3d t(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng));
    std::vector<Vector3d> X;
    while (X.size() < 7) {
      const Vector3d p(0.2 * u(rng), 0.2 * u(rng), 1.0);
      if (std::all_of(X.begin(), X.end(), [&p](const Vector3d& q) { return (p - q).norm() > 0.08; })) X.push_back(p);
    }
    Matrix2Xd m(2, 7), m_star(2, 7);
    for (int i = 0; i < 7; ++i) {
      m_star.col(i) = X[static_cast<std::size_t>(i)].hnormalized() + Eigen::Vector2d(u(rng), u(rng)) * (0.5 / f);
      m.col(i) = (R * X[static_cast<std::size_t>(i)] + t).hnormalized() + Eigen::Vector2d(u(rng), u(rng)) * (0.5 / f);
    }
    const int wrong = draw < kDraws ? 1 : 2;
    std::vector<bool> truth(7, true);
    for (int k = 0; k < wrong;) {
      const int i = pick(rng);
      if (!truth[static_cast<std::size_t>(i)]) continue;
      truth[static_cast<std::size_t>(i)] = false;
      const double a = angle(rng);
      m.col(i) += r(rng) / f * Eigen::Vector2d(std::cos(a), std::sin(a));
      ++k;
    }
    std::vector<bool> inliers;
    const auto H = estimateHomographyRobust(m_star, m, threshold, &inliers);
    ASSERT_TRUE(H) << draw << ": " << H.status().message;
    exact[wrong] += inliers == truth;
    if (wrong == 2) {
      std::vector<cv::Point2d> a, b;
      for (int i = 0; i < 7; ++i) {
        a.emplace_back(m_star(0, i), m_star(1, i));
        b.emplace_back(m(0, i), m(1, i));
      }
      cv::Mat mask;
      cv::findHomography(a, b, cv::RANSAC, threshold, mask);
      bool same = !mask.empty();
      for (int i = 0; same && i < 7; ++i) same = (mask.at<unsigned char>(i) != 0) == truth[static_cast<std::size_t>(i)];
      exact_cv += same;
    }
  }
  EXPECT_GE(exact[1], 0.99 * kDraws);
  EXPECT_GE(exact[2], 0.9 * kDraws);
  EXPECT_GT(exact[2], exact_cv);
  std::printf("exact consensus with 2 wrong of 7: uvs %d / %d, OpenCV RANSAC %d / %d\n", exact[2], kDraws, exact_cv, kDraws);
  // The corners of a square and its centre, the centre 50 px off.
  Matrix2Xd m_star(2, 5);
  m_star << -0.2, 0.2, 0.2, -0.2, 0.0, -0.2, -0.2, 0.2, 0.2, 0.0;
  Matrix2Xd m = m_star;
  m.col(4) += Eigen::Vector2d(30.0, 40.0) / f;
  const auto H = estimateHomographyRobust(m_star, m, threshold);
  ASSERT_FALSE(H);
  EXPECT_NE(H.status().message.find("no consensus"), std::string::npos) << H.status().message;
}

TEST(Estimation, DltEqualsOpenCvAndRejectsDegenerateInput) {
  std::mt19937_64 rng(8);
  const Scene sc = randomScene(rng);
  const auto H = estimateHomography(sc.m_star, sc.m);
  ASSERT_TRUE(H) << H.status().message;
  EXPECT_LT((normalise(*H) - normalise(homographyOf(sc.truth))).norm(), 1e-8);
  std::vector<cv::Point2d> a, b;
  for (Eigen::Index i = 0; i < sc.m.cols(); ++i) {
    a.emplace_back(sc.m_star(0, i), sc.m_star(1, i));
    b.emplace_back(sc.m(0, i), sc.m(1, i));
  }
  const cv::Mat Hcv = cv::findHomography(a, b, 0);
  Matrix3d He;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) He(r, c) = Hcv.at<double>(r, c);
  // OpenCV's least squares is itself only ~1e-7 from the truth here, ours 1e-8.
  EXPECT_LT((normalise(*H) - normalise(He)).norm(), 1e-6);
  EXPECT_NE(degeneracy(sc.m_star.leftCols(3), sc.m.leftCols(3)).find("at least 4"), std::string::npos);
  Matrix2Xd line = sc.m_star, line1 = sc.m;
  line.col(2) = 0.5 * (line.col(0) + line.col(1));
  EXPECT_NE(degeneracy(line, line1).find("collinear"), std::string::npos);
  EXPECT_EQ(degeneracy(sc.m_star, sc.m), "");
}

}  // namespace
