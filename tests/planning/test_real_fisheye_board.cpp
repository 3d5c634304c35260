// The two-view estimation on real fisheye views of a planar board (tests/data/omni_calib_data.xml: real
// corner detections, 15 views of a 6 x 9 chessboard). The camera and every view's board pose come from
// OpenCV's omnidirectional calibration of the same detections (cv::omnidir, Mei's model with distortion,
// an independent implementation); the detections are undistorted into the distortion-free unified model
// uvs uses (same K and xi). For every pair of views the relative pose of the two board resections is the
// truth the two-view estimate (which sees only the two images) is judged against.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <opencv2/calib3d.hpp>
#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "../common/BoardPairs.h"
#include "uvs/camera/UnifiedCamera.h"
#include "uvs/planning/TwoViewPlanner.h"

namespace {

using namespace uvs::planning;
using uvs_test::BoardViews;
using uvs_test::PairStats;

// On the corners more than 5 deg in front of both image planes (the paper's virtual plane).
PairStats estimateEveryPair(const BoardViews& b, bool model_adjustment) {
  return uvs_test::estimateEveryPair(b, model_adjustment, 0.09, "fisheye");
}

// The bearing of a pixel under Mei's model with distortion (OpenCV's omnidir: the unified projection, then
// radial k1, k2 and tangential p1, p2 distortion, then K): the distortion inverted by fixed-point iteration,
// the unified lifting on the sphere (which keeps the points beyond 90 deg from the axis, where the
// perspective undistortion cv::omnidir::undistortPoints returns flips them).
Eigen::Vector3d sphereOf(const cv::Vec2d& pixel, const cv::Mat& K, const cv::Mat& D, double xi) {
  const double fx = K.at<double>(0, 0), fy = K.at<double>(1, 1), cx = K.at<double>(0, 2), cy = K.at<double>(1, 2);
  const double k1 = D.at<double>(0), k2 = D.at<double>(1), p1 = D.at<double>(2), p2 = D.at<double>(3);
  const double xd = (pixel[0] - cx) / fx, yd = (pixel[1] - cy) / fy;
  double x = xd, y = yd;
  for (int it = 0; it < 50; ++it) {
    const double r2 = x * x + y * y, radial = 1 + k1 * r2 + k2 * r2 * r2;
    const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x), dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  const double r2 = x * x + y * y, f = (xi + std::sqrt(1 + (1 - xi * xi) * r2)) / (1 + r2);
  return Eigen::Vector3d(f * x, f * y, f - xi);
}

BoardViews loadBoard() {
  BoardViews b;
  cv::FileStorage fs(std::string(UVS_TEST_DATA) + "/omni_calib_data.xml", cv::FileStorage::READ);
  EXPECT_TRUE(fs.isOpened());
  std::vector<cv::Mat> obj, img;
  cv::Size size;
  fs["objectPoints"] >> obj;
  fs["imagePoints"] >> img;
  fs["imageSize"] >> size;
  for (auto& m : obj) m.convertTo(m, CV_64FC3);
  for (auto& m : img) m.convertTo(m, CV_64FC2);
  cv::Mat K, D, xi, idx;
  std::vector<cv::Mat> rvecs, tvecs;
  b.rms_px = cv::omnidir::calibrate(obj, img, size, K, xi, D, rvecs, tvecs, cv::omnidir::CALIB_FIX_SKEW,
                                    cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 300, 1e-10), idx);
  const auto camera = std::make_shared<uvs::camera::UnifiedCamera>(K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2),
                                         xi.at<double>(0), size.width, size.height);
  b.camera = camera;
  const int n = obj[0].rows;
  b.model.resize(3, n);
  for (int i = 0; i < n; ++i) {
    const cv::Vec3d p = obj[0].at<cv::Vec3d>(i);
    b.model.col(i) = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  for (int k = 0; k < idx.cols; ++k) {
    const int v = idx.at<int>(k);
    Eigen::Matrix2Xd px(2, n);
    bool ok = true;
    for (int i = 0; i < n; ++i) {
      const cv::Vec2d u = img[static_cast<std::size_t>(v)].at<cv::Vec2d>(i);
      Eigen::Vector2d q;
      ok = ok && camera->project(sphereOf(u, K, D, xi.at<double>(0)), q);
      px.col(i) = q;
    }
    if (!ok) continue;
    cv::Mat R;
    cv::Rodrigues(rvecs[static_cast<std::size_t>(k)], R);
    Eigen::Matrix3d Re;
    cv::cv2eigen(R, Re);
    const cv::Vec3d t = tvecs[static_cast<std::size_t>(k)].reshape(3).at<cv::Vec3d>(0);
    b.pixels.push_back(px);
    b.cRo.push_back(Re);
    b.cto.push_back(Eigen::Vector3d(t[0], t[1], t[2]));
  }
  return b;
}

// The free points (the board only scales them). Measured: all 105 pairs estimated (with the linear route
// alone, 32 of 284 pairs of a similar set failed: no decomposition put every point in front); both
// decompositions kept in 41; no pair where the estimate is beyond 3 of its sigmas (rotation and direction,
// each against its largest sigma) and the true decomposition is not kept; the truth within 3 sigmas of a
// kept minimum in 104 of 105 (the other: the true plane, its normal 1.3 deg off, its rotation 2.0 deg off at
// sigma 0.60, 3.3 sigmas, within the truth's own calibration error); the best-cost minimum's rotation error
// median 1.14 deg, 90th percentile 16.7 deg (when both are kept, the best cost is as likely the other
// decomposition: the ambiguity the plan must be safe under, not a failure).
TEST(RealFisheyeBoard, EveryPairIsEstimatedAndTheTruthIsAmongTheKeptMinima) {
  const BoardViews b = loadBoard();
  ASSERT_EQ(b.pixels.size(), 15u);
  EXPECT_LT(b.rms_px, 1.0);  // the calibration fits the real detections
  const PairStats st = estimateEveryPair(b, false);
  EXPECT_EQ(st.pairs, 105);
  EXPECT_EQ(st.failed, 0);
  EXPECT_GE(st.planar, st.pairs * 9 / 10);  // seen as a plane (measured 101 of 105: short baselines reconstruct too loosely)
  EXPECT_EQ(st.wrong_plane_only, 0);        // the measure
  EXPECT_LE(st.truth_missing, 1);           // stricter: measured 1 (3.3 sigmas, the true plane kept), see above
  EXPECT_GT(st.both, st.pairs / 5);         // the ambiguity is real here, and carried
  EXPECT_LT(st.median, 2.0);
}

// The board's geometry in the bundle adjustment (the main job's default with a known object): the same
// measures, and the ambiguity far more often resolved by the data. Measured: 105 pairs, none failed, none
// left with both decompositions, the truth within 3 sigmas of the kept minimum in all 105; rotation error
// median 0.45 deg, 90th percentile 0.82 deg (free points: 41 ambiguous, 1.14 and 16.7 deg).
TEST(RealFisheyeBoard, TheBoardModelResolvesMostOfTheAmbiguity) {
  const BoardViews b = loadBoard();
  const PairStats free = estimateEveryPair(b, false), model = estimateEveryPair(b, true);
  EXPECT_EQ(model.pairs, 105);
  EXPECT_EQ(model.failed, 0);
  EXPECT_EQ(model.wrong_plane_only, 0);
  EXPECT_LE(model.truth_missing, 1);
  EXPECT_LT(model.both, free.both);  // fewer pairs left ambiguous
  EXPECT_LE(model.median, free.median);
  EXPECT_LT(model.p90, free.p90);
}

// Every corner, those the camera sees behind its image plane included (beyond 90 deg off its axis: no
// virtual-plane image, so the linear step runs on their bearings; refused before, "point N is behind a
// camera"). Measured: 105 pairs, 95 with corners beyond 90 deg, none failed, none confidently wrong, the truth
// within 3 sigmas of a kept minimum in all; free points 23 left ambiguous (41 on the corners 5 deg in front),
// rotation error median 0.57 deg (sigma 0.60), p90 10.5; with the board model none ambiguous, median 0.022
// deg (sigma 0.31), p90 0.036 (0.45 and 0.82 on the corners in front).
TEST(RealFisheyeBoard, EveryCornerIsUsedThoseBeyondNinetyDegreesIncluded) {
  const BoardViews b = loadBoard();
  for (bool model_adjustment : {false, true}) {
    const PairStats st = uvs_test::estimateEveryPair(b, model_adjustment, -1.0, "fisheye, every corner");
    std::printf("model %d: pairs %d, failed %d, beyond 90 deg %d, both %d, truth missing %d, confidently wrong %d, "
                "median %.3f deg (sigma %.3f), p90 %.3f\n", model_adjustment ? 1 : 0, st.pairs, st.failed, st.beyond_90,
                st.both, st.truth_missing, st.wrong_plane_only, st.median, st.median_sigma_deg, st.p90);
    EXPECT_EQ(st.pairs, 105);
    EXPECT_EQ(st.failed, 0);
    EXPECT_GE(st.beyond_90, 90);
    EXPECT_EQ(st.wrong_plane_only, 0);
    EXPECT_LE(st.truth_missing, 1);
    if (model_adjustment) {
      EXPECT_EQ(st.both, 0);
      EXPECT_LT(st.p90, 0.2);
    } else {
      EXPECT_LT(st.median, 2.0);
    }
  }
}

}  // namespace
