// OpenCV's pinhole calibration in the files it comes in: OpenCV's own sample calibration
// (tests/data/opencv-stereo/left_intrinsics.yml, from opencv-doc's samples/data: k1 k2 p1 p2 k3 with
// k3 = 0.238), its ROS camera_info form (plumb_bob, five coefficients), a rational_polynomial camera_info
// and an OpenCV file with the rational and thin-prism terms. Each is read as `opencv-pinhole` and projects
// within 1e-9 px of cv::projectPoints (the coefficients read by cv::FileStorage independently) and lifts
// within 1e-9 of cv::undistortPoints' rays over the whole image; the vectors OpenCV does not have, a tilted
// sensor and a skew with k3 are refused naming the key and the file.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "../common/TempFiles.h"
#include "uvs/common/Error.h"
#include "uvs/io/CameraCalibrationFile.h"

namespace {

using namespace uvs;
using Eigen::Vector2d;
using Eigen::Vector3d;

const std::filesystem::path kLeft = std::filesystem::path(UVS_TEST_DATA) / "opencv-stereo" / "left_intrinsics.yml";

std::filesystem::path tempDir() { return uvs_test::freshTempDir("uvs_test_opencv_files"); }
using uvs_test::write;

std::string refusal(const std::filesystem::path& file) {
  try {
    io::readCentralCamera(file);
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string list(const std::vector<double>& v) {
  std::ostringstream s;
  s.precision(17);
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  return s.str();
}

// The camera against OpenCV's own functions with K and D as given: projection of points over the image's
// field, lifting of a grid of pixels over the whole image.
void expectAgreesWithOpenCv(const camera::CentralCamera& cam, const cv::Matx33d& K, const std::vector<double>& D) {
  std::mt19937_64 g(17);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<cv::Point3d> object;
  std::vector<Vector3d> points;
  for (int i = 0; i < 1000; ++i) {  // rays through the image (from its pixel grid, lifted by the pinhole part)
    const Vector3d X((u(g) * cam.width() - K(0, 2)) / K(0, 0), (u(g) * cam.height() - K(1, 2)) / K(1, 1), 1.0);
    points.push_back(X * (0.5 + 3 * u(g)));
    object.emplace_back(points.back().x(), points.back().y(), points.back().z());
  }
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, image);
  double worst = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    Vector2d p;
    ASSERT_TRUE(cam.project(points[i], p));
    worst = std::max(worst, (p - Vector2d(image[i].x, image[i].y)).norm());
  }
  EXPECT_LT(worst, 1e-9);
  std::vector<cv::Point2d> pixels, rays;
  for (int v = 0; v <= cam.height(); v += 20)
    for (int c = 0; c <= cam.width(); c += 20) pixels.emplace_back(c, v);
  cv::undistortPoints(pixels, rays, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 2000, 1e-13));
  worst = 0;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    Vector3d s;
    ASSERT_TRUE(cam.lift(Vector2d(pixels[i].x, pixels[i].y), s)) << pixels[i];
    worst = std::max(worst, (Vector2d(s.x() / s.z(), s.y() / s.z()) - Vector2d(rays[i].x, rays[i].y)).norm());
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(OpenCvCalibrationFiles, OpenCvsSampleCalibrationIsReadWithK3) {
  const auto cam = io::readCentralCamera(kLeft);
  ASSERT_EQ(cam->model(), "opencv-pinhole");
  EXPECT_EQ(cam->width(), 640);
  EXPECT_EQ(cam->height(), 480);
  cv::FileStorage fs(kLeft.string(), cv::FileStorage::READ);
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  const std::vector<double> d(D.begin<double>(), D.end<double>());
  ASSERT_EQ(d.size(), 5u);
  EXPECT_GT(d[4], 0.2);  // k3 = 0.238
  EXPECT_DOUBLE_EQ(cam->parameters()(8), d[4]);
  expectAgreesWithOpenCv(*cam, cv::Matx33d(K), d);
}

TEST(OpenCvCalibrationFiles, RosCameraInfoPlumbBobAndRationalPolynomial) {
  const auto dir = tempDir();
  cv::FileStorage fs(kLeft.string(), cv::FileStorage::READ);
  cv::Mat Km, Dm;
  fs["camera_matrix"] >> Km;
  fs["distortion_coefficients"] >> Dm;
  const cv::Matx33d K(Km);
  const std::vector<double> plumb(Dm.begin<double>(), Dm.end<double>());
  const std::vector<double> rational = {0.61, -0.12, 8e-4, -5e-4, 0.021, 0.93, 0.08, 0.012};
  const std::string k = "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [" + list({K(0, 0), 0, K(0, 2), 0, K(1, 1), K(1, 2), 0, 0, 1}) + "]\n";
  for (const auto& [model, D] : {std::pair{std::string("plumb_bob"), plumb}, std::pair{std::string("rational_polynomial"), rational}}) {
    const auto f = write(dir, model + ".yaml",
                         "image_width: 640\nimage_height: 480\ncamera_name: left\n" + k + "distortion_model: " + model +
                             "\ndistortion_coefficients:\n  rows: 1\n  cols: " + std::to_string(D.size()) +
                             "\n  data: [" + list(D) + "]\n");
    const auto cam = io::readCentralCamera(f);
    ASSERT_EQ(cam->model(), "opencv-pinhole") << model;
    expectAgreesWithOpenCv(*cam, K, D);
  }
  // The wrong number of coefficients for the model named: refused with the count.
  const auto bad = write(dir, "bad.yaml", "image_width: 640\nimage_height: 480\n" + k +
                                              "distortion_model: rational_polynomial\ndistortion_coefficients:\n"
                                              "  rows: 1\n  cols: 5\n  data: [0.1, 0, 0, 0, 0.1]\n");
  EXPECT_NE(refusal(bad).find("rational_polynomial has 8"), std::string::npos) << refusal(bad);
  EXPECT_NE(refusal(bad).find("bad.yaml"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(OpenCvCalibrationFiles, RationalAndThinPrismFileStorage) {
  const auto dir = tempDir();
  const cv::Matx33d K(410, 0, 322, 0, 405, 241, 0, 0, 1);
  const std::vector<double> D = {0.61, -0.12, 8e-4, -5e-4, 0.021, 0.93, 0.08, 0.012, 1.2e-3, -2e-4, -9e-4, 1e-4};
  {
    cv::FileStorage out((dir / "prism.yml").string(), cv::FileStorage::WRITE);
    out << "image_width" << 640 << "image_height" << 480 << "camera_matrix" << cv::Mat(K)
        << "distortion_coefficients" << cv::Mat(D);
  }
  const auto cam = io::readCentralCamera(dir / "prism.yml");
  ASSERT_EQ(cam->model(), "opencv-pinhole");
  expectAgreesWithOpenCv(*cam, K, D);
  // Six coefficients, a tilted sensor, a skew with k3: refused naming the key.
  const auto writeD = [&](const std::string& name, const std::vector<double>& d, double skew) {
    cv::FileStorage out((dir / name).string(), cv::FileStorage::WRITE);
    out << "image_width" << 640 << "image_height" << 480
        << "camera_matrix" << cv::Mat(cv::Matx33d(410, skew, 322, 0, 405, 241, 0, 0, 1)) << "distortion_coefficients"
        << cv::Mat(d);
    return dir / name;
  };
  std::vector<double> tilted(14, 0.0);
  tilted[13] = 0.02;
  EXPECT_NE(refusal(writeD("six.yml", std::vector<double>(6, 0.01), 0)).find("distortion_coefficients: OpenCV distortion: 6 coefficients"),
            std::string::npos);
  EXPECT_NE(refusal(writeD("tilt.yml", tilted, 0)).find("tilted sensor"), std::string::npos);
  EXPECT_NE(refusal(writeD("skew.yml", {0.1, 0, 0, 0, 0.2}, 0.5)).find("camera_matrix: a skew with k3"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
