// One homography-servo iteration (estimate H, decompose, visibility, track by
// continuity, weighted mean, law) with 4, 10 and 50 points, against OpenCV's
// findHomography + decomposeHomographyMat + filterHomographyDecompByVisibleRefpoints alone; exact and with
// 0.5 px of noise (where uvs also weighs the visibility evidence against the noise).
#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>

#include <Eigen/Geometry>

#include <random>
#include <vector>

#include "uvs/homography/HomographyServo.h"

namespace {

using namespace uvs::homography;

struct Images {
  Matrix2Xd m_star, m;
};

// n points on a plane seen from two poses; with noise (sigma per normalised coordinate) in both images.
Images images(int n, double sigma = 0.0) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::normal_distribution<double> noise(0.0, sigma > 0 ? sigma : 1.0);
  const Matrix3d R = Eigen::AngleAxisd(0.5, Vector3d(0.3, 0.2, 1.0).normalized()).toRotationMatrix();
  const Vector3d t(0.1, -0.05, 0.2);
  Images im{Matrix2Xd(2, n), Matrix2Xd(2, n)};
  for (int i = 0; i < n; ++i) {
    const Vector3d X(u(rng), u(rng), 1.0);
    im.m_star.col(i) = X.hnormalized();
    im.m.col(i) = (R * X + t).hnormalized();
    if (sigma > 0) {
      im.m_star.col(i) += Eigen::Vector2d(sigma * noise(rng), sigma * noise(rng));
      im.m.col(i) += Eigen::Vector2d(sigma * noise(rng), sigma * noise(rng));
    }
  }
  return im;
}

void iterationUvs(benchmark::State& state) {
  const Images im = images(static_cast<int>(state.range(0)));
  HomographyServo servo;
  servo.step(im.m_star, im.m);  // the first iteration labels the candidates
  for (auto _ : state) {
    const ServoStep s = servo.step(im.m_star, im.m);
    benchmark::DoNotOptimize(s.v.data());
  }
}

// With 0.5 px of noise at 400 px focal length (the noise given, so that 4 points test it too): every
// iteration then propagates the noise to both candidates' visibility margins and the task's deviation.
void iterationUvsNoisy(benchmark::State& state) {
  const double sigma = 0.5 / 400;
  const Images im = images(static_cast<int>(state.range(0)), sigma);
  HomographyServoOptions o;
  o.detection.sigma = sigma;
  HomographyServo servo(o);
  servo.step(im.m_star, im.m);
  for (auto _ : state) {
    const ServoStep s = servo.step(im.m_star, im.m);
    benchmark::DoNotOptimize(s.v.data());
  }
}

void opencvCalls(benchmark::State& state, double sigma) {
  const Images im = images(static_cast<int>(state.range(0)), sigma);
  std::vector<cv::Point2d> a, b;
  std::vector<cv::Point2f> af, bf;
  for (Eigen::Index i = 0; i < im.m.cols(); ++i) {
    a.emplace_back(im.m_star(0, i), im.m_star(1, i));
    b.emplace_back(im.m(0, i), im.m(1, i));
    af.emplace_back(static_cast<float>(im.m_star(0, i)), static_cast<float>(im.m_star(1, i)));
    bf.emplace_back(static_cast<float>(im.m(0, i)), static_cast<float>(im.m(1, i)));
  }
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  for (auto _ : state) {
    const cv::Mat H = cv::findHomography(a, b, 0);
    std::vector<cv::Mat> Rs, ts, ns;
    cv::decomposeHomographyMat(H, K, Rs, ts, ns);
    std::vector<int> possible;
    cv::filterHomographyDecompByVisibleRefpoints(Rs, ns, af, bf, possible);
    benchmark::DoNotOptimize(possible.data());
  }
}

// The robust estimate on few points with one wrong detection (50 px at a 400 px focal length, 3 px
// threshold): uvs's exhaustive locally optimised consensus (n <= 10) beside OpenCV's RANSAC.
Images withOutlier(int n) {
  Images im = images(n, 0.5 / 400);
  im.m.col(0) += Eigen::Vector2d(30.0, 40.0) / 400.0;
  return im;
}

void robustUvs(benchmark::State& state) {
  const Images im = withOutlier(static_cast<int>(state.range(0)));
  std::vector<bool> inliers;
  for (auto _ : state) {
    const auto H = estimateHomographyRobust(im.m_star, im.m, 3.0 / 400, &inliers);
    benchmark::DoNotOptimize(H.ok());
  }
}

void robustOpencv(benchmark::State& state) {
  const Images im = withOutlier(static_cast<int>(state.range(0)));
  std::vector<cv::Point2d> a, b;
  for (Eigen::Index i = 0; i < im.m.cols(); ++i) {
    a.emplace_back(im.m_star(0, i), im.m_star(1, i));
    b.emplace_back(im.m(0, i), im.m(1, i));
  }
  for (auto _ : state) {
    cv::Mat mask;
    const cv::Mat H = cv::findHomography(a, b, cv::RANSAC, 3.0 / 400, mask);
    benchmark::DoNotOptimize(H.data);
  }
}

}  // namespace

BENCHMARK(iterationUvs)->Name("homography_iteration/uvs")->Arg(4)->Arg(10)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(opencvCalls, exact, 0.0)->Name("homography_iteration/opencv_find_decompose_filter")->Arg(4)->Arg(10)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(iterationUvsNoisy)->Name("homography_iteration_noisy/uvs")->Arg(4)->Arg(10)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(opencvCalls, noisy, 0.5 / 400)->Name("homography_iteration_noisy/opencv_find_decompose_filter")->Arg(4)->Arg(10)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(robustUvs)->Name("homography_robust/uvs_exhaustive_consensus")->Arg(7)->Arg(10)->Unit(benchmark::kMicrosecond);
BENCHMARK(robustOpencv)->Name("homography_robust/opencv_ransac")->Arg(7)->Arg(10)->Unit(benchmark::kMicrosecond);
