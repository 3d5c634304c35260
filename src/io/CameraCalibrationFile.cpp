#include "uvs/io/CameraCalibrationFile.h"

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "uvs/common/Error.h"

namespace uvs::io {

namespace {

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& problem) {
  throw common::InputError(file.string() + ": " + problem);
}

camera::DistortedCamera make(const std::filesystem::path& file, double fx, double fy, double cx, double cy, double skew,
                     double xi, const camera::RadTanDistortion& d, int width, int height) {
  for (double v : {fx, fy, cx, cy, skew, xi, d.k1, d.k2, d.p1, d.p2})
    if (!std::isfinite(v)) fail(file, "a calibration value is not finite");
  if (!(fx > 0 && fy > 0)) fail(file, "the focal lengths must be positive");
  if (!(xi >= 0 && xi <= 10)) fail(file, "xi must be in [0, 10] (got " + std::to_string(xi) + ")");
  if (width <= 0 || height <= 0) fail(file, "the image size is missing (image_width, image_height)");
  return camera::DistortedCamera(camera::UnifiedCamera(fx, fy, cx, cy, xi, width, height), skew, d);
}

camera::DistortedCamera readOpenCv(const std::filesystem::path& file, int fallback_width, int fallback_height) {
  cv::FileStorage fs;
  try {
    if (!fs.open(file.string(), cv::FileStorage::READ)) fail(file, "cannot be read as an OpenCV calibration");
  } catch (const cv::Exception& e) {
    fail(file, "not a valid OpenCV calibration file (" + e.msg + ")");
  }
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  if (K.empty()) fail(file, "camera_matrix: missing");
  if (K.rows != 3 || K.cols != 3) fail(file, "camera_matrix: must be 3x3");
  K.convertTo(K, CV_64F);
  camera::RadTanDistortion d;
  if (!D.empty()) {
    D.convertTo(D, CV_64F);
    if (D.total() != 4)
      fail(file, "distortion_coefficients: " + std::to_string(D.total()) +
                     " coefficients, a model uvs does not support (it reads cv::omnidir's 4: k1 k2 p1 p2)");
    d = {D.at<double>(0), D.at<double>(1), D.at<double>(2), D.at<double>(3)};
  }
  const cv::FileNode xi_node = fs["xi"];
  if (xi_node.empty()) fail(file, "xi: missing (not a cv::omnidir calibration)");
  double xi = 0.0;
  if (xi_node.isReal() || xi_node.isInt()) {
    xi = static_cast<double>(xi_node);
  } else {
    cv::Mat xm;
    xi_node >> xm;
    if (xm.total() != 1) fail(file, "xi: must be one number");
    xm.convertTo(xm, CV_64F);
    xi = xm.at<double>(0);
  }
  int width = fallback_width, height = fallback_height;
  if (!fs["image_width"].empty()) width = static_cast<int>(fs["image_width"]);
  if (!fs["image_height"].empty()) height = static_cast<int>(fs["image_height"]);
  if (!fs["image_size"].empty()) {
    std::vector<int> size;
    fs["image_size"] >> size;
    if (size.size() != 2) fail(file, "image_size: must be [width, height]");
    width = size[0];
    height = size[1];
  }
  if (std::abs(K.at<double>(1, 0)) + std::abs(K.at<double>(2, 0)) + std::abs(K.at<double>(2, 1)) > 0 ||
      K.at<double>(2, 2) != 1.0)
    fail(file, "camera_matrix: must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]]");
  return make(file, K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2), K.at<double>(0, 1),
              xi, d, width, height);
}

std::vector<double> numbers(const std::filesystem::path& file, const YAML::Node& node, const std::string& key,
                            std::size_t count) {
  if (!node[key]) fail(file, key + ": missing");
  std::vector<double> out;
  try {
    out = node[key].as<std::vector<double>>();
  } catch (const YAML::Exception&) {
    fail(file, key + ": must be a list of numbers");
  }
  if (out.size() != count)
    fail(file, key + ": must have " + std::to_string(count) + " numbers (got " + std::to_string(out.size()) + ")");
  return out;
}

camera::DistortedCamera readKalibr(const std::filesystem::path& file, const YAML::Node& root, const std::string& camera) {
  const YAML::Node cam = root[camera];
  if (!cam || !cam.IsMap()) fail(file, camera + ": no such camera in the camchain");
  const std::string where = camera + ".";
  const std::string model = cam["camera_model"] ? cam["camera_model"].as<std::string>() : "";
  const std::string dist = cam["distortion_model"] ? cam["distortion_model"].as<std::string>() : "none";
  double xi = 0.0, fu, fv, pu, pv;
  if (model == "omni") {
    const auto i = numbers(file, cam, "intrinsics", 5);
    xi = i[0], fu = i[1], fv = i[2], pu = i[3], pv = i[4];
  } else if (model == "pinhole") {
    const auto i = numbers(file, cam, "intrinsics", 4);
    fu = i[0], fv = i[1], pu = i[2], pv = i[3];
  } else {
    fail(file, where + "camera_model: \"" + model + "\" is not supported (uvs reads omni and pinhole)");
  }
  camera::RadTanDistortion d;
  if (dist == "radtan") {
    const auto c = numbers(file, cam, "distortion_coeffs", 4);
    d = {c[0], c[1], c[2], c[3]};
  } else if (dist != "none") {
    fail(file, where + "distortion_model: \"" + dist + "\" is not supported (uvs reads radtan and none)");
  }
  const auto res = numbers(file, cam, "resolution", 2);
  return make(file, fu, fv, pu, pv, 0.0, xi, d, static_cast<int>(res[0]), static_cast<int>(res[1]));
}

}  // namespace

camera::DistortedCamera readCameraCalibration(const std::filesystem::path& file, const std::string& camera,
                                      int fallback_width, int fallback_height) {
  std::ifstream in(file);
  if (!in) fail(file, "cannot open the calibration file");
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  if (s.rfind("%YAML:1.", 0) == 0 || s.find("<opencv_storage>") != std::string::npos)
    return readOpenCv(file, fallback_width, fallback_height);
  YAML::Node root;
  try {
    root = YAML::Load(s);
  } catch (const YAML::Exception& e) {
    fail(file, "not valid YAML (" + std::string(e.what()) + ")");
  }
  if (!root.IsMap()) fail(file, "neither an OpenCV calibration nor a kalibr camchain");
  if (root["camera_matrix"]) return readOpenCv(file, fallback_width, fallback_height);
  try {
    return readKalibr(file, root, camera);
  } catch (const YAML::Exception& e) {
    fail(file, "bad kalibr camchain (" + std::string(e.what()) + ")");
  }
}

}  // namespace uvs::io
