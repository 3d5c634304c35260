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

#include "uvs/planning/TwoViewPlanner.h"

namespace {

using namespace uvs::planning;

struct BoardViews {
  uvs::camera::UnifiedCamera camera{1, 1, 0, 0, 0, 1, 1};
  double rms_px = 0;
  Eigen::Matrix3Xd model;                 // board points (its own frame, units of the squares' 0.2)
  std::vector<Eigen::Matrix2Xd> pixels;   // distortion-free unified pixels of each view
  std::vector<Eigen::Matrix3d> cRo;       // each view's board pose: X_c = cRo X_o + cto
  std::vector<Eigen::Vector3d> cto;
};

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
  b.camera = uvs::camera::UnifiedCamera(K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2),
                                         xi.at<double>(0), size.width, size.height);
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
      ok = ok && b.camera.project(sphereOf(u, K, D, xi.at<double>(0)), q);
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

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / EIGEN_PI; }

double angleDeg3(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / EIGEN_PI;
}

// The unit normal, away from the camera, of the plane fitted to points (least squares).
Eigen::Vector3d planeNormalOf(const Eigen::Matrix3Xd& points) {
  const Eigen::Vector3d mean = points.rowwise().mean();
  const Eigen::Matrix3Xd c = points.colwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c * c.transpose());
  const Eigen::Vector3d n = es.eigenvectors().col(0);
  return n.dot(mean) < 0 ? Eigen::Vector3d(-n) : n;
}

// What the two-view estimation gives on every pair of the 15 views.
struct PairStats {
  int pairs = 0, failed = 0, planar = 0, both = 0, truth_missing = 0, wrong_plane_only = 0;
  double median = 0, p90 = 0;  // best-cost minimum's rotation error (deg)
};

// Every pair of the 15 views, on the corners more than 5 deg in front of both image planes (the planner's
// domain: the paper's virtual plane), the pixel noise taken as the calibration's RMS reprojection error.
PairStats estimateEveryPair(const BoardViews& b, bool model_adjustment) {
  TwoViewPlannerOptions options;
  options.pixel_sigma_px = b.rms_px;
  options.model_adjustment = model_adjustment;
  // The camera was calibrated on these very photos: its intrinsics are held. (Estimated under the default
  // prior, 1 % and 2 px, far looser than this calibration, the two views move them with the detections'
  // errors, and the pose's sigma given them no longer covers the reference pose: 3 pairs beyond 3 sigmas.)
  options.uncertainty.estimate_intrinsics = false;
  PairStats st;
  std::vector<double> errors;
  for (std::size_t i = 0; i < b.pixels.size(); ++i)
    for (std::size_t j = i + 1; j < b.pixels.size(); ++j) {
      // The truth: c_i R c_j and the centre of camera j in frame i, from the two board resections.
      const Eigen::Matrix3d R = b.cRo[i] * b.cRo[j].transpose();
      const Eigen::Vector3d d = (b.cto[i] - R * b.cto[j]).normalized();
      // The corners whose bearings (lifted from the pixels, not from the truth) are more than 5 deg in front
      // of both image planes.
      std::vector<Eigen::Index> keep;
      for (Eigen::Index c = 0; c < b.model.cols(); ++c) {
        Eigen::Vector3d s0, s1;
        if (b.camera.lift(b.pixels[i].col(c), s0) && b.camera.lift(b.pixels[j].col(c), s1) && s0.z() > 0.09 &&
            s1.z() > 0.09)
          keep.push_back(c);
      }
      if (keep.size() < 12) continue;
      ++st.pairs;
      Eigen::Matrix2Xd q0(2, keep.size()), q1(2, keep.size());
      Eigen::Matrix3Xd model(3, keep.size());
      for (std::size_t c = 0; c < keep.size(); ++c) {
        q0.col(static_cast<Eigen::Index>(c)) = b.pixels[i].col(keep[c]);
        q1.col(static_cast<Eigen::Index>(c)) = b.pixels[j].col(keep[c]);
        model.col(static_cast<Eigen::Index>(c)) = b.model.col(keep[c]);
      }
      const TwoViewEstimate e = estimateTwoView(b.camera, q0, q1, ScaleSource::knownObject(model), options);
      if (!e.ok()) {
        ++st.failed;
        ADD_FAILURE() << "views " << i << ", " << j << ": " << e.status.message;
        continue;
      }
      EXPECT_EQ(e.model.has_value(), model_adjustment);
      st.planar += e.planar;
      st.both += !e.rival_minima.empty();
      auto within = [&](const uvs::geometry::TwoViewBundleResult& m) {
        const double rot = angleDeg(m.R.transpose() * R) * EIGEN_PI / 180;
        const double dir = std::acos(std::clamp(m.d.dot(d), -1.0, 1.0));
        return rot <= 3 * m.rotationSigma() && dir <= 3 * m.directionSigma();
      };
      bool kept = within(e.bundle);
      for (const auto& r : e.rival_minima) kept = kept || within(r);
      st.truth_missing += !kept;
      // The issue's own measure: the estimate beyond 3 of its sigmas from the truth while the true
      // decomposition is not among the kept minima (a kept minimum is the true one when the truth is within 3
      // of its sigmas, or when its plane's normal is the board's within 10 deg: with a short baseline the
      // normal is loose, with a long one the pose is tight; either identifies it).
      const Eigen::Vector3d n_true = b.cRo[i].col(2) * (b.cRo[i].col(2).dot(b.cto[i]) > 0 ? 1.0 : -1.0);
      bool true_plane_kept = kept || angleDeg3(planeNormalOf(e.bundle.points), n_true) < 10;
      for (const auto& r : e.rival_minima) true_plane_kept = true_plane_kept || angleDeg3(planeNormalOf(r.points), n_true) < 10;
      st.wrong_plane_only += !within(e.bundle) && !true_plane_kept;
      errors.push_back(angleDeg(e.bundle.R.transpose() * R));
    }
  if (errors.empty()) return st;
  std::sort(errors.begin(), errors.end());
  st.median = errors[errors.size() / 2];
  st.p90 = errors[errors.size() * 9 / 10];
  ::testing::Test::RecordProperty(std::string(model_adjustment ? "model: " : "free points: ") + "pairs, failed, planar, both kept, truth not within 3 sigma of a kept minimum, beyond 3 sigma "
                 "without the true plane kept",
                 std::to_string(st.pairs) + ", " + std::to_string(st.failed) + ", " + std::to_string(st.planar) + ", " +
                     std::to_string(st.both) + ", " + std::to_string(st.truth_missing) + ", " +
                     std::to_string(st.wrong_plane_only));
  ::testing::Test::RecordProperty(std::string(model_adjustment ? "model: " : "free points: ") + "best-cost rotation error median, 90th percentile (deg)",
                 std::to_string(st.median) + ", " + std::to_string(st.p90));
  return st;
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

}  // namespace
