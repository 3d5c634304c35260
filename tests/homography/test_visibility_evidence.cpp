// The noise-aware false-solution test: the first-order covariance of a candidate against finite differences
// and a Monte Carlo of noisy images, the normalised margins, and the sequential decision (a single noisy
// violation does not decide; a wrong early decision is revised; the paper's rule is the limit).
#include "uvs/homography/VisibilityEvidence.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <string>

#include "uvs/common/TangentBasis.h"
#include "uvs/homography/HomographyServo.h"

namespace {

using namespace uvs;

using namespace uvs::homography;

struct Pair {
  Solution truth;
  Matrix2Xd m_star, m;
};

// Seven points on the plane n ᵀ X* = 1 of F*, about `radius` from its foot, seen from F* and from (R, t).
Pair scene(const Matrix3d& R, const Vector3d& t, const Vector3d& n, double radius = 0.15) {
  Pair p{{R, t, n.normalized()}, Matrix2Xd(2, 7), Matrix2Xd(2, 7)};
  const Vector3d nn = n.normalized();
  const Vector3d e1 = nn.cross(Vector3d::UnitX()).normalized(), e2 = nn.cross(e1);
  for (int k = 0; k < 7; ++k) {
    const double a = 2 * EIGEN_PI * k / 7 + 0.3, r = radius * (1 + (k % 3) / 6.0);
    const Vector3d X = nn + r * std::cos(a) * e1 + r * std::sin(a) * e2;
    p.m_star.col(k) = X.hnormalized();
    p.m.col(k) = (R * X + t).hnormalized();
  }
  return p;
}

Pair defaultPair() {
  return scene(Eigen::AngleAxisd(0.4, Vector3d(0.3, 0.2, 1).normalized()).toRotationMatrix(), Vector3d(0.15, -0.1, 0.25),
               Vector3d(0.1, -0.05, 1));
}

// One draw of both images with noise, the DLT, and the decomposition's candidate nearest the truth
// (ok false when the DLT fails).
struct Draw {
  Matrix2Xd m_star, m;
  Solution nearest;
  bool ok = false;
};
Draw noisyDraw(const Pair& p, std::mt19937_64& rng, std::normal_distribution<double>& noise) {
  Draw d{p.m_star, p.m, {}, false};
  for (Eigen::Index j = 0; j < d.m_star.cols(); ++j) {
    d.m_star.col(j) += Eigen::Vector2d(noise(rng), noise(rng));
    d.m.col(j) += Eigen::Vector2d(noise(rng), noise(rng));
  }
  const auto H = estimateHomography(d.m_star, d.m);
  if (!H.ok()) return d;
  const auto distance = [&](const Solution& c) { return (c.n - p.truth.n).norm() + (c.t - p.truth.t).norm(); };
  const std::vector<Solution> all = decompose(normalise(*H));
  d.nearest = all.front();
  for (const Solution& c : all)
    if (distance(c) < distance(d.nearest)) d.nearest = c;
  d.ok = true;
  return d;
}

// The transfer of m* by the candidate moved by theta (the local coordinates of VisibilityEvidence.h), with
// the tangent basis B given.
Eigen::VectorXd transfer(const Solution& c, const Eigen::Matrix<double, 3, 2>& B, const Eigen::Matrix<double, 8, 1>& th,
                         const Matrix2Xd& m_star) {
  const Matrix3d R = Eigen::AngleAxisd(th.head<3>().norm(), th.head<3>().norm() > 0 ? Vector3d(th.head<3>().normalized())
                                                                                     : Vector3d::UnitX())
                         .toRotationMatrix() *
                     c.R;
  const Matrix3d H = R + (c.t + th.segment<3>(3)) * (c.n + B * th.tail<2>()).transpose();
  Eigen::VectorXd out(2 * m_star.cols());
  for (Eigen::Index j = 0; j < m_star.cols(); ++j) out.segment<2>(2 * j) = (H * m_star.col(j).homogeneous()).hnormalized();
  return out;
}

// d pi(H m*) / d m* by central differences of the transfer.
Eigen::Matrix2d transferJacobianFd(const Solution& c, const Eigen::Vector2d& ms) {
  const Matrix3d H = c.R + c.t * c.n.transpose();
  Eigen::Matrix2d A;
  const double h = 1e-6;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d d = Eigen::Vector2d::Zero();
    d(k) = h;
    A.col(k) = ((H * (ms + d).homogeneous()).hnormalized() - (H * (ms - d).homogeneous()).hnormalized()) / (2 * h);
  }
  return A;
}

// The transfer's Jacobian d pi(H(theta) m*) / d theta by central differences (2n x 8), in tangent basis B.
Eigen::MatrixXd thetaJacobianFd(const Solution& c, const Eigen::Matrix<double, 3, 2>& B, const Matrix2Xd& m_star) {
  Eigen::MatrixXd J(2 * m_star.cols(), 8);
  const double h = 1e-6;
  for (int k = 0; k < 8; ++k) {
    Eigen::Matrix<double, 8, 1> d = Eigen::Matrix<double, 8, 1>::Zero();
    d(k) = h;
    J.col(k) = (transfer(c, B, d, m_star) - transfer(c, B, -d, m_star)) / (2 * h);
  }
  return J;
}

TEST(VisibilityEvidence, InformationMatchesFiniteDifferencesOfTheTransfer) {
  const Pair p = defaultPair();
  const auto information = candidateInformation(p.truth, p.m_star);
  ASSERT_TRUE(information) << information.status().message;
  const Matrix8d M = *information;
  // Any orthonormal tangent basis: the (omega, delta_t) block and the determinant do not depend on it.
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = p.truth.n.cross(Vector3d(0.2, 1, 0.3)).normalized();
  B.col(1) = p.truth.n.cross(B.col(0));
  const Eigen::MatrixXd J = thetaJacobianFd(p.truth, B, p.m_star);
  Eigen::MatrixXd fd = Eigen::MatrixXd::Zero(8, 8);
  const Matrix3d H = p.truth.R + p.truth.t * p.truth.n.transpose();
  for (Eigen::Index j = 0; j < p.m_star.cols(); ++j) {
    const Eigen::Matrix2d A = transferJacobianFd(p.truth, p.m_star.col(j));
    EXPECT_LT((transferJacobian(H, p.m_star.col(j)) - A).norm(), 1e-7 * A.norm());
    const Eigen::Matrix2d W = (Eigen::Matrix2d::Identity() + A * A.transpose()).inverse();
    fd += J.middleRows(2 * j, 2).transpose() * W * J.middleRows(2 * j, 2);
  }
  EXPECT_LT((M.topLeftCorner<6, 6>() - fd.topLeftCorner(6, 6)).norm(), 1e-6 * fd.norm());
  EXPECT_NEAR(M.determinant(), fd.determinant(), 1e-6 * std::abs(fd.determinant()));
}

// The candidate's covariance and every constraint's standard deviation against a Monte Carlo of the DLT on
// images with noise in both, when the current view is twice closer than the reference (the transfer doubles
// the reference image's noise, A ~ 2), as close, and twice farther (A ~ 1/2); the A = I weight of before
// (2 sigma² (Jᵀ J)⁻¹, bearings independent) misses by far at the closer view.
TEST(VisibilityEvidence, CovarianceAgreesWithAMonteCarloAtCloserEqualAndFartherViews) {
  const double sigma = 0.5 / 400;  // 0.5 px at 400 px focal length, per coordinate, in both images
  const Matrix3d R = Eigen::AngleAxisd(0.3, Vector3d(0.3, 0.2, 1).normalized()).toRotationMatrix();
  const Vector3d n = Vector3d(0.1, -0.05, 1).normalized();
  struct View {
    const char* name;
    Vector3d t;
  };
  for (const View& view : {View{"closer", Vector3d(0.3, -0.2, -0.5)}, View{"equal", Vector3d(0.4, -0.25, 0.0)},
                           View{"farther", Vector3d(0.5, -0.3, 1.0)}}) {
    SCOPED_TRACE(view.name);
    const Pair p = scene(R, view.t, n, 0.35);
    const Matrix3d H = p.truth.R + p.truth.t * p.truth.n.transpose();
    const double a = transferJacobian(H, p.m_star.col(0)).norm() / std::sqrt(2.0);
    const std::string name = view.name;
    if (name == "closer") {
      EXPECT_GT(a, 1.7);
    } else if (name == "farther") {
      EXPECT_LT(a, 0.6);
    }
    const auto M = candidateInformation(p.truth, p.m_star);
    ASSERT_TRUE(M);
    const auto covariance = candidateCovariance(*M, sigma);
    ASSERT_TRUE(covariance);
    const Matrix8d cov = *covariance;
    const Eigen::Matrix<double, 3, 2> B = common::tangentBasis(p.truth.n);
    // The A = I prediction of before, from the test's own finite-difference Jacobian.
    const Eigen::MatrixXd J = thetaJacobianFd(p.truth, B, p.m_star);
    const Eigen::MatrixXd cov_identity = 2 * sigma * sigma * (J.transpose() * J).inverse();
    const Eigen::Index n_pts = p.m_star.cols();
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0.0, sigma);
    const int draws = 4000;
    Eigen::Matrix<double, 8, 1> s1 = Eigen::Matrix<double, 8, 1>::Zero(), s2 = s1;
    Eigen::VectorXd g1 = Eigen::VectorXd::Zero(2 * n_pts), g2 = g1;
    for (int d = 0; d < draws; ++d) {
      const Draw dr = noisyDraw(p, rng, noise);
      ASSERT_TRUE(dr.ok);
      const Matrix2Xd &ms = dr.m_star, &m = dr.m;
      const Solution* best = &dr.nearest;
      const Eigen::AngleAxisd w(best->R * p.truth.R.transpose());
      Eigen::Matrix<double, 8, 1> th;
      th << w.angle() * w.axis(), best->t - p.truth.t, B.transpose() * (best->n - p.truth.n);
      s1 += th;
      s2 += th.cwiseProduct(th);
      for (Eigen::Index j = 0; j < n_pts; ++j) {
        const double g_ref = best->n.dot(ms.col(j).homogeneous().normalized());
        const double g_cur = (best->R * best->n).dot(m.col(j).homogeneous().normalized());
        g1(2 * j) += g_ref;
        g2(2 * j) += g_ref * g_ref;
        g1(2 * j + 1) += g_cur;
        g2(2 * j + 1) += g_cur * g_cur;
      }
    }
    double worst_identity = 0;
    for (int k = 0; k < 8; ++k) {
      const double mean = s1(k) / draws, sd = std::sqrt(s2(k) / draws - mean * mean);
      EXPECT_NEAR(sd / std::sqrt(cov(k, k)), 1.0, 0.15) << "theta " << k;
      worst_identity = std::max(worst_identity, std::abs(sd / std::sqrt(cov_identity(k, k)) - 1.0));
    }
    for (Eigen::Index j = 0; j < n_pts; ++j)
      for (const bool reference : {true, false}) {
        const Eigen::Index i = 2 * j + (reference ? 0 : 1);
        const double mean = g1(i) / draws, sd = std::sqrt(g2(i) / draws - mean * mean);
        const ConstraintEvidence e = visibilityConstraint(p.truth, p.m_star, p.m, j, reference, sigma, &cov);
        EXPECT_NEAR(sd / e.sd, 1.0, 0.15) << "point " << j << (reference ? " reference" : " current");
      }
    if (name == "closer") {
      EXPECT_GT(worst_identity, 0.3);
    }
  }
}

// The one-pass evidence (the servo's: Jacobians computed once, the gradients' non-zero entries only) against
// the three calls it replaces, on both candidates of noisy views, the false one violating visibility too.
TEST(VisibilityEvidence, TheOnePassEvidenceEqualsTheThreeCalls) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0.0, 0.5 / 400);
  std::vector<TransferJacobians> work;
  int compared = 0;
  for (const Pair& p : {defaultPair(), scene(Eigen::AngleAxisd(0.9, Vector3d(1, 0.3, 0.1).normalized()).toRotationMatrix(),
                                             Vector3d(-0.3, 0.2, 0.4), Vector3d(0.4, 0.1, 1), 0.3)}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Draw d = noisyDraw(p, rng, noise);
      if (!d.ok) continue;
      const auto H = estimateHomography(d.m_star, d.m);
      ASSERT_TRUE(H.ok());
      for (const Solution& c : decompose(normalise(*H))) {
        for (const double sigma : {0.0, 0.5 / 400}) {
          Matrix8d M, C, M1, C1;
          const auto Mr = candidateInformation(c, d.m_star);
          const auto Cr = Mr ? candidateCovariance(*Mr, sigma) : common::Result<Matrix8d>(Mr.status());
          const bool det = sigma > 0 && Mr && Cr;
          if (det) M = *Mr, C = *Cr;
          const VisibilityMargin a = visibilityMargin(c, d.m_star, d.m, sigma, det ? &C : nullptr);
          VisibilityMargin b;
          EXPECT_EQ(candidateEvidence(c, d.m_star, d.m, sigma, work, M1, C1, b), det);
          if (det) {
            EXPECT_EQ(M1, M);  // the same sums
            EXPECT_EQ(C1, C);
          }
          EXPECT_EQ(a.point, b.point);
          EXPECT_EQ(a.reference, b.reference);
          EXPECT_EQ(a.near_border, b.near_border);
          EXPECT_EQ(a.g, b.g);
          if (std::isfinite(a.z)) EXPECT_NEAR(b.z, a.z, 1e-9 * std::max(1.0, std::abs(a.z)));
          else EXPECT_EQ(b.z, a.z);
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 100);
}

TEST(VisibilityEvidence, MarginSpreadAndTaskSigmaAgreeWithAMonteCarloOfNoisyImages) {
  const Pair p = defaultPair();
  const double sigma = 0.5 / 400;  // 0.5 px at 400 px focal length, per coordinate, in both images
  const auto JtJ = candidateInformation(p.truth, p.m_star);
  ASSERT_TRUE(JtJ);
  const auto covariance = candidateCovariance(*JtJ, sigma);
  ASSERT_TRUE(covariance);
  const Matrix8d cov = *covariance;
  const VisibilityMargin predicted = visibilityMargin(p.truth, p.m_star, p.m, sigma, &cov);
  ASSERT_TRUE(predicted.point);
  const double sd_predicted = predicted.g / predicted.z;
  const double task_predicted = taskSigma(*JtJ, sigma);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, sigma);
  const int draws = 3000;
  double sum = 0, sum2 = 0, task2 = 0;
  for (int d = 0; d < draws; ++d) {
    const Draw dr = noisyDraw(p, rng, noise);
    ASSERT_TRUE(dr.ok);
    const Matrix2Xd &ms = dr.m_star, &m = dr.m;
    const Solution* best = &dr.nearest;
    // The same constraint as the prediction's minimum, with this draw's candidate and bearing.
    const Matrix2Xd& img = predicted.reference ? ms : m;
    const Vector3d u = img.col(*predicted.point).homogeneous().normalized();
    const double g = (predicted.reference ? best->n : Vector3d(best->R * best->n)).dot(u);
    sum += g;
    sum2 += g * g;
    common::Vector6d e;
    e << best->t - p.truth.t, gibbs(best->R) - gibbs(p.truth.R);
    task2 += e.squaredNorm();
  }
  const double mean = sum / draws, sd = std::sqrt(sum2 / draws - mean * mean);
  EXPECT_NEAR(sd / sd_predicted, 1.0, 0.12) << sd << " vs " << sd_predicted;
  EXPECT_NEAR(std::sqrt(task2 / draws) / task_predicted, 1.0, 0.2);
  // Without noise the margin is ±inf by its sign (the paper's exact rule).
  EXPECT_EQ(visibilityMargin(p.truth, p.m_star, p.m, 0.0, nullptr).z, std::numeric_limits<double>::infinity());
}

TEST(VisibilityEvidence, ASingleNoisyViolationDoesNotDecideButPersistentOnesDo) {
  FalseSolutionDetector test;  // threshold 5, drift 0.5
  int k = 0;
  for (; k < 10; ++k) EXPECT_EQ(test.add(k, 8.0, 3.0), FalseSolutionDetector::Event::none);
  // One iteration at which b violates by 3 standard deviations: the paper's rule would switch here.
  EXPECT_EQ(test.add(k++, 8.0, -3.0), FalseSolutionDetector::Event::none);
  FalseSolutionDetector paper({1e-12, 0.0, false});
  EXPECT_EQ(paper.add(0, 8.0, -3.0), FalseSolutionDetector::Event::decided);
  EXPECT_EQ(paper.believedTrue(), 0);
  for (; k < 20; ++k) EXPECT_EQ(test.add(k, 8.0, 2.0), FalseSolutionDetector::Event::none);
  EXPECT_FALSE(test.believedTrue());
  EXPECT_DOUBLE_EQ(test.evidenceB(), 0.0);  // the flip has been forgotten
  // Persistent violations two standard deviations deep: decided at the fourth (1.5 per iteration).
  for (int i = 0; i < 3; ++i) EXPECT_EQ(test.add(k++, 8.0, -2.0), FalseSolutionDetector::Event::none);
  EXPECT_EQ(test.add(k, 8.0, -2.0), FalseSolutionDetector::Event::decided);
  EXPECT_EQ(test.believedTrue(), 0);
  EXPECT_EQ(test.decisionIteration(), k);
  // Evidence against both: no decision.
  FalseSolutionDetector both;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(both.add(i, -6.0, -6.0), FalseSolutionDetector::Event::none);
  EXPECT_FALSE(both.believedTrue());
}

TEST(VisibilityEvidence, AWrongEarlyDecisionIsRevisedByLaterEvidence) {
  FalseSolutionDetector test;
  EXPECT_EQ(test.add(0, -6.0, 4.0), FalseSolutionDetector::Event::decided);  // a looks false: b believed true
  EXPECT_EQ(test.believedTrue(), 1);
  int k = 1, revised_at = -1;
  for (; k < 30 && revised_at < 0; ++k)
    if (test.add(k, 2.0, -2.5) == FalseSolutionDetector::Event::revised) revised_at = k;
  EXPECT_EQ(revised_at, 3);  // S_b: 2, 4, 6 >= 5, above S_a: 5.5, 3, 0.5, 0
  EXPECT_EQ(test.believedTrue(), 0);
  EXPECT_EQ(test.revisions(), 1);
  EXPECT_EQ(test.firstDecisionIteration(), 0);
  EXPECT_EQ(test.decisionIteration(), 3);
  FalseSolutionDetector stubborn({5.0, 0.5, false});
  stubborn.add(0, -6.0, 4.0);
  for (int i = 1; i < 30; ++i) EXPECT_EQ(stubborn.add(i, 2.0, -2.5), FalseSolutionDetector::Event::none);
  EXPECT_EQ(stubborn.believedTrue(), 1);
}

}  // namespace

namespace {

// A constructed start: the paper's set-up driven by the mean law, without noise, up to the iteration at which
// the false candidate is about to leave visibility (its margin within 0.3-2 standard deviations of 0.5 px
// of noise, the true one's far beyond). One noisy image there makes the paper's rule switch (it happens to
// pick the right candidate here, but on noise alone: the same flip with the roles exchanged would pick the
// wrong one for good); the sequential test does not decide on it, and forgets it when the images are exact
// again.
TEST(VisibilityEvidence, ASingleNoisyFlipNearTheCrossingDoesNotSwitchTheServo) {
  const Vector3d n = Vector3d::UnitZ();
  Matrix3d R = Eigen::AngleAxisd(36.0 * EIGEN_PI / 180, Vector3d(0.3, 0.2, 1.0).normalized()).toRotationMatrix();
  Vector3d t(0.15, -0.1, 0.25);
  const double sigma = 0.5 / 400;
  HomographyServoOptions o;
  o.detection.sigma = sigma;
  HomographyServo ours(o);
  o.detection.threshold = 1e-12;
  o.detection.drift = 0;
  o.detection.revise = false;
  HomographyServo paper(o);
  o.mode = Mode::mean;
  HomographyServo driver(o);  // moves the camera: the mean law, never switching
  Pair p = scene(R, t, n);
  bool constructed = false;
  for (int k = 0; k < 200 && !constructed; ++k) {
    p = scene(R, t, n);
    const ServoStep sd = driver.step(p.m_star, p.m);
    const ServoStep so = ours.step(p.m_star, p.m), sp = paper.step(p.m_star, p.m);
    ASSERT_TRUE(sd.ok() && so.ok() && sp.ok());
    ASSERT_FALSE(sp.believed_true) << k;  // exact images, both visible: no decision yet
    const double z_lo = std::min(sd.margin_a.z, sd.margin_b.z), z_hi = std::max(sd.margin_a.z, sd.margin_b.z);
    constructed = z_lo > 0.3 && z_lo < 2.0 && z_hi > 6.0;
    // The camera moves by the mean law's twist for 0.1 s (X = R X* + t in the camera frame: a twist (v, w)
    // gives dR = -[w]x R dt, dt = -(v + w x t) dt).
    const Vector3d v = sd.v.head<3>() * 0.1, w = sd.v.tail<3>() * 0.1;
    const Matrix3d dR = Eigen::AngleAxisd(w.norm(), w.norm() > 0 ? Vector3d(w.normalized()) : Vector3d::UnitX())
                            .toRotationMatrix()
                            .transpose();
    if (!constructed) {
      t = dR * (t - v);
      R = dR * R;
    }
  }
  ASSERT_TRUE(constructed) << "the mean law never brought the false candidate near its border";
  // Search the noise draws for one at which the paper's rule decides (the reference image stays exact, so
  // the current one carries the noise of both: sqrt 2 sigma).
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, std::sqrt(2.0) * sigma);
  bool found = false;
  for (int draw = 0; draw < 2000 && !found; ++draw) {
    Matrix2Xd noisy = p.m;
    for (Eigen::Index j = 0; j < noisy.cols(); ++j) noisy.col(j) += Eigen::Vector2d(noise(rng), noise(rng));
    HomographyServo pp = paper, uu = ours;
    const ServoStep sp = pp.step(p.m_star, noisy);
    if (!sp.ok() || !sp.believed_true) continue;
    found = true;
    const ServoStep su = uu.step(p.m_star, noisy);
    ASSERT_TRUE(su.ok());
    EXPECT_FALSE(su.believed_true) << "one noisy image decided";
    EXPECT_GT(su.evidence_a + su.evidence_b, 0.0);  // the flip was seen, and weighed
    for (int k = 0; k < 5; ++k) {
      const ServoStep e = uu.step(p.m_star, p.m);
      EXPECT_FALSE(e.believed_true);
    }
    EXPECT_DOUBLE_EQ(uu.step(p.m_star, p.m).evidence_a + uu.step(p.m_star, p.m).evidence_b, 0.0);  // forgotten
  }
  EXPECT_TRUE(found) << "no draw flipped a candidate's visibility";
}

}  // namespace

namespace {

// The minimum over k constraints on the border drifts by E[min of k N(0, 1)]: against the exact values, and
// the CUSUM's mean time to a false alarm with k constraints on the border, with the correction, at least the
// single constraint's (about 900 iterations, Page 1954), where the uncorrected minimum alarms within tens.
TEST(VisibilityEvidence, TheMinimumOverConstraintsOnTheBorderKeepsTheSingleConstraintsFalseAlarmTime) {
  using uvs::homography::expectedMinimumOfNormals;
  EXPECT_EQ(expectedMinimumOfNormals(1), 0.0);
  EXPECT_NEAR(expectedMinimumOfNormals(2), -1.0 / std::sqrt(EIGEN_PI), 1e-6);  // closed form for k = 2
  EXPECT_NEAR(expectedMinimumOfNormals(3), -1.5 / std::sqrt(EIGEN_PI), 1e-6);  // and k = 3
  EXPECT_NEAR(expectedMinimumOfNormals(4), -1.029375, 1e-5);
  EXPECT_NEAR(expectedMinimumOfNormals(8), -1.423600, 1e-5);
  std::mt19937_64 rng(12);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto meanRunLength = [&](int k, bool corrected, int runs, int cap) {
    double total = 0;
    for (int r = 0; r < runs; ++r) {
      uvs::homography::CusumTest test;
      int t = 1;
      for (; t < cap; ++t) {
        double z = std::numeric_limits<double>::infinity();
        for (int j = 0; j < k; ++j) z = std::min(z, n01(rng));
        if (test.add(corrected ? z - expectedMinimumOfNormals(k) : z)) break;
      }
      total += t;
    }
    return total / runs;
  };
  const double single = meanRunLength(1, false, 300, 20000);
  RecordProperty("one constraint: mean iterations to a false alarm", std::to_string(single));
  EXPECT_GT(single, 600.0);
  for (int k : {2, 4, 8}) {
    const double raw = meanRunLength(k, false, 300, 20000), fixed = meanRunLength(k, true, 300, 20000);
    RecordProperty("k = " + std::to_string(k) + ": uncorrected / corrected", std::to_string(raw) + " / " + std::to_string(fixed));
    EXPECT_LT(raw, 60.0) << k;                // the minimum's drift alarms quickly ...
    EXPECT_GE(fixed, 0.9 * single) << k;      // ... the corrected statistic keeps the single constraint's time
  }
}

}  // namespace

namespace {

// A grazing view, from images: the plane n ᵀ X* = 1 of the true candidate with 1, 2 or 4 of its points on
// its vanishing line (n ᵀ m̄* = 0, the limit of points ever farther along it), where both of the point's
// constraints (reference n ᵀ m̂* and current (R n)ᵀ m̂ = (1 + nᵀRᵀt) n ᵀ m̄* / |.|) are exactly on the
// border: 2, 4 or 8 constraints with g = 0, the others far inside. Every iteration draws new noisy images
// (0.5 px in both), estimates H (DLT), decomposes, takes the candidate nearest the truth and its margin, as
// the servo does; the CUSUM of z_corrected runs until it alarms. Its mean time to that false alarm is at
// least the documented single constraint's (about 900 iterations, Page 1954 with h = 5, k = 0.5), where the
// uncorrected minimum alarms sooner (measured: 575, 486, 198 iterations; corrected 2465, >= 2500, >= 2500,
// censored at 2500: the constraints share the candidate's noise, so their minimum drifts less than that of
// independent ones, -0.005, -0.08, -0.17 instead of -0.56, -1.03, -1.42, and the correction is conservative).
TEST(VisibilityEvidence, AGrazingViewFromImagesKeepsTheSingleConstraintsFalseAlarmTime) {
  const double sigma = 0.5 / 400;
  const Vector3d n = Vector3d(0.0, -0.8, 0.6);  // vanishing line y = 0.75
  const Matrix3d R = Eigen::AngleAxisd(0.15, Vector3d(0.2, 1.0, 0.1).normalized()).toRotationMatrix();
  const Vector3d t(0.25, 0.05, 0.1);
  const Solution truth{R, t, n};
  const Matrix3d H = R + t * n.transpose();
  for (const int on_border : {1, 2, 4}) {
    SCOPED_TRACE(on_border);
    Matrix2Xd m_star(2, 6 + on_border), m(2, 6 + on_border);
    for (int j = 0; j < 6; ++j)  // inside: a 3 x 2 grid at y = -0.35 and 0.3 (n ᵀ m̄* 0.88 and 0.36)
      m_star.col(j) = Eigen::Vector2d(-0.35 + 0.35 * (j % 3), j < 3 ? -0.35 : 0.3);
    for (int j = 0; j < on_border; ++j) m_star.col(6 + j) = Eigen::Vector2d(-0.3 + 0.2 * j, 0.75);
    for (Eigen::Index j = 0; j < m_star.cols(); ++j) m.col(j) = (H * m_star.col(j).homogeneous()).hnormalized();
    const Pair pair{truth, m_star, m};
    {
      const auto M = candidateInformation(truth, m_star);
      ASSERT_TRUE(M);
      const auto covariance = candidateCovariance(*M, sigma);
      ASSERT_TRUE(covariance);
      const Matrix8d cov = *covariance;
      const VisibilityMargin exact = visibilityMargin(truth, m_star, m, sigma, &cov);
      EXPECT_NEAR(exact.z, 0.0, 1e-6);
      EXPECT_EQ(exact.near_border, 2 * on_border);
    }
    std::mt19937_64 rng(static_cast<std::uint64_t>(40 + on_border));
    std::normal_distribution<double> noise(0.0, sigma);
    const int runs = 12, cap = 2500;
    double corrected_total = 0, raw_total = 0, z_sum = 0, z2_sum = 0;
    long draws = 0;
    for (int r = 0; r < runs; ++r) {
      CusumTest corrected, raw;
      int t_corrected = 0, t_raw = 0;
      for (int k = 1; k <= cap && (t_corrected == 0 || t_raw == 0); ++k) {
        const Draw dr = noisyDraw(pair, rng, noise);
        ASSERT_TRUE(dr.ok);
        const auto M = candidateInformation(dr.nearest, dr.m_star);
        ASSERT_TRUE(M);
        const auto covariance = candidateCovariance(*M, sigma);
        ASSERT_TRUE(covariance);
        const Matrix8d cov = *covariance;
        const VisibilityMargin v = visibilityMargin(dr.nearest, dr.m_star, dr.m, sigma, &cov);
        z_sum += v.z;
        z2_sum += v.z * v.z;
        ++draws;
        if (t_corrected == 0 && corrected.add(v.z_corrected)) t_corrected = k;
        if (t_raw == 0 && raw.add(v.z)) t_raw = k;
      }
      corrected_total += t_corrected == 0 ? cap : t_corrected;  // censored at the cap: a lower bound
      raw_total += t_raw == 0 ? cap : t_raw;
    }
    const double corrected_mean = corrected_total / runs, raw_mean = raw_total / runs;
    const double z_mean = z_sum / draws, z_sd = std::sqrt(z2_sum / draws - z_mean * z_mean);
    RecordProperty("on the border " + std::to_string(2 * on_border) + ": mean z, sd z, uncorrected, corrected",
                   std::to_string(z_mean) + ", " + std::to_string(z_sd) + ", " + std::to_string(raw_mean) + ", " +
                       std::to_string(corrected_mean));
    EXPECT_NEAR(z_sd, 1.0, 0.1);  // the margin's standard deviation is right where it matters, on the border
    EXPECT_GE(corrected_mean, 900.0);
  }
}

}  // namespace
