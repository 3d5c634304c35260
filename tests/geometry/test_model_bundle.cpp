// The two-view bundle adjustment with a known object (refineTwoViewWithModel): exact without noise from a
// perturbed start, its 12 x 12 covariance against the spread of a Monte Carlo (NEES and each dof's variance),
// the relative pose's 5 x 5 summary against the same spread, the start from a free reconstruction, and, on a
// small plane, a pose far better determined than with free points.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <random>

#include "uvs/geometry/TwoViewBundleAdjustment.h"

namespace {

using namespace uvs::geometry;

Eigen::Matrix3d rot(double deg, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(deg * EIGEN_PI / 180, axis.normalized()).toRotationMatrix();
}

Eigen::Vector3d logOf(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// A 4 x 3 grid on a 0.12 x 0.08 m board (the model, z = 0 in its own frame) 0.45 m in front of a fisheye
// camera (xi = 0.9), turned 50 deg; the goal camera 0.25 m to the side, turned 30 deg towards it.
struct BoardScene {
  uvs::camera::UnifiedCamera cam{300, 300, 400, 300, 0.9, 800, 600};
  Eigen::Matrix3Xd model;
  Eigen::Matrix3d Ro, R;
  Eigen::Vector3d to, t;
  Eigen::Matrix2Xd p0, p1;
  explicit BoardScene(bool planar = true) {
    model.resize(3, 12);
    for (int i = 0; i < 12; ++i)
      model.col(i) = Eigen::Vector3d(-0.06 + 0.04 * (i % 4), -0.04 + 0.04 * (i / 4), planar ? 0.0 : 0.01 * ((i * 7) % 5 - 2));
    Ro = rot(50, Eigen::Vector3d(0.2, 1, 0)) * rot(180, Eigen::Vector3d::UnitX());  // the board faces camera 0
    to = Eigen::Vector3d(0.02, -0.01, 0.45);
    R = rot(-30, Eigen::Vector3d::UnitY());
    t = Eigen::Vector3d(0.25, 0.02, 0.05);
    p0.resize(2, 12);
    p1.resize(2, 12);
    for (int i = 0; i < 12; ++i) {
      const Eigen::Vector3d b = Ro * model.col(i) + to;
      Eigen::Vector2d q0, q1;
      EXPECT_TRUE(cam.project(b, q0) && cam.project(R.transpose() * (b - t), q1));
      p0.col(i) = q0;
      p1.col(i) = q1;
    }
  }
  Eigen::Matrix<double, 12, 1> errorOf(const ModelTwoViewResult& r) const {  // truth ⊟ estimate, tangent space
    Eigen::Matrix<double, 12, 1> e;
    e << logOf(Ro * r.Ro.transpose()), to - r.to, logOf(R * r.R.transpose()), t - r.t;
    return e;
  }
};

TEST(ModelBundle, RecoversBothPosesWithoutNoiseFromAPerturbedStart) {
  const BoardScene sc;
  const auto obs = bearingsFromPixels(sc.cam, sc.p0, sc.p1, 0.5);
  ASSERT_TRUE(obs) << obs.status().message;
  const ModelTwoViewResult r =
      refineTwoViewWithModel(*obs, sc.model, rot(4, Eigen::Vector3d(1, 2, 3)) * sc.Ro, sc.to + Eigen::Vector3d(0.01, 0, -0.02),
                             rot(3, Eigen::Vector3d(-1, 1, 0)) * sc.R, sc.t * 1.1);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_LT(sc.errorOf(r).norm(), 1e-8);
  EXPECT_LT(r.final_cost, 1e-14);
  EXPECT_GT(r.initial_cost, 1.0);
  EXPECT_EQ(r.residuals, 48);
  EXPECT_TRUE(r.covariance_ok);
  EXPECT_LT((r.pointsInView0(sc.model).col(5) - (sc.Ro * sc.model.col(5) + sc.to)).norm(), 1e-9);
}

// The start from a free reconstruction (units of |d|, any scale): the similarity returns both metric poses.
TEST(ModelBundle, StartsFromAFreeReconstructionAtItsOwnScale) {
  const BoardScene sc;
  const double s = 1.0 / sc.t.norm();
  const Eigen::Matrix3Xd points = ((sc.Ro * sc.model).colwise() + sc.to) * s;
  const auto pose = modelPoseFromReconstruction(sc.model, sc.t.normalized(), points);
  ASSERT_TRUE(pose) << pose.status().message;
  EXPECT_LT(logOf(pose->Ro * sc.Ro.transpose()).norm(), 1e-9);
  EXPECT_LT((pose->to - sc.to).norm(), 1e-9);
  EXPECT_LT((pose->t - sc.t).norm(), 1e-9);
  // Points on a line do not fix the object's rotation.
  Eigen::Matrix3Xd line = sc.model;
  line.row(1).setZero();
  line.row(2).setZero();
  const auto degenerate = modelPoseFromReconstruction(line, sc.t.normalized(), points);
  EXPECT_FALSE(degenerate);
  EXPECT_EQ(degenerate.status().code, uvs::common::StatusCode::degenerate);
}

// Gaussian noise of 0.7 px, 400 trials from the truth: the NEES of the 12 dofs averages 12, each dof's
// sample variance is its predicted one within 25 %, and the 5-dof summary of the relative pose has NEES 5.
TEST(ModelBundle, CovarianceAgreesWithTheSpreadOfAMonteCarlo) {
  const BoardScene sc;
  const double sigma = 0.7;
  std::mt19937_64 g(31);
  std::normal_distribution<double> noise(0.0, sigma);
  double nees = 0, nees5 = 0;
  Eigen::Matrix<double, 12, 1> var = Eigen::Matrix<double, 12, 1>::Zero();
  Eigen::Matrix<double, 12, 12> predicted = Eigen::Matrix<double, 12, 12>::Zero();
  int runs = 0;
  for (int k = 0; k < 400; ++k) {
    Eigen::Matrix2Xd p0 = sc.p0, p1 = sc.p1;
    for (Eigen::Index i = 0; i < p0.size(); ++i) p0.data()[i] += noise(g), p1.data()[i] += noise(g);
    const auto obs = bearingsFromPixels(sc.cam, p0, p1, sigma);
    ASSERT_TRUE(obs) << obs.status().message;
    const ModelTwoViewResult r = refineTwoViewWithModel(*obs, sc.model, sc.Ro, sc.to, sc.R, sc.t);
    if (!r.ok() || !r.covariance_ok) continue;
    const Eigen::Matrix<double, 12, 1> e = sc.errorOf(r);
    nees += e.dot(r.covariance.ldlt().solve(e));
    var += e.cwiseAbs2();
    predicted += r.covariance;
    // The relative pose as the free adjustment states it: (δθ, δd), d_true ≈ normalise(d + B δd).
    const Eigen::Vector3d d = r.t.normalized(), d_true = sc.t.normalized();
    Eigen::Matrix<double, 5, 1> e5;
    e5 << e.segment<3>(6), uvs::common::tangentBasis(d).transpose() * d_true / d.dot(d_true);
    nees5 += e5.dot(r.relativePoseCovariance().ldlt().solve(e5));
    ++runs;
  }
  ASSERT_GT(runs, 395);
  nees /= runs;
  nees5 /= runs;
  var /= runs;
  predicted /= runs;
  RecordProperty("mean NEES of the 12 dofs (12 expected), of the relative pose (5)",
                 std::to_string(nees) + ", " + std::to_string(nees5));
  EXPECT_GT(nees, 12 * 0.85);
  EXPECT_LT(nees, 12 * 1.15);
  EXPECT_GT(nees5, 5 * 0.8);
  EXPECT_LT(nees5, 5 * 1.2);
  for (int j = 0; j < 12; ++j) {
    EXPECT_GT(var(j), 0.75 * predicted(j, j)) << "dof " << j;
    EXPECT_LT(var(j), 1.25 * predicted(j, j)) << "dof " << j;
  }
}

// What the model is for: on this small board the free points leave the relative rotation loose; the
// model's rotation sigma is several times smaller on the same bearings.
TEST(ModelBundle, TheModelDeterminesTheRelativePoseFarBetterThanFreePoints) {
  const BoardScene sc;
  const auto obs = bearingsFromPixels(sc.cam, sc.p0, sc.p1, 1.0);
  ASSERT_TRUE(obs);
  const ModelTwoViewResult m = refineTwoViewWithModel(*obs, sc.model, sc.Ro, sc.to, sc.R, sc.t);
  const Eigen::Matrix3Xd b = ((sc.Ro * sc.model).colwise() + sc.to) / sc.t.norm();
  const TwoViewBundleResult f = refineTwoView(*obs, sc.R, sc.t.normalized(), b);
  ASSERT_TRUE(m.ok() && m.covariance_ok && f.ok() && f.covariance_ok);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m.relativePoseCovariance().topLeftCorner<3, 3>());
  const double model_sigma = std::sqrt(eig.eigenvalues()(2));
  RecordProperty("relative rotation sigma, free points and model (deg)",
                 std::to_string(f.rotationSigma() * 180 / EIGEN_PI) + ", " + std::to_string(model_sigma * 180 / EIGEN_PI));
  EXPECT_LT(model_sigma, 0.5 * f.rotationSigma());
}

TEST(ModelBundle, BadInputIsRejected) {
  const BoardScene sc;
  const auto obs = bearingsFromPixels(sc.cam, sc.p0, sc.p1, 0.5);
  ASSERT_TRUE(obs);
  EXPECT_THROW(refineTwoViewWithModel(*obs, sc.model.leftCols(11), sc.Ro, sc.to, sc.R, sc.t), std::invalid_argument);
  // Three points do not determine two poses: said so, not a silent fit.
  const auto three = bearingsFromPixels(sc.cam, sc.p0.leftCols(3), sc.p1.leftCols(3), 0.5);
  ASSERT_TRUE(three);
  const ModelTwoViewResult r = refineTwoViewWithModel(*three, sc.model.leftCols(3), sc.Ro, sc.to, sc.R, sc.t);
  EXPECT_EQ(r.status.code, uvs::common::StatusCode::invalid_input);
}

}  // namespace

namespace {

// The two-view bundle adjustments on cameras of other models: the TUM VI fisheye in Kannala-Brandt and in
// the Double Sphere, the board seen from the same two poses; the
// bearings lifted by each model (its analytic Jacobian in the weights): exact without noise, and the
// model adjustment's NEES near 12 under noise.
TEST(ModelBundle, WorksOnKannalaBrandtAndDoubleSphereCameras) {
  using uvs::camera::CentralCamera;
  const uvs::camera::KannalaBrandtCamera kb(190.97847715128717, 190.9733070521226, 254.93170605935475,
                                            256.8974428996504,
                                            Eigen::Vector4d(0.0034823894022493434, 0.0007150348452162257,
                                                            -0.0020532361418706202, 0.00020293673591811182),
                                            512, 512);
  const uvs::camera::DoubleSphereCamera ds(158.28600034966977, 158.2743455478755, 254.96116578191653,
                                           256.8894218032305, -0.17213086034353243, 0.5931177593944744, 512, 512);
  const BoardScene sc;  // its geometry; the pixels are the other cameras'
  for (const CentralCamera* cam : {static_cast<const CentralCamera*>(&kb), static_cast<const CentralCamera*>(&ds)}) {
    Eigen::Matrix2Xd p0(2, 12), p1(2, 12);
    for (int i = 0; i < 12; ++i) {
      const Eigen::Vector3d b = sc.Ro * sc.model.col(i) + sc.to;
      Eigen::Vector2d a, c;
      ASSERT_TRUE(cam->project(b, a) && cam->project(sc.R.transpose() * (b - sc.t), c));
      p0.col(i) = a;
      p1.col(i) = c;
    }
    const auto obs = bearingsFromPixels(*cam, p0, p1, 0.5);
    ASSERT_TRUE(obs) << obs.status().message;
    const ModelTwoViewResult exact = refineTwoViewWithModel(*obs, sc.model, rot(3, Eigen::Vector3d(1, 0, 1)) * sc.Ro,
                                                            sc.to * 1.05, sc.R, sc.t * 0.95);
    ASSERT_TRUE(exact.ok()) << cam->model() << ": " << exact.status.message;
    EXPECT_LT(sc.errorOf(exact).norm(), 1e-8) << cam->model();
    std::mt19937_64 g(41);
    std::normal_distribution<double> noise(0.0, 0.5);
    double nees = 0;
    int runs = 0;
    for (int k = 0; k < 200; ++k) {
      Eigen::Matrix2Xd q0 = p0, q1 = p1;
      for (Eigen::Index i = 0; i < q0.size(); ++i) q0.data()[i] += noise(g), q1.data()[i] += noise(g);
      const auto o = bearingsFromPixels(*cam, q0, q1, 0.5);
      ASSERT_TRUE(o);
      const ModelTwoViewResult r = refineTwoViewWithModel(*o, sc.model, sc.Ro, sc.to, sc.R, sc.t);
      if (!r.ok() || !r.covariance_ok) continue;
      const Eigen::Matrix<double, 12, 1> e = sc.errorOf(r);
      nees += e.dot(r.covariance.ldlt().solve(e));
      ++runs;
    }
    ASSERT_GT(runs, 195);
    nees /= runs;
    RecordProperty(cam->model() + ": mean NEES of the 12 dofs (12 expected)", std::to_string(nees));
    EXPECT_GT(nees, 12 * 0.8) << cam->model();
    EXPECT_LT(nees, 12 * 1.25) << cam->model();
  }
}

}  // namespace
