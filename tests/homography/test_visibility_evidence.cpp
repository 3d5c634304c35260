// The noise-aware false-solution test: the first-order covariance of a candidate against finite differences
// and a Monte Carlo of noisy images, the normalised margins, and the sequential decision (a single noisy
// violation does not decide; a wrong early decision is revised; the paper's rule is the limit).
#include "uvs/homography/VisibilityEvidence.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cmath>
#include <random>

#include "uvs/homography/HomographyServo.h"

namespace {

using namespace uvs;

using namespace uvs::homography;

struct Pair {
  Solution truth;
  Matrix2Xd m_star, m;
};

// Seven points on the plane n ᵀ X* = 1 of F*, seen from F* and from (R, t).
Pair scene(const Matrix3d& R, const Vector3d& t, const Vector3d& n) {
  Pair p{{R, t, n.normalized()}, Matrix2Xd(2, 7), Matrix2Xd(2, 7)};
  const Vector3d nn = n.normalized();
  const Vector3d e1 = nn.cross(Vector3d::UnitX()).normalized(), e2 = nn.cross(e1);
  for (int k = 0; k < 7; ++k) {
    const double a = 2 * EIGEN_PI * k / 7 + 0.3, r = 0.15 + 0.025 * (k % 3);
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

TEST(VisibilityEvidence, InformationMatchesFiniteDifferencesOfTheTransfer) {
  const Pair p = defaultPair();
  Matrix8d JtJ;
  ASSERT_TRUE(candidateInformation(p.truth, p.m_star, JtJ));
  // Any orthonormal tangent basis: the (omega, delta_t) block and the determinant do not depend on it.
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = p.truth.n.cross(Vector3d(0.2, 1, 0.3)).normalized();
  B.col(1) = p.truth.n.cross(B.col(0));
  Eigen::MatrixXd J(14, 8);
  const double h = 1e-6;
  for (int k = 0; k < 8; ++k) {
    Eigen::Matrix<double, 8, 1> d = Eigen::Matrix<double, 8, 1>::Zero();
    d(k) = h;
    J.col(k) = (transfer(p.truth, B, d, p.m_star) - transfer(p.truth, B, -d, p.m_star)) / (2 * h);
  }
  const Eigen::MatrixXd fd = J.transpose() * J;
  EXPECT_LT((JtJ.topLeftCorner<6, 6>() - fd.topLeftCorner(6, 6)).norm(), 1e-6 * fd.norm());
  EXPECT_NEAR(JtJ.determinant(), fd.determinant(), 1e-6 * std::abs(fd.determinant()));
}

TEST(VisibilityEvidence, MarginSpreadAndTaskSigmaAgreeWithAMonteCarloOfNoisyImages) {
  const Pair p = defaultPair();
  const double sigma = 0.5 / 400;  // 0.5 px at 400 px focal length, per coordinate, in both images
  Matrix8d JtJ, cov;
  ASSERT_TRUE(candidateInformation(p.truth, p.m_star, JtJ));
  ASSERT_TRUE(candidateCovariance(JtJ, sigma, cov));
  const VisibilityMargin predicted = visibilityMargin(p.truth, p.m_star, p.m, sigma, &cov);
  ASSERT_GE(predicted.point, 0);
  const double sd_predicted = predicted.g / predicted.z;
  const double task_predicted = taskSigma(JtJ, sigma);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, sigma);
  const int draws = 3000;
  double sum = 0, sum2 = 0, task2 = 0;
  for (int d = 0; d < draws; ++d) {
    Matrix2Xd ms = p.m_star, m = p.m;
    for (Eigen::Index j = 0; j < ms.cols(); ++j) {
      ms.col(j) += Eigen::Vector2d(noise(rng), noise(rng));
      m.col(j) += Eigen::Vector2d(noise(rng), noise(rng));
    }
    const auto H = estimateHomography(ms, m);
    ASSERT_TRUE(H.ok()) << H.status().message;
    const std::vector<Solution> all = decompose(normalise(*H));
    const Solution* best = &all.front();  // the candidate nearest the truth
    for (const Solution& c : all)
      if ((c.n - p.truth.n).norm() + (c.t - p.truth.t).norm() < (best->n - p.truth.n).norm() + (best->t - p.truth.t).norm())
        best = &c;
    // The same constraint as the prediction's minimum, with this draw's candidate and bearing.
    const Matrix2Xd& img = predicted.reference ? ms : m;
    const Vector3d u = img.col(predicted.point).homogeneous().normalized();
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
  FalseSolutionDetector paper(1e-12, 0.0, false);
  EXPECT_EQ(paper.add(0, 8.0, -3.0), FalseSolutionDetector::Event::decided);
  EXPECT_EQ(paper.believedTrue(), 0);
  for (; k < 20; ++k) EXPECT_EQ(test.add(k, 8.0, 2.0), FalseSolutionDetector::Event::none);
  EXPECT_EQ(test.believedTrue(), -1);
  EXPECT_DOUBLE_EQ(test.evidenceB(), 0.0);  // the flip has been forgotten
  // Persistent violations two standard deviations deep: decided at the fourth (1.5 per iteration).
  for (int i = 0; i < 3; ++i) EXPECT_EQ(test.add(k++, 8.0, -2.0), FalseSolutionDetector::Event::none);
  EXPECT_EQ(test.add(k, 8.0, -2.0), FalseSolutionDetector::Event::decided);
  EXPECT_EQ(test.believedTrue(), 0);
  EXPECT_EQ(test.decisionIteration(), k);
  // Evidence against both: no decision.
  FalseSolutionDetector both;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(both.add(i, -6.0, -6.0), FalseSolutionDetector::Event::none);
  EXPECT_EQ(both.believedTrue(), -1);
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
  FalseSolutionDetector stubborn(5.0, 0.5, false);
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
    ASSERT_EQ(sp.believed_true, -1) << k;  // exact images, both visible: no decision yet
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
    if (!sp.ok() || sp.believed_true < 0) continue;
    found = true;
    const ServoStep su = uu.step(p.m_star, noisy);
    ASSERT_TRUE(su.ok());
    EXPECT_EQ(su.believed_true, -1) << "one noisy image decided";
    EXPECT_GT(su.evidence_a + su.evidence_b, 0.0);  // the flip was seen, and weighed
    for (int k = 0; k < 5; ++k) {
      const ServoStep e = uu.step(p.m_star, p.m);
      EXPECT_EQ(e.believed_true, -1);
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
