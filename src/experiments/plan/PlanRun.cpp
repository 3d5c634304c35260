#include "experiments/plan/PlanRun.h"

#include <visp3/core/vpThetaUVector.h>
#include <visp3/robot/vpSimulatorCamera.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <cstdio>
#include <limits>

#include "uvs/servo/IbvsController.h"
#include "uvs/servo/VpRobotAdapter.h"
#include "uvs/geometry/TwoViewBundleAdjustment.h"
#include "uvs/planning/PlannedTrajectory.h"
#include "uvs/planning/RobustCertificate.h"
#include "uvs/sim/Random.h"
#include "uvs/sim/Faults.h"
#include "uvs/sim/SimulatedCamera.h"

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;


double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / EIGEN_PI; }

Eigen::Matrix3d rotationOf(const vpHomogeneousMatrix& M) {
  Eigen::Matrix3d R;
  for (unsigned r = 0; r < 3; ++r)
    for (unsigned c = 0; c < 3; ++c) R(r, c) = M[r][c];
  return R;
}

Eigen::Vector3d translationOf(const vpHomogeneousMatrix& M) { return {M[0][3], M[1][3], M[2][3]}; }

struct Truth {
  camera::AnyCamera camera;  // the controllers' camera (the ideal unified one, or the scenario's model)
  Eigen::Matrix3Xd points;  // c0, metres
  vpHomogeneousMatrix wMcd;
  std::vector<ObstacleConfig> obstacles;
  double dead_zone_px = 0.0;  // radius about the true principal point, 0: none
};

// Records a margin of one constraint (of point or obstacle `index`, and point `other` for a pair); a negative
// one is a violation (first time, worst amount).
void checkMargin(ConstraintViolation::Kind kind, int index, double margin, double t, TrackingOutcome& out,
                 int other = -1) {
  if (!(margin <= 0.0) && !(kind != ConstraintViolation::Kind::obstacle && std::isnan(margin))) return;
  const double amount = std::isnan(margin) ? std::numeric_limits<double>::infinity() : -margin;
  for (auto& v : out.violations)
    if (v.kind == kind && v.index == index && v.other == other) {
      if (amount > v.amount) {
        v.amount = amount;
        v.worst_t = t;
      }
      return;
    }
  ConstraintViolation v;
  v.kind = kind;
  v.index = index;
  v.other = other;
  v.first_t = v.worst_t = t;
  v.amount = amount;
  out.violations.push_back(v);
}

// The separation the plan keeps every pair at (the problem's), and the features' true radius (m; 0: points):
// what the truth's images are checked against.
struct SeparationCheck {
  const planning::PlanningProblem* problem = nullptr;  // the plan's separation (none: not checked)
  double radius_m = 0.0;
  double view_cone = planning::kFrontCone;  // the cone the points must stay in (the plan's)
};

// Every constraint of the plan against the truth at one instant: each point inside the plan's view cone of the
// true camera (in front of it for the paper's cone), inside its image and outside the dead zone; the camera
// centre outside every obstacle's safe sphere.
void checkTruth(const Truth& truth, const vpHomogeneousMatrix& wMc, double t, TrackingOutcome& out,
                const SeparationCheck& sep = {}) {
  using Kind = ConstraintViolation::Kind;
  const vpHomogeneousMatrix cMw = wMc.inverse();
  const Eigen::Vector2d centre(truth.camera->intrinsics().cx, truth.camera->intrinsics().cy);
  Eigen::Matrix3Xd X(3, truth.points.cols());
  Eigen::Matrix2Xd pixels(2, truth.points.cols());
  for (Eigen::Index i = 0; i < truth.points.cols(); ++i) {
    const int k = static_cast<int>(i);
    const Eigen::Vector3d c_X = transformPoint(cMw, truth.points.col(i));
    X.col(i) = c_X;
    const double depth = planning::viewConeMargin(c_X, sep.view_cone);
    out.min_depth_m = std::min(out.min_depth_m, depth);
    checkMargin(Kind::behind_camera, k, depth, t, out);
    Eigen::Vector2d p;
    const double margin = truth.camera->project(c_X, p) ? truth.camera->imageMargin(p) : kNaN;
    pixels.col(i) = std::isfinite(margin) ? p : Eigen::Vector2d(kNaN, kNaN);
    out.min_image_margin_px = std::min(out.min_image_margin_px, margin);
    checkMargin(Kind::outside_image, k, margin, t, out);
    if (truth.dead_zone_px > 0 && std::isfinite(margin)) {
      const double dz = (p - centre).norm() - truth.dead_zone_px;
      out.min_dead_zone_margin_px = std::min(out.min_dead_zone_margin_px, dz);
      checkMargin(Kind::dead_zone, k, dz, t, out);
    }
  }
  if (sep.problem) checkSeparation(*sep.problem, *truth.camera, sep.radius_m, X, pixels, t, out);
  const Eigen::Vector3d c(wMc[0][3], wMc[1][3], wMc[2][3]);
  for (std::size_t j = 0; j < truth.obstacles.size(); ++j) {
    const double m = (c - truth.obstacles[j].centre).norm() - truth.obstacles[j].radius;
    out.min_obstacle_clearance_m = std::min(out.min_obstacle_clearance_m, m);
    checkMargin(Kind::obstacle, static_cast<int>(j), m, t, out);
  }
}

// Noise-free pixels of every point from camera pose wMc; false if one is not projectable.
bool imageAt(const Truth& truth, const vpHomogeneousMatrix& wMc, Eigen::Matrix2Xd& p) {
  const vpHomogeneousMatrix cMw = wMc.inverse();
  p.resize(2, truth.points.cols());
  bool ok = true;
  for (Eigen::Index i = 0; i < truth.points.cols(); ++i) {
    Eigen::Vector2d q;
    if (truth.camera->project(transformPoint(cMw, truth.points.col(i)), q)) {
      p.col(i) = q;
    } else {
      p.col(i).setConstant(kNaN);
      ok = false;
    }
  }
  return ok;
}

// The truth of one period of a tracking loop.
void recordTracking(const Truth& truth, const vpSimulatorCamera& robot, const ProjectedPointSource& source,
                    const servo::IbvsController& controller, const Eigen::Matrix2Xd& desired_true, double t_track,
                    const servo::EyeInHandPeriod& period, const SeparationCheck& sep, TrackingOutcome& out) {
  const vpHomogeneousMatrix wMc = robot.getPosition();
  TrackingSample smp;
  smp.t = period.t;
  smp.position = translationOf(wMc);
  smp.theta_u = thetaU(rotationOf(wMc));
  checkTruth(truth, wMc, period.t, out, sep);
  smp.pixels = source.truth();
  const bool measured = !(period.last && period.stop == servo::LoopStop::features_lost);
  smp.w = measured ? controller.reference().w : kNaN;
  smp.reference = controller.reference().pixels;
  if (!measured) smp.reference.setConstant(kNaN);
  smp.error_px = measured ? controller.errorPx() : kNaN;
  smp.velocity = period.command;
  double sq_true = 0.0, dev = 0.0;
  for (Eigen::Index i = 0; i < smp.pixels.cols(); ++i) {
    sq_true += (smp.pixels.col(i) - desired_true.col(i)).squaredNorm();
    if (measured && period.t <= t_track) dev = std::max(dev, (smp.pixels.col(i) - smp.reference.col(i)).norm());
  }
  out.max_deviation_px = std::max(out.max_deviation_px, dev);
  out.final_image_error_px = std::sqrt(sq_true / double(smp.pixels.cols()));
  out.final_translation_error_m = translationError(wMc, truth.wMcd);
  out.final_rotation_error_deg = rotationErrorDeg(wMc, truth.wMcd);
  out.samples.push_back(std::move(smp));
}

// The image pipeline of a plan scene: dots facing the middle of the two camera centres, the dead zone black.
std::unique_ptr<SimulatedImaging> planImaging(const PlanScenario& sc, const Truth& truth,
                                              std::function<vpHomogeneousMatrix()> cMw, std::uint64_t seed,
                                              const std::filesystem::path& video, const std::filesystem::path& frames) {
  const vpHomogeneousMatrix cdMw = truth.wMcd.inverse();
  const Eigen::Vector3d facing = 0.5 * Eigen::Vector3d(truth.wMcd[0][3], truth.wMcd[1][3], truth.wMcd[2][3]);
  const camera::AnyCamera real = sc.camera.sensor();
  Eigen::Matrix2Xd desired(2, truth.points.cols());
  for (Eigen::Index i = 0; i < truth.points.cols(); ++i) {
    Eigen::Vector2d p;
    desired.col(i).setConstant(kNaN);
    if (real->project(transformPoint(cdMw, truth.points.col(i)), p)) desired.col(i) = p;
  }
  return std::make_unique<SimulatedImaging>(
      sc.measurement, *real, truth.points, std::vector<vpHomogeneousMatrix>{vpHomogeneousMatrix(), cdMw}, facing,
      std::move(cMw), seed, desired, video, frames,
      std::optional<Eigen::Vector2d>(Eigen::Vector2d(truth.camera->intrinsics().cx, truth.camera->intrinsics().cy)),
      truth.dead_zone_px);
}

// The tracker predicts each dot by the planned image trajectory's step from frame to frame (period dt).
void predictByReference(SimulatedImaging& imaging, const servo::ImageReference& reference, double dt) {
  auto from = std::make_shared<servo::ImageReferenceSample>(), to = std::make_shared<servo::ImageReferenceSample>();
  for (servo::ImageReferenceSample* r : {from.get(), to.get()}) {  // sized as at() expects (IbvsController's)
    const Eigen::Index n = reference.points();
    r->s.setZero(2 * n);
    r->s_dot.setZero(2 * n);
    r->rho.setZero(n);
    r->pixels.setZero(2, n);
  }
  imaging.images().setMotion([&reference, from, to, dt](int k, Eigen::Matrix2Xd& displacement) {
    reference.at((k - 1) * dt, *from);
    reference.at(k * dt, *to);
    displacement = to->pixels - from->pixels;
    return true;
  });
}

// Closed loop on vpSimulatorCamera with the unified IBVS controller: tracking of `reference` until its end,
// then regulation to its last image. Stops when converged after the reference's end, when a point is lost,
// or at t_max.
TrackingOutcome closedLoop(const Truth& truth, const camera::CentralCamera& model, const PlanScenario& sc, double gain,
                           double t_max, bool noisy, Random& rng, const servo::ImageReference& reference,
                           const SeparationCheck& sep = {}, MediaStaging* media = nullptr, ImagingOutcome* record = nullptr) {
  TrackingOutcome out;
  // The real run meets the scenario's faults; the ideal one none.
  const FaultsConfig faults = noisy ? sc.faults : FaultsConfig{};
  FaultySimulatorCamera robot(faults.actuation);
  configureSimulatedCamera(robot, sc.tracking.dt, vpHomogeneousMatrix());
  servo::VpRobotAdapter plant(robot);
  const bool images = noisy && sc.measurement.images();
  const PixelNoise noise = noisy && !images ? sc.noise.pixelNoise() : PixelNoise{};
  ProjectedPointSource geometric(*truth.camera, truth.points, robot, noise, rng);
  std::unique_ptr<SimulatedImaging> imaging;
  if (images)
    imaging = planImaging(sc, truth, [&robot] { return robot.getPosition().inverse(); },
                          static_cast<std::uint64_t>(rng.uniform() * 0x1.0p53),
                          media && sc.measurement.video ? media->video() : std::filesystem::path(),
                          media && sc.measurement.record_frames ? media->frames() : std::filesystem::path());
  if (imaging && sc.measurement.keep_identities.value_or(false))
    predictByReference(*imaging, reference, sc.tracking.dt);
  servo::PointSource& measured = imaging ? imaging->source() : static_cast<servo::PointSource&>(geometric);
  std::optional<FaultyPointSource> faulty;
  if (faults.measurement.any())
    faulty.emplace(measured, faults.measurement, sc.tracking.dt, sc.seed);  // the noise draws stay those of the fault-free run
  servo::PointSource& source = faulty ? static_cast<servo::PointSource&>(*faulty) : measured;
  servo::IbvsControllerOptions options;
  options.law.lambda = gain;
  // The measured error cannot fall below the noise.
  options.convergence_px = sc.tracking.convergence_px + 1.25 * noise.pointRms();
  options.dt = sc.tracking.dt;
  configureForFaults(faults, options);
  servo::IbvsController controller(model, reference, options);
  Eigen::Matrix2Xd desired_true;
  imageAt(truth, truth.wMcd, desired_true);
  out.min_obstacle_clearance_m = out.min_image_margin_px = out.min_depth_m = out.min_dead_zone_margin_px =
      out.min_separation_margin_px = std::numeric_limits<double>::infinity();
  SeparationCheck check = sep;
  if (imaging) check.radius_m = imaging->dotRadius();
  servo::EyeInHandLoopLimits limits;
  // A robot's speed and acceleration limits slow the reference's clock (retimed, not dropped): the budget
  // then has the reference's duration once more.
  const sim::ActuationFaults& drive = faults.actuation;
  const bool slowed = drive.max_linear_speed > 0 || drive.max_angular_speed > 0 || drive.max_linear_acceleration > 0 ||
                      drive.max_angular_acceleration > 0;
  limits.max_time_s = t_max + (slowed ? reference.endTime() : 0.0);
  const double t_track = reference.endTime();
  const servo::EyeInHandLoopEnd end = servo::runEyeInHandLoop(plant, source, controller, limits, [&](const servo::EyeInHandPeriod& p) {
    if (imaging) geometric.updateTruth();
    recordTracking(truth, robot, geometric, controller, desired_true, t_track, p, check, out);
  });
  // The stop: the loop's last command is a zero twist, which a drive with a delay or acceleration limits
  // reaches only after some periods, each checked against the truth.
  out.braking_periods = brakeToRest(robot, [&](int k) {
    checkTruth(truth, robot.getPosition(), end.t + (k + 1) * sc.tracking.dt, out, check);
    out.rest_position = translationOf(robot.getPosition());
  });
  if (imaging && record) *record = imaging->finish();
  if (faults.any()) out.faults = faultsJson(faults, faulty ? &*faulty : nullptr, robot, &controller);
  out.iterations = end.iterations;
  out.converged = end.stop == servo::LoopStop::converged;
  out.features_lost = end.stop == servo::LoopStop::features_lost || end.stop == servo::LoopStop::controller_failed;
  if (end.stop == servo::LoopStop::features_lost)
    out.failure = imaging ? imaging->images().problem() + " at t = " + std::to_string(end.t) + " s"
                          : "a point left the image at t = " + std::to_string(end.t) + " s";
  else if (end.stop == servo::LoopStop::controller_failed)
    out.failure = end.controller.message + " at t = " + std::to_string(end.t) + " s";
  else if (!out.converged)
    out.failure = "no convergence by t = " + std::to_string(t_max) + " s";
  return out;
}

Truth truthOf(const PlanScenario& sc) {
  Truth truth{sc.camera.controller(), Eigen::Matrix3Xd(3, static_cast<Eigen::Index>(sc.points.size())), sc.desired.wMc(),
              sc.obstacles, sc.dead_zone_px};
  truth.obstacles.insert(truth.obstacles.end(), sc.unmodelled_obstacles.begin(), sc.unmodelled_obstacles.end());
  for (auto& o : truth.obstacles) o.radius += sc.camera_body_radius_m;  // the body's sphere, not its centre
  for (std::size_t i = 0; i < sc.points.size(); ++i) truth.points.col(static_cast<Eigen::Index>(i)) = sc.points[i];
  return truth;
}

// The standard deviation that weights the bearings: the pixel noise's, or a nominal 0.5 px without noise
// (the weights then only scale the cost).
double weightSigma(const PixelNoise& noise) { return noise.amplitude_px == 0.0 ? 0.5 : noise.standardDeviation(); }

// What the scenario tells the library (a real set-up's knowledge): the planner, the linear route, the noise,
// and the uncertainty check (the ideal run has exact data and skips it).
}  // namespace

planning::TwoViewPlannerOptions plannerOptions(const PlanScenario& sc, bool real) {
  planning::TwoViewPlannerOptions o;
  o.two_view.method = sc.pose_estimation;
  o.bundle_adjustment = sc.pose_refinement != PlanScenario::PoseRefinement::none;
  o.model_adjustment = sc.pose_refinement == PlanScenario::PoseRefinement::bundle;
  if (sc.plane_normal) {
    o.plane_normal_known = true;
    o.two_view.plane_normal_prior = *sc.plane_normal;
  }
  o.pixel_sigma_px = weightSigma(real ? sc.noise.pixelNoise() : PixelNoise{});
  o.planner = sc.planner;
  const auto& u = sc.uncertainty;
  o.uncertainty.enabled = u.enabled && real;
  o.uncertainty.confidence_sigma = u.confidence_sigma;
  o.uncertainty.rounds = u.rounds;
  o.uncertainty.clearance_margin = u.clearance_margin_m;
  o.uncertainty.focal_sigma_rel = u.focal_sigma_rel;
  o.uncertainty.principal_sigma_px = u.principal_sigma_px;
  o.uncertainty.estimate_intrinsics = u.estimate_intrinsics;
  return o;
}

namespace {

// The constraints the planner is told: the known obstacles (metres, c0), the dead zone about the estimated
// principal point, the image margin and the depth bound.
planning::TwoViewPlanConstraints constraintsOf(const PlanScenario& sc, const camera::CentralCamera& model,
                                               const Eigen::VectorXd& radii_px) {
  planning::TwoViewPlanConstraints c;
  c.min_separation_px = sc.minSeparationPx();
  c.feature_radius_px.assign(radii_px.data(), radii_px.data() + radii_px.size());
  // Metres (refused unknown); grown by the camera's body.
  for (const auto& o : sc.obstacles) c.obstacles.push_back({o.centre, o.radius + sc.camera_body_radius_m});
  if (sc.dead_zone_px > 0) c.dead_zone = planning::DeadZone{Eigen::Vector2d(model.intrinsics().cx, model.intrinsics().cy), sc.dead_zone_px};
  c.image_margin_px = sc.image_margin_px;
  c.min_depth = sc.min_depth;
  return c;
}

// Steps 1-4: the two measured images (the simulated world: rendered and detected, or projected with noise),
// the scale source the world gives (the robot's measured motion, or the object's model), then the library's
// estimate; scored against the truth.
PlanRun prepare(const PlanScenario& sc, const Truth& truth, bool real, Random& rng) {
  const int n = static_cast<int>(truth.points.cols());
  const camera::AnyCamera model =
      real ? camera::AnyCamera(std::shared_ptr<const camera::CentralCamera>(truth.camera->withIntrinsics(
                 {sc.estimated.px, sc.estimated.py, sc.estimated.u0, sc.estimated.v0})))
           : truth.camera;
  PlanRun run(model);
  run.label = real ? "real" : "ideal";
  const PixelNoise noise = real ? sc.noise.pixelNoise() : PixelNoise{};
  // 1. The two measured unified images.
  Eigen::Matrix2Xd p0, p1, real0, real1;
  Eigen::VectorXd radii;  // the blobs' image radii in the start image (px)
  if (real && sc.measurement.images()) {  // detected in rendered frames at the two poses
    std::string problem;
    const auto im = planImaging(sc, truth, [] { return vpHomogeneousMatrix(); }, sc.seed, {}, {});
    const bool start_ok = im->detectAt(vpHomogeneousMatrix(), p0, real0, problem, &radii);
    run.start_frame = im->lastStill();
    if (!start_ok) {
      run.failure = "the measured start image: " + problem;
      return run;
    }
    const bool goal_ok = im->detectAt(truth.wMcd.inverse(), p1, real1, problem);
    run.goal_frame = im->lastStill();
    if (!goal_ok) {
      run.failure = "the measured goal image: " + problem;
      return run;
    }
  } else {
    imageAt(truth, vpHomogeneousMatrix(), p0);
    imageAt(truth, truth.wMcd, p1);
    for (int i = 0; i < n; ++i) {
      p0.col(i) += noise.draw2(rng);
      p1.col(i) += noise.draw2(rng);
    }
  }
  run.measured_start = p0;
  run.measured_goal = p1;
  run.measured_radii = radii;
  // The metric scale the world provides (the estimate has |d| = 1).
  const Eigen::Matrix3d R_true = rotationOf(truth.wMcd);
  const Eigen::Vector3d d_true = translationOf(truth.wMcd);
  planning::ScaleSource scale;
  if (sc.scale == PlanScenario::Scale::known) {
    scale = planning::ScaleSource::knownObject(truth.points);  // the object's model, as a user would know it
  } else if (sc.scale == PlanScenario::Scale::robot) {
    run.measured_baseline_m = d_true.norm() * (1.0 + (real ? rng.uniform(-sc.scale_error, sc.scale_error) : 0.0));
    scale = planning::ScaleSource::robotMotion(run.measured_baseline_m, sc.scale_error);
  }
  run.planning_scale = sc.scale == PlanScenario::Scale::unknown ? d_true.norm() : 1.0;
  // 2-4. The library: lifting, virtual plane, pose, bundle adjustment, scale, the planning problem.
  planning::TwoViewEstimate estimate = planning::estimateTwoView(*model, p0, p1, scale, plannerOptions(sc, real));
  if (!estimate.ok()) {
    run.failure = estimate.status.message;
    run.decision.status = estimate.status;
    run.decision.estimate = std::move(estimate);
    return run;
  }
  auto errors = [&](const Eigen::Matrix3d& R, const Eigen::Vector3d& d, double& rot, double& dir) {
    rot = angleDeg(R.transpose() * R_true);
    dir = std::acos(std::clamp(d.normalized().dot(d_true.normalized()), -1.0, 1.0)) * 180.0 / EIGEN_PI;
  };
  errors(estimate.linear.R, estimate.linear.d, run.linear_rotation_error_deg, run.linear_translation_direction_error_deg);
  errors(estimate.pose.R, estimate.pose.d, run.rotation_error_deg, run.translation_direction_error_deg);
  run.decision.problem = planning::problemOf(estimate, constraintsOf(sc, *model, run.measured_radii));
  run.decision.estimate = std::move(estimate);
  return run;
}

// Steps 1-5: estimate, then the library's decision (plan, certified under the estimate's uncertainty, or
// declined), and the planned path sampled for the figures.
PlanRun planOne(const PlanScenario& sc, const Truth& truth, bool real, Random& rng) {
  PlanRun run = prepare(sc, truth, real, rng);
  if (!run.ok()) return run;
  const int n = static_cast<int>(truth.points.cols());
  const camera::CentralCamera& cam = *truth.camera;
  const camera::AnyCamera model = run.decision.problem.camera;
  run.decision = planning::planFromEstimate(std::move(run.decision.estimate), constraintsOf(sc, *model, run.measured_radii),
                                            plannerOptions(sc, real));
  const planning::PlanningProblem& pb = run.decision.problem;
  run.planned = samplePlan(pb, run.decision.plan.path, 400);
  run.unified_image_inside = run.virtual_plane_inside = true;
  for (const PlannedSample& s : run.planned)
    for (int i = 0; i < n; ++i) {
      if (!(std::isfinite(s.unified(0, i)) && cam.isInsideImage(s.unified.col(i)))) run.unified_image_inside = false;
      if (!(std::isfinite(s.virtual_px(0, i)) && cam.isInsideImage(s.virtual_px.col(i)))) run.virtual_plane_inside = false;
    }
  return run;
}

PlanRun runOne(const PlanScenario& sc, const Truth& truth, bool real, Random& rng, MediaStaging* media = nullptr,
               ImagingOutcome* record = nullptr) {
  PlanRun run = planOne(sc, truth, real, rng);
  if (!run.ok() || !run.decision.planned()) return run;
  const camera::AnyCamera model = run.decision.problem.camera;
  // 6. Track the planned image trajectory, then regulate to its end (the measured desired image).
  const planning::PlannedImageReference reference = run.decision.reference(sc.tracking.duration_s);
  run.tracking = closedLoop(truth, *model, sc, sc.tracking.gain, sc.tracking.duration_s + sc.tracking.settle_s, real,
                            rng, reference, SeparationCheck{&run.decision.problem, 0.0, run.decision.problem.view_cone},
                            media, record);
  return run;
}

}  // namespace

void checkSeparation(const planning::PlanningProblem& problem, const camera::CentralCamera& camera, double radius_m,
                     const Eigen::Matrix3Xd& c_X, const Eigen::Matrix2Xd& p, double t, TrackingOutcome& out) {
  if (!(problem.min_separation_px > 0)) return;
  const Eigen::Index n = c_X.cols();
  Eigen::VectorXd r(n);
  for (Eigen::Index i = 0; i < n; ++i) r(i) = radius_m > 0 ? radius_m * camera.imageScale(c_X.col(i)) : 0.0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const double m = (p.col(i) - p.col(j)).norm() - r(i) - r(j) - problem.separationRequired(i, j);
      if (!std::isfinite(m)) continue;  // a point not projectable: the image check reports it
      out.min_separation_margin_px = std::min(out.min_separation_margin_px, m);
      checkMargin(ConstraintViolation::Kind::separation, static_cast<int>(i), m, t, out, static_cast<int>(j));
    }
}

const char* toString(ConstraintViolation::Kind kind) {
  switch (kind) {
    case ConstraintViolation::Kind::behind_camera: return "behind_camera";
    case ConstraintViolation::Kind::outside_image: return "outside_image";
    case ConstraintViolation::Kind::dead_zone: return "dead_zone";
    case ConstraintViolation::Kind::obstacle: return "obstacle";
    case ConstraintViolation::Kind::separation: return "separation";
  }
  return "unknown";
}

std::string ConstraintViolation::describe() const {
  char b[200];
  const char* what = kind == Kind::behind_camera   ? "went behind the camera"
                     : kind == Kind::outside_image ? "left the image"
                     : kind == Kind::dead_zone     ? "entered the dead zone"
                                                   : "safe sphere was entered by the camera";
  const char* unit = kind == Kind::behind_camera || kind == Kind::obstacle ? "m" : "px";
  if (kind == Kind::separation) {
    std::snprintf(b, sizeof b, "points %d and %d came closer than the plan keeps them at t = %.3g s (by up to %.3g px "
                  "at t = %.3g s)", index + 1, other + 1, first_t, amount, worst_t);
    return b;
  }
  if (std::isinf(amount))
    std::snprintf(b, sizeof b, "point %d %s at t = %.3g s (not projectable)", index + 1, what, first_t);
  else
    std::snprintf(b, sizeof b, "%s %d %s at t = %.3g s (by up to %.3g %s at t = %.3g s)",
                  kind == Kind::obstacle ? "obstacle" : "point", index + 1, what, first_t, amount, unit, worst_t);
  return b;
}

bool PlanOutcome::success() const {
  for (const auto* r : {&ideal, &real})
    if (*r && !((*r)->ok() && (*r)->decision.planned() && (*r)->tracking.converged &&
                (*r)->tracking.violations.empty()))
      return false;
  return ideal.has_value() || real.has_value();
}

std::vector<PlannedSample> samplePlan(const planning::PlanningProblem& pb, const planning::PolynomialPath& path,
                                      int samples) {
  std::vector<PlannedSample> out;
  const int n = static_cast<int>(pb.points.cols());
  for (int j = 0; j <= samples; ++j) {
    PlannedSample s;
    s.w = static_cast<double>(j) / samples;
    s.d = path.d(s.w);
    s.theta_u = thetaU(path.R(s.w));
    s.unified.resize(2, n);
    s.virtual_px.resize(2, n);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector2d p;
      if (planning::plannedPixel(pb, path, i, s.w, p)) s.unified.col(i) = p; else s.unified.col(i).setConstant(kNaN);
      if (planning::plannedVirtualPixel(pb, path, i, s.w, p)) s.virtual_px.col(i) = p; else s.virtual_px.col(i).setConstant(kNaN);
    }
    out.push_back(std::move(s));
  }
  return out;
}

PlanRun estimateAndPlan(const PlanScenario& sc, std::uint64_t seed) {
  Random rng(seed);
  const Truth truth = truthOf(sc);
  if (sc.run_ideal) prepare(sc, truth, false, rng);  // the same noise draws as simulatePlan
  return planOne(sc, truth, true, rng);
}

PlanRun preparePlanRun(const PlanScenario& sc, bool real, std::uint64_t seed) {
  Random rng(seed);
  const Truth truth = truthOf(sc);
  if (real && sc.run_ideal) prepare(sc, truth, false, rng);  // the same noise draws as simulatePlan
  return prepare(sc, truth, real, rng);
}

bool measuredImagesDetected(const PlanScenario& sc, std::string& problem) {
  if (!sc.measurement.images()) return true;
  const Truth truth = truthOf(sc);
  const auto im = planImaging(sc, truth, [] { return vpHomogeneousMatrix(); }, sc.seed, {}, {});
  Eigen::Matrix2Xd p;
  return im->detectAt(vpHomogeneousMatrix(), p, problem) && im->detectAt(truth.wMcd.inverse(), p, problem);
}

PlanOutcome simulatePlan(const PlanScenario& sc, std::uint64_t seed, MediaStaging* media) {
  const Truth truth = truthOf(sc);
  PlanOutcome out;
  Random rng(seed);
  if (sc.run_ideal) out.ideal = runOne(sc, truth, false, rng);
  if (sc.run_real) out.real = runOne(sc, truth, true, rng, media, &out.imaging);

  const PlanRun* base = out.ideal ? &*out.ideal : &*out.real;
  if (base->ok()) {
    if (sc.baseline_straight)
      out.baselines.straight = planning::certify(base->decision.problem,
                                                 planning::PolynomialPath(1, 1, base->decision.problem.R_goal, base->decision.problem.d_goal),
                                                 sc.planner.certify_factor * (sc.planner.samples + 1));
    if (sc.baseline_perspective && base->decision.problem.camera.unified()) {
      planning::PlanningProblem pp = base->decision.problem;
      pp.camera = pp.camera.unified()->withXi(0.0);
      pp.eps_start = pp.eps_virtual_start;  // for xi = 0 the unified image is the virtual plane
      pp.eps_goal = pp.eps_virtual_goal;
      out.baselines.perspective = planning::plan(pp, sc.planner);
      out.baselines.perspective_planned = samplePlan(pp, out.baselines.perspective->path, 200);
    }
    if (sc.baseline_ibvs) {
      // Plain IBVS from the initial to the desired image, no plan: desired features, ranges of the
      // reconstruction at the desired pose, the same gain, ideal measurements.
      const planning::PlanningProblem& pb = base->decision.problem;
      const camera::CentralCamera& model = *pb.camera;
      const int n = static_cast<int>(pb.points.cols());
      Eigen::VectorXd s_goal(2 * n), rho_goal(n);
      for (int i = 0; i < n; ++i) {
        s_goal.segment<2>(2 * i) = model.pixelToNormalized(base->measured_goal.col(i));
        rho_goal(i) = base->decision.metres_per_unit * (pb.points.col(i) - pb.d_goal).norm();
      }
      Eigen::Matrix2Xd p_goal(2, n);
      for (int i = 0; i < n; ++i) p_goal.col(i) = model.normalizedToPixel(s_goal.segment<2>(2 * i));
      const servo::FixedImageReference reference(s_goal, p_goal, rho_goal);
      Random quiet(seed);
      out.baselines.ibvs = closedLoop(truth, model, sc, 0.25 * sc.tracking.gain,
                                      sc.tracking.duration_s + sc.tracking.settle_s, false, quiet, reference,
                                      SeparationCheck{nullptr, 0.0, base->decision.problem.view_cone});
    }
  }
  return out;
}

}  // namespace uvs::experiments
