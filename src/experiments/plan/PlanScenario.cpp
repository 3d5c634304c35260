#include "experiments/plan/PlanScenario.h"

#include <Eigen/Geometry>

#include <limits>

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {
using Scale = PlanScenario::Scale;
constexpr NamedValue<PlanScenario::Scale> kScales[] = {{"robot", PlanScenario::Scale::robot},
                                                       {"known", PlanScenario::Scale::known},
                                                       {"unknown", PlanScenario::Scale::unknown}};
constexpr NamedValue<geometry::PoseMethod> kPoseMethods[] = {{"auto", geometry::PoseMethod::automatic},
                                                             {"essential", geometry::PoseMethod::essential},
                                                             {"homography", geometry::PoseMethod::homography}};
constexpr NamedValue<PlanScenario::PoseRefinement> kRefinements[] = {{"bundle", PlanScenario::PoseRefinement::bundle},
                                                                     {"free_points", PlanScenario::PoseRefinement::free_points},
                                                                     {"none", PlanScenario::PoseRefinement::none}};
constexpr NamedValue<planning::PlannerAlgorithm> kAlgorithms[] = {{"slsqp", planning::PlannerAlgorithm::slsqp},
                                                                  {"mma", planning::PlannerAlgorithm::mma},
                                                                  {"cobyla", planning::PlannerAlgorithm::cobyla}};
}  // namespace

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Pip positions of a die face showing `n` (1..5), in face coordinates (units of the pip offset).
std::vector<Eigen::Vector2d> pips(int n) {
  switch (n) {
    case 1: return {{0, 0}};
    case 2: return {{-1, -1}, {1, 1}};
    case 3: return {{-1, -1}, {0, 0}, {1, 1}};
    case 4: return {{-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
    default: return {{-1, -1}, {1, -1}, {0, 0}, {-1, 1}, {1, 1}};
  }
}

void readObstacles(ObjectReader& r, const char* key, std::vector<ObstacleConfig>& out) {
  if (!r.has(key)) {
    r.raw(key);
    return;
  }
  const nlohmann::json& list = r.raw(key);
  if (!list.is_array()) r.fail(key, "must be a list of {centre, radius}");
  std::vector<ObstacleConfig> obs;
  for (std::size_t i = 0; i < list.size(); ++i) {
    ObjectReader o(list[i], r.source(), r.name(key) + "[" + std::to_string(i + 1) + "]");
    ObstacleConfig c;
    o.vector3("centre", c.centre);
    o.number("radius", c.radius, 0.0, std::numeric_limits<double>::infinity(), true);
    o.finish();
    obs.push_back(c);
  }
  out = obs;
}

nlohmann::json obstaclesJson(const std::vector<ObstacleConfig>& obstacles) {
  nlohmann::json obs = nlohmann::json::array();
  for (const auto& o : obstacles) obs.push_back({{"centre", {o.centre.x(), o.centre.y(), o.centre.z()}}, {"radius", o.radius}});
  return obs;
}

void readRange(ObjectReader& r, const char* key, std::array<double, 2>& range, double lo, double hi) {
  std::vector<double> v(range.begin(), range.end());
  r.numbers(key, v, 2, lo, hi);
  if (v[0] > v[1]) r.fail(key, "must be [min, max] with min <= max");
  range = {v[0], v[1]};
}

void readStudyRanges(ObjectReader r, PlanStudyRanges& s) {
  r.boolean("vary_setup", s.vary_setup);
  readRange(r, "distance_factor", s.distance_factor, 0.2, 5.0);
  readRange(r, "angle_deg", s.angle_deg, 0.0, 180.0);
  readRange(r, "roll_deg", s.roll_deg, -180.0, 180.0);
  readRange(r, "obstacle_fraction", s.obstacle_fraction, 0.05, 0.95);
  readRange(r, "obstacle_radius_m", s.obstacle_radius_m, 0.001, 10.0);
  r.number("obstacle_offset_m", s.obstacle_offset_m, 0.0, 10.0);
  r.boolean("draw_calibration", s.draw_calibration);
  r.integer("audit_scenes", s.audit_scenes, 0, 1000);
  r.boolean("audit_likelihood", s.audit_likelihood);
  if (r.has("noise_px") && !(r.raw("noise_px").is_array() && r.raw("noise_px").empty())) {  // []: none
    r.numbers("noise_px", s.noise_px, 0, 0.0, 50.0);
    for (std::size_t i = 0; i < s.noise_px.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (s.noise_px[i] == s.noise_px[j]) r.fail("noise_px", "lists an amplitude twice");
  }
  r.finish();
}

nlohmann::json rangesJson(const PlanStudyRanges& s) {
  return {{"vary_setup", s.vary_setup}, {"distance_factor", s.distance_factor}, {"angle_deg", s.angle_deg}, {"roll_deg", s.roll_deg},
          {"obstacle_fraction", s.obstacle_fraction}, {"obstacle_radius_m", s.obstacle_radius_m},
          {"obstacle_offset_m", s.obstacle_offset_m}, {"noise_px", s.noise_px}, {"draw_calibration", s.draw_calibration},
          {"audit_scenes", s.audit_scenes}, {"audit_likelihood", s.audit_likelihood}};
}

// The scene as AprilTags (key `tags`, instead of `points`): each tag's four corners become points.
void readTags(ObjectReader& r, PlanScenario& s) {
  if (r.has("points")) r.fail("tags", "replaces points (the tags' corners are the points): give one of them");
  const nlohmann::json& list = r.raw("tags");
  if (!list.is_array() || list.empty()) r.fail("tags", "must be a non-empty list of {id, centre, facing, size}");
  s.points.clear();
  for (std::size_t i = 0; i < list.size(); ++i) {
    ObjectReader t(list[i], r.source(), r.name("tags") + "[" + std::to_string(i + 1) + "]");
    TagConfig tag;
    t.integer("id", tag.id, 0, 586);
    for (const TagConfig& other : s.tags)
      if (other.id == tag.id) t.fail("id", std::to_string(tag.id) + " is listed twice (a tag's id is its identity)");
    t.vector3("centre", tag.centre);
    t.vector3("facing", tag.facing);
    if (!(tag.facing.norm() > 1e-9)) t.fail("facing", "must not be zero");
    tag.facing.normalize();
    t.number("size", tag.size, 0.0, 10.0, true);
    t.finish();
    const Eigen::Matrix3Xd corners = tagCorners(tag.centre, tag.facing, tag.size);
    for (int c = 0; c < 4; ++c) s.points.push_back(corners.col(c));
    s.tags.push_back(tag);
  }
  s.measurement.detector = MeasurementConfig::Detector::apriltag;
}

// Planning under the estimate's uncertainty (key `uncertainty`).
void readUncertainty(ObjectReader u, PlanScenario::Uncertainty& x) {
  u.boolean("enabled", x.enabled);
  u.number("confidence_sigma", x.confidence_sigma, 0.0, 10.0, true);
  u.integer("rounds", x.rounds, 0, 10);
  u.number("clearance_margin_m", x.clearance_margin_m, 0.0, 10.0);
  u.number("focal_sigma_rel", x.focal_sigma_rel, 0.0, 0.5);
  u.number("principal_sigma_px", x.principal_sigma_px, 0.0, 1000.0);
  u.boolean("estimate_intrinsics", x.estimate_intrinsics);
  u.finish();
}

// How the two-view estimate is made: the scale source, the pose method, a known plane normal, the refinement.
void readEstimation(ObjectReader& r, PlanScenario& s) {
  r.choice("scale", s.scale, kScales);
  r.number("scale_error", s.scale_error, 0.0, 0.5);
  if (s.scale == Scale::unknown && !s.obstacles.empty())
    r.fail("scale", "unknown: the obstacles are in metres and the planner has no metric scale; give scale: robot "
                    "(|d| from the robot's measured motion) or known (a known object size), or no obstacles");
  r.choice("pose_estimation", s.pose_estimation, kPoseMethods);
  if (r.has("plane_normal")) {
    Eigen::Vector3d n;
    r.vector3("plane_normal", n);
    if (!(n.norm() > 1e-9)) r.fail("plane_normal", "must not be zero");
    s.plane_normal = n.normalized();
  }
  r.choice("pose_refinement", s.pose_refinement, kRefinements);
}

// The image and depth constraints of the plan (key `constraints`).
void readConstraints(ObjectReader c, PlanScenario& s) {
  c.number("image_margin_px", s.image_margin_px, 0.0, kInf);
  c.number("min_depth", s.min_depth, 0.0, kInf);
  if (c.has("min_separation_px")) {
    double v = 0;
    c.number("min_separation_px", v, 0.0, 1000.0);
    s.min_separation_px = v;
  }
  c.finish();
}

// The planner's options (key `planner`).
void readPlanner(ObjectReader p, planning::PlannerOptions& planner) {
  p.integer("sigma", planner.sigma, 1, 12);
  p.integer("tau", planner.tau, 1, 12);
  p.integer("max_sigma", planner.max_sigma, 1, 12);
  p.integer("max_tau", planner.max_tau, 1, 12);
  p.integer("samples", planner.samples, 4, 1000);
  p.integer("certify_factor", planner.certify_factor, 10, 1000);
  p.choice("algorithm", planner.algorithm, kAlgorithms);
  p.integer("max_evaluations", planner.max_evaluations, 1, 1000000);
  p.integer("starts", planner.starts, 1, 5);
  p.boolean("feasibility_only", planner.feasibility_only);
  p.number("margin_target", planner.margin_target, 0.0, 1e9, true);
  p.number("regularisation", planner.regularisation, 0.0, 1e6);
  p.finish();
  if (planner.max_sigma < planner.sigma) p.fail("max_sigma", "must be >= sigma");
  if (planner.max_tau < planner.tau) p.fail("max_tau", "must be >= tau");
}

// The tracking loop along the plan and the regulation after it (key `tracking`).
void readTracking(ObjectReader t, TrackingConfig& tracking) {
  t.number("duration_s", tracking.duration_s, 0.0, 1e4, true);
  t.number("dt", tracking.dt, 0.0, 10.0, true);
  t.number("gain", tracking.gain, 0.0, 1000.0, true);
  t.number("settle_s", tracking.settle_s, 0.0, 1e4);
  t.number("convergence_px", tracking.convergence_px, 0.0, kInf, true);
  t.finish();
}

// Which runs are made (key `runs`: at least one) and which baselines beside them (key `baselines`).
void readRunsAndBaselines(ObjectReader& r, PlanScenario& s) {
  {
    ObjectReader u = r.child("runs");
    u.boolean("ideal", s.run_ideal);
    u.boolean("real", s.run_real);
    u.finish();
    if (!s.run_ideal && !s.run_real) u.fail("real", "at least one of runs.ideal and runs.real must be true");
  }
  {
    ObjectReader b = r.child("baselines");
    b.boolean("straight", s.baseline_straight);
    b.boolean("ibvs", s.baseline_ibvs);
    b.boolean("perspective", s.baseline_perspective);
    b.finish();
  }
}

}  // namespace

PlanScenario PlanScenario::defaults() {
  PlanScenario s;
  s.measurement.keep_identities = true;
  s.name = "shen-chesi-hung-2010-fisheye";
  s.description =
      "The seed paper's example (CCA 2010, section IV), in metres: a fisheye camera (xi = 1) with K of eq. 32 "
      "and an 800x600 image; estimated K of eq. 33 and pixel noise uniform in [-1, 1] px in the real run. The "
      "initial camera is at the origin with the identity rotation, the desired one at [-0.22, 0, 0.60] rotated "
      "2.1991 rad about y. The scene: the pips of five 5 cm dice showing 1 to 5 on the face towards the "
      "initial camera, turned by 0, 20, 40, 60 and 80 deg about the vertical, centred 0.34-0.48 m in front of "
      "the initial camera and up to 13 cm off its axis (15 points, not coplanar). One spherical obstacle of "
      "radius 6 cm (safe distance) sits on the midpoint of the straight segment between the camera centres. "
      "The metric scale of the two-view reconstruction comes from the robot's measured motion between the two "
      "views (|d| within 1 %).";
  s.camera = CameraConfig{};  // K of eq. 32, xi = 1, 800x600
  const double half = 0.014;  // pip offset from the face centre (5 cm die)
  const Eigen::Vector3d centres[5] = {{-0.10, 0.06, 0.36}, {0.09, 0.07, 0.34}, {0.03, -0.045, 0.42},
                                      {-0.08, -0.09, 0.48}, {0.10, -0.06, 0.45}};
  for (int k = 0; k < 5; ++k) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(EIGEN_PI / 9.0 * k, Eigen::Vector3d::UnitY()).toRotationMatrix();
    for (const Eigen::Vector2d& q : pips(k + 1)) {
      // The face towards -z (the initial camera), 2 cm in front of the die centre.
      const Eigen::Vector3d local(half * q.x(), half * q.y(), -0.025);
      s.points.push_back(centres[k] + R * local);
    }
  }
  s.desired.position = {-0.22, 0.0, 0.60};
  s.desired.axis = {0.0, 1.0, 0.0};
  s.desired.angle_deg = 2.1991 * 180.0 / EIGEN_PI;
  s.obstacles = {{Eigen::Vector3d(-0.11, 0.0, 0.30), 0.06}};
  return s;
}

PlanScenario PlanScenario::fromJson(const nlohmann::json& doc, const std::string& source) {
  PlanScenario s = defaults();
  ObjectReader r(doc, source);
  readScenarioHeader(r, s.name, s.description, s.seed);
  s.camera.read(r.child("camera"));
  // Another model than the unified one: the planner's intrinsics default to the camera's own.
  if (!s.camera.unified()) s.estimated = {s.camera.px, s.camera.py, s.camera.u0, s.camera.v0};
  s.estimated.read(r.child("estimated_camera"), s.camera.width, s.camera.height);
  if (r.has("tags"))
    readTags(r, s);
  else
    r.vector3List("points", s.points, 4);
  s.desired.read(r.child("desired"));
  readObstacles(r, "obstacles", s.obstacles);
  readObstacles(r, "unmodelled_obstacles", s.unmodelled_obstacles);
  r.number("dead_zone_px", s.dead_zone_px, 0.0, kInf);
  r.number("camera_body_radius_m", s.camera_body_radius_m, 0.0, kInf);
  readStudyRanges(r.child("study"), s.study);
  readUncertainty(r.child("uncertainty"), s.uncertainty);
  readEstimation(r, s);
  readConstraints(r.child("constraints"), s);
  readPlanner(r.child("planner"), s.planner);
  readTracking(r.child("tracking"), s.tracking);
  s.noise.read(r.child("noise"));
  s.measurement.read(r.child("measurement"), !s.tags.empty());
  s.faults.read(r.child("faults"));
  s.faults.checkFeatures(r, s.points.size());
  if (!s.tags.empty() && s.measurement.detector != MeasurementConfig::Detector::apriltag)
    r.fail("measurement", "detector: a tag scene is detected as AprilTags (detector: apriltag), not dots");
  for (const TagConfig& tag : s.tags) s.measurement.tag_ids.push_back(tag.id);
  readRunsAndBaselines(r, s);
  r.finish();
  return s;
}

double PlanScenario::minSeparationPx() const {
  if (min_separation_px) return *min_separation_px;
  // vpDot2 sees two blobs as two while a pixel of background separates them: with antialiased edges, a gap of
  // 2 px between the discs.
  return measurement.images() && measurement.detector == MeasurementConfig::Detector::dots ? 2.0 : 0.0;
}

nlohmann::json PlanScenario::toJson() const {
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : points) pts.push_back(vec(p));
  nlohmann::json tag_list = nlohmann::json::array();
  for (const TagConfig& t : tags)
    tag_list.push_back({{"id", t.id}, {"centre", vec(t.centre)}, {"facing", vec(t.facing)}, {"size", t.size}});
  const nlohmann::json obs = obstaclesJson(obstacles);
  nlohmann::json j = {{"name", name},
          {"description", description},
          {"seed", seed},
          {"camera", camera.toJson()},
          {"estimated_camera", estimated.toJson()},
          {"points", pts},
          {"desired", desired.toJson()},
          {"obstacles", obs},
          {"dead_zone_px", dead_zone_px},
          {"camera_body_radius_m", camera_body_radius_m},
          {"uncertainty",
           {{"enabled", uncertainty.enabled}, {"confidence_sigma", uncertainty.confidence_sigma},
            {"rounds", uncertainty.rounds}, {"clearance_margin_m", uncertainty.clearance_margin_m},
            {"focal_sigma_rel", uncertainty.focal_sigma_rel}, {"principal_sigma_px", uncertainty.principal_sigma_px},
            {"estimate_intrinsics", uncertainty.estimate_intrinsics}}},
          {"unmodelled_obstacles", obstaclesJson(unmodelled_obstacles)},
          {"study", rangesJson(study)},
          {"scale", nameOf(scale, kScales)},
          {"scale_error", scale_error},
          {"pose_estimation", nameOf(pose_estimation, kPoseMethods)},
          {"pose_refinement", nameOf(pose_refinement, kRefinements)},
          {"constraints", {{"image_margin_px", image_margin_px}, {"min_depth", min_depth}, {"min_separation_px", minSeparationPx()}}},
          {"planner",
           {{"sigma", planner.sigma},
            {"tau", planner.tau},
            {"max_sigma", planner.max_sigma},
            {"max_tau", planner.max_tau},
            {"samples", planner.samples},
            {"certify_factor", planner.certify_factor},
            {"algorithm", nameOf(planner.algorithm, kAlgorithms)},
            {"max_evaluations", planner.max_evaluations},
            {"starts", planner.starts},
            {"feasibility_only", planner.feasibility_only},
            {"margin_target", planner.margin_target},
            {"regularisation", planner.regularisation}}},
          {"tracking",
           {{"duration_s", tracking.duration_s},
            {"dt", tracking.dt},
            {"gain", tracking.gain},
            {"settle_s", tracking.settle_s},
            {"convergence_px", tracking.convergence_px}}},
          {"noise", noise.toJson()},
          {"measurement", measurement.toJson()},
          {"faults", faults.toJson()},
          {"runs", {{"ideal", run_ideal}, {"real", run_real}}},
          {"baselines", {{"straight", baseline_straight}, {"ibvs", baseline_ibvs}, {"perspective", baseline_perspective}}}};
  if (plane_normal) j["plane_normal"] = vec(*plane_normal);  // absent: not stated (every decomposition kept)
  if (!tags.empty()) {  // the points are the tags' corners
    j.erase("points");
    j["tags"] = tag_list;
  }
  return j;
}

void PlanScenario::checkGeometry(const std::string& source) const {
  if (points.size() < 4)
    throw common::InputError(source + ": points: needs at least 4 points (got " + std::to_string(points.size()) + ")");
  const camera::AnyCamera cam = camera.controller();
  checkPointsVisible(source, "initial pose (the origin)", *cam, points, vpHomogeneousMatrix());
  checkPointsVisible(source, "desired", *cam, points, desired.wMc());
  // A tag seen from behind shows its mirror image, which decodes as no tag.
  const vpHomogeneousMatrix wMcd = desired.wMc();
  const Eigen::Vector3d centres[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d(wMcd[0][3], wMcd[1][3], wMcd[2][3])};
  for (std::size_t k = 0; k < tags.size(); ++k)
    for (int v = 0; v < 2; ++v)
      if (!((centres[v] - tags[k].centre).dot(tags[k].facing) > 0.0))
        throw common::InputError(source + ": tags[" + std::to_string(k + 1) + "] (id " + std::to_string(tags[k].id) +
                                 ") faces away from the " + (v == 0 ? "initial" : "desired") +
                                 " camera: its facing must point towards both camera centres");
}

}  // namespace uvs::experiments
