// Projection and lifting of 1e5 points: uvs::camera::UnifiedCamera vs cv::omnidir; each model of the CentralCamera
// interface (through its virtual call) beside cv::fisheye (Kannala-Brandt) and cv::omnidir (Mei with radtan).
#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/ccalib/omnidir.hpp>

#include <random>
#include <vector>

#include "uvs/camera/CameraModels.h"
#include "uvs/camera/UnifiedCamera.h"

namespace {

constexpr int kPoints = 100000;
const uvs::camera::UnifiedCamera kCam(400, 400, 400, 300, 1.0, 800, 600);
const cv::Matx33d kK(400, 0, 400, 0, 400, 300, 0, 0, 1);

Eigen::Matrix3Xd cloud() {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> xy(-1.0, 1.0), z(0.2, 3.0);
  Eigen::Matrix3Xd X(3, kPoints);
  for (int i = 0; i < kPoints; ++i) X.col(i) << xy(rng), xy(rng), z(rng);
  return X;
}

void projectUvs(benchmark::State& state) {
  const Eigen::Matrix3Xd X = cloud();
  Eigen::Matrix2Xd p(2, kPoints);
  Eigen::Array<bool, 1, Eigen::Dynamic> valid(kPoints);
  for (auto _ : state) {
    kCam.projectBatch(X, p, valid);
    benchmark::DoNotOptimize(p.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

void projectUvsPerPoint(benchmark::State& state) {
  const Eigen::Matrix3Xd X = cloud();
  Eigen::Matrix2Xd p(2, kPoints);
  for (auto _ : state) {
    for (int i = 0; i < kPoints; ++i) {
      Eigen::Vector2d q(0.0, 0.0);
      kCam.project(X.col(i), q);
      p.col(i) = q;
    }
    benchmark::DoNotOptimize(p.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

void projectOmnidir(benchmark::State& state) {
  const Eigen::Matrix3Xd X = cloud();
  cv::Mat object(1, kPoints, CV_64FC3);
  for (int i = 0; i < kPoints; ++i) object.at<cv::Vec3d>(0, i) = cv::Vec3d(X(0, i), X(1, i), X(2, i));
  cv::Mat image;
  for (auto _ : state) {
    cv::omnidir::projectPoints(object, image, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), kK, 1.0, cv::Vec4d(0, 0, 0, 0));
    benchmark::DoNotOptimize(image.data);
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

Eigen::Matrix2Xd pixels() {
  Eigen::Matrix2Xd p(2, kPoints);
  Eigen::Array<bool, 1, Eigen::Dynamic> valid;
  kCam.projectBatch(cloud(), p, valid);
  return p;
}

void liftUvs(benchmark::State& state) {
  const Eigen::Matrix2Xd p = pixels();
  Eigen::Matrix3Xd s(3, kPoints);
  Eigen::Array<bool, 1, Eigen::Dynamic> valid(kPoints);
  for (auto _ : state) {
    kCam.liftBatch(p, s, valid);
    benchmark::DoNotOptimize(s.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

// Pixel to the perspective (virtual-plane) point: what omnidir::undistortPoints returns.
void virtualPlaneUvs(benchmark::State& state) {
  const Eigen::Matrix2Xd p = pixels();
  Eigen::Matrix2Xd m(2, kPoints);
  for (auto _ : state) {
    for (int i = 0; i < kPoints; ++i) {
      Eigen::Vector2d q(0.0, 0.0);
      kCam.normalizedToVirtualPlane(kCam.pixelToNormalized(p.col(i)), q);
      m.col(i) = q;
    }
    benchmark::DoNotOptimize(m.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

void virtualPlaneOmnidir(benchmark::State& state) {
  const Eigen::Matrix2Xd p = pixels();
  cv::Mat distorted(1, kPoints, CV_64FC2);
  for (int i = 0; i < kPoints; ++i) distorted.at<cv::Vec2d>(0, i) = cv::Vec2d(p(0, i), p(1, i));
  cv::Mat undistorted;
  const cv::Mat xi = (cv::Mat_<double>(1, 1) << 1.0);
  for (auto _ : state) {
    cv::omnidir::undistortPoints(distorted, undistorted, cv::Mat(kK), cv::Mat(cv::Vec4d(0, 0, 0, 0)), xi,
                                 cv::Mat::eye(3, 3, CV_64F));
    benchmark::DoNotOptimize(undistorted.data);
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

// The TUM VI fisheye (published calibrations) in each model, and a Mei camera with distortion.
const uvs::camera::KannalaBrandtCamera kKb(190.97847715128717, 190.9733070521226, 254.93170605935475, 256.8974428996504,
                                           Eigen::Vector4d(0.0034823894022493434, 0.0007150348452162257,
                                                           -0.0020532361418706202, 0.00020293673591811182),
                                           512, 512);
const uvs::camera::DoubleSphereCamera kDs(158.28600034966977, 158.2743455478755, 254.96116578191653, 256.8894218032305,
                                          -0.17213086034353243, 0.5931177593944744, 512, 512);
const uvs::camera::EnhancedUnifiedCamera kEucm(191.14799816648748, 191.13150946585135, 254.95857715233118,
                                               256.8815466235898, 0.6291060871161842, 1.0418067403139693, 512, 512);
const uvs::camera::UnifiedRadTanCamera kMei(uvs::camera::UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600),
                                            uvs::camera::RadTanDistortion{-0.2, 0.05, 1e-4, -1e-4});

// A model a point at a time through the camera interface, on `points()` (by default the cloud above).
void projectModel(benchmark::State& state, const uvs::camera::CentralCamera* cam, Eigen::Matrix3Xd (*points)() = cloud) {
  const Eigen::Matrix3Xd X = points();
  Eigen::Matrix2Xd p(2, kPoints);
  for (auto _ : state) {
    for (int i = 0; i < kPoints; ++i) {
      Eigen::Vector2d q(0.0, 0.0);
      cam->project(X.col(i), q);
      p.col(i) = q;
    }
    benchmark::DoNotOptimize(p.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

// The pixels of `points()` lifted back to bearings.
void liftModel(benchmark::State& state, const uvs::camera::CentralCamera* cam, Eigen::Matrix3Xd (*points)() = cloud) {
  const Eigen::Matrix3Xd X = points();
  Eigen::Matrix2Xd p(2, kPoints);
  for (int i = 0; i < kPoints; ++i) {
    Eigen::Vector2d q(0.0, 0.0);
    cam->project(X.col(i), q);
    p.col(i) = q;
  }
  Eigen::Matrix3Xd s(3, kPoints);
  for (auto _ : state) {
    for (int i = 0; i < kPoints; ++i) {
      Eigen::Vector3d b(0, 0, 0);
      cam->lift(p.col(i), b);
      s.col(i) = b;
    }
    benchmark::DoNotOptimize(s.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

void projectFisheye(benchmark::State& state) {
  const Eigen::Matrix3Xd X = cloud();
  std::vector<cv::Point3d> object(kPoints);
  for (int i = 0; i < kPoints; ++i) object[static_cast<std::size_t>(i)] = cv::Point3d(X(0, i), X(1, i), X(2, i));
  std::vector<cv::Point2d> image;
  const Eigen::VectorXd q = kKb.parameters();
  const cv::Matx33d K(q(0), 0, q(2), 0, q(1), q(3), 0, 0, 1);
  for (auto _ : state) {
    cv::fisheye::projectPoints(object, image, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, cv::Vec4d(q(4), q(5), q(6), q(7)));
    benchmark::DoNotOptimize(image.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

// cv::fisheye::undistortPoints: pixel to the normalised plane, with its default criteria (10 iterations or a
// step below 1e-8 rad) or iterated to uvs's accuracy (a step below 1e-15 rad).
void liftFisheye(benchmark::State& state, bool converged) {
  const Eigen::Matrix3Xd X = cloud();
  std::vector<cv::Point2d> distorted(kPoints), undistorted;
  for (int i = 0; i < kPoints; ++i) {
    Eigen::Vector2d q(0.0, 0.0);
    kKb.project(X.col(i), q);
    distorted[static_cast<std::size_t>(i)] = cv::Point2d(q.x(), q.y());
  }
  const Eigen::VectorXd q = kKb.parameters();
  const cv::Matx33d K(q(0), 0, q(2), 0, q(1), q(3), 0, 0, 1);
  for (auto _ : state) {
    if (converged)
      cv::fisheye::undistortPoints(distorted, undistorted, K, cv::Vec4d(q(4), q(5), q(6), q(7)), cv::noArray(),
                                   cv::noArray(), cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 100, 1e-15));
    else
      cv::fisheye::undistortPoints(distorted, undistorted, K, cv::Vec4d(q(4), q(5), q(6), q(7)));
    benchmark::DoNotOptimize(undistorted.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

void projectOmnidirRadTan(benchmark::State& state) {
  const Eigen::Matrix3Xd X = cloud();
  cv::Mat object(1, kPoints, CV_64FC3);
  for (int i = 0; i < kPoints; ++i) object.at<cv::Vec3d>(0, i) = cv::Vec3d(X(0, i), X(1, i), X(2, i));
  cv::Mat image;
  for (auto _ : state) {
    cv::omnidir::projectPoints(object, image, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), kK, 1.0,
                               cv::Vec4d(-0.2, 0.05, 1e-4, -1e-4));
    benchmark::DoNotOptimize(image.data);
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

// The Mei camera's pixels (kMei: the unified model with radial-tangential distortion) undistorted by
// cv::omnidir onto the perspective plane (its iterative undistortion, as it comes).
void liftOmnidirRadTan(benchmark::State& state) {
  const Eigen::Matrix3Xd X = cloud();
  cv::Mat distorted(1, kPoints, CV_64FC2);
  for (int i = 0; i < kPoints; ++i) {
    Eigen::Vector2d q(0.0, 0.0);
    kMei.project(X.col(i), q);
    distorted.at<cv::Vec2d>(0, i) = cv::Vec2d(q.x(), q.y());
  }
  const cv::Mat xi = (cv::Mat_<double>(1, 1) << 1.0);
  cv::Mat undistorted;
  for (auto _ : state) {
    cv::omnidir::undistortPoints(distorted, undistorted, cv::Mat(kK), cv::Mat(cv::Vec4d(-0.2, 0.05, 1e-4, -1e-4)), xi,
                                 cv::Mat::eye(3, 3, CV_64F));
    benchmark::DoNotOptimize(undistorted.data);
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

// OpenCV's sample calibration of its left camera (samples/data/left_intrinsics.yml: k1 k2 p1 p2 k3), on
// points seen in its image (rays of uniform random pixels, ranges 0.5 - 3).
const uvs::camera::OpenCvPinholeCamera kLeft(535.91573396163199, 535.91573396163199, 342.28315473308373,
                                             235.57082909788173,
                                             uvs::camera::OpenCvDistortion::fromVector(
                                                 {-0.26637260909660682, -0.038588898922304653, 0.0017831947042852964,
                                                  -0.00028122100441115472, 0.23839153080878486}),
                                             640, 480);
const cv::Matx33d kLeftK(kLeft.fx(), 0, kLeft.cx(), 0, kLeft.fy(), kLeft.cy(), 0, 0, 1);
const std::vector<double> kLeftD = {-0.26637260909660682, -0.038588898922304653, 0.0017831947042852964,
                                    -0.00028122100441115472, 0.23839153080878486};

std::vector<cv::Point2d> leftPixels() {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0, 640), v(0, 480);
  std::vector<cv::Point2d> p(kPoints);
  for (auto& q : p) q = cv::Point2d(u(rng), v(rng));
  return p;
}

Eigen::Matrix3Xd leftCloud() {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> range(0.5, 3.0);
  const std::vector<cv::Point2d> p = leftPixels();
  Eigen::Matrix3Xd X(3, kPoints);
  for (int i = 0; i < kPoints; ++i) {
    Eigen::Vector3d s;
    kLeft.lift(Eigen::Vector2d(p[static_cast<std::size_t>(i)].x, p[static_cast<std::size_t>(i)].y), s);
    X.col(i) = s * range(rng);
  }
  return X;
}

void projectLeftOpenCv(benchmark::State& state) {
  const Eigen::Matrix3Xd X = leftCloud();
  std::vector<cv::Point3d> object(kPoints);
  for (int i = 0; i < kPoints; ++i) object[static_cast<std::size_t>(i)] = cv::Point3d(X(0, i), X(1, i), X(2, i));
  std::vector<cv::Point2d> image;
  for (auto _ : state) {
    cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), kLeftK, kLeftD, image);
    benchmark::DoNotOptimize(image.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

// cv::undistortPoints: by default 5 fixed-point iterations (not converged near the image's corners), or
// iterated until its reprojection error is below 1e-12 px (uvs's accuracy).
void liftLeftOpenCv(benchmark::State& state, bool converged) {
  const std::vector<cv::Point2d> p = leftPixels();
  std::vector<cv::Point2d> rays;
  const cv::TermCriteria criteria = converged ? cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 1000, 1e-12)
                                              : cv::TermCriteria(cv::TermCriteria::COUNT, 5, 0.01);
  for (auto _ : state) {
    cv::undistortPoints(p, rays, kLeftK, kLeftD, cv::noArray(), cv::noArray(), criteria);
    benchmark::DoNotOptimize(rays.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

BENCHMARK_CAPTURE(projectModel, left, &kLeft, leftCloud)->Name("project_opencv_pinhole_1e5/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK(projectLeftOpenCv)->Name("project_opencv_pinhole_1e5/opencv_projectPoints")->Unit(benchmark::kMicrosecond);
// uvs's lift (the unit bearing, converged to 1e-15) of the pixels of leftCloud, the rays of leftPixels.
BENCHMARK_CAPTURE(liftModel, left, &kLeft, leftCloud)->Name("lift_opencv_pinhole_1e5/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(liftLeftOpenCv, converged, true)
    ->Name("lift_opencv_pinhole_1e5/opencv_undistortPoints_converged")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(liftLeftOpenCv, default, false)
    ->Name("lift_opencv_pinhole_1e5/opencv_undistortPoints_5_iterations")
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_CAPTURE(projectModel, kb, &kKb)->Name("project_kb_1e5/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK(projectFisheye)->Name("project_kb_1e5/opencv_fisheye")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(liftModel, kb, &kKb)->Name("lift_kb_1e5/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(liftFisheye, default, false)->Name("lift_kb_1e5/opencv_fisheye_undistort")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(liftFisheye, converged, true)
    ->Name("lift_kb_1e5/opencv_fisheye_undistort_converged")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(projectModel, mei, &kMei)->Name("project_mei_radtan_1e5/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK(projectOmnidirRadTan)->Name("project_mei_radtan_1e5/opencv_omnidir")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(liftModel, mei, &kMei)->Name("lift_mei_radtan_1e5/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK(liftOmnidirRadTan)->Name("lift_mei_radtan_1e5/opencv_omnidir_undistort")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(projectModel, ds, &kDs)->Name("project_ds_1e5/uvs_interface")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(liftModel, ds, &kDs)->Name("lift_ds_1e5/uvs_interface")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(projectModel, eucm, &kEucm)->Name("project_eucm_1e5/uvs_interface")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(liftModel, eucm, &kEucm)->Name("lift_eucm_1e5/uvs_interface")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(projectModel, unified, &kMei)->Name("project_1e5/uvs_interface_mei_radtan")->Unit(benchmark::kMicrosecond);

BENCHMARK(projectUvs)->Name("project_1e5/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK(projectUvsPerPoint)->Name("project_1e5/uvs_per_point")->Unit(benchmark::kMicrosecond);
BENCHMARK(projectOmnidir)->Name("project_1e5/opencv_omnidir")->Unit(benchmark::kMicrosecond);
BENCHMARK(liftUvs)->Name("lift_1e5/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK(virtualPlaneUvs)->Name("virtual_plane_1e5/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK(virtualPlaneOmnidir)->Name("virtual_plane_1e5/opencv_omnidir_undistort")->Unit(benchmark::kMicrosecond);
