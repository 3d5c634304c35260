// uvs::servo::IbvsLaw: equality with vpServo's law, feed-forward tracking of a moving
// target, rank deficiency, speed limits, option checks.
#include "uvs/servo/IbvsLaw.h"

#include <Eigen/SVD>
#include <gtest/gtest.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/visual_features/vpGenericFeature.h>
#include <visp3/vs/vpServo.h>

#include <random>
#include <vector>

#include "uvs/camera/UnifiedCamera.h"
#include "uvs/servo/FeaturePointUnified.h"

namespace {

using namespace uvs;

using uvs::servo::IbvsLaw;
using uvs::servo::IbvsLawOptions;
using uvs::camera::UnifiedCamera;
using uvs::common::Vector6d;
using MatrixX6 = Eigen::Matrix<double, Eigen::Dynamic, 6>;

Eigen::Vector3d transform(const vpHomogeneousMatrix& aMb, const Eigen::Vector3d& b_X) {
  const vpColVector X = aMb * vpColVector({b_X.x(), b_X.y(), b_X.z(), 1.0});
  return {X[0], X[1], X[2]};
}

const std::vector<Eigen::Vector3d> kPoints = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0},
                                              {-0.1, 0.1, 0},  {0, 0, -0.08},  {0.05, -0.02, 0.05}};

// Features and interaction matrix of the points seen from wMc.
void measure(const camera::UnifiedCamera& cam, const vpHomogeneousMatrix& wMc, Eigen::VectorXd& s, MatrixX6& L) {
  const int n = static_cast<int>(kPoints.size());
  s.resize(2 * n);
  L.resize(2 * n, 6);
  const vpHomogeneousMatrix cMw = wMc.inverse();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d X = transform(cMw, kPoints[static_cast<std::size_t>(i)]);
    Eigen::Vector2d m;
    ASSERT_TRUE(cam.projectNormalized(X, m));
    camera::UnifiedCamera::Matrix26 Li;
    ASSERT_TRUE(cam.interactionMatrix(m, X.norm(), Li));
    s.segment<2>(2 * i) = m;
    L.middleRows<2>(2 * i) = Li;
  }
}

TEST(IbvsLaw, EqualsVpServoAndItsFeedForwardHelper) {
  const camera::UnifiedCamera cam(400, 400, 400, 300, 1.0, 800, 600);
  const int n = static_cast<int>(kPoints.size());
  std::vector<uvs::servo::FeaturePointUnified> s(kPoints.size(), uvs::servo::FeaturePointUnified(1.0)),
      sd(kPoints.size(), uvs::servo::FeaturePointUnified(1.0));
  const vpHomogeneousMatrix wMc(0.1, 0.05, -0.6, 0.2, -0.3, 0.4), wMcd(0, 0, -0.5, 0, 0, 0);
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT, vpServo::PSEUDO_INVERSE);
  task.setLambda(0.7);
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(s[i].buildFrom(cam, transform(wMc.inverse(), kPoints[i])));
    ASSERT_TRUE(sd[i].buildFrom(cam, transform(wMcd.inverse(), kPoints[i])));
    task.addFeature(s[i], sd[i]);
  }
  const vpColVector v_visp = task.computeControlLaw();

  Eigen::VectorXd sv, sdv;
  MatrixX6 L, Ld;
  measure(cam, wMc, sv, L);
  measure(cam, wMcd, sdv, Ld);
  servo::IbvsLawOptions options;
  options.lambda = 0.7;
  const servo::IbvsLaw law(options);
  common::Vector6d v;
  const auto status = law.compute(L, sv - sdv, nullptr, v);
  EXPECT_TRUE(status.fullRank());
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(v(k), v_visp[static_cast<unsigned>(k)], 1e-10);

  Eigen::VectorXd sdot = Eigen::VectorXd::LinSpaced(2 * n, -0.3, 0.5);
  vpColVector sdot_visp(static_cast<unsigned>(2 * n));
  for (int k = 0; k < 2 * n; ++k) sdot_visp[static_cast<unsigned>(k)] = sdot(k);
  const vpColVector v_ff = v_visp + uvs::servo::feedForwardTerm(task, sdot_visp);
  law.compute(L, sv - sdv, &sdot, v);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(v(k), v_ff[static_cast<unsigned>(k)], 1e-10);
  EXPECT_THROW(uvs::servo::feedForwardTerm(task, vpColVector(3)), std::invalid_argument);
}

// Tracks a target moving with a constant twist; returns the RMS error (normalised
// units) over the last second.
double trackingError(bool feed_forward) {
  const camera::UnifiedCamera cam(400, 400, 400, 300, 1.0, 800, 600);
  servo::IbvsLawOptions options;
  options.lambda = 2.0;
  const servo::IbvsLaw law(options);
  const double dt = 0.01, T = 6.0;
  vpColVector twist_d({0.05, -0.03, 0.02, 0.1, 0.15, -0.2});  // desired camera's twist (its own frame)
  const vpHomogeneousMatrix wMcd0(0, 0, -0.5, 0, 0, 0);
  vpHomogeneousMatrix wMc(0.03, -0.02, -0.55, 0.05, -0.05, 0.1);
  auto desired = [&](double t, Eigen::VectorXd& s, MatrixX6& L) {
    measure(cam, wMcd0 * vpExponentialMap::direct(twist_d, t), s, L);
  };
  Eigen::VectorXd s, sd, sd_p, sd_m;
  MatrixX6 L, Ld;
  double sum = 0.0;
  int count = 0;
  for (double t = 0.0; t < T; t += dt) {
    measure(cam, wMc, s, L);
    desired(t, sd, Ld);
    const double h = 1e-5;  // ds*/dt by central differences, independent of L
    desired(t + h, sd_p, Ld);
    desired(t - h, sd_m, Ld);
    const Eigen::VectorXd sdot = (sd_p - sd_m) / (2 * h);
    common::Vector6d v;
    law.compute(L, s - sd, feed_forward ? &sdot : nullptr, v);
    if (t > T - 1.0) {
      sum += (s - sd).squaredNorm();
      ++count;
    }
    vpColVector vv(6);
    for (unsigned k = 0; k < 6; ++k) vv[k] = v(k);
    wMc = wMc * vpExponentialMap::direct(vv, dt);
  }
  return std::sqrt(sum / count);
}

TEST(IbvsLaw, FeedForwardRemovesTheTrackingLag) {
  const double with = trackingError(true), without = trackingError(false);
  // Without feed-forward the lag is |ds*/dt|/lambda; with it only the O(dt) discretisation error remains.
  EXPECT_GT(without, 1e-2);
  EXPECT_LT(with, 0.05 * without);
}

TEST(IbvsLaw, RankDeficientMatrixGivesAFiniteMinimumNormTwist) {
  const camera::UnifiedCamera cam(400, 400, 400, 300, 1.0, 800, 600);
  Eigen::VectorXd s;
  MatrixX6 L;
  measure(cam, vpHomogeneousMatrix(0, 0, -0.5, 0, 0, 0), s, L);
  const MatrixX6 L2 = L.topRows(4);  // two points: rank 4
  const Eigen::VectorXd e = Eigen::VectorXd::Constant(4, 0.1);
  const servo::IbvsLaw law;
  common::Vector6d v;
  const auto status = law.compute(L2, e, nullptr, v);
  EXPECT_EQ(status.rank, 4);
  EXPECT_FALSE(status.fullRank());
  EXPECT_TRUE(v.allFinite());
  // Minimum-norm least squares: equals the SVD pseudo-inverse solution.
  const common::Vector6d expected = -0.5 * L2.jacobiSvd(Eigen::ComputeFullU | Eigen::ComputeFullV).solve(e);
  EXPECT_LT((v - expected).norm(), 1e-9 * expected.norm());
  // Damping shrinks the twist.
  servo::IbvsLawOptions damped;
  damped.damping = 0.5;
  common::Vector6d vd;
  servo::IbvsLaw(damped).compute(L2, e, nullptr, vd);
  EXPECT_LT(vd.norm(), v.norm());
}

TEST(IbvsLaw, SpeedLimitsScaleTheWholeTwist) {
  const camera::UnifiedCamera cam(400, 400, 400, 300, 1.0, 800, 600);
  Eigen::VectorXd s;
  MatrixX6 L;
  measure(cam, vpHomogeneousMatrix(0, 0, -0.5, 0, 0, 0), s, L);
  const Eigen::VectorXd e = Eigen::VectorXd::LinSpaced(L.rows(), -1.0, 1.0);
  common::Vector6d free_v, limited;
  servo::IbvsLaw().compute(L, e, nullptr, free_v);
  servo::IbvsLawOptions o;
  o.max_linear_speed = 0.1 * free_v.head<3>().norm();
  o.max_angular_speed = 10.0 * free_v.tail<3>().norm();
  const auto status = servo::IbvsLaw(o).compute(L, e, nullptr, limited);
  EXPECT_NEAR(limited.head<3>().norm(), o.max_linear_speed, 1e-12);
  EXPECT_NEAR(status.scale, 0.1, 1e-12);
  EXPECT_LT((limited - 0.1 * free_v).norm(), 1e-12);  // direction kept
}

TEST(IbvsLaw, InvalidOptionsThrowNamingTheField) {
  servo::IbvsLawOptions o;
  o.lambda = -1.0;
  try {
    servo::IbvsLaw law(o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'lambda'"), std::string::npos);
  }
  o = {};
  o.damping = NAN;
  EXPECT_THROW(servo::IbvsLaw{o}, std::invalid_argument);
  o = {};
  o.rank_tolerance = 1.5;
  EXPECT_THROW(servo::IbvsLaw{o}, std::invalid_argument);
}

}  // namespace
