// The pinhole part estimated with the two-view geometry under its prior: the linearisation against the bundle
// adjustment's own cost and covariance, the residuals' intrinsics Jacobian against finite differences of a
// re-lift, the images' information recovering the intrinsics they determine, and a posterior covariance that
// agrees with the spread of a Monte Carlo with the prior's mean drawn from the prior (NEES).
#include "uvs/geometry/TwoViewCalibration.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include <cmath>
#include <random>

#include "FisheyeTwoViewScene.h"

namespace {

using namespace uvs;
using namespace uvs::geometry;
using Scene = uvs::testing::FisheyeTwoViewScene;

constexpr double kSigmaPx = 0.5;

Eigen::Matrix2Xd noisy(const Eigen::Matrix2Xd& p, std::mt19937_64& g, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  Eigen::Matrix2Xd q = p;
  for (Eigen::Index i = 0; i < q.size(); ++i) q(i) += n(g);
  return q;
}

Eigen::Vector4d intrinsicsOf(const camera::CentralCamera& c) { return {c.fx(), c.fy(), c.cx(), c.cy()}; }

TwoViewBundleResult bundleAt(const camera::CentralCamera& cam, const Scene& sc, const Eigen::Matrix2Xd& p0,
                             const Eigen::Matrix2Xd& p1) {
  const auto obs = bearingsFromPixels(cam, p0, p1, kSigmaPx);
  EXPECT_TRUE(obs);
  return refineTwoView(*obs, sc.R, sc.d, sc.b);
}

// A calibration 3 % and 5 px off the truth (K̃ of eq. 33: 412, 390, 405, 302) with wide sigmas (10 %, 20 px):
// where precise images determine the intrinsics, they pull them from it.
IntrinsicsPrior wideOffPrior() {
  IntrinsicsPrior prior;
  prior.mean << 412, 390, 405, 302;
  prior.sigma << 0.1 * 412, 0.1 * 390, 20, 20;
  return prior;
}

TEST(TwoViewCalibration, TheLinearisationIsTheBundleAdjustmentsCostAndCovariance) {
  const Scene sc;
  std::mt19937_64 g(3);
  const Eigen::Matrix2Xd p0 = noisy(sc.p0, g, kSigmaPx), p1 = noisy(sc.p1, g, kSigmaPx);
  const auto obs = bearingsFromPixels(sc.cam, p0, p1, kSigmaPx);
  ASSERT_TRUE(obs);
  const TwoViewBundleResult ba = refineTwoView(*obs, sc.R, sc.d, sc.b);
  ASSERT_TRUE(ba.ok() && ba.covariance_ok);
  const TwoViewLinearisation lin = lineariseTwoView(*obs, ba.R, ba.d, ba.points);
  ASSERT_EQ(lin.r.size(), 4 * sc.b.cols());
  ASSERT_EQ(lin.J.cols(), 5 + 3 * sc.b.cols());
  EXPECT_NEAR(0.5 * lin.r.squaredNorm(), ba.final_cost, 1e-9 * (1 + ba.final_cost));
  // A minimum: the Gauss-Newton step from it is a tiny fraction of a sigma.
  const Eigen::MatrixXd H = lin.J.transpose() * lin.J;
  const Eigen::VectorXd grad = lin.J.transpose() * lin.r;
  EXPECT_LT(grad.dot(H.ldlt().solve(grad)), 1e-4);
  const Eigen::MatrixXd cov = H.inverse().topLeftCorner(5, 5);
  EXPECT_LT((cov - ba.covariance).norm(), 1e-9 + 1e-6 * ba.covariance.norm());
}

TEST(TwoViewCalibration, TheResidualsIntrinsicsJacobianMatchesFiniteDifferencesOfARelift) {
  const Scene sc;
  const Eigen::MatrixXd Jq = intrinsicsResidualJacobian(sc.cam, sc.p0, sc.p1, kSigmaPx);
  const Eigen::Vector4d q = intrinsicsOf(sc.cam);
  for (int j = 0; j < 4; ++j) {
    const double h = j < 2 ? 1e-3 * q(j) : 0.1;
    Eigen::VectorXd r[2];
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector4d qs = q;
      qs(j) += side == 0 ? h : -h;
      const auto cam = sc.cam.withIntrinsics({qs(0), qs(1), qs(2), qs(3)});
      // The weights held at the true intrinsics', as Gauss-Newton holds them.
      const auto lifted = bearingsFromPixels(*cam, sc.p0, sc.p1, kSigmaPx);
      const auto held = bearingsFromPixels(sc.cam, sc.p0, sc.p1, kSigmaPx);
      ASSERT_TRUE(lifted && held);
      BearingObservations obs = *lifted;
      obs.W0 = held->W0;
      obs.W1 = held->W1;
      r[side] = lineariseTwoView(obs, sc.R, sc.d, sc.b).r;
    }
    const Eigen::VectorXd fd = (r[0] - r[1]) / (2 * h);
    EXPECT_LT((fd - Jq.col(j)).norm(), 1e-4 * Jq.col(j).norm()) << "intrinsic " << j;
  }
}

// Noise-free images weighted as precise (0.005 px), a prior far off (the paper's K̃ against K, eq. 32-33) and
// broad: two views of the scene determine all four intrinsics, and the estimate moves to the truth; its
// posterior is no wider than the prior. (At 0.5 px the same images say almost nothing about them: the prior
// carries the calibration, TwoViewCalibration.h.)
TEST(TwoViewCalibration, PreciseImagesPullTheIntrinsicsToTheTruth) {
  const Scene sc;
  const IntrinsicsPrior prior = wideOffPrior();
  const double sigma = 0.005;
  const auto lifted = bearingsFromPixels(sc.cam, sc.p0, sc.p1, sigma);
  ASSERT_TRUE(lifted);
  const TwoViewCalibration c =
      calibrateTwoView(sc.cam, sc.p0, sc.p1, sigma, prior, refineTwoView(*lifted, sc.R, sc.d, sc.b));
  ASSERT_TRUE(c.ok()) << c.status.message;
  EXPECT_GE(c.iterations, 1);
  const Eigen::Vector4d truth = intrinsicsOf(sc.cam);
  const Eigen::Vector4d before = prior.mean - truth, after = c.intrinsics - truth;
  EXPECT_LT(after.norm(), 0.05 * before.norm()) << c.intrinsics.transpose();
  EXPECT_LT(after.dot(c.data_information * after), 0.01 * before.dot(c.data_information * before));
  for (int j = 0; j < 4; ++j) EXPECT_LE(c.covariance(j, j), prior.sigma(j) * prior.sigma(j) * (1 + 1e-9));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(c.data_information);
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-6 * eig.eigenvalues().maxCoeff());  // an information: PSD
  EXPECT_TRUE(c.bundle.ok() && c.bundle.covariance_ok);
  EXPECT_NEAR(c.priorMahalanobis2(), (c.intrinsics - prior.mean).cwiseQuotient(prior.sigma).squaredNorm(), 1e-9);
}

// A point far beyond the others (10^5 and 10^7 baselines away: a background point, or one the bundle
// adjustment pushed out for want of parallax, as drawn set-ups do) squares to a J_xᵀ J_x singular to machine
// precision. The estimate is still made (it was refused as "not determined" in 7.5 % of a study's trials),
// pulls the intrinsics to the truth as the other points allow, and its reduced information equals
// J_qᵀ (I − Π) J_q with Π from a QR of the whole J_x at the same solution (an independent computation).
TEST(TwoViewCalibration, APointWithoutParallaxDoesNotStopTheEstimate) {
  for (double far : {1e5, 1e7}) {
    Scene sc;
    const Eigen::Vector3d X = far * sc.b.col(0);
    Eigen::Vector2d q0, q1;
    ASSERT_TRUE(sc.cam.project(X, q0) && sc.cam.project(sc.R.transpose() * (X - sc.d), q1));
    sc.b.col(0) = X;
    sc.p0.col(0) = q0;
    sc.p1.col(0) = q1;
    const IntrinsicsPrior prior = wideOffPrior();
    const double sigma = 0.005;
    const auto lifted = bearingsFromPixels(sc.cam, sc.p0, sc.p1, sigma);
    ASSERT_TRUE(lifted);
    TwoViewBundleOptions quiet;
    quiet.compute_covariance = false;
    const TwoViewBundleResult start = refineTwoView(*lifted, sc.R, sc.d, sc.b, quiet);
    ASSERT_TRUE(start.ok()) << start.status.message;
    TwoViewCalibrationOptions options;
    options.bundle.compute_covariance = false;
    const TwoViewCalibration c = calibrateTwoView(sc.cam, sc.p0, sc.p1, sigma, prior, start, options);
    ASSERT_TRUE(c.ok()) << far << ": " << c.status.message;
    const Eigen::Vector4d truth = intrinsicsOf(sc.cam);
    EXPECT_LT((c.intrinsics - truth).norm(), 0.05 * (prior.mean - truth).norm()) << far << ": " << c.intrinsics.transpose();
    const auto cam = sc.cam.withIntrinsics({c.intrinsics(0), c.intrinsics(1), c.intrinsics(2), c.intrinsics(3)});
    const Eigen::MatrixXd Jq = intrinsicsResidualJacobian(*cam, sc.p0, sc.p1, sigma);
    const TwoViewLinearisation lin = lineariseTwoView(c.bearings, c.bundle.R, c.bundle.d, c.bundle.points);
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(lin.J);
    Eigen::MatrixXd rest = qr.householderQ().adjoint() * Jq;
    rest.topRows(lin.J.cols()).setZero();
    const Eigen::Matrix4d reference = rest.transpose() * rest;
    EXPECT_LT((c.data_information - reference).norm(), 1e-6 * reference.norm()) << far << ":\n" << c.data_information
                                                                                 << "\n" << reference;
  }
}

TEST(TwoViewCalibration, AZeroSigmaHoldsItsIntrinsic) {
  const Scene sc;
  IntrinsicsPrior prior = IntrinsicsPrior::of(sc.cam, 0.03, 0.0);
  prior.mean(0) = 412;
  const TwoViewCalibration c = calibrateTwoView(sc.cam, sc.p0, sc.p1, kSigmaPx, prior, bundleAt(sc.cam, sc, sc.p0, sc.p1));
  ASSERT_TRUE(c.ok()) << c.status.message;
  EXPECT_EQ(c.intrinsics(2), sc.cam.cx());
  EXPECT_EQ(c.intrinsics(3), sc.cam.cy());
  EXPECT_EQ(c.covariance.row(2).norm() + c.covariance.col(3).norm(), 0.0);
  EXPECT_LT(c.intrinsics(0), 412.0);  // towards the truth (400), by what the images and the prior weigh
  EXPECT_GT(c.intrinsics(0), 400.0 - 1.0);
}

TEST(TwoViewCalibration, BadInputIsRefusedNamingIt) {
  const Scene sc;
  IntrinsicsPrior prior = IntrinsicsPrior::of(sc.cam, 0.03, 5.0);
  prior.sigma(1) = -1;
  const TwoViewBundleResult ba = bundleAt(sc.cam, sc, sc.p0, sc.p1);
  try {
    calibrateTwoView(sc.cam, sc.p0, sc.p1, kSigmaPx, prior, ba);
    ADD_FAILURE() << "a negative sigma was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("IntrinsicsPrior::sigma"), std::string::npos) << e.what();
  }
  EXPECT_THROW(calibrateTwoView(sc.cam, sc.p0, sc.p1.leftCols(10), kSigmaPx, IntrinsicsPrior::of(sc.cam, 0.03, 5), ba),
               std::invalid_argument);
}

// The prior's mean drawn from the prior about the truth (a user's calibration is one draw of its own error),
// the pixels with Gaussian noise of 0.05 px (where the images weigh as much as the prior): the estimate's
// error under the posterior covariance is chi-square with 4 dofs on average (NEES), and the estimate is nearer
// the truth than the prior's mean.
TEST(TwoViewCalibration, ThePosteriorAgreesWithTheSpreadOfAMonteCarlo) {
  const Scene sc;
  std::mt19937_64 g(17);
  std::normal_distribution<double> n01(0.0, 1.0);
  const IntrinsicsPrior about = IntrinsicsPrior::of(sc.cam, 0.03, 5.0);
  const int trials = 200;
  double nees = 0, prior_error = 0, posterior_error = 0;
  int ok = 0;
  for (int t = 0; t < trials; ++t) {
    IntrinsicsPrior prior = about;
    for (int j = 0; j < 4; ++j) prior.mean(j) += about.sigma(j) * n01(g);
    const double sigma = 0.05;
    const Eigen::Matrix2Xd p0 = noisy(sc.p0, g, sigma), p1 = noisy(sc.p1, g, sigma);
    const auto cam = sc.cam.withIntrinsics({prior.mean(0), prior.mean(1), prior.mean(2), prior.mean(3)});
    const auto lifted = bearingsFromPixels(*cam, p0, p1, sigma);
    ASSERT_TRUE(lifted);
    const TwoViewCalibration c = calibrateTwoView(sc.cam, p0, p1, sigma, prior, refineTwoView(*lifted, sc.R, sc.d, sc.b));
    if (!c.ok()) continue;
    ++ok;
    const Eigen::Vector4d e = c.intrinsics - intrinsicsOf(sc.cam);
    nees += e.dot(c.covariance.ldlt().solve(e));
    prior_error += (prior.mean - intrinsicsOf(sc.cam)).cwiseQuotient(about.sigma).squaredNorm();
    posterior_error += e.cwiseQuotient(about.sigma).squaredNorm();
  }
  ASSERT_GE(ok, trials - 2);
  nees /= ok;
  // The mean of `ok` chi-square(4) draws: 4 with a standard deviation sqrt(8 / ok) = 0.2.
  EXPECT_NEAR(nees, 4.0, 0.7);
  EXPECT_LT(posterior_error, 0.8 * prior_error);
}

}  // namespace
