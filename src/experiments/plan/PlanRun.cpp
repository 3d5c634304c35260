#include "experiments/plan/PlanRun.h"

#include <visp3/core/vpThetaUVector.h>
#include <visp3/robot/vpSimulatorCamera.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "uvs/servo/IbvsController.h"
#include "uvs/geometry/TwoViewBundleAdjustment.h"
#include "uvs/planning/PlannedTrajectory.h"
#include "uvs/planning/RobustCertificate.h"
#include "uvs/sim/Random.h"
#include "uvs/sim/SimulatedCamera.h"

namespace uvs::exp {

using namespace uvs::io;
using namespace uvs::sim;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

Eigen::Vector3d thetaU(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / EIGEN_PI; }

Eigen::Matrix3d rotationOf(const vpHomogeneousMatrix& M) {
  Eigen::Matrix3d R;
  for (unsigned r = 0; r < 3; ++r)
    for (unsigned c = 0; c < 3; ++c) R(r, c) = M[r][c];
  return R;
}

Eigen::Vector3d translationOf(const vpHomogeneousMatrix& M) { return {M[0][3], M[1][3], M[2][3]}; }

struct Truth {
  camera::UnifiedCamera camera;
  Eigen::Matrix3Xd points;  // c0, metres
  vpHomogeneousMatrix wMcd;
  std::vector<ObstacleConfig> obstacles;
  double dead_zone_px = 0.0;  // radius about the true principal point, 0: none
};

// Records a margin of one constraint; a negative one is a violation (first time, worst amount).
void checkMargin(ConstraintViolation::Kind kind, int index, double margin, double t, TrackingOutcome& out) {
  if (!(margin <= 0.0) && !(kind != ConstraintViolation::Kind::obstacle && std::isnan(margin))) return;
  const double amount = std::isnan(margin) ? std::numeric_limits<double>::infinity() : -margin;
  for (auto& v : out.violations)
    if (v.kind == kind && v.index == index) {
      if (amount > v.amount) {
        v.amount = amount;
        v.worst_t = t;
      }
      return;
    }
  out.violations.push_back({kind, index, t, t, amount});
}

// Every constraint of the plan against the truth at one instant: each point in front of the true camera,
// inside its image and outside the dead zone; the camera centre outside every obstacle's safe sphere.
void checkTruth(const Truth& truth, const vpHomogeneousMatrix& wMc, double t, TrackingOutcome& out) {
  using Kind = ConstraintViolation::Kind;
  const vpHomogeneousMatrix cMw = wMc.inverse();
  const Eigen::Vector2d centre(truth.camera.u0(), truth.camera.v0());
  for (Eigen::Index i = 0; i < truth.points.cols(); ++i) {
    const int k = static_cast<int>(i);
    const Eigen::Vector3d c_X = transformPoint(cMw, truth.points.col(i));
    out.min_depth_m = std::min(out.min_depth_m, c_X.z());
    checkMargin(Kind::behind_camera, k, c_X.z(), t, out);
    Eigen::Vector2d p;
    const double margin = truth.camera.project(c_X, p) ? truth.camera.imageMargin(p) : kNaN;
    out.min_image_margin_px = std::min(out.min_image_margin_px, margin);
    checkMargin(Kind::outside_image, k, margin, t, out);
    if (truth.dead_zone_px > 0 && std::isfinite(margin)) {
      const double dz = (p - centre).norm() - truth.dead_zone_px;
      out.min_dead_zone_margin_px = std::min(out.min_dead_zone_margin_px, dz);
      checkMargin(Kind::dead_zone, k, dz, t, out);
    }
  }
  const Eigen::Vector3d c(wMc[0][3], wMc[1][3], wMc[2][3]);
  for (std::size_t j = 0; j < truth.obstacles.size(); ++j)
    checkMargin(Kind::obstacle, static_cast<int>(j), (c - truth.obstacles[j].centre).norm() - truth.obstacles[j].radius,
                t, out);
}

// Noise-free pixels of every point from camera pose wMc; false if one is not projectable.
bool imageAt(const Truth& truth, const vpHomogeneousMatrix& wMc, Eigen::Matrix2Xd& p) {
  const vpHomogeneousMatrix cMw = wMc.inverse();
  p.resize(2, truth.points.cols());
  bool ok = true;
  for (Eigen::Index i = 0; i < truth.points.cols(); ++i) {
    Eigen::Vector2d q;
    if (truth.camera.project(transformPoint(cMw, truth.points.col(i)), q)) {
      p.col(i) = q;
    } else {
      p.col(i).setConstant(kNaN);
      ok = false;
    }
  }
  return ok;
}

double clearance(const Truth& truth, const Eigen::Vector3d& c) {
  double m = std::numeric_limits<double>::infinity();
  for (const auto& o : truth.obstacles) m = std::min(m, (c - o.centre).norm() - o.radius);
  return m;
}

// The truth of one period of a tracking loop.
void recordTracking(const Truth& truth, const vpSimulatorCamera& robot, const ProjectedPointSource& source,
                    const servo::IbvsController& controller, const Eigen::Matrix2Xd& desired_true, double t_track,
                    const servo::EyeInHandPeriod& period, TrackingOutcome& out) {
  const vpHomogeneousMatrix wMc = robot.getPosition();
  TrackingSample smp;
  smp.t = period.t;
  smp.position = translationOf(wMc);
  smp.theta_u = thetaU(rotationOf(wMc));
  out.min_obstacle_clearance_m = std::min(out.min_obstacle_clearance_m, clearance(truth, smp.position));
  checkTruth(truth, wMc, period.t, out);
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

// Closed loop on vpSimulatorCamera with the unified IBVS controller: tracking of `reference` until its end,
// then regulation to its last image. Stops when converged after the reference's end, when a point is lost,
// or at t_max.
// The image pipeline of a plan scene: dots facing the middle of the two camera centres, the dead zone black.
std::unique_ptr<SimulatedImaging> planImaging(const PlanScenario& sc, const Truth& truth,
                                              std::function<vpHomogeneousMatrix()> cMw, std::uint64_t seed,
                                              const std::filesystem::path& video, const std::filesystem::path& frames) {
  const vpHomogeneousMatrix cdMw = truth.wMcd.inverse();
  const Eigen::Vector3d facing = 0.5 * Eigen::Vector3d(truth.wMcd[0][3], truth.wMcd[1][3], truth.wMcd[2][3]);
  const camera::DistortedCamera real = sc.camera.makeReal();
  Eigen::Matrix2Xd desired(2, truth.points.cols());
  for (Eigen::Index i = 0; i < truth.points.cols(); ++i) {
    Eigen::Vector2d p;
    desired.col(i).setConstant(kNaN);
    if (real.project(transformPoint(cdMw, truth.points.col(i)), p)) desired.col(i) = p;
  }
  return std::make_unique<SimulatedImaging>(
      sc.measurement, real, truth.points, std::vector<vpHomogeneousMatrix>{vpHomogeneousMatrix(), cdMw}, facing,
      std::move(cMw), seed, desired, video, frames,
      std::optional<Eigen::Vector2d>(Eigen::Vector2d(truth.camera.u0(), truth.camera.v0())), truth.dead_zone_px);
}

TrackingOutcome closedLoop(const Truth& truth, const camera::UnifiedCamera& model, const PlanScenario& sc, double gain,
                           double t_max, bool noisy, Random& rng, const servo::ImageReference& reference,
                           MediaStaging* media = nullptr, ImagingOutcome* record = nullptr) {
  TrackingOutcome out;
  vpSimulatorCamera robot;
  configureSimulatedCamera(robot, sc.tracking.dt, vpHomogeneousMatrix());
  const bool images = noisy && sc.measurement.images();
  const PixelNoise noise = noisy && !images ? sc.noise.pixelNoise() : PixelNoise{};
  ProjectedPointSource geometric(truth.camera, truth.points, robot, noise, rng);
  std::unique_ptr<SimulatedImaging> imaging;
  if (images)
    imaging = planImaging(sc, truth, [&robot] { return robot.getPosition().inverse(); },
                          static_cast<std::uint64_t>(rng.uniform() * 0x1.0p53),
                          media && sc.measurement.video ? media->video() : std::filesystem::path(),
                          media && sc.measurement.record_frames ? media->frames() : std::filesystem::path());
  servo::PointSource& source = imaging ? imaging->source() : static_cast<servo::PointSource&>(geometric);
  servo::IbvsControllerOptions options;
  options.law.lambda = gain;
  // The measured error cannot fall below the noise.
  options.convergence_px = sc.tracking.convergence_px + 1.25 * noise.pointRms();
  servo::IbvsController controller(model, reference, options);
  Eigen::Matrix2Xd desired_true;
  imageAt(truth, truth.wMcd, desired_true);
  out.min_obstacle_clearance_m = out.min_image_margin_px = out.min_depth_m = out.min_dead_zone_margin_px =
      std::numeric_limits<double>::infinity();
  servo::EyeInHandLoopLimits limits;
  limits.dt = sc.tracking.dt;
  limits.max_time_s = t_max;
  const double t_track = reference.endTime();
  const servo::EyeInHandLoopEnd end = servo::runEyeInHandLoop(robot, source, controller, limits, [&](const servo::EyeInHandPeriod& p) {
    if (imaging) geometric.updateTruth();
    recordTracking(truth, robot, geometric, controller, desired_true, t_track, p, out);
  });
  if (imaging && record) *record = imaging->finish();
  out.iterations = end.iterations;
  out.converged = end.stop == servo::LoopStop::converged;
  out.features_lost = end.stop == servo::LoopStop::features_lost || end.stop == servo::LoopStop::controller_failed;
  if (end.stop == servo::LoopStop::features_lost)
    out.failure = imaging ? imaging->images().problem() + " at t = " + std::to_string(end.t) + " s"
                          : "a point left the image at t = " + std::to_string(end.t) + " s";
  else if (end.stop == servo::LoopStop::controller_failed)
    out.failure = controller.failure() + " at t = " + std::to_string(end.t) + " s";
  else if (!out.converged)
    out.failure = "no convergence by t = " + std::to_string(t_max) + " s";
  return out;
}

Truth truthOf(const PlanScenario& sc) {
  Truth truth{sc.camera.make(), Eigen::Matrix3Xd(3, static_cast<Eigen::Index>(sc.points.size())), sc.desired.wMc(),
              sc.obstacles, sc.dead_zone_px};
  truth.obstacles.insert(truth.obstacles.end(), sc.unmodelled_obstacles.begin(), sc.unmodelled_obstacles.end());
  for (std::size_t i = 0; i < sc.points.size(); ++i) truth.points.col(static_cast<Eigen::Index>(i)) = sc.points[i];
  return truth;
}

// Two-view bundle adjustment on the unit sphere from every candidate pose (the RANSAC solutions and the
// linear refits); the lowest cost wins. Points that a candidate cannot triangulate start on their bearing
// at the median range of the others.
geometry::TwoViewBundleResult refineOnSphere(const geometry::BearingObservations& obs,
                                             const std::vector<geometry::RelativePose>& candidates,
                                             std::vector<geometry::TwoViewBundleResult>* all = nullptr) {
  geometry::TwoViewBundleResult best;
  best.failure = "no candidate pose";
  const Eigen::Index n = obs.s0.cols();
  for (const auto& c : candidates) {
    const Eigen::Vector3d d = c.d.normalized();
    Eigen::Matrix3Xd b0(3, n);
    std::vector<double> ranges;
    std::vector<bool> good(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Vector3d bi;
      good[static_cast<std::size_t>(i)] = geometry::triangulateBearings(obs.s0.col(i), obs.s1.col(i), c.R, d, bi);
      if (good[static_cast<std::size_t>(i)]) ranges.push_back(bi.norm());
      b0.col(i) = bi;
    }
    std::sort(ranges.begin(), ranges.end());
    const double r = ranges.empty() ? 1.0 : ranges[ranges.size() / 2];
    for (Eigen::Index i = 0; i < n; ++i)
      if (!good[static_cast<std::size_t>(i)]) b0.col(i) = r * obs.s0.col(i);
    geometry::TwoViewBundleResult res = geometry::refineTwoView(obs, c.R, d, b0);
    if (res.ok && all) all->push_back(res);
    if (res.ok && (!best.ok || res.final_cost < best.final_cost)) best = res;
    if (!best.ok && !res.ok) best.failure = res.failure;
  }
  return best;
}

// The standard deviation that weights the bearings: the pixel noise's, or a nominal 0.5 px without noise
// (the weights then only scale the cost).
double weightSigma(const PixelNoise& noise) { return noise.amplitude_px == 0.0 ? 0.5 : noise.standardDeviation(); }

// Step 3b: the two-view bundle adjustment on the sphere from every candidate, and its rival minima.
bool refinePose(const PlanScenario& sc, const camera::UnifiedCamera& model, const Eigen::Matrix2Xd& p0, const Eigen::Matrix2Xd& p1,
                const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1, const geometry::TwoViewOptions& to,
                const geometry::RelativePose* pose, const PixelNoise& noise, PlanRun& run, Eigen::Matrix3Xd& b) {
  std::string why;
  const double sigma = weightSigma(noise);
  geometry::BearingObservations obs;
  if (!geometry::bearingsFromPixels(model, p0, p1, sigma, obs, &why)) {
    run.failure = "pose refinement failed: " + why;
    return false;
  }
  std::vector<geometry::RelativePose> starts = {*pose};
  if (pose->method == "essential") {
    for (const auto& c : geometry::essentialCandidates(m0, m1, to)) starts.push_back(c);
    // And the basins a global rotation search finds that RANSAC's candidates do not cover.
    std::vector<Eigen::Matrix3d> known;
    for (const auto& c : starts) known.push_back(c.R);
    for (const auto& c : geometry::rotationSearchStarts(obs.s0, obs.s1, known)) starts.push_back(c);
  }
  std::vector<geometry::TwoViewBundleResult> minima;
  run.bundle = refineOnSphere(obs, starts, &minima);
  run.bearings = obs;
  // Other minima the data cannot rule out at the scenario's confidence (cost within half the chi-square
  // quantile of 5 pose dofs) are rival truths the plan must also be safe for.
  const double c = sc.uncertainty.confidence_sigma, delta = 0.5 * (5.0 + 3.0 * c * std::sqrt(10.0));
  for (const auto& m : minima)
    if (m.final_cost <= run.bundle.final_cost + delta &&
        (angleDeg(m.R.transpose() * run.bundle.R) > 0.5 || std::acos(std::clamp(m.d.dot(run.bundle.d), -1.0, 1.0)) > 0.01)) {
      bool known = false;
      for (const auto& r : run.rival_minima) known = known || angleDeg(m.R.transpose() * r.R) < 0.5;
      if (!known) run.rival_minima.push_back(m);
    }
  if (!run.bundle.ok) {
    run.failure = "pose refinement failed: " + run.bundle.failure;
    return false;
  }
  run.pose.R = run.bundle.R;
  run.pose.d = run.bundle.d;
  b = run.bundle.points;
  return true;
}

// Steps 1-4: measured images, virtual plane, pose, reconstruction, the planning problem.
PlanRun prepare(const PlanScenario& sc, const Truth& truth, bool real, Random& rng) {
  PlanRun run;
  run.label = real ? "real" : "ideal";
  const int n = static_cast<int>(truth.points.cols());
  const camera::UnifiedCamera& cam = truth.camera;
  const camera::UnifiedCamera model = real ? camera::UnifiedCamera(sc.estimated.px, sc.estimated.py, sc.estimated.u0, sc.estimated.v0,
                                                   cam.xi(), cam.width(), cam.height())
                                   : cam;
  const PixelNoise noise = real ? sc.noise.pixelNoise() : PixelNoise{};
  // 1. The two measured unified images.
  Eigen::Matrix2Xd p0, p1;
  if (real && sc.measurement.images()) {  // detected in rendered frames at the two poses
    std::string problem;
    const auto im = planImaging(sc, truth, [] { return vpHomogeneousMatrix(); }, sc.seed, {}, {});
    if (!im->detectAt(vpHomogeneousMatrix(), p0, problem) || !im->detectAt(truth.wMcd.inverse(), p1, problem)) {
      run.failure = "the measured images: " + problem;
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
  // 2. Lift with the model's K and re-project onto the virtual plane.
  Eigen::Matrix2Xd m0(2, n), m1(2, n);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector2d a, b;
    if (!model.normalizedToVirtualPlane(model.pixelToNormalized(p0.col(i)), a) ||
        !model.normalizedToVirtualPlane(model.pixelToNormalized(p1.col(i)), b)) {
      run.failure = "point " + std::to_string(i + 1) +
                    " is behind a camera (not re-projectable onto the virtual plane): the views cannot be related";
      return run;
    }
    m0.col(i) = a;
    m1.col(i) = b;
  }
  // 3. Relative pose and reconstruction.
  geometry::TwoViewOptions to;
  to.method = sc.pose_estimation;
  to.focal_px = model.px();
  std::string why;
  const auto pose = geometry::estimateRelativePose(m0, m1, to, &why);
  if (!pose) {
    run.failure = "pose estimation failed: " + why;
    return run;
  }
  run.pose = *pose;
  const Eigen::Matrix3d R_true = rotationOf(truth.wMcd);
  const Eigen::Vector3d d_true = translationOf(truth.wMcd);
  auto errors = [&](const Eigen::Matrix3d& R, const Eigen::Vector3d& d, double& rot, double& dir) {
    rot = angleDeg(R.transpose() * R_true);
    dir = std::acos(std::clamp(d.normalized().dot(d_true.normalized()), -1.0, 1.0)) * 180.0 / EIGEN_PI;
  };
  errors(pose->R, pose->d, run.linear_rotation_error_deg, run.linear_translation_direction_error_deg);
  Eigen::Matrix3Xd b = geometry::triangulate(m0, m1, pose->R, pose->d);
  if (sc.pose_refinement == PlanScenario::PoseRefinement::bundle &&
      !refinePose(sc, model, p0, p1, m0, m1, to, &*pose, noise, run, b))
    return run;
  errors(run.pose.R, run.pose.d, run.rotation_error_deg, run.translation_direction_error_deg);
  // The metric scale (the estimate has |d| = 1): from the robot's measured motion, a known object, or none.
  double scale = 1.0;
  if (sc.scale == PlanScenario::Scale::known) {
    const Eigen::Matrix3Xd bc = b.colwise() - b.rowwise().mean();
    const Eigen::Matrix3Xd tc = truth.points.colwise() - truth.points.rowwise().mean();
    scale = std::sqrt(tc.squaredNorm() / bc.squaredNorm());
  } else if (sc.scale == PlanScenario::Scale::robot) {
    run.measured_baseline_m = d_true.norm() * (1.0 + (real ? rng.uniform(-sc.scale_error, sc.scale_error) : 0.0));
    scale = run.measured_baseline_m;
  }
  run.planning_scale = sc.scale == PlanScenario::Scale::unknown ? d_true.norm() : 1.0;
  b *= scale;

  // 4. The planning problem.
  planning::PlanningProblem& pb = run.problem;
  pb.camera = model;
  pb.points = b;
  pb.R_goal = run.pose.R;
  pb.d_goal = run.pose.d * scale;
  for (const auto& o : sc.obstacles) pb.obstacles.push_back({o.centre, o.radius});  // metres (refused unknown)
  if (sc.dead_zone_px > 0) pb.dead_zone = planning::DeadZone{Eigen::Vector2d(model.u0(), model.v0()), sc.dead_zone_px};
  pb.image_margin_px = sc.image_margin_px;
  pb.min_depth = sc.min_depth;
  pb.length_scale = pb.d_goal.norm();
  pb.pixel_scale = 0.5 * std::min(cam.width(), cam.height());
  // Noise terms (eq. 13): model image of the reconstruction minus the measured image.
  pb.eps_start.resize(2, n);
  pb.eps_goal.resize(2, n);
  pb.eps_virtual_start.resize(2, n);
  pb.eps_virtual_goal.resize(2, n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d X0 = b.col(i), X1 = run.pose.R.transpose() * (b.col(i) - pb.d_goal);
    Eigen::Vector2d q0, q1;
    if (!model.project(X0, q0) || !model.project(X1, q1) || !(X0.z() > 0) || !(X1.z() > 0)) {
      run.failure = "reconstructed point " + std::to_string(i + 1) + " is not in front of both cameras";
      return run;
    }
    pb.eps_start.col(i) = q0 - p0.col(i);
    pb.eps_goal.col(i) = q1 - p1.col(i);
    pb.eps_virtual_start.col(i) = model.normalizedToPixel(X0.hnormalized()) - model.normalizedToPixel(m0.col(i));
    pb.eps_virtual_goal.col(i) = model.normalizedToPixel(X1.hnormalized()) - model.normalizedToPixel(m1.col(i));
  }
  run.ok = true;
  return run;
}

// The calibration's uncertainty: the intrinsics at ±c sigma one at a time (focal lengths relative, principal
// point in pixels); for each, the measured pixels lifted again, the bundle adjustment redone from the estimate,
// and the planned pixels lifted by that camera when the plan is certified.
void intrinsicsHypotheses(const PlanScenario& sc, const PlanRun& run, double scale,
                          std::vector<planning::SceneHypothesis>& hyps) {
  const auto& u = sc.uncertainty;
  if (!(u.focal_sigma_rel > 0) && !(u.principal_sigma_px > 0)) return;
  const camera::UnifiedCamera& K = run.problem.camera;
  const double c = u.confidence_sigma, sigma = weightSigma(sc.noise.pixelNoise());
  const char* names[4] = {"px", "py", "u0", "v0"};
  for (int k = 0; k < 4; ++k)
    for (int sign : {-1, 1}) {
      double q[4] = {K.px(), K.py(), K.u0(), K.v0()};
      q[k] += sign * c * (k < 2 ? u.focal_sigma_rel * q[k] : u.principal_sigma_px);
      const camera::UnifiedCamera cam(q[0], q[1], q[2], q[3], K.xi(), K.width(), K.height());
      geometry::BearingObservations obs;
      if (!geometry::bearingsFromPixels(cam, run.measured_start, run.measured_goal, sigma, obs)) continue;
      geometry::TwoViewBundleOptions o;
      o.compute_covariance = false;
      const geometry::TwoViewBundleResult r = geometry::refineTwoView(obs, run.bundle.R, run.bundle.d, run.bundle.points, o);
      if (!r.ok) continue;
      planning::SceneHypothesis h;
      h.points = r.points * scale;
      h.R_goal = r.R;
      h.d_goal = r.d * scale;
      h.camera = cam;
      h.label = std::string(names[k]) + (sign > 0 ? " +" : " -") + numberText(c) + " sigma";
      hyps.push_back(h);
    }
}

// The hypotheses of the estimate at the scenario's confidence c: the estimate itself, the profile bounds of the
// pose along the covariance's principal directions, the metric scale at ±c of its own spread (the robot's
// measured |d|: uniform relative error, sigma = e / sqrt 3), rival minima, and the calibration's uncertainty.
std::vector<planning::SceneHypothesis> hypothesesOf(const PlanScenario& sc, const PlanRun& run, double scale) {
  const geometry::TwoViewBundleResult& ba = run.bundle;
  const double c = sc.uncertainty.confidence_sigma;
  std::vector<planning::SceneHypothesis> hyps;
  auto scene = [&](const Eigen::Matrix3d& R, const Eigen::Vector3d& d, double k, const std::string& label) {
    planning::SceneHypothesis h;
    h.points = ba.points;
    for (Eigen::Index i = 0; i < ba.points.cols(); ++i) {
      Eigen::Vector3d b;
      if (geometry::triangulateBearings(run.bearings.s0.col(i), run.bearings.s1.col(i), R, d, b)) h.points.col(i) = b;
    }
    h.points *= k;
    h.R_goal = R;
    h.d_goal = d * k;
    h.label = label;
    hyps.push_back(h);
  };
  scene(ba.R, ba.d, scale, "the estimate");  // resection reproduces the planned path: a check of the check
  // The profile bounds of the pose at c sigma (the cost up by c²/2 with the points re-optimised): where the
  // cost valley is curved, farther than the covariance's c sqrt(λ).
  // And the valley of the cost along the two weakest directions, every pose visited up to the same rise.
  auto add = [&](const geometry::PoseBound& pb, const std::string& kind) {
    planning::SceneHypothesis h;
    h.points = pb.points * scale;
    h.R_goal = pb.R;
    h.d_goal = pb.d * scale;
    char label[96];
    std::snprintf(label, sizeof label, "%s %d%s (cost +%.2g)", kind.c_str(), pb.direction + 1, pb.sign > 0 ? "+" : "-",
                  pb.cost_increase);
    h.label = label;
    hyps.push_back(h);
  };
  for (const auto& pb : geometry::profileBounds(run.bearings, ba, 0.5 * c * c, c)) add(pb, "pose bound along direction");
  for (const auto& pb : geometry::profileValley(run.bearings, ba, 0.5 * c * c)) add(pb, "cost valley along direction");
  if (sc.scale == PlanScenario::Scale::robot && sc.scale_error > 0)
    for (int sign : {-1, 1})
      scene(ba.R, ba.d, scale * (1 + sign * c * sc.scale_error / std::sqrt(3.0)),
            std::string("scale ") + (sign > 0 ? "+" : "-") + numberText(c) + " sigma");
  for (std::size_t k = 0; k < run.rival_minima.size(); ++k)
    scene(run.rival_minima[k].R, run.rival_minima[k].d, scale, "rival minimum " + std::to_string(k + 1));
  intrinsicsHypotheses(sc, run, scale, hyps);
  return hyps;
}

// Certifies the nominal plan under the hypotheses; while it is not safe, plans again with the obstacle that
// failed grown by its deficit (and the depth bound raised), up to `rounds` times. A plan still unsafe is
// declined, naming the uncertainty.
void planUnderUncertainty(const PlanScenario& sc, PlanRun& run) {
  const auto& ba = run.bundle;
  char sigmas[160];
  std::snprintf(sigmas, sizeof sigmas, "rotation %g-sigma %.2g deg, translation direction %g-sigma %.2g deg",
                sc.uncertainty.confidence_sigma, sc.uncertainty.confidence_sigma * ba.rotationSigma() * kDegPerRad,
                sc.uncertainty.confidence_sigma, sc.uncertainty.confidence_sigma * ba.directionSigma() * kDegPerRad);
  run.uncertainty = sigmas;
  if (!ba.ok || !ba.covariance_ok) {
    run.declined = true;
    run.decline_reason = "the images do not determine the relative pose (its covariance is singular)";
    return;
  }
  // Goodness of fit: the minimum's cost against the chi-square quantile of its residual dofs at the same
  // confidence (Wilson-Hilferty); above it, no pose explains the images at the stated noise (a wrong basin,
  // a mismatched point, a noise model that does not hold), and the covariance means nothing.
  const double dof = ba.residuals - 5.0 - 3.0 * double(ba.points.cols()), z = sc.uncertainty.confidence_sigma;
  const double q = dof * std::pow(1 - 2 / (9 * dof) + z * std::sqrt(2 / (9 * dof)), 3);
  if (dof > 0 && 2 * ba.final_cost > q) {
    char why[200];
    std::snprintf(why, sizeof why, "the images fit no relative pose at the stated noise: chi-square %.3g for %g dofs "
                  "(%g-sigma bound %.3g)", 2 * ba.final_cost, dof, z, q);
    run.declined = true;
    run.decline_reason = why;
    return;
  }
  const std::vector<planning::SceneHypothesis> hyps = hypothesesOf(sc, run, run.problem.d_goal.norm());
  planning::PlanningProblem inflated = run.problem;
  for (int round = 0;; ++round) {
    run.robust = planning::certifyUnderHypotheses(run.problem, run.plan.path, hyps);
    run.robust_rounds = round;
    if (run.robust.safe(sc.uncertainty.clearance_margin_m)) return;
    if (round == sc.uncertainty.rounds) break;
    const double margin = sc.uncertainty.clearance_margin_m;
    if (run.robust.resected && run.robust.clearance <= margin && run.robust.obstacle >= 0)
      inflated.obstacles[static_cast<std::size_t>(run.robust.obstacle)].radius += 2 * margin - run.robust.clearance;
    if (run.robust.resected && run.robust.depth <= 0) inflated.min_depth += margin - run.robust.depth;
    const planning::PlanResult again = planning::plan(inflated, sc.planner);
    if (!again.feasible) break;
    run.plan = again;
  }
  char why[320];
  const auto& m = run.robust;
  const std::string hyp = m.hypothesis >= 0 ? hyps[static_cast<std::size_t>(m.hypothesis)].label : "?";
  if (!m.resected)
    std::snprintf(why, sizeof why, "%s: the planned images cannot be shown by any camera pose under '%s'", sigmas, hyp.c_str());
  else if (m.clearance <= sc.uncertainty.clearance_margin_m)
    std::snprintf(why, sizeof why, "%s: no path keeps obstacle %d clear by %.3g m (clearance %.3g m at w = %.2f under '%s')",
                  sigmas, m.obstacle + 1, sc.uncertainty.clearance_margin_m, m.clearance, m.w, hyp.c_str());
  else
    std::snprintf(why, sizeof why, "%s: no path keeps point %d in front of the camera (under '%s', w = %.2f)", sigmas,
                  m.point + 1, hyp.c_str(), m.w);
  run.declined = true;
  run.decline_reason = why;
}

// Steps 1-5: estimate, plan, and keep the plan only if it is safe under the estimate's uncertainty.
PlanRun planOne(const PlanScenario& sc, const Truth& truth, bool real, Random& rng) {
  PlanRun run = prepare(sc, truth, real, rng);
  if (!run.ok) return run;
  const int n = static_cast<int>(truth.points.cols());
  const camera::UnifiedCamera& cam = truth.camera;
  const planning::PlanningProblem& pb = run.problem;

  // 5. Plan, keep the plan only if it is safe for every scene the estimate's uncertainty allows, and sample it.
  run.plan = planning::plan(pb, sc.planner);
  if (run.plan.feasible && sc.uncertainty.enabled && real) planUnderUncertainty(sc, run);  // the ideal run has exact data
  run.planned = samplePlan(pb, run.plan.path, 400);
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
  if (!run.ok || !run.plan.feasible || run.declined) return run;
  const camera::UnifiedCamera& model = run.problem.camera;
  const planning::PlanningProblem& pb = run.problem;
  // 6. Track the planned image trajectory, then regulate to its end (the measured desired image).
  const planning::PlannedImageReference reference(pb, run.plan.path, sc.tracking.duration_s, run.metres_per_unit);
  run.tracking = closedLoop(truth, model, sc, sc.tracking.gain, sc.tracking.duration_s + sc.tracking.settle_s, real,
                            rng, reference, media, record);
  return run;
}

}  // namespace

const char* toString(ConstraintViolation::Kind kind) {
  switch (kind) {
    case ConstraintViolation::Kind::behind_camera: return "behind_camera";
    case ConstraintViolation::Kind::outside_image: return "outside_image";
    case ConstraintViolation::Kind::dead_zone: return "dead_zone";
    case ConstraintViolation::Kind::obstacle: return "obstacle";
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
  if (std::isinf(amount))
    std::snprintf(b, sizeof b, "point %d %s at t = %.3g s (not projectable)", index + 1, what, first_t);
  else
    std::snprintf(b, sizeof b, "%s %d %s at t = %.3g s (by up to %.3g %s at t = %.3g s)",
                  kind == Kind::obstacle ? "obstacle" : "point", index + 1, what, first_t, amount, unit, worst_t);
  return b;
}

bool PlanOutcome::success() const {
  for (const auto* r : {&ideal, &real})
    if (*r && !((*r)->ok && (*r)->plan.feasible && !(*r)->declined && (*r)->tracking.converged &&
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

PlanOutcome simulatePlan(const PlanScenario& sc, std::uint64_t seed, MediaStaging* media) {
  const Truth truth = truthOf(sc);
  PlanOutcome out;
  Random rng(seed);
  if (sc.run_ideal) out.ideal = runOne(sc, truth, false, rng);
  if (sc.run_real) out.real = runOne(sc, truth, true, rng, media, &out.imaging);

  const PlanRun* base = out.ideal ? &*out.ideal : &*out.real;
  if (base->ok) {
    if (sc.baseline_straight)
      out.baselines.straight = planning::certify(base->problem,
                                                 planning::PolynomialPath(1, 1, base->problem.R_goal, base->problem.d_goal),
                                                 sc.planner.certify_factor * (sc.planner.samples + 1));
    if (sc.baseline_perspective) {
      planning::PlanningProblem pp = base->problem;
      pp.camera = pp.camera.withXi(0.0);
      pp.eps_start = pp.eps_virtual_start;  // for xi = 0 the unified image is the virtual plane
      pp.eps_goal = pp.eps_virtual_goal;
      out.baselines.perspective = planning::plan(pp, sc.planner);
      out.baselines.perspective_planned = samplePlan(pp, out.baselines.perspective->path, 200);
    }
    if (sc.baseline_ibvs) {
      // Plain IBVS from the initial to the desired image, no plan: desired features, ranges of the
      // reconstruction at the desired pose, the same gain, ideal measurements.
      const planning::PlanningProblem& pb = base->problem;
      const camera::UnifiedCamera& model = pb.camera;
      const int n = static_cast<int>(pb.points.cols());
      Eigen::VectorXd s_goal(2 * n), rho_goal(n);
      for (int i = 0; i < n; ++i) {
        s_goal.segment<2>(2 * i) = model.pixelToNormalized(base->measured_goal.col(i));
        rho_goal(i) = base->metres_per_unit * (pb.points.col(i) - pb.d_goal).norm();
      }
      Eigen::Matrix2Xd p_goal(2, n);
      for (int i = 0; i < n; ++i) p_goal.col(i) = model.normalizedToPixel(s_goal.segment<2>(2 * i));
      const servo::FixedImageReference reference(s_goal, p_goal, rho_goal);
      Random quiet(seed);
      out.baselines.ibvs = closedLoop(truth, model, sc, 0.25 * sc.tracking.gain,
                                      sc.tracking.duration_s + sc.tracking.settle_s, false, quiet, reference);
    }
  }
  return out;
}

}  // namespace uvs::exp
