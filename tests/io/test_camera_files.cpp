// Calibration files of every central camera model uvs has, in the formats they come in: CamOdoCal's YAML
// (MEI, KANNALA_BRANDT, PINHOLE), kalibr's camchain (pinhole, omni, ds, eucm with radtan, equidistant, none),
// OpenCV's fisheye FileStorage, ROS camera_info, ViSP's XML. The parameter values are published calibrations
// of real cameras (LVI-SAM's MEI fisheye, TUM VI's fisheye in KB, DS and EUCM); each camera read projects as
// an independent implementation of its model does (cv::omnidir, cv::fisheye, ViSP's vpMeterPixelConversion),
// and the files uvs cannot read are refused naming the model, the key and the file.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/core.hpp>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpXmlParserCamera.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "../common/TempFiles.h"
#include "uvs/common/Error.h"
#include "uvs/io/CameraCalibrationFile.h"

namespace {

using namespace uvs;
using Eigen::Vector2d;
using Eigen::Vector3d;

std::filesystem::path tempDir() { return uvs_test::freshTempDir("uvs_test_camera_files"); }
using uvs_test::write;

std::string refusal(const std::filesystem::path& file, const std::string& camera = "cam0") {
  try {
    io::readCentralCamera(file, camera);
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "no error";
}

// Points in front of the image plane, up to 80 deg off the axis.
std::vector<Vector3d> frontPoints() {
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vector3d> v;
  for (int i = 0; i < 500; ++i) {
    const double t = 80.0 * EIGEN_PI / 180 * std::sqrt(u(g)), a = 2 * EIGEN_PI * u(g);
    v.emplace_back(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t));
  }
  return v;
}

void expectFisheyeProjection(const camera::CentralCamera& cam) {
  ASSERT_EQ(cam.model(), "kannala-brandt");
  const Eigen::VectorXd q = cam.parameters();
  std::vector<cv::Point3d> object;
  for (const auto& X : frontPoints()) object.emplace_back(X.x(), X.y(), X.z());
  std::vector<cv::Point2d> image;
  cv::fisheye::projectPoints(object, image, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                             cv::Matx33d(q(0), 0, q(2), 0, q(1), q(3), 0, 0, 1), cv::Vec4d(q(4), q(5), q(6), q(7)));
  for (std::size_t i = 0; i < object.size(); ++i) {
    Vector2d p;
    ASSERT_TRUE(cam.project(Vector3d(object[i].x, object[i].y, object[i].z), p));
    EXPECT_LT((p - Vector2d(image[i].x, image[i].y)).norm(), 1e-9);
  }
}

// LVI-SAM's published fisheye calibration (CamOdoCal MEI, 720 x 540, xi 1.99).
TEST(CameraFiles, CamOdoCalMeiProjectsAsOpenCvOmnidir) {
  const auto dir = tempDir();
  const auto f = write(dir, "mei.yaml",
                       "%YAML:1.0\n---\nmodel_type: MEI\ncamera_name: camera\nimage_width: 720\nimage_height: 540\n"
                       "mirror_parameters:\n   xi: 1.9926618269451453\ndistortion_parameters:\n"
                       "   k1: -0.0399258932468764\n   k2: 0.15160828121223818\n   p1: 0.00017756967825777937\n"
                       "   p2: -0.0011531239076798612\nprojection_parameters:\n   gamma1: 669.8940458885896\n"
                       "   gamma2: 669.1450614220616\n   u0: 377.9459252967363\n   v0: 279.63655686698144\n");
  const auto cam = io::readCentralCamera(f);
  ASSERT_EQ(cam->model(), "unified-radtan");
  EXPECT_EQ(cam->width(), 720);
  const Eigen::VectorXd q = cam->parameters();
  EXPECT_DOUBLE_EQ(q(4), 1.9926618269451453);
  std::vector<cv::Vec3d> object;
  for (const auto& X : frontPoints()) object.emplace_back(X.x(), X.y(), X.z());
  std::vector<cv::Vec2d> image;
  cv::omnidir::projectPoints(object, image, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                             cv::Matx33d(q(0), 0, q(2), 0, q(1), q(3), 0, 0, 1), q(4), cv::Vec4d(q(5), q(6), q(7), q(8)));
  for (std::size_t i = 0; i < object.size(); ++i) {
    Vector2d p;
    ASSERT_TRUE(cam->project(Vector3d(object[i][0], object[i][1], object[i][2]), p));
    EXPECT_LT((p - Vector2d(image[i][0], image[i][1])).norm(), 1e-9);
  }
  // The loops that take the unified model read it too.
  EXPECT_DOUBLE_EQ(io::readCameraCalibration(f).ideal().xi(), 1.9926618269451453);
  // A key missing: named.
  const auto g = write(dir, "mei_noxi.yaml",
                       "%YAML:1.0\n---\nmodel_type: MEI\nimage_width: 720\nimage_height: 540\n"
                       "distortion_parameters:\n   k1: 0\n   k2: 0\n   p1: 0\n   p2: 0\n"
                       "projection_parameters:\n   gamma1: 600\n   gamma2: 600\n   u0: 360\n   v0: 270\n");
  EXPECT_NE(refusal(g).find("mirror_parameters.xi: missing"), std::string::npos) << refusal(g);
  std::filesystem::remove_all(dir);
}

// TUM VI's fisheye in Kannala-Brandt, in CamOdoCal's form (θ_d = θ + k2 θ³ + ..., mu, mv), kalibr's
// (pinhole + equidistant), OpenCV's FileStorage (distortion_model: fisheye) and ROS camera_info
// (equidistant): the same camera each time, projecting as cv::fisheye does.
TEST(CameraFiles, KannalaBrandtInEveryFormatProjectsAsOpenCvFisheye) {
  const auto dir = tempDir();
  const std::string k = "0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202, 0.00020293673591811182";
  const auto camodocal = write(dir, "kb.yaml",
                               "%YAML:1.0\n---\nmodel_type: KANNALA_BRANDT\ncamera_name: cam0\nimage_width: 512\n"
                               "image_height: 512\nprojection_parameters:\n   k2: 0.0034823894022493434\n"
                               "   k3: 0.0007150348452162257\n   k4: -0.0020532361418706202\n"
                               "   k5: 0.00020293673591811182\n   mu: 190.97847715128717\n   mv: 190.9733070521226\n"
                               "   u0: 254.93170605935475\n   v0: 256.8974428996504\n");
  const auto kalibr = write(dir, "camchain.yaml",
                            "cam0:\n  camera_model: pinhole\n  intrinsics: [190.97847715128717, 190.9733070521226, "
                            "254.93170605935475, 256.8974428996504]\n  distortion_model: equidistant\n"
                            "  distortion_coeffs: [" + k + "]\n  resolution: [512, 512]\n");
  const auto ros = write(dir, "camera_info.yaml",
                         "image_width: 512\nimage_height: 512\ncamera_name: cam0\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
                         "  data: [190.97847715128717, 0, 254.93170605935475, 0, 190.9733070521226, 256.8974428996504, 0, 0, 1]\n"
                         "distortion_model: equidistant\ndistortion_coefficients:\n  rows: 1\n  cols: 4\n  data: [" + k + "]\n");
  {
    cv::FileStorage fs((dir / "fisheye.yaml").string(), cv::FileStorage::WRITE);
    fs << "camera_matrix" << cv::Mat(cv::Matx33d(190.97847715128717, 0, 254.93170605935475, 0, 190.9733070521226,
                                                 256.8974428996504, 0, 0, 1));
    fs << "distortion_coefficients"
       << cv::Mat(cv::Matx14d(0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202, 0.00020293673591811182));
    fs << "distortion_model" << "fisheye";
    fs << "image_width" << 512 << "image_height" << 512;
  }
  Eigen::VectorXd first;
  for (const auto& f : {camodocal, kalibr, ros, dir / "fisheye.yaml"}) {
    const auto cam = io::readCentralCamera(f);
    expectFisheyeProjection(*cam);
    if (first.size() == 0) first = cam->parameters();
    EXPECT_LT((cam->parameters() - first).norm(), 1e-12) << f;
  }
  // The unified-model loops refuse it, naming the model.
  try {
    io::readCameraCalibration(kalibr);
    ADD_FAILURE() << "read";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the camera model is kannala-brandt"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// kalibr's ds and eucm (TUM VI's published values): read in kalibr's parameter order.
TEST(CameraFiles, KalibrDoubleSphereAndEucm) {
  const auto dir = tempDir();
  const auto f = write(dir, "camchain.yaml",
                       "cam0:\n  camera_model: ds\n  intrinsics: [-0.17213086034353243, 0.5931177593944744, "
                       "158.28600034966977, 158.2743455478755, 254.96116578191653, 256.8894218032305]\n"
                       "  distortion_model: none\n  resolution: [512, 512]\n"
                       "cam1:\n  camera_model: eucm\n  intrinsics: [0.6291060871161842, 1.0418067403139693, "
                       "191.14799816648748, 191.13150946585135, 254.95857715233118, 256.8815466235898]\n"
                       "  distortion_model: none\n  resolution: [512, 512]\n"
                       "cam2:\n  camera_model: fov\n  intrinsics: [0.9, 190, 190, 256, 256]\n  resolution: [512, 512]\n"
                       "cam3:\n  camera_model: ds\n  intrinsics: [0.1, 1.5, 158, 158, 255, 256]\n  resolution: [512, 512]\n");
  const auto ds = io::readCentralCamera(f, "cam0");
  ASSERT_EQ(ds->model(), "double-sphere");
  EXPECT_DOUBLE_EQ(ds->parameters()(4), -0.17213086034353243);  // xi
  EXPECT_DOUBLE_EQ(ds->parameters()(5), 0.5931177593944744);    // alpha
  EXPECT_DOUBLE_EQ(ds->parameters()(0), 158.28600034966977);
  const auto eu = io::readCentralCamera(f, "cam1");
  ASSERT_EQ(eu->model(), "eucm");
  EXPECT_DOUBLE_EQ(eu->parameters()(4), 0.6291060871161842);
  EXPECT_DOUBLE_EQ(eu->parameters()(5), 1.0418067403139693);
  // TUM VI's lens sees beyond 90 deg in both.
  EXPECT_GT(ds->fieldOfView().max_incidence, EIGEN_PI / 2);
  EXPECT_GT(eu->fieldOfView().max_incidence, EIGEN_PI / 2);
  EXPECT_NE(refusal(f, "cam2").find("camera_model: \"fov\" is not supported"), std::string::npos) << refusal(f, "cam2");
  EXPECT_NE(refusal(f, "cam2").find(f.string()), std::string::npos);
  EXPECT_NE(refusal(f, "cam3").find("alpha must be in [0, 1)"), std::string::npos) << refusal(f, "cam3");
  std::filesystem::remove_all(dir);
}

// ViSP's XML, written by ViSP's own parser, read back; each model projects as vpMeterPixelConversion does.
TEST(CameraFiles, VispXmlProjectsAsVisp) {
  const auto dir = tempDir();
  vpCameraParameters kb, persp;
  kb.initProjWithKannalaBrandtDistortion(190.97847715128717, 190.9733070521226, 254.93170605935475, 256.8974428996504,
                                         {0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202,
                                          0.00020293673591811182});
  persp.initPersProjWithDistortion(1089.9, 1090.1, 326.1, 230.5, -0.196, 0.204);
  vpXmlParserCamera w;
  ASSERT_EQ(w.save(kb, (dir / "kb.xml").string(), "fisheye", 512, 512), vpXmlParserCamera::SEQUENCE_OK);
  ASSERT_EQ(w.save(persp, (dir / "persp.xml").string(), "myCamera", 640, 480), vpXmlParserCamera::SEQUENCE_OK);
  const auto a = io::readCentralCamera(dir / "kb.xml", "fisheye");
  const auto b = io::readCentralCamera(dir / "persp.xml", "myCamera");
  ASSERT_EQ(a->model(), "kannala-brandt");
  ASSERT_EQ(b->model(), "unified-radtan");
  EXPECT_EQ(a->width(), 512);
  EXPECT_EQ(b->height(), 480);
  for (const auto& X : frontPoints()) {
    if (X.z() < 0.3) continue;  // ViSP's perspective models divide by z
    for (const auto& [cam, visp] : {std::pair{a.get(), &kb}, std::pair{b.get(), &persp}}) {
      double u = 0, v = 0;
      vpMeterPixelConversion::convertPoint(*visp, X.x() / X.z(), X.y() / X.z(), u, v);
      Vector2d p;
      ASSERT_TRUE(cam->project(X, p));
      EXPECT_LT((p - Vector2d(u, v)).norm(), 1e-9) << cam->model();
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(CameraFiles, UnknownModelsAreRefusedNamingThem) {
  const auto dir = tempDir();
  const auto s = write(dir, "scaramuzza.yaml", "%YAML:1.0\n---\nmodel_type: SCARAMUZZA\nimage_width: 640\nimage_height: 480\n");
  EXPECT_NE(refusal(s).find("model_type: \"SCARAMUZZA\" is not supported"), std::string::npos) << refusal(s);
  EXPECT_NE(refusal(s).find("scaramuzza.yaml"), std::string::npos);
  const auto r = write(dir, "rational.yaml",
                       "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
                       "  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\ndistortion_model: fov\n"
                       "distortion_coefficients:\n  rows: 1\n  cols: 1\n  data: [0.9]\n");
  EXPECT_NE(refusal(r).find("distortion_model: \"fov\" is not supported"), std::string::npos) << refusal(r);
  const auto m = write(dir, "noK.yaml", "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n");
  EXPECT_NE(refusal(m).find("camera_matrix.data: missing"), std::string::npos) << refusal(m);
  std::filesystem::remove_all(dir);
}

// A section of the wrong shape (a scalar where a map belongs) is refused naming the section, not by the
// parser's assertion (a fuzzed CamOdoCal file ended in OpenCV's "Assertion failed isMap()").
TEST(CameraFiles, ASectionOfTheWrongShapeIsRefusedNamingIt) {
  const auto dir = tempDir();
  const auto c = write(dir, "scalar.yaml",
                       "%YAML:1.0\n---\nmodel_type: PINHOLE\nimage_width: 640\nimage_height: 480\n"
                       "distortion_parameters:\n   k1: 0\n   k2: 0\n   p1: 0\n   p2: 0\n"
                       "projection_parameters: 7\n");
  EXPECT_NE(refusal(c).find("projection_parameters: must be a map"), std::string::npos) << refusal(c);
  EXPECT_NE(refusal(c).find("scalar.yaml"), std::string::npos);
  const auto r = write(dir, "ros_scalar.yaml",
                       "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
                       "  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\ndistortion_model: plumb_bob\n"
                       "distortion_coefficients: 3\n");
  EXPECT_NE(refusal(r).find("distortion_coefficients: must be a map {rows, cols, data}"), std::string::npos)
      << refusal(r);
  std::filesystem::remove_all(dir);
}

}  // namespace
