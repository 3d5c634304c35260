#include "experiments/homography/HomographyScenario.h"

#include <Eigen/Dense>

#include <cmath>
#include <limits>

#include "uvs/homography/Homography.h"

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {
constexpr NamedValue<homography::Mode> kModes[] = {
    {"mean", homography::Mode::mean}, {"switching", homography::Mode::switching}, {"oracle", homography::Mode::oracle}};
}  // namespace

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

void readDetection(ObjectReader d, HomographyScenario& s) {
  if (d.has("noise_px") && d.raw("noise_px").is_string()) {
    std::string v;
    d.text("noise_px", v);
    if (v != "auto") d.fail("noise_px", "must be auto or a number >= 0 (got \"" + v + "\")");
    s.detection_noise_px = -1;
  } else {
    double v = s.detection_noise_px < 0 ? 0.0 : s.detection_noise_px;
    const bool given = d.has("noise_px");
    d.number("noise_px", v, 0.0, 1e3);
    if (given) s.detection_noise_px = v;
  }
  d.number("threshold", s.detection_threshold, 0.0, 1e6, true);
  d.number("drift", s.detection_drift, 0.0, 1e3);
  d.boolean("revise", s.detection_revise);
  d.finish();
}

void readRange(ObjectReader& r, const char* key, std::array<double, 2>& range, double lo, double hi) {
  std::vector<double> v(range.begin(), range.end());
  r.numbers(key, v, 2, lo, hi);
  if (v[0] > v[1]) r.fail(key, "must be [low, high] with low <= high");
  range = {v[0], v[1]};
}

void readStudy(ObjectReader r, HomographyScenario::StudyRanges& st) {
  readRange(r, "rotation_deg", st.rotation_deg, 0.0, 170.0);
  r.number("lateral_m", st.lateral_m, 0.0, 10.0);
  readRange(r, "depth_m", st.depth_m, -10.0, 10.0);
  st.noise_levels_given = r.has("noise_levels_px");
  r.numbers("noise_levels_px", st.noise_levels_px, 0, 0.0, 100.0);  // refuses an empty list
  if (r.has("modes")) {
    const nlohmann::json& list = r.raw("modes");
    if (!list.is_array() || list.empty()) r.fail("modes", "must be a non-empty list of mean, switching, oracle");
    st.modes.clear();
    for (const auto& m : list) {
      if (!m.is_string()) r.fail("modes", "must be a list of mean, switching, oracle");
      bool found = false;
      for (const auto& nv : kModes)
        if (m.get<std::string>() == nv.name) st.modes.push_back(nv.value), found = true;
      if (!found) r.fail("modes", "must be a list of mean, switching, oracle (got \"" + m.get<std::string>() + "\")");
    }
  }
  r.number("reach_tolerance_m", st.reach_tolerance_m, 0.0, 10.0, true);
  r.number("reach_tolerance_deg", st.reach_tolerance_deg, 0.0, 180.0, true);
  r.finish();
}

}  // namespace

namespace {
nlohmann::json studyJson(const HomographyScenario::StudyRanges& st) {
  nlohmann::json modes = nlohmann::json::array();
  for (homography::Mode m : st.modes) modes.push_back(homography::toString(m));
  return {{"rotation_deg", st.rotation_deg},   {"lateral_m", st.lateral_m},
          {"depth_m", st.depth_m},             {"noise_levels_px", st.noise_levels_px},
          {"modes", modes},                    {"reach_tolerance_m", st.reach_tolerance_m},
          {"reach_tolerance_deg", st.reach_tolerance_deg}};
}
}  // namespace

HomographyScenario HomographyScenario::defaults() {
  HomographyScenario s;
  s.name = "vargas-malis-2005";
  s.description =
      "The simulations of Vargas and Malis (CDC-ECC 2005): a planar target of 7 points (no three collinear, "
      "within 0.2 m of the axis) on the plane z = 1 m of the reference camera frame (n* = [0, 0, 1], d* = 1); "
      "a 640x480 camera with 400 px focal length starts 36 deg off in orientation and 0.3 m away; lambda = 1, "
      "lambda_f = 0.25, one iteration every 0.1 s.";
  s.camera.px = s.camera.py = 400.0;
  s.camera.u0 = 320.0;
  s.camera.v0 = 240.0;
  s.camera.xi = 0.0;
  s.camera.width = 640;
  s.camera.height = 480;
  // Seven points near a circle of radius 0.15-0.2 m: no three collinear (a grid would be degenerate).
  for (int k = 0; k < 7; ++k) {
    const double a = 2.0 * EIGEN_PI * k / 7.0 + 0.3, r = 0.15 + 0.025 * (k % 3);
    s.points.emplace_back(r * std::cos(a), r * std::sin(a), 1.0);
  }
  s.initial.position = {0.15, -0.1, -0.23};
  s.initial.axis = {0.3, 0.2, 1.0};
  s.initial.angle_deg = 36.0;
  return s;
}

HomographyScenario HomographyScenario::fromJson(const nlohmann::json& doc, const std::string& source) {
  HomographyScenario s = defaults();
  ObjectReader r(doc, source);
  readScenarioHeader(r, s.name, s.description, s.seed);
  s.camera.read(r.child("camera"));
  if (s.camera.xi != 0.0) r.fail("camera", "homography servoing needs a perspective camera: xi must be 0");
  s.estimated = {s.camera.px, s.camera.py, s.camera.u0, s.camera.v0};  // default: the true intrinsics
  s.estimated.read(r.child("estimated_camera"), s.camera.width, s.camera.height);
  r.vector3List("points", s.points, 4);
  s.initial.read(r.child("initial"));
  {
    ObjectReader c = r.child("control");
    c.choice("mode", s.mode, kModes);
    c.number("gain", s.gain, 0.0, 1000.0, true);
    c.number("lambda_f", s.lambda_f, 0.0, 1000.0, true);
    c.number("dt", s.dt, 0.0, 10.0, true);
    if (c.has("detection")) readDetection(c.child("detection"), s);
    c.finish();
  }
  {
    ObjectReader c = r.child("simulation");
    c.integer("max_iterations", s.max_iterations, 1, 10000000);
    c.number("convergence", s.convergence, 0.0, kInf, true);
    c.number("convergence_sigmas", s.convergence_sigmas, 0.0, 1e3);
    c.number("average_weight", s.average_weight, 0.0, 1.0, true);
    c.finish();
  }
  s.noise.read(r.child("noise"));
  s.measurement.read(r.child("measurement"), true, true);
  s.faults.read(r.child("faults"));
  s.faults.checkFeatures(r, s.points.size());
  if (s.measurement.images() && s.measurement.detector == MeasurementConfig::Detector::apriltag) {
    // The tag's corners replace the points (idempotent: the corners' own tag is the same square), once the
    // points are known to be a planar target.
    s.checkGeometry(source);
    Eigen::Matrix3Xd P(3, static_cast<Eigen::Index>(s.points.size()));
    for (std::size_t i = 0; i < s.points.size(); ++i) P.col(static_cast<Eigen::Index>(i)) = s.points[i];
    const Eigen::Matrix3Xd corners = aprilTagCorners(P);
    s.points.clear();
    for (Eigen::Index i = 0; i < 4; ++i) s.points.emplace_back(corners.col(i));
  }
  if (s.points.size() == 4 && s.detection_noise_px < 0 && (s.measurement.images() || s.noise.amplitude_px > 0.0))
    r.fail("control", "detection.noise_px: auto estimates the noise from the homography's residuals, and 4 points "
                      "leave none; give the detector's noise (about 0.05 px for AprilTag corners)");
  if (r.has("study")) readStudy(r.child("study"), s.study);
  r.finish();
  return s;
}

homography::HomographyControllerOptions HomographyScenario::controllerOptions(homography::Mode m) const {
  homography::HomographyControllerOptions o;
  o.servo.mode = m;
  o.servo.lambda = gain;
  o.servo.lambda_f = lambda_f;
  if (detection_noise_px >= 0) o.servo.detection.sigma = detection_noise_px / estimated.px;  // else estimated
  o.servo.detection.threshold = detection_threshold;
  o.servo.detection.drift = detection_drift;
  o.servo.detection.revise = detection_revise;
  o.convergence = convergence;
  o.convergence_sigmas = convergence_sigmas;
  o.average_weight = average_weight;
  Eigen::Vector3d n;
  double d = 1.0;
  plane(n, d);
  o.servo.normal_prior = n;
  // The loop's period, and the reference plane's distance for the prediction (taught with the reference
  // image, as its normal is); with faults and compensation, the robot's delay and limits and the robust
  // estimate (sim::configureForFaults).
  o.dt = dt;
  o.plane_distance = d;
  sim::configureForFaults(faults, o);
  return o;
}

nlohmann::json HomographyScenario::toJson() const {
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : points) pts.push_back(vec(p));
  return {{"name", name},
          {"description", description},
          {"seed", seed},
          {"camera", camera.toJson()},
          {"estimated_camera", estimated.toJson()},
          {"points", pts},
          {"initial", initial.toJson()},
          {"control",
           {{"mode", homography::toString(mode)},
            {"gain", gain},
            {"lambda_f", lambda_f},
            {"dt", dt},
            {"detection",
             {{"noise_px", detection_noise_px < 0 ? nlohmann::json("auto") : nlohmann::json(detection_noise_px)},
              {"threshold", detection_threshold},
              {"drift", detection_drift},
              {"revise", detection_revise}}}}},
          {"simulation",
           {{"max_iterations", max_iterations}, {"convergence", convergence}, {"convergence_sigmas", convergence_sigmas}, {"average_weight", average_weight}}},
          {"noise", noise.toJson()},
          {"measurement", measurement.toJson()},
          {"faults", faults.toJson()},
          {"study", studyJson(study)}};
}

void HomographyScenario::plane(Eigen::Vector3d& n, double& d) const {
  Eigen::Matrix3Xd P(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) P.col(static_cast<Eigen::Index>(i)) = points[i];
  const Eigen::Vector3d c = P.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(P.colwise() - c, Eigen::ComputeFullU);
  n = svd.matrixU().col(2);
  d = n.dot(c);
  if (d < 0) {
    n = -n;
    d = -d;
  }
}

camera::AnyCamera HomographyScenario::estimatedCamera() const {
  if (camera.unified())
    return camera::UnifiedCamera(estimated.px, estimated.py, estimated.u0, estimated.v0, 0.0, camera.width, camera.height);
  return camera::AnyCamera(std::shared_ptr<const camera::CentralCamera>(
      camera.controller()->withIntrinsics({estimated.px, estimated.py, estimated.u0, estimated.v0})));
}

void HomographyScenario::checkGeometry(const std::string& source) const {
  if (points.size() < 4)
    throw common::InputError(source + ": points: needs at least 4 points (got " + std::to_string(points.size()) + ")");
  Eigen::Vector3d n;
  double d = 0.0;
  plane(n, d);
  double size = 0.0, off = 0.0;
  for (const auto& p : points) {
    size = std::max(size, (p - points.front()).norm());
    off = std::max(off, std::abs(n.dot(p) - d));
  }
  if (off > 1e-6 * std::max(size, 1e-9))
    throw common::InputError(source + ": points: the target is not planar (a point is " + std::to_string(off) +
                     " m off the best plane)");
  if (!(d > 0)) throw common::InputError(source + ": points: the target's plane passes through the reference camera");
  const camera::AnyCamera cam = camera.controller();
  checkPointsVisible(source, "reference pose (the origin)", *cam, points, vpHomogeneousMatrix());
  // The controller re-projects the reference image onto its camera's virtual plane: every point must lift
  // in front of the estimated camera.
  const camera::AnyCamera est = estimatedCamera();
  for (std::size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d p, m;
    cam->project(points[i], p);
    if (!est->toVirtualPlane(p, m))
      throw common::InputError(source + ": estimated_camera: reference point " + std::to_string(i + 1) +
                               " is not in front of the estimated camera (its intrinsics are too far from the camera's)");
  }
  checkPointsVisible(source, "initial", *cam, points, initial.wMc());
  Eigen::Matrix2Xd a(2, static_cast<Eigen::Index>(points.size())), b = a;
  const vpHomogeneousMatrix cMw = initial.wMc().inverse();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const vpColVector X = cMw * vpColVector({points[i].x(), points[i].y(), points[i].z(), 1.0});
    a.col(static_cast<Eigen::Index>(i)) = points[i].hnormalized();
    b.col(static_cast<Eigen::Index>(i)) = Eigen::Vector2d(X[0] / X[2], X[1] / X[2]);
  }
  const std::string why = homography::degeneracy(a, b);
  if (!why.empty()) throw common::InputError(source + ": points: degenerate target: " + why);
}

}  // namespace uvs::experiments
