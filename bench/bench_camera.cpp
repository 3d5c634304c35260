// Projection and lifting of 1e5 points: uvs::UnifiedCamera vs cv::omnidir.
#include <benchmark/benchmark.h>
#include <opencv2/ccalib/omnidir.hpp>

#include <random>
#include <vector>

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

}  // namespace

BENCHMARK(projectUvs)->Name("project_1e5/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK(projectUvsPerPoint)->Name("project_1e5/uvs_per_point")->Unit(benchmark::kMicrosecond);
BENCHMARK(projectOmnidir)->Name("project_1e5/opencv_omnidir")->Unit(benchmark::kMicrosecond);
BENCHMARK(liftUvs)->Name("lift_1e5/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK(virtualPlaneUvs)->Name("virtual_plane_1e5/uvs")->Unit(benchmark::kMicrosecond);
BENCHMARK(virtualPlaneOmnidir)->Name("virtual_plane_1e5/opencv_omnidir_undistort")->Unit(benchmark::kMicrosecond);
