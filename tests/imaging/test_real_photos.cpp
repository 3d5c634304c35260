// uvs on photographs it did not render: OpenCV's sample stereo chessboard photos (tests/data/opencv-stereo,
// opencv-doc's samples/data: 13 left and 13 right 640 x 480 photos of a 9 x 6 board of 25 mm squares) and
// OpenCV's calibration of the left camera from them (left_intrinsics.yml: K, k1 k2 p1 p2 k3 and every view's
// board pose). The board detected by uvs::imaging::detectChessboard in every photo; its corners, projected
// with OpenCV's own calibration of each view, fall within the calibration's stated per-view error; every pair
// of the 13 views (78) through the main job's two-view estimation, with the board known and with free points,
// judged against the relative pose of OpenCV's two resections.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <visp3/blob/vpDot2.h>

#include "../common/BoardPairs.h"
#include "uvs/common/Error.h"
#include "uvs/homography/Homography.h"
#include "uvs/homography/HomographyServo.h"
#include "uvs/imaging/DotTracker.h"
#include "uvs/imaging/AprilTagCorners.h"
#include "uvs/imaging/Targets.h"
#include "uvs/camera/OpenCvPinholeCamera.h"
#include "uvs/io/CameraCalibrationFile.h"
#include "uvs/projective/ProjectiveGeometry.h"

namespace {

using namespace uvs;
using Eigen::Vector2d;
using Eigen::Vector3d;

const std::filesystem::path kData = std::filesystem::path(UVS_TEST_DATA) / "opencv-stereo";
// The views of left_intrinsics.yml's extrinsic_parameters, in its order (left10.jpg is not in the set).
const std::vector<std::string> kViews = {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"};
const imaging::ChessboardTarget kBoard{9, 6, 0.025};

struct LeftCalibration {
  std::vector<Eigen::Matrix3d> cRo;
  std::vector<Vector3d> cto;
  std::vector<double> per_view_rms;
  double rms = 0;
};

LeftCalibration readExtrinsics() {
  cv::FileStorage fs((kData / "left_intrinsics.yml").string(), cv::FileStorage::READ);
  cv::Mat ext, err;
  fs["extrinsic_parameters"] >> ext;
  fs["per_view_reprojection_errors"] >> err;
  LeftCalibration c;
  c.rms = static_cast<double>(fs["avg_reprojection_error"]);
  for (int k = 0; k < ext.rows; ++k) {
    cv::Mat R;
    cv::Rodrigues(cv::Vec3d(ext.at<double>(k, 0), ext.at<double>(k, 1), ext.at<double>(k, 2)), R);
    Eigen::Matrix3d Re;
    cv::cv2eigen(R, Re);
    c.cRo.push_back(Re);
    c.cto.emplace_back(ext.at<double>(k, 3), ext.at<double>(k, 4), ext.at<double>(k, 5));
    c.per_view_rms.push_back(err.at<float>(k));
  }
  return c;
}

// RMS distance (px) of the detected corners to the board points projected with a view's pose.
double rmsOf(const camera::CentralCamera& cam, const imaging::TargetDetection& d, const Eigen::Matrix3Xd& board,
             const Eigen::Matrix3d& R, const Vector3d& t) {
  double sum = 0;
  for (Eigen::Index i = 0; i < d.pixels.cols(); ++i) {
    Vector2d p;
    EXPECT_TRUE(cam.project(R * board.col(i) + t, p));
    sum += (p - d.pixels.col(i)).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(d.pixels.cols()));
}

// The detections and OpenCV's pose of each view in the board frame uvs numbers. OpenCV's calibration
// numbered each view's corners as its detector returned them; where that is the board turned by 180 deg
// (the detector's two-fold ambiguity, which uvs removes), the view's pose is turned back.
uvs_test::BoardViews loadLeftViews(std::vector<double>* rms_ratio = nullptr) {
  uvs_test::BoardViews b;
  b.camera = io::readCentralCamera(kData / "left_intrinsics.yml");
  const LeftCalibration cal = readExtrinsics();
  EXPECT_EQ(cal.cRo.size(), kViews.size());
  b.rms_px = cal.rms;
  const double W = (kBoard.columns - 1) * kBoard.square_m, H = (kBoard.rows - 1) * kBoard.square_m;
  for (std::size_t k = 0; k < kViews.size(); ++k) {
    const auto d = imaging::detectChessboard(imaging::readGrayImage(kData / ("left" + kViews[k] + ".jpg")), kBoard);
    if (!d.ok()) {
      ADD_FAILURE() << "left" << kViews[k] << ".jpg: " << d.status().message;
      continue;
    }
    b.model = d->target_points;
    Eigen::Matrix3d R = cal.cRo[k];
    Vector3d t = cal.cto[k];
    // The board turned by 180 deg about its centre: OpenCV's point (W − x, H − y, 0) is uvs's (x, y, 0).
    const Eigen::Matrix3d Rz = Eigen::Vector3d(-1, -1, 1).asDiagonal();
    const Eigen::Matrix3d R_turned = R * Rz;
    const Vector3d t_turned = R * Vector3d(W, H, 0) + t;
    const double as_is = rmsOf(*b.camera, *d, b.model, R, t), turned = rmsOf(*b.camera, *d, b.model, R_turned, t_turned);
    if (turned < as_is) R = R_turned, t = t_turned;
    const double rms = std::min(as_is, turned);
    if (rms_ratio) rms_ratio->push_back(rms / cal.per_view_rms[k]);
    b.pixels.push_back(d->pixels);
    b.view_rms_px.push_back(cal.per_view_rms[k]);
    b.cRo.push_back(R);
    b.cto.push_back(t);
  }
  return b;
}

// Every photo's board found whole (54 corners, numbered with the first row to the right), and OpenCV's own
// calibration of the view projects the board onto uvs's corners within its stated per-view error: the
// projection of the opencv-pinhole model read from the file, the detector and the numbering agree with the
// calibration OpenCV computed from the same photos. (Measured: the ratio of uvs's RMS to the stated one,
// 0.99 - 1.03 in 12 views, 1.22 in left13.)
TEST(RealPhotos, EveryBoardIsFoundAndFitsOpenCvsCalibration) {
  std::vector<double> ratio;
  const uvs_test::BoardViews b = loadLeftViews(&ratio);
  ASSERT_EQ(b.pixels.size(), kViews.size());
  for (std::size_t k = 0; k < ratio.size(); ++k) {
    EXPECT_EQ(b.pixels[k].cols(), 54);
    EXPECT_LT(ratio[k], 1.3) << "left" << kViews[k];
    EXPECT_GT(ratio[k], 0.8) << "left" << kViews[k];
  }
  for (const auto& px : b.pixels) {  // the row axis to the right: the mean of the last column right of the first's
    double first = 0, last = 0;
    for (int r = 0; r < 6; ++r) first += px(0, 9 * r), last += px(0, 9 * r + 8);
    EXPECT_GT(last, first);
  }
}

// Every pair (78) of the 13 real views: estimated, none confidently wrong, with the board known and with
// free points; rotation errors against OpenCV's resections (numbers recorded in the test's properties, and in
// docs/real-photos.md). Measured: board known, rotation error median 0.006 deg (its stated sigma's median
// 0.115 deg: the truth is OpenCV's resection of the same corners, so this is agreement with OpenCV, not an
// absolute accuracy), 90th percentile 0.046 deg, no pair ambiguous; free points, median 0.38 deg (sigma
// 0.28 deg), 90th percentile 26 deg (both decompositions kept in 29 pairs, the best-cost one as likely the
// other), the truth beyond 3 sigmas of every kept minimum in 3 pairs, none of them without the true plane
// kept. Before the planar twin was kept by its own fit (TwoViewEstimation.cpp, distinctMinima) the free
// points were confidently wrong in 3 pairs: the likelihood-ratio test ruled the true decomposition out at
// +10 to +22 in cost.
TEST(RealPhotos, EveryPairOfTheLeftViewsIsEstimatedAndNoneIsConfidentlyWrong) {
  const uvs_test::BoardViews b = loadLeftViews();
  ASSERT_EQ(b.pixels.size(), kViews.size());
  const uvs_test::PairStats known = uvs_test::estimateEveryPair(b, true, -1.0, "left photos");
  const uvs_test::PairStats free = uvs_test::estimateEveryPair(b, false, -1.0, "left photos");
  for (const auto* st : {&known, &free}) {
    EXPECT_EQ(st->pairs, 78);
    EXPECT_EQ(st->failed, 0);
    EXPECT_EQ(st->wrong_plane_only, 0);  // none confidently wrong
  }
  EXPECT_EQ(known.truth_missing, 0);
  EXPECT_EQ(known.both, 0);  // the board's geometry resolves the plane's ambiguity in every pair
  EXPECT_LT(known.median, known.median_sigma_deg);
  EXPECT_LT(known.p90, 3 * known.median_sigma_deg);
  EXPECT_LT(free.median, 2 * free.median_sigma_deg);
  EXPECT_LE(free.truth_missing, 3);  // measured 3, each with the true plane kept
  std::printf("board known: median %.3f deg (sigma %.3f), p90 %.3f; truth missing %d, both %d\n", known.median,
              known.median_sigma_deg, known.p90, known.truth_missing, known.both);
  std::printf("free points: median %.3f deg (sigma %.3f), p90 %.3f; truth missing %d, both %d\n", free.median,
              free.median_sigma_deg, free.p90, free.truth_missing, free.both);
  std::printf("direction: known %.3f / %.3f, free %.3f / %.3f\n", known.median_direction_deg, known.p90_direction_deg,
              free.median_direction_deg, free.p90_direction_deg);
}

// ViSP's real dot-grid photos (visp-images-data, installed by scripts/install-deps.sh: calibration/
// grid36-0[1-4].pgm, four views of a 6 x 6 grid of black dots, some with a digit drawn inside; ViSP's data,
// GPL-2, read in place, not copied): every dot found and numbered alike in the four views. Checked
// independently: the centres against ViSP's own blob tracker (vpDot2's centre of gravity, started at each),
// the median within 0.5 px; and the views' correspondences through the plane's homography (OpenCV's
// least-squares fit) within 1 px RMS, which a wrong numbering would miss by tens of pixels.
TEST(RealPhotos, ViSPsDotGridIsFoundAndMatchedInEveryView) {
  const std::filesystem::path dir = "/usr/share/visp-images-data/ViSP-images/calibration";
  ASSERT_TRUE(std::filesystem::exists(dir / "grid36-01.pgm")) << "install visp-images-data (scripts/install-deps.sh)";
  const imaging::DotGridTarget grid{6, 6, 0.03, false};
  std::vector<imaging::TargetDetection> views;
  for (int k = 1; k <= 4; ++k) {
    const auto I = imaging::readGrayImage(dir / ("grid36-0" + std::to_string(k) + ".pgm"));
    const auto d = imaging::detectDotGrid(I, grid);
    ASSERT_TRUE(d.ok()) << k << ": " << d.status().message;
    ASSERT_EQ(d->pixels.cols(), 36);
    std::vector<double> off;
    for (Eigen::Index i = 0; i < 36; ++i) {
      vpDot2 dot;
      vpImage<unsigned char> J = I;
      dot.initTracking(J, vpImagePoint(d->pixels(1, i), d->pixels(0, i)));
      off.push_back((Vector2d(dot.getCog().get_u(), dot.getCog().get_v()) - d->pixels.col(i)).norm());
    }
    std::sort(off.begin(), off.end());
    EXPECT_LT(off[18], 0.5) << "view " << k;  // the median (measured 0.10 - 0.34 px)
    EXPECT_LT(off[28], 1.0) << "view " << k;   // 29 of 36 within 1 px (vpDot2 strays by 16-21 px on 2 to 7
                                               // dots a view, those with a digit drawn inside)
    views.push_back(*d);
  }
  for (std::size_t k = 1; k < views.size(); ++k) {
    const auto m = imaging::matchById(views[0], views[k]);
    ASSERT_TRUE(m.ok());
    ASSERT_EQ(m->ids.size(), 36u);
    std::vector<cv::Point2d> a, b;
    for (Eigen::Index i = 0; i < 36; ++i) {
      a.emplace_back(m->first(0, i), m->first(1, i));
      b.emplace_back(m->second(0, i), m->second(1, i));
    }
    const cv::Mat H = cv::findHomography(a, b, 0);
    std::vector<cv::Point2d> mapped;
    cv::perspectiveTransform(a, mapped, H);
    double sum = 0;
    for (std::size_t i = 0; i < a.size(); ++i) sum += std::pow(cv::norm(mapped[i] - b[i]), 2);
    EXPECT_LT(std::sqrt(sum / 36), 1.0) << "views 1 and " << k + 1;
  }
}

// The projective method's stereo rig on real corners: OpenCV's 13 stereo pairs (left and right photos of the
// board, the rig fixed), pooled over the pairs, the corners undistorted to the linear cameras the method
// assumes: the left with OpenCV's calibration of the left camera (left_intrinsics.yml), the right with
// OpenCV's stereo calibration's right camera (intrinsics.yml, M2 D2), both read as opencv-pinhole. The
// fundamental matrix (uvs::projective's normalised 8 point) and the projective reconstruction (canonical
// cameras, triangulation) reproject every corner at the corner noise. Measured: 0.200 px RMS undistorted,
// 0.233 px on the raw pixels (the distortion within this board's part of the image is mild; the stereo
// calibration's left camera, D1 = (0.30, -1.04), does not describe these photos: 0.72 px). The right view's
// corners are numbered like the left's by the two views' resected poses (imaging::numberedLike).
TEST(RealPhotos, TheStereoRigsProjectiveReconstructionFitsTheRealCornersAtTheirNoise) {
  cv::FileStorage fs((kData / "intrinsics.yml").string(), cv::FileStorage::READ);
  cv::Mat K2, D2;
  fs["M2"] >> K2;
  fs["D2"] >> D2;
  const camera::OpenCvPinholeCamera right(
      K2.at<double>(0, 0), K2.at<double>(1, 1), K2.at<double>(0, 2), K2.at<double>(1, 2),
      camera::OpenCvDistortion::fromVector(std::vector<double>(D2.begin<double>(), D2.end<double>())), 640, 480);
  const auto left = io::readCentralCamera(kData / "left_intrinsics.yml");
  const auto linear = [](const camera::CentralCamera& cam, const Vector2d& p) {  // the undistorted pixel
    Vector3d s;
    EXPECT_TRUE(cam.lift(p, s));
    return Vector2d(cam.fx() * s.x() / s.z() + cam.cx(), cam.fy() * s.y() / s.z() + cam.cy());
  };
  std::vector<Vector2d> xl, xr, rawl, rawr;
  int pairs = 0, renumbered = 0;
  for (const std::string& v : kViews) {
    const auto a = imaging::detectChessboard(imaging::readGrayImage(kData / ("left" + v + ".jpg")), kBoard);
    const auto b = imaging::detectChessboard(imaging::readGrayImage(kData / ("right" + v + ".jpg")), kBoard);
    if (!a.ok() || !b.ok()) continue;
    ++pairs;
    const auto b_like_a = imaging::numberedLike(*left, *a, *b, &right);
    ASSERT_TRUE(b_like_a.ok()) << b_like_a.status().message;
    renumbered += b_like_a->pixels != b->pixels;
    const auto m = imaging::matchById(*a, *b_like_a);
    ASSERT_TRUE(m.ok());
    for (Eigen::Index i = 0; i < m->first.cols(); ++i) {
      rawl.push_back(m->first.col(i));
      rawr.push_back(m->second.col(i));
      xl.push_back(linear(*left, m->first.col(i)));
      xr.push_back(linear(right, m->second.col(i)));
    }
  }
  EXPECT_GE(pairs, 12);
  // One pair (left02 / right02: the board's rows within 2 deg of the image's vertical) is numbered by the
  // image rule differently in the two photos; the resected poses number it alike.
  EXPECT_EQ(renumbered, 1);
  const auto residualRms = [](const std::vector<Vector2d>& l, const std::vector<Vector2d>& r) {
    Eigen::Matrix2Xd x(2, l.size()), xp(2, r.size());
    for (std::size_t i = 0; i < l.size(); ++i) x.col(static_cast<Eigen::Index>(i)) = l[i], xp.col(static_cast<Eigen::Index>(i)) = r[i];
    const auto F = projective::fundamentalMatrix(x, xp);
    EXPECT_TRUE(F.ok());
    projective::Matrix34 P, Pp;
    projective::canonicalCameras(*F, P, Pp);
    double sum = 0;
    for (Eigen::Index i = 0; i < x.cols(); ++i) {
      const projective::Vector4d M = projective::triangulate(P, Pp, x.col(i), xp.col(i));
      Vector2d a, b;
      EXPECT_TRUE(projective::projectPoint(P, M, a) && projective::projectPoint(Pp, M, b));
      sum += (a - x.col(i)).squaredNorm() + (b - xp.col(i)).squaredNorm();
    }
    return std::sqrt(sum / static_cast<double>(2 * x.cols()));
  };
  const double undistorted = residualRms(xl, xr), raw = residualRms(rawl, rawr);
  ::testing::Test::RecordProperty("stereo pairs, corners, reprojection RMS undistorted / raw (px)",
                                  std::to_string(pairs) + ", " + std::to_string(xl.size()) + ", " +
                                      std::to_string(undistorted) + " / " + std::to_string(raw));
  std::printf("stereo: %d pairs, %zu corners, projective reconstruction RMS %.3f px undistorted, %.3f px raw\n", pairs,
              xl.size(), undistorted, raw);
  EXPECT_LT(undistorted, 0.3);
  EXPECT_LT(undistorted, raw);
}

// The homography method (Vargas, Malis) on the 78 real pairs: the corners lifted with OpenCV's calibration to
// normalised coordinates, the homography of each pair (uvs's normalised DLT), its analytical decomposition and
// the visibility test. Against OpenCV's resections of the two views: the true decomposition is always among
// the visible ones; when visibility leaves one alone it is the true one (the false one detected by
// visibility, never the true one removed). Measured: the true one visible in all 78 (rotation error median
// 0.20 deg, worst 1.66 deg), visibility alone decides in 51, the true one each time; in the other 27 both stay
// visible, the case the method's mean of the two and its switch are for.
TEST(RealPhotos, TheHomographyDecompositionOfRealPairsKeepsTheTrueSolutionVisible) {
  const uvs_test::BoardViews b = loadLeftViews();
  ASSERT_EQ(b.pixels.size(), kViews.size());
  int pairs = 0, unique = 0, unique_true = 0, true_visible = 0;
  std::vector<double> errors;
  for (std::size_t j = 0; j < b.pixels.size(); ++j)    // F*: the goal view j
    for (std::size_t i = 0; i < b.pixels.size(); ++i) {  // F: the current view i
      if (i <= j) continue;
      const Eigen::Index n = b.pixels[i].cols();
      Eigen::Matrix2Xd m_star(2, n), m(2, n);
      for (Eigen::Index k = 0; k < n; ++k) {
        Eigen::Vector2d a, c;
        ASSERT_TRUE(b.camera->toVirtualPlane(b.pixels[j].col(k), a) && b.camera->toVirtualPlane(b.pixels[i].col(k), c));
        m_star.col(k) = a;
        m.col(k) = c;
      }
      const auto H = homography::estimateHomography(m_star, m);
      ASSERT_TRUE(H.ok()) << H.status().message;
      const auto visible = homography::visibleSolutions(homography::decompose(homography::normalise(*H)), m_star, m);
      ASSERT_FALSE(visible.empty()) << i << ", " << j;
      ++pairs;
      const Eigen::Matrix3d R_true = b.cRo[i] * b.cRo[j].transpose();  // cMc*'s rotation
      double best = 1e9;
      for (const auto& v : visible) best = std::min(best, uvs_test::angleDeg(v.R.transpose() * R_true));
      errors.push_back(best);
      true_visible += best < 2.0;
      if (visible.size() == 1) {
        ++unique;
        unique_true += best < 2.0;
      }
    }
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2], worst = errors.back();
  ::testing::Test::RecordProperty("pairs, true decomposition visible (2 deg), visibility alone decides, of those true; "
                                  "rotation error of the true one: median, worst (deg)",
                                  std::to_string(pairs) + ", " + std::to_string(true_visible) + ", " +
                                      std::to_string(unique) + ", " + std::to_string(unique_true) + "; " +
                                      std::to_string(median) + ", " + std::to_string(worst));
  std::printf("homography: %d pairs, true visible in %d, unique in %d (true in %d); error median %.3f, worst %.3f deg\n",
              pairs, true_visible, unique, unique_true, median, worst);
  EXPECT_EQ(pairs, 78);
  EXPECT_EQ(true_visible, pairs);
  EXPECT_EQ(unique_true, unique);
}

// The homography servo (Vargas, Malis) along ViSP's real cube sequence (visp-images-data, read in place: 80
// frames, 384 x 288, twelve white dots on the perimeter of a 4 x 4 grid on a black square). The dots tracked
// by uvs::imaging::DotTracker from start pixels in frame 0; the goal F* is the last frame and the current
// views are the frames in order, as the servo would see them on its way. The sequence's calibration is not
// published, so it is computed from the sequence itself, independently of uvs: OpenCV's calibrateCamera on the
// dots' layout (equally spaced, up to scale; no distortion; 0.10 px RMS), which also gives every frame's
// resection (a consistency check with the same K, not a ground truth: moved by one of its sigmas, about 18 px
// in focal length, the rotation errors double). Against those, in the 64 frames with |t|/d* >= 0.1 (nearer
// the goal the two solutions meet and their normals are noise; 7 of the 64 repeat an earlier frame): the
// servo's continuity labels keep the resection's candidate under one label in every frame; visibility rules
// neither candidate out in any of them, so the servo does not decide there and runs the paper's mean law;
// where the normals are well determined (|t|/d* >= 0.3, 54 frames) the other candidate is at least twice as
// far from the resection's rotation and its normal at least twice as far from the plane's. (Measured: the
// rotation ratio 2.6 or more, the kept normal within 5.6 deg of the plane's and the other's 25 deg or more
// away; the kept rotation's error median 3.3 deg, worst 8.0: the 12-dot homography's, at 0.1 px of noise, as an
// independent Monte Carlo of the same pipeline reproduces; the resection's own relative rotation is good to
// 0.5 deg; the calibration 624, 601, 207, 122 px.)
TEST(RealPhotos, TheHomographyServosEstimateAlongViSPsRealCubeSequence) {
  const std::string pattern = "/usr/share/visp-images-data/ViSP-images/cube/image.%04d.pgm";
  ASSERT_TRUE(std::filesystem::exists("/usr/share/visp-images-data/ViSP-images/cube/image.0000.pgm"))
      << "install visp-images-data (scripts/install-deps.sh)";
  const double start[12][2] = {{193.0, 86.7},  {208.5, 85.5},  {224.3, 84.5},  {239.7, 83.5},
                               {241.0, 98.3},  {242.2, 113.4}, {243.5, 128.5}, {227.6, 129.5},
                               {212.0, 130.7}, {196.3, 131.8}, {195.3, 116.8}, {194.0, 101.7}};
  const int grid[12][2] = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {3, 1}, {3, 2}, {3, 3}, {2, 3}, {1, 3}, {0, 3}, {0, 2}, {0, 1}};
  Eigen::Matrix2Xd expected(2, 12);
  std::vector<cv::Point3f> layout;
  for (int i = 0; i < 12; ++i) {
    expected.col(i) = Vector2d(start[i][0], start[i][1]);
    layout.emplace_back(static_cast<float>(grid[i][0]), static_cast<float>(grid[i][1]), 0.f);
  }
  imaging::DotTracker dots;
  std::vector<Eigen::Matrix2Xd> pixels;
  for (int k = 0; k < 80; ++k) {
    char name[128];
    std::snprintf(name, sizeof name, pattern.c_str(), k);
    const auto I = imaging::readGrayImage(name);
    Eigen::Matrix2Xd p;
    const auto st = k == 0 ? dots.initialise(I, expected) : dots.detect(I, p);
    ASSERT_TRUE(st.ok()) << "frame " << k << ": " << st.message;
    pixels.push_back(dots.pixels());
  }
  // The sequence's own calibration and resections (OpenCV).
  std::vector<std::vector<cv::Point3f>> objects(pixels.size(), layout);
  std::vector<std::vector<cv::Point2f>> images;
  for (const auto& p : pixels) {
    images.emplace_back();
    for (int i = 0; i < 12; ++i) images.back().emplace_back(static_cast<float>(p(0, i)), static_cast<float>(p(1, i)));
  }
  cv::Mat K = (cv::Mat_<double>(3, 3) << 600, 0, 192, 0, 600, 144, 0, 0, 1), dist, sd_in, sd_ex, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  const double rms = cv::calibrateCamera(objects, images, cv::Size(384, 288), K, dist, rvecs, tvecs, sd_in, sd_ex,
                                         per_view, cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_ZERO_TANGENT_DIST |
                                                       cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3);
  ASSERT_LT(rms, 0.2);  // the layout holds: 0.1 px
  std::vector<Eigen::Matrix3d> cRo;
  std::vector<Vector3d> cto;
  for (std::size_t k = 0; k < rvecs.size(); ++k) {
    cv::Mat R;
    cv::Rodrigues(rvecs[k], R);
    Eigen::Matrix3d Re;
    cv::cv2eigen(R, Re);
    cRo.push_back(Re);
    cto.emplace_back(tvecs[k].at<double>(0), tvecs[k].at<double>(1), tvecs[k].at<double>(2));
  }
  const std::size_t goal = pixels.size() - 1;
  const auto normalised = [&](const Eigen::Matrix2Xd& p) {
    Eigen::Matrix2Xd m(2, p.cols());
    for (Eigen::Index i = 0; i < p.cols(); ++i)
      m.col(i) = Vector2d((p(0, i) - K.at<double>(0, 2)) / K.at<double>(0, 0), (p(1, i) - K.at<double>(1, 2)) / K.at<double>(1, 1));
    return m;
  };
  const Eigen::Matrix2Xd m_star = normalised(pixels[goal]);
  Vector3d n_true = cRo[goal].col(2);  // the plane's normal in F*, facing the camera's side (d* > 0)
  if (n_true.dot(cto[goal]) < 0) n_true = -n_true;
  homography::HomographyServo servo;
  int checked = 0, far = 0, apart = 0, normals_apart = 0, both_visible = 0, decided = 0, decided_true = 0,
      true_label = -1, label_kept = 0, first_decision = -1;
  double worst_rotation = 0, worst_normal = 0, nearest_other_normal = 180;
  std::vector<double> errors;
  for (std::size_t k = 0; k < goal; ++k) {
    const homography::ServoStep s = servo.step(m_star, normalised(pixels[k]));
    ASSERT_TRUE(s.ok()) << "frame " << k << ": " << s.status.message;
    const Eigen::Matrix3d R_true = cRo[k] * cRo[goal].transpose();  // cMc*'s rotation
    const double t_over_d = (cto[k] - R_true * cto[goal]).norm() / n_true.dot(cto[goal]);
    if (s.believed_true && first_decision < 0) first_decision = static_cast<int>(k);
    if (t_over_d < 0.1) continue;  // near the goal the two solutions meet and their normals are noise
    ++checked;
    both_visible += s.a_visible && s.b_visible;
    const double e_a = uvs_test::angleDeg(s.a.R.transpose() * R_true), e_b = uvs_test::angleDeg(s.b.R.transpose() * R_true);
    const int label = e_a < e_b ? 0 : 1;  // the resection's candidate
    if (true_label < 0) true_label = label;
    label_kept += label == true_label;
    const homography::Solution& truth = label == 0 ? s.a : s.b;
    const homography::Solution& other = label == 0 ? s.b : s.a;
    errors.push_back(std::min(e_a, e_b));
    if (t_over_d >= 0.3) {  // the normals are well determined: the cue visibility does not use
      ++far;
      const double normal_true = uvs_test::angleDeg3(truth.n, n_true), normal_other = uvs_test::angleDeg3(other.n, n_true);
      worst_normal = std::max(worst_normal, normal_true);
      nearest_other_normal = std::min(nearest_other_normal, normal_other);
      normals_apart += normal_true < 0.5 * normal_other;
      apart += std::max(e_a, e_b) > 2 * std::min(e_a, e_b);
      worst_rotation = std::max(worst_rotation, std::min(e_a, e_b));
    }
    if (s.believed_true) ++decided, decided_true += *s.believed_true == label;
  }
  ASSERT_GT(checked, 50);
  std::sort(errors.begin(), errors.end());
  std::printf("cube: calibration %.1f %.1f %.1f %.1f (RMS %.3f px); %d frames with |t|/d* >= 0.1, both candidates "
              "visible in %d, decided in %d (true in %d); the resection's candidate one label in %d, its rotation "
              "error median %.2f deg; at |t|/d* >= 0.3 (%d frames): the other twice as far in %d, worst %.2f deg, its "
              "normal within %.2f deg, the other's %.1f deg or more away; first decision at frame %d\n",
              K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2), rms, checked, both_visible,
              decided, decided_true, label_kept, errors[errors.size() / 2], far, apart, worst_rotation, worst_normal,
              nearest_other_normal, first_decision);
  EXPECT_EQ(label_kept, checked);  // continuity keeps the physical solutions' labels on real frames
  EXPECT_EQ(apart, far);
  EXPECT_EQ(normals_apart, far);  // the resection's normal is the plane's, the other's at least twice as far off
  EXPECT_EQ(both_visible, checked);  // while the two are apart, visibility rules neither out
  EXPECT_EQ(decided_true, decided);  // so no decision there (and one, were it taken, must be the true one)
}

// AprilTags in a real photo: ViSP's AprilTag.pgm (visp-images-data, read in place: a sheet of twelve 36h11
// tags, ids 8-19, on a desk) through uvs::imaging::AprilTagCorners, the tags assigned by id. Every tag found;
// each corner checked against two others: OpenCV's own detector (cv::aruco, DICT_APRILTAG_36h11, its AprilTag
// corner refinement, which keeps the AprilTag library's convention of a pixel's centre at +1/2; an
// independent implementation), worst corner 0.44 px; and ViSP's published ground truth
// (ground_truth_detection.txt: (i, j) per corner, the same +1/2 convention), worst 0.29 px.
TEST(RealPhotos, AprilTagsInAViSPPhotoAgreeWithOpenCvAndTheGroundTruth) {
  const std::filesystem::path dir = "/usr/share/visp-images-data/ViSP-images/AprilTag";
  ASSERT_TRUE(std::filesystem::exists(dir / "AprilTag.pgm")) << "install visp-images-data (scripts/install-deps.sh)";
  std::vector<int> ids;
  for (int id = 8; id <= 19; ++id) ids.push_back(id);
  const auto I = imaging::readGrayImage(dir / "AprilTag.pgm");
  imaging::AprilTagCorners tags(ids, imaging::AprilTagCorners::Assignment::by_id);
  const auto st = tags.initialise(I, Eigen::Matrix2Xd::Zero(2, 48));
  ASSERT_TRUE(st.ok()) << st.message;
  const Eigen::Matrix2Xd& uvs_corners = tags.pixels();
  // OpenCV's detector, corners refined to sub-pixel.
  const cv::Mat gray(static_cast<int>(I.getHeight()), static_cast<int>(I.getWidth()), CV_8UC1, const_cast<unsigned char*>(I.bitmap));
  std::vector<std::vector<cv::Point2f>> found;
  std::vector<int> found_ids;
  const auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_APRILTAG;
  cv::aruco::detectMarkers(gray, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11), found, found_ids, params);
  // ViSP's ground truth: "36h11_id:_N" then four corners.
  std::map<int, std::vector<Vector2d>> truth;
  {
    std::ifstream in(dir / "ground_truth_detection.txt");
    std::string label;
    while (in >> label) {
      const int id = std::stoi(label.substr(label.rfind('_') + 1));
      for (int c = 0; c < 4; ++c) {
        double u, v;
        in >> u >> v;
        truth[id].emplace_back(v - 0.5, u - 0.5);  // the file gives (i, j): row, column
      }
    }
  }
  int compared_cv = 0, compared_truth = 0;
  double worst_cv = 0, worst_truth = 0;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    std::vector<Vector2d> mine;
    for (int c = 0; c < 4; ++c) mine.push_back(uvs_corners.col(static_cast<Eigen::Index>(4 * k + c)));
    // Corner correspondence by nearest (the libraries number a tag's corners from different starts).
    const auto nearest = [&](const std::vector<Vector2d>& other, double& worst) {
      for (const Vector2d& p : mine) {
        double best = 1e9;
        for (const Vector2d& q : other) best = std::min(best, (p - q).norm());
        worst = std::max(worst, best);
      }
    };
    for (std::size_t j = 0; j < found_ids.size(); ++j) {
      if (found_ids[j] != ids[k]) continue;
      std::vector<Vector2d> theirs;
      for (const auto& q : found[j]) theirs.emplace_back(q.x - 0.5, q.y - 0.5);  // its AprilTag refinement: centre at +1/2
      nearest(theirs, worst_cv);
      ++compared_cv;
    }
    if (truth.count(ids[k])) {
      nearest(truth[ids[k]], worst_truth);
      ++compared_truth;
    }
  }
  std::printf("apriltag: %d tags against OpenCV (worst corner %.3f px), %d against the ground truth (%.3f px)\n",
              compared_cv, worst_cv, compared_truth, worst_truth);
  EXPECT_GE(compared_cv, 10);
  EXPECT_EQ(compared_truth, 12);
  EXPECT_LT(worst_cv, 0.6);     // measured 0.44 px
  EXPECT_LT(worst_truth, 0.5);  // measured 0.29 px
  // The board's one-shot detection: a tag of the board not in the photo is left out, the others kept as the
  // tracker found them.
  imaging::AprilTagBoard board;
  for (int id = 8; id <= 19; ++id) board.tags.push_back({id, 0.04, Vector2d(0.1 * (id % 4), 0.1 * (id / 4))});
  board.tags.push_back({30, 0.04, Vector2d(1, 1)});
  const auto d = imaging::detectAprilTags(I, board);
  ASSERT_TRUE(d.ok()) << d.status().message;
  ASSERT_EQ(d->ids.size(), 48u);
  for (std::size_t i = 0; i < 48; ++i) {
    EXPECT_EQ(d->ids[i], 4 * (8 + static_cast<int>(i) / 4) + static_cast<int>(i) % 4);
    EXPECT_LT((d->pixels.col(static_cast<Eigen::Index>(i)) - uvs_corners.col(static_cast<Eigen::Index>(i))).norm(), 1e-9);
  }
}

TEST(RealPhotos, AMissingPhotoOrNoBoardIsSaidClearly) {
  try {
    imaging::readGrayImage(kData / "left10.jpg");
    ADD_FAILURE() << "no error";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("left10.jpg: cannot be read as an image"), std::string::npos) << e.what();
  }
  const auto wrong = imaging::detectChessboard(imaging::readGrayImage(kData / "left01.jpg"), {7, 7, 0.025});
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message.find("no 7 x 7 chessboard"), std::string::npos);
  EXPECT_THROW(imaging::detectChessboard(imaging::readGrayImage(kData / "left01.jpg"), {2, 6, 0.025}),
               std::invalid_argument);
}

}  // namespace
