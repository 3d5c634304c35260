#include "experiments/common/Config.h"

#include <Eigen/Geometry>

#include "uvs/camera/CameraModels.h"

#include <algorithm>
#include "uvs/io/CameraCalibrationFile.h"

#include <visp3/core/vpMath.h>
#include <visp3/core/vpRotationMatrix.h>
#include <visp3/core/vpThetaUVector.h>
#include <visp3/core/vpTranslationVector.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <limits>

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

namespace {

constexpr const char* kUnifiedKeys[] = {"px", "py", "u0", "v0", "xi", "skew", "distortion"};

// The inline model of `camera` (its keys the model's parameter names, width and height), built by the
// camera factory: a value the model refuses is named by its constructor's message.
std::shared_ptr<const camera::CentralCamera> readInlineModel(ObjectReader& r, const std::string& name) {
  const std::vector<std::string>& names = camera::cameraParameterNames(name);
  const auto own = [&names](const std::string& key) { return std::find(names.begin(), names.end(), key) != names.end(); };
  for (const char* key : kUnifiedKeys)
    if (r.has(key) && !own(key)) r.fail(key, "not a parameter of the " + name + " model");
  auto need = [&r, &name](const std::string& key) {
    if (!r.has(key.c_str())) r.fail(key.c_str(), "missing (the " + name + " model needs it)");
  };
  Eigen::VectorXd p(static_cast<Eigen::Index>(names.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    need(names[i]);
    r.number(names[i].c_str(), p(static_cast<Eigen::Index>(i)), -kInf, kInf);
  }
  int width = 0, height = 0;
  need("width");
  need("height");
  r.integer("width", width, 1, 100000);
  r.integer("height", height, 1, 100000);
  r.finish();
  try {
    return camera::makeCamera(name, p, width, height);
  } catch (const std::invalid_argument& e) {
    // Named by the parameter the model's message names (its key), else by the model.
    const std::string what = e.what();
    for (const std::string& key : names) {
      const std::size_t at = what.find(key);
      const auto letter = [&what](std::size_t i) { return i < what.size() && std::isalnum(static_cast<unsigned char>(what[i])); };
      if (at != std::string::npos && !letter(at + key.size()) && (at == 0 || !letter(at - 1))) r.fail(key.c_str(), what);
    }
    r.fail("model", what);
  }
}

}  // namespace

camera::UnifiedCamera CameraConfig::make() const {
  if (model) throw std::logic_error("CameraConfig::make: the camera is the " + model->model() + " model, not the unified one");
  return {px, py, u0, v0, xi, width, height};
}

std::string CameraConfig::label() const {
  if (model) return model->model();
  char b[40];
  std::snprintf(b, sizeof b, "xi = %g", xi);
  return b;
}

camera::AnyCamera CameraConfig::controller() const {
  return model ? camera::AnyCamera(model) : camera::AnyCamera(make());
}

camera::AnyCamera CameraConfig::sensor() const {
  return model ? camera::AnyCamera(model) : camera::AnyCamera(makeReal());
}

void CameraConfig::read(ObjectReader r) {
  if (r.has("calibration")) {
    r.text("calibration", calibration);
    r.text("calibration_camera", calibration_camera);
    for (const char* key : {"px", "py", "u0", "v0", "xi", "width", "height", "skew", "distortion", "model"})
      if (r.has(key)) r.fail(key, "not allowed with calibration (the file gives it)");
    std::filesystem::path file(calibration);
    const std::filesystem::path dir = std::filesystem::path(r.source()).parent_path();
    if (file.is_relative() && !dir.empty() && std::filesystem::exists(dir / file)) file = dir / file;
    calibration = file.string();
    std::shared_ptr<const camera::CentralCamera> cam = io::readCentralCamera(file, calibration_camera);
    width = cam->width(), height = cam->height();
    if (const auto* d = dynamic_cast<const camera::UnifiedRadTanCamera*>(cam.get())) {
      px = d->ideal().fx(), py = d->ideal().fy(), u0 = d->ideal().cx(), v0 = d->ideal().cy();
      xi = d->ideal().xi();
      skew = d->skew();
      distortion = d->distortion();
    } else if (const auto* u = dynamic_cast<const camera::UnifiedCamera*>(cam.get())) {
      px = u->fx(), py = u->fy(), u0 = u->cx(), v0 = u->cy(), xi = u->xi();
    } else {
      const camera::CentralCamera::Intrinsics k = cam->intrinsics();
      px = k.fx, py = k.fy, u0 = k.cx, v0 = k.cy;
      model = std::move(cam);
    }
    r.finish();
    return;
  }
  std::string name = "unified";
  if (r.has("model")) {
    r.text("model", name);
    try {
      camera::cameraParameterNames(name);
    } catch (const std::invalid_argument& e) {
      r.fail("model", e.what());
    }
    if (name != "unified") {
      model = readInlineModel(r, name);
      width = model->width(), height = model->height();
      const camera::CentralCamera::Intrinsics k = model->intrinsics();
      px = k.fx, py = k.fy, u0 = k.cx, v0 = k.cy;
      return;
    }
  }
  r.number("skew", skew, -kInf, kInf);
  if (r.has("distortion")) {
    ObjectReader d = r.child("distortion");
    d.number("k1", distortion.k1, -10.0, 10.0);
    d.number("k2", distortion.k2, -10.0, 10.0);
    d.number("p1", distortion.p1, -1.0, 1.0);
    d.number("p2", distortion.p2, -1.0, 1.0);
    d.finish();
  }
  r.number("px", px, 0.0, kInf, true);
  r.number("py", py, 0.0, kInf, true);
  r.number("u0", u0, -kInf, kInf);
  r.number("v0", v0, -kInf, kInf);
  r.number("xi", xi, 0.0, 10.0);
  r.integer("width", width, 1, 100000);
  r.integer("height", height, 1, 100000);
  r.finish();
}

nlohmann::json CameraConfig::toJson() const {
  if (model) {
    nlohmann::json j = {{"model", model->model()}};
    const std::vector<std::string> names = model->parameterNames();
    const Eigen::VectorXd q = model->parameters();
    for (std::size_t i = 0; i < names.size(); ++i) j[names[i]] = q(static_cast<Eigen::Index>(i));
    j["width"] = width;
    j["height"] = height;
    return j;
  }
  nlohmann::json j = {{"px", px}, {"py", py}, {"u0", u0}, {"v0", v0}, {"xi", xi}, {"width", width}, {"height", height}};
  if (skew != 0.0) j["skew"] = skew;
  if (!distortion.isZero())
    j["distortion"] = {{"k1", distortion.k1}, {"k2", distortion.k2}, {"p1", distortion.p1}, {"p2", distortion.p2}};
  return j;
}

void FaultsConfig::read(ObjectReader r) {
  sim::MeasurementFaults& m = measurement;
  r.integer("latency_periods", m.latency_periods, 0, 100);
  r.number("drop_rate", m.drop_rate, 0.0, 0.99);
  r.number("outlier_rate", m.outlier_rate, 0.0, 1.0);
  if (r.has("outlier_px")) {
    std::vector<double> px;
    r.numbers("outlier_px", px, 2, 0.0, 10000.0);
    if (!(px[0] > 0) || !(px[1] >= px[0])) r.fail("outlier_px", "must be [min, max] with 0 < min <= max");
    m.outlier_min_px = px[0];
    m.outlier_max_px = px[1];
  }
  r.number("swap_rate", m.swap_rate, 0.0, 1.0);
  if (r.has("occlusion")) {
    const nlohmann::json& list = r.raw("occlusion");
    if (!list.is_array()) r.fail("occlusion", "must be a list of {feature, from_s, to_s}");
    for (std::size_t i = 0; i < list.size(); ++i) {
      ObjectReader o(list[i], r.source(), r.name("occlusion") + "[" + std::to_string(i + 1) + "]");
      sim::Occlusion occ;
      int feature = 1;
      o.integer("feature", feature, 1, 100000);
      occ.feature = feature - 1;
      o.number("from_s", occ.from_s, 0.0, kInf);
      o.number("to_s", occ.to_s, 0.0, kInf);
      if (!(occ.to_s > occ.from_s)) o.fail("to_s", "must be after from_s");
      o.finish();
      m.occlusions.push_back(occ);
    }
  }
  sim::ActuationFaults& a = actuation;
  r.integer("actuation_delay_periods", a.delay_periods, 0, 64);
  if (joints) {
    r.number("max_acceleration", a.max_joint_acceleration, 0.0, 1e4);
    r.number("max_joint_speed", a.max_joint_speed, 0.0, 100.0);
  } else {
    if (r.has("max_acceleration")) {
      std::vector<double> v;
      r.numbers("max_acceleration", v, 2, 0.0, kInf);
      a.max_linear_acceleration = v[0];
      a.max_angular_acceleration = v[1];
    }
    if (r.has("max_speed")) {
      std::vector<double> v;
      r.numbers("max_speed", v, 2, 0.0, kInf);
      a.max_linear_speed = v[0];
      a.max_angular_speed = v[1];
    }
  }
  r.boolean("compensation", compensation);
  r.finish();
}

void FaultsConfig::checkFeatures(const ObjectReader& r, std::size_t n) const {
  for (const sim::Occlusion& o : measurement.occlusions)
    if (o.feature >= static_cast<int>(n))
      r.fail("faults", "occlusion of feature " + std::to_string(o.feature + 1) + ": the scene has " + std::to_string(n) +
                           " points");
}

nlohmann::json FaultsConfig::toJson() const {
  nlohmann::json occ = nlohmann::json::array();
  for (const sim::Occlusion& o : measurement.occlusions)
    occ.push_back({{"feature", o.feature + 1}, {"from_s", o.from_s}, {"to_s", o.to_s}});
  nlohmann::json j = {{"latency_periods", measurement.latency_periods},
          {"drop_rate", measurement.drop_rate},
          {"outlier_rate", measurement.outlier_rate},
          {"outlier_px", {measurement.outlier_min_px, measurement.outlier_max_px}},
          {"swap_rate", measurement.swap_rate},
          {"occlusion", occ},
          {"actuation_delay_periods", actuation.delay_periods},
          {"max_acceleration", joints ? nlohmann::json(actuation.max_joint_acceleration)
                                      : nlohmann::json({actuation.max_linear_acceleration, actuation.max_angular_acceleration})},
          {"compensation", compensation}};
  if (joints) j["max_joint_speed"] = actuation.max_joint_speed;
  else j["max_speed"] = {actuation.max_linear_speed, actuation.max_angular_speed};
  return j;
}

nlohmann::json finiteOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

Eigen::Vector3d thetaU(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd a(R);
  return a.angle() * a.axis();
}

nlohmann::json faultsJson(const FaultsConfig& faults, const sim::FaultyPointSource* source,
                          const sim::FaultySimulatorCamera& robot, const servo::IbvsController* controller) {
  nlohmann::json j = faults.toJson();
  j["dropped_frames"] = source ? source->dropped() : 0;
  j["outliers_injected"] = source ? source->outliers() : 0;
  j["swaps_injected"] = source ? source->swaps() : 0;
  j["occluded_feature_periods"] = source ? source->occluded() : 0;
  j["plant_clipped_periods"] = robot.clippedPeriods();
  if (controller) {
    j["features_rejected"] = controller->rejectedFeatures();
    j["swaps_detected"] = controller->swapsDetected();
  }
  return j;
}

void IntrinsicsConfig::read(ObjectReader r, int width, int height) {
  const double f_max = 100.0 * std::max(width, height);
  r.number("px", px, 0.0, f_max, true);
  r.number("py", py, 0.0, f_max, true);
  r.number("u0", u0, -double(width), 2.0 * width);
  r.number("v0", v0, -double(height), 2.0 * height);
  r.finish();
}

nlohmann::json IntrinsicsConfig::toJson() const { return {{"px", px}, {"py", py}, {"u0", u0}, {"v0", v0}}; }

void PoseConfig::read(ObjectReader r) {
  r.vector3("position", position);
  r.vector3("axis", axis);
  r.number("angle_deg", angle_deg, -360.0, 360.0);
  if (!(axis.norm() > 0.0) && angle_deg != 0.0) r.fail("axis", "must be non-zero when angle_deg is not 0");
  if (!position.allFinite()) r.fail("position", "must be finite");
  r.finish();
}

nlohmann::json PoseConfig::toJson() const {
  return {{"position", vec(position)}, {"axis", vec(axis)}, {"angle_deg", angle_deg}};
}

vpHomogeneousMatrix PoseConfig::wMc() const {
  const Eigen::Vector3d u = axis.norm() > 0.0 ? axis.normalized() : Eigen::Vector3d::UnitZ();
  const double a = vpMath::rad(angle_deg);
  return vpHomogeneousMatrix(vpTranslationVector(position.x(), position.y(), position.z()),
                             vpThetaUVector(a * u.x(), a * u.y(), a * u.z()));
}

namespace {
constexpr NamedValue<PixelNoise::Model> kNoiseModels[] = {{"uniform", PixelNoise::Model::uniform},
                                                         {"gaussian", PixelNoise::Model::gaussian}};
}  // namespace

void NoiseConfig::read(ObjectReader r) {
  r.choice("model", model, kNoiseModels);
  r.number("amplitude_px", amplitude_px, 0.0, 1000.0);
  r.finish();
}

nlohmann::json NoiseConfig::toJson() const { return {{"model", nameOf(model, kNoiseModels)}, {"amplitude_px", amplitude_px}}; }

void readScenarioHeader(ObjectReader& r, std::string& name, std::string& description, std::uint64_t& seed) {
  r.text("name", name);
  r.text("description", description);
  r.seed("seed", seed);
}

nlohmann::json degreesJson(const Eigen::Matrix<double, 6, 1>& q) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) a.push_back(q(i) / kDeg);
  return a;
}

std::string numberText(double value) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", value);
  return b;
}

void checkPointsVisible(const std::string& source, const std::string& pose_name, const camera::CentralCamera& cam,
                        const std::vector<Eigen::Vector3d>& points, const vpHomogeneousMatrix& wMc, double margin_px) {
  const vpHomogeneousMatrix cMw = wMc.inverse();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const vpColVector X = cMw * vpColVector({points[i].x(), points[i].y(), points[i].z(), 1.0});
    Eigen::Vector2d p;
    const std::string which = source + ": " + pose_name + ": point " + std::to_string(i + 1);
    if (!cam.project(Eigen::Vector3d(X[0], X[1], X[2]), p))
    {
      const auto* u = dynamic_cast<const camera::UnifiedCamera*>(&cam);
      throw common::InputError(which + " is not projectable by the camera (" +
                               (u ? "xi = " + std::to_string(u->xi()) : cam.model() + " model") + ") from this pose");
    }
    if (!cam.isInsideImage(p, margin_px))
      throw common::InputError(which + " projects to (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) +
                       "), outside the " + std::to_string(cam.width()) + "x" + std::to_string(cam.height()) + " image");
  }
}

double rotationErrorDeg(const vpHomogeneousMatrix& aMb, const vpHomogeneousMatrix& aMc) {
  const vpThetaUVector tu((aMb.inverse() * aMc).getRotationMatrix());
  return vpMath::deg(std::sqrt(tu.sumSquare()));
}

double translationError(const vpHomogeneousMatrix& aMb, const vpHomogeneousMatrix& aMc) {
  return (aMb.getTranslationVector() - aMc.getTranslationVector()).frobeniusNorm();
}

}  // namespace uvs::experiments
