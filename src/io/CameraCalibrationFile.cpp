#include "uvs/io/CameraCalibrationFile.h"

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <vector>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpXmlParserCamera.h>

#include "uvs/camera/CameraFactory.h"
#include "uvs/common/Error.h"

namespace uvs::io {

namespace {

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& problem) {
  throw common::InputError(file.string() + ": " + problem);
}

using CameraPtr = std::unique_ptr<camera::CentralCamera>;

// Every model through the one factory (camera/CameraFactory.h): its name, its parameters in its order, the
// image; a value its constructor refuses is said as the file's problem.
CameraPtr build(const std::filesystem::path& file, const std::string& model, std::initializer_list<double> parameters,
                int width, int height) {
  for (double v : parameters)
    if (!std::isfinite(v)) fail(file, "a calibration value is not finite");
  if (width <= 0 || height <= 0) fail(file, "the image size is missing or not positive (image_width, image_height)");
  const std::vector<double> p(parameters);
  try {
    return camera::makeCamera(model, Eigen::Map<const Eigen::VectorXd>(p.data(), static_cast<Eigen::Index>(p.size())),
                              width, height);
  } catch (const std::invalid_argument& e) {
    fail(file, e.what());
  }
}

// The unified model with radtan distortion and skew (a pinhole camera with radtan for xi = 0).
CameraPtr make(const std::filesystem::path& file, double fx, double fy, double cx, double cy, double skew,
                     double xi, const camera::RadTanDistortion& d, int width, int height) {
  for (double v : {fx, fy, cx, cy, skew, xi, d.k1, d.k2, d.p1, d.p2})
    if (!std::isfinite(v)) fail(file, "a calibration value is not finite");
  if (!(fx > 0 && fy > 0)) fail(file, "the focal lengths must be positive");
  if (!(xi >= 0 && xi <= 10)) fail(file, "xi must be in [0, 10] (got " + std::to_string(xi) + ")");
  if (width <= 0 || height <= 0) fail(file, "the image size is missing (image_width, image_height)");
  return build(file, "unified-radtan", {fx, fy, cx, cy, xi, d.k1, d.k2, d.p1, d.p2, skew}, width, height);
}

CameraPtr makeKb(const std::filesystem::path& file, double fx, double fy, double cx, double cy, const Eigen::Vector4d& k,
                 int width, int height) {
  return build(file, "kannala-brandt", {fx, fy, cx, cy, k(0), k(1), k(2), k(3)}, width, height);
}

// OpenCV's pinhole model with k3 (and the rational k4..k6, the thin prism s1..s4): 5, 8, 12 or 14 coefficients.
CameraPtr makeOpenCvPinhole(const std::filesystem::path& file, double fx, double fy, double cx, double cy, double skew,
                            const std::vector<double>& c, int width, int height) {
  if (skew != 0.0) fail(file, "camera_matrix: a skew with k3 (or the rational, thin-prism terms) is not supported");
  camera::OpenCvDistortion d;
  try {
    d = camera::OpenCvDistortion::fromVector(c);
  } catch (const std::invalid_argument& e) {
    fail(file, std::string("distortion_coefficients: ") + e.what());
  }
  const auto a = d.asArray();
  return build(file, "opencv-pinhole",
               {fx, fy, cx, cy, a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11]}, width, height);
}

// Radtan's four (or five with k3 = 0) coefficients are Mei's model at xi = 0 (which keeps a skew); more are
// OpenCV's whole pinhole model.
bool radtanOnly(const std::vector<double>& c) { return c.size() == 0 || c.size() == 4 || (c.size() == 5 && c[4] == 0.0); }

double real(const std::filesystem::path& file, const cv::FileNode& parent, const std::string& section,
            const std::string& key) {
  if (!section.empty()) {  // a section of the wrong shape is named, not left to OpenCV's assertions
    const cv::FileNode s = parent[section];
    if (s.empty()) fail(file, section + "." + key + ": missing");
    if (!s.isMap()) fail(file, section + ": must be a map (of " + key + " and the other parameters)");
  }
  const cv::FileNode n = section.empty() ? parent[key] : parent[section][key];
  const std::string name = section.empty() ? key : section + "." + key;
  if (n.empty()) fail(file, name + ": missing");
  if (!n.isReal() && !n.isInt()) fail(file, name + ": must be a number");
  return static_cast<double>(n);
}

// CamOdoCal's camera files (cv::FileStorage YAML with `model_type`), as VINS-Fusion and many drivers use them.
CameraPtr readCamOdoCal(const std::filesystem::path& file, const cv::FileStorage& fs) {
  const std::string type = static_cast<std::string>(fs["model_type"]);
  const cv::FileNode root = fs.root();
  const int width = static_cast<int>(real(file, root, "", "image_width"));
  const int height = static_cast<int>(real(file, root, "", "image_height"));
  auto r = [&](const char* section, const char* key) { return real(file, root, section, key); };
  if (type == "MEI")
    return make(file, r("projection_parameters", "gamma1"), r("projection_parameters", "gamma2"),
                r("projection_parameters", "u0"), r("projection_parameters", "v0"), 0.0, r("mirror_parameters", "xi"),
                {r("distortion_parameters", "k1"), r("distortion_parameters", "k2"), r("distortion_parameters", "p1"),
                 r("distortion_parameters", "p2")},
                width, height);
  if (type == "PINHOLE")
    return make(file, r("projection_parameters", "fx"), r("projection_parameters", "fy"),
                r("projection_parameters", "cx"), r("projection_parameters", "cy"), 0.0, 0.0,
                {r("distortion_parameters", "k1"), r("distortion_parameters", "k2"), r("distortion_parameters", "p1"),
                 r("distortion_parameters", "p2")},
                width, height);
  if (type == "KANNALA_BRANDT")  // θ_d = θ + k2 θ³ + k3 θ⁵ + k4 θ⁷ + k5 θ⁹, focal lengths mu, mv
    return makeKb(file, r("projection_parameters", "mu"), r("projection_parameters", "mv"),
                  r("projection_parameters", "u0"), r("projection_parameters", "v0"),
                  Eigen::Vector4d(r("projection_parameters", "k2"), r("projection_parameters", "k3"),
                                  r("projection_parameters", "k4"), r("projection_parameters", "k5")),
                  width, height);
  fail(file, "model_type: \"" + type + "\" is not supported (uvs reads CamOdoCal's MEI, KANNALA_BRANDT and PINHOLE)");
}

// OpenCV's own files: cv::omnidir (with xi), cv::fisheye (`distortion_model: fisheye` or `equidistant`, 4
// coefficients), or the pinhole model (4 coefficients: Mei's at xi = 0; 5, 8, 12 or 14: opencv-pinhole).
CameraPtr readOpenCv(const std::filesystem::path& file, int fallback_width, int fallback_height) {
  cv::FileStorage fs;
  try {
    if (!fs.open(file.string(), cv::FileStorage::READ)) fail(file, "cannot be read as an OpenCV calibration");
  } catch (const cv::Exception& e) {
    fail(file, "not a valid OpenCV calibration file (" + e.msg + ")");
  }
  if (!fs["model_type"].empty()) return readCamOdoCal(file, fs);
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  if (K.empty()) fail(file, "camera_matrix: missing");
  if (K.rows != 3 || K.cols != 3) fail(file, "camera_matrix: must be 3x3");
  K.convertTo(K, CV_64F);
  std::vector<double> c;
  if (!D.empty()) {
    D.convertTo(D, CV_64F);
    c.assign(D.begin<double>(), D.end<double>());
  }
  std::string model = fs["distortion_model"].empty() ? "" : static_cast<std::string>(fs["distortion_model"]);
  const cv::FileNode xi_node = fs["xi"];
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
  const double fx = K.at<double>(0, 0), fy = K.at<double>(1, 1), cx = K.at<double>(0, 2), cy = K.at<double>(1, 2),
               skew = K.at<double>(0, 1);
  if (model == "fisheye" || model == "equidistant") {
    if (c.size() != 4) fail(file, "distortion_coefficients: a fisheye model needs 4 (k1 k2 k3 k4)");
    if (skew != 0.0) fail(file, "camera_matrix: a fisheye camera with skew is not supported");
    return makeKb(file, fx, fy, cx, cy, Eigen::Vector4d(c[0], c[1], c[2], c[3]), width, height);
  }
  if (!model.empty() && model != "radtan" && model != "plumb_bob")
    fail(file, "distortion_model: \"" + model + "\" is not supported (uvs reads radtan/plumb_bob, fisheye/equidistant)");
  double xi = 0.0;
  if (!xi_node.empty()) {
    if (xi_node.isReal() || xi_node.isInt()) {
      xi = static_cast<double>(xi_node);
    } else {
      cv::Mat xm;
      xi_node >> xm;
      if (xm.total() != 1) fail(file, "xi: must be one number");
      xm.convertTo(xm, CV_64F);
      xi = xm.at<double>(0);
    }
  }
  if (!radtanOnly(c)) {
    if (!xi_node.empty()) fail(file, "distortion_coefficients: cv::omnidir's model (xi) takes 4 (k1 k2 p1 p2)");
    return makeOpenCvPinhole(file, fx, fy, cx, cy, skew, c, width, height);
  }
  camera::RadTanDistortion d;
  if (c.size() == 4) d = {c[0], c[1], c[2], c[3]};
  return make(file, fx, fy, cx, cy, skew, xi, d, width, height);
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

CameraPtr readKalibr(const std::filesystem::path& file, const YAML::Node& root, const std::string& camera) {
  const YAML::Node cam = root[camera];
  if (!cam || !cam.IsMap()) fail(file, camera + ": no such camera in the camchain");
  const std::string where = camera + ".";
  const std::string model = cam["camera_model"] ? cam["camera_model"].as<std::string>() : "";
  const std::string dist = cam["distortion_model"] ? cam["distortion_model"].as<std::string>() : "none";
  const auto res = numbers(file, cam, "resolution", 2);
  const int width = static_cast<int>(res[0]), height = static_cast<int>(res[1]);
  auto noDistortion = [&] {
    if (dist != "none")
      fail(file, where + "distortion_model: \"" + dist + "\" with camera_model " + model + " is not supported (none)");
  };
  if (model == "ds") {  // intrinsics [xi, alpha, fu, fv, pu, pv]
    noDistortion();
    const auto i = numbers(file, cam, "intrinsics", 6);
    return build(file, "double-sphere", {i[2], i[3], i[4], i[5], i[0], i[1]}, width, height);
  }
  if (model == "eucm") {  // intrinsics [alpha, beta, fu, fv, pu, pv]
    noDistortion();
    const auto i = numbers(file, cam, "intrinsics", 6);
    return build(file, "eucm", {i[2], i[3], i[4], i[5], i[0], i[1]}, width, height);
  }
  double xi = 0.0, fu, fv, pu, pv;
  if (model == "omni") {
    const auto i = numbers(file, cam, "intrinsics", 5);
    xi = i[0], fu = i[1], fv = i[2], pu = i[3], pv = i[4];
  } else if (model == "pinhole") {
    const auto i = numbers(file, cam, "intrinsics", 4);
    fu = i[0], fv = i[1], pu = i[2], pv = i[3];
  } else {
    fail(file, where + "camera_model: \"" + model + "\" is not supported (uvs reads pinhole, omni, ds and eucm)");
  }
  if (dist == "equidistant") {
    if (model != "pinhole") fail(file, where + "distortion_model: equidistant goes with camera_model pinhole");
    const auto c = numbers(file, cam, "distortion_coeffs", 4);
    return makeKb(file, fu, fv, pu, pv, Eigen::Vector4d(c[0], c[1], c[2], c[3]), width, height);
  }
  camera::RadTanDistortion d;
  if (dist == "radtan") {
    const auto c = numbers(file, cam, "distortion_coeffs", 4);
    d = {c[0], c[1], c[2], c[3]};
  } else if (dist != "none") {
    fail(file, where + "distortion_model: \"" + dist + "\" is not supported (uvs reads radtan, equidistant and none)");
  }
  return make(file, fu, fv, pu, pv, 0.0, xi, d, width, height);
}

// A ROS camera_info YAML (camera_calibration's output): camera_matrix and distortion_coefficients as
// {rows, cols, data}, distortion_model plumb_bob or equidistant.
CameraPtr readRosCameraInfo(const std::filesystem::path& file, const YAML::Node& root) {
  auto data = [&](const char* key, std::size_t min_count) {
    if (!root[key]) fail(file, std::string(key) + ": missing");
    if (!root[key].IsMap()) fail(file, std::string(key) + ": must be a map {rows, cols, data}");
    if (!root[key]["data"]) fail(file, std::string(key) + ".data: missing");
    std::vector<double> v;
    try {
      v = root[key]["data"].as<std::vector<double>>();
    } catch (const YAML::Exception&) {
      fail(file, std::string(key) + ".data: must be a list of numbers");
    }
    if (v.size() < min_count) fail(file, std::string(key) + ".data: too few numbers");
    return v;
  };
  const std::vector<double> K = data("camera_matrix", 9), D = data("distortion_coefficients", 0);
  if (!root["image_width"] || !root["image_height"]) fail(file, "image_width, image_height: missing");
  const int width = root["image_width"].as<int>(), height = root["image_height"].as<int>();
  const std::string model = root["distortion_model"] ? root["distortion_model"].as<std::string>() : "plumb_bob";
  if (model == "equidistant") {
    if (D.size() != 4) fail(file, "distortion_coefficients: equidistant needs 4 (k1 k2 k3 k4)");
    return makeKb(file, K[0], K[4], K[2], K[5], Eigen::Vector4d(D[0], D[1], D[2], D[3]), width, height);
  }
  if (model != "plumb_bob" && model != "rational_polynomial")
    fail(file, "distortion_model: \"" + model +
                   "\" is not supported (uvs reads plumb_bob, rational_polynomial and equidistant)");
  if (model == "plumb_bob" && D.size() != 5 && !D.empty())
    fail(file, "distortion_coefficients: plumb_bob has 5 (k1 k2 p1 p2 k3), got " + std::to_string(D.size()));
  if (model == "rational_polynomial" && D.size() != 8)
    fail(file, "distortion_coefficients: rational_polynomial has 8 (k1 k2 p1 p2 k3 k4 k5 k6), got " +
                   std::to_string(D.size()));
  if (!radtanOnly(D)) return makeOpenCvPinhole(file, K[0], K[4], K[2], K[5], K[1], D, width, height);
  camera::RadTanDistortion d;
  if (!D.empty()) d = {D[0], D[1], D[2], D[3]};
  return make(file, K[0], K[4], K[2], K[5], K[1], 0.0, d, width, height);
}

// ViSP's camera XML, read by ViSP's own parser: its perspective models (without and with distortion; kud
// maps ideal to distorted normalised coordinates as radtan's k1) and its Kannala-Brandt model.
CameraPtr readVispXml(const std::filesystem::path& file, const std::string& camera) {
  const std::string text = [&] {
    std::ifstream in(file);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  auto tagged = [&](const std::string& value) { return text.find(">" + value + "<") != std::string::npos; };
  // The file's camera: the one named, else its first.
  std::string name = camera;
  if (!tagged(camera)) {
    const std::size_t a = text.find("<name>"), b = text.find("</name>");
    if (a == std::string::npos || b == std::string::npos) fail(file, "camera.name: missing");
    name = text.substr(a + 6, b - a - 6);
  }
  const std::size_t w0 = text.find("<image_width>"), h0 = text.find("<image_height>");
  const int width = w0 == std::string::npos ? 0 : std::atoi(text.c_str() + w0 + 13);
  const int height = h0 == std::string::npos ? 0 : std::atoi(text.c_str() + h0 + 14);
  struct Kind {
    const char* tag;
    vpCameraParameters::vpCameraParametersProjType type;
  };
  const Kind kinds[] = {{"ProjWithKannalaBrandtDistortion", vpCameraParameters::ProjWithKannalaBrandtDistortion},
                        {"perspectiveProjWithDistortion", vpCameraParameters::perspectiveProjWithDistortion},
                        {"perspectiveProjWithoutDistortion", vpCameraParameters::perspectiveProjWithoutDistortion}};
  for (const Kind& k : kinds) {
    if (!tagged(k.tag)) continue;
    vpXmlParserCamera parser;
    vpCameraParameters cam;
    if (parser.parse(cam, file.string(), name, k.type, static_cast<unsigned>(std::max(width, 0)),
                     static_cast<unsigned>(std::max(height, 0))) != vpXmlParserCamera::SEQUENCE_OK)
      fail(file, std::string("ViSP's parser cannot read camera \"") + name + "\" with model " + k.tag);
    const int w = static_cast<int>(parser.getWidth()), h = static_cast<int>(parser.getHeight());
    if (k.type == vpCameraParameters::ProjWithKannalaBrandtDistortion) {
      // ViSP writes k1..k5 with k5 = 0 (its projection uses four: θ_d = θ (1 + k1 θ² + ... + k4 θ⁸)).
      std::vector<double> c = cam.getKannalaBrandtDistortionCoefficients();
      if (c.size() == 5 && c[4] == 0.0) c.resize(4);
      if (c.size() != 4)
        fail(file, "the Kannala-Brandt model is read with 4 distortion coefficients, or 5 with k5 = 0 (got " +
                       std::to_string(c.size()) + ")");
      return makeKb(file, cam.get_px(), cam.get_py(), cam.get_u0(), cam.get_v0(), Eigen::Vector4d(c[0], c[1], c[2], c[3]), w, h);
    }
    camera::RadTanDistortion d;
    if (k.type == vpCameraParameters::perspectiveProjWithDistortion) d.k1 = cam.get_kud();
    return make(file, cam.get_px(), cam.get_py(), cam.get_u0(), cam.get_v0(), 0.0, 0.0, d, w, h);
  }
  fail(file, "model.type: none that uvs reads (perspectiveProjWithoutDistortion, perspectiveProjWithDistortion, "
             "ProjWithKannalaBrandtDistortion)");
}

}  // namespace

std::unique_ptr<camera::CentralCamera> readCentralCamera(const std::filesystem::path& file, const std::string& camera,
                                                         int fallback_width, int fallback_height) {
  std::ifstream in(file);
  if (!in) fail(file, "cannot open the calibration file");
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  if (s.rfind("%YAML:1.", 0) == 0 || s.find("<opencv_storage>") != std::string::npos)
    return readOpenCv(file, fallback_width, fallback_height);
  if (s.find("<root>") != std::string::npos && s.find("<camera>") != std::string::npos) return readVispXml(file, camera);
  YAML::Node root;
  try {
    root = YAML::Load(s);
  } catch (const YAML::Exception& e) {
    fail(file, "not valid YAML (" + std::string(e.what()) + ")");
  }
  if (!root.IsMap()) fail(file, "neither an OpenCV, CamOdoCal, ROS or ViSP calibration nor a kalibr camchain");
  try {
    if (root["camera_matrix"] && root["camera_matrix"].IsMap()) return readRosCameraInfo(file, root);
    if (root["camera_matrix"]) return readOpenCv(file, fallback_width, fallback_height);
    return readKalibr(file, root, camera);
  } catch (const YAML::Exception& e) {
    fail(file, "bad calibration YAML (" + std::string(e.what()) + ")");
  }
}

camera::UnifiedRadTanCamera readCameraCalibration(const std::filesystem::path& file, const std::string& camera,
                                              int fallback_width, int fallback_height) {
  const auto cam = readCentralCamera(file, camera, fallback_width, fallback_height);
  if (const auto* u = dynamic_cast<const camera::UnifiedRadTanCamera*>(cam.get())) return *u;
  fail(file, "the camera model is " + cam->model() + ": this loop takes the unified model (with radtan distortion) only");
}

}  // namespace uvs::io
