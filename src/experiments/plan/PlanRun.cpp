#include "experiments/plan/PlanRun.h"

#include <visp3/core/vpThetaUVector.h>
#include <visp3/robot/vpSimulatorCamera.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>

#include "uvs/control/IbvsController.h"
#include "uvs/planning/PlannedTrajectory.h"
#include "uvs/sim/Random.h"
#include "uvs/sim/SimulatedCamera.h"

namespace uvs::exp {

using namespace uvs::io;
using namespace uvs::sim;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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
  UnifiedCamera camera;
  Eigen::Matrix3Xd points;  // c0, metres
  vpHomogeneousMatrix wMcd;
  std::vector<ObstacleConfig> obstacles;
};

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
                    const IbvsController& controller, const Eigen::Matrix2Xd& desired_true, double t_track,
                    const EyeInHandPeriod& period, TrackingOutcome& out) {
  const vpHomogeneousMatrix wMc = robot.getPosition();
  TrackingSample smp;
  smp.t = period.t;
  smp.position = translationOf(wMc);
  smp.theta_u = thetaU(rotationOf(wMc));
  out.min_obstacle_clearance_m = std::min(out.min_obstacle_clearance_m, clearance(truth, smp.position));
  smp.pixels = source.truth();
  const bool measured = !(period.last && period.stop == LoopStop::features_lost);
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
TrackingOutcome closedLoop(const Truth& truth, const UnifiedCamera& model, const PlanScenario& sc, double gain,
                           double t_max, bool noisy, Random& rng, const ImageReference& reference) {
  TrackingOutcome out;
  vpSimulatorCamera robot;
  configureSimulatedCamera(robot, sc.tracking.dt, vpHomogeneousMatrix());
  const PixelNoise noise = noisy ? sc.noise.pixelNoise() : PixelNoise{};
  ProjectedPointSource source(truth.camera, truth.points, robot, noise, rng);
  IbvsControllerOptions options;
  options.law.lambda = gain;
  // The measured error cannot fall below the noise.
  options.convergence_px = sc.tracking.convergence_px + 1.25 * noise.pointRms();
  IbvsController controller(model, reference, options);
  Eigen::Matrix2Xd desired_true;
  imageAt(truth, truth.wMcd, desired_true);
  out.min_obstacle_clearance_m = std::numeric_limits<double>::infinity();
  EyeInHandLoopLimits limits;
  limits.dt = sc.tracking.dt;
  limits.max_time_s = t_max;
  const double t_track = reference.endTime();
  const EyeInHandLoopEnd end = runEyeInHandLoop(robot, source, controller, limits, [&](const EyeInHandPeriod& p) {
    recordTracking(truth, robot, source, controller, desired_true, t_track, p, out);
  });
  out.iterations = end.iterations;
  out.converged = end.stop == LoopStop::converged;
  out.features_lost = end.stop == LoopStop::features_lost || end.stop == LoopStop::controller_failed;
  if (end.stop == LoopStop::features_lost)
    out.failure = "a point left the image at t = " + std::to_string(end.t) + " s";
  else if (end.stop == LoopStop::controller_failed)
    out.failure = controller.failure() + " at t = " + std::to_string(end.t) + " s";
  else if (!out.converged)
    out.failure = "no convergence by t = " + std::to_string(t_max) + " s";
  return out;
}

Truth truthOf(const PlanScenario& sc) {
  Truth truth{sc.camera.make(), Eigen::Matrix3Xd(3, static_cast<Eigen::Index>(sc.points.size())), sc.desired.wMc(),
              sc.obstacles};
  for (std::size_t i = 0; i < sc.points.size(); ++i) truth.points.col(static_cast<Eigen::Index>(i)) = sc.points[i];
  return truth;
}

// Steps 1-4: measured images, virtual plane, pose, reconstruction, the planning problem.
PlanRun prepare(const PlanScenario& sc, const Truth& truth, bool real, Random& rng) {
  PlanRun run;
  run.label = real ? "real" : "ideal";
  const int n = static_cast<int>(truth.points.cols());
  const UnifiedCamera& cam = truth.camera;
  const UnifiedCamera model = real ? UnifiedCamera(sc.estimated.px, sc.estimated.py, sc.estimated.u0, sc.estimated.v0,
                                                   cam.xi(), cam.width(), cam.height())
                                   : cam;
  const PixelNoise noise = real ? sc.noise.pixelNoise() : PixelNoise{};
  // 1. The two measured unified images.
  Eigen::Matrix2Xd p0, p1;
  imageAt(truth, vpHomogeneousMatrix(), p0);
  imageAt(truth, truth.wMcd, p1);
  for (int i = 0; i < n; ++i) {
    p0.col(i) += noise.draw2(rng);
    p1.col(i) += noise.draw2(rng);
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
  run.rotation_error_deg = angleDeg(pose->R.transpose() * R_true);
  run.translation_direction_error_deg = std::acos(std::clamp(pose->d.dot(d_true.normalized()), -1.0, 1.0)) * 180.0 / EIGEN_PI;
  Eigen::Matrix3Xd b = geometry::triangulate(m0, m1, pose->R, pose->d);
  double scale = 1.0;  // planning units -> metres is unknown; obstacles are given relative to |d| = 1
  if (sc.scale == PlanScenario::Scale::known) {
    const Eigen::Matrix3Xd bc = b.colwise() - b.rowwise().mean();
    const Eigen::Matrix3Xd tc = truth.points.colwise() - truth.points.rowwise().mean();
    scale = std::sqrt(tc.squaredNorm() / bc.squaredNorm());
  }
  const double to_planning = sc.scale == PlanScenario::Scale::known ? 1.0 : 1.0 / d_true.norm();
  run.planning_scale = sc.scale == PlanScenario::Scale::known ? 1.0 : d_true.norm();
  b *= scale;

  // 4. The planning problem.
  planning::PlanningProblem& pb = run.problem;
  pb.camera = model;
  pb.points = b;
  pb.R_goal = pose->R;
  pb.d_goal = pose->d * scale;
  for (const auto& o : truth.obstacles) pb.obstacles.push_back({o.centre * to_planning, o.radius * to_planning});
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
    const Eigen::Vector3d X0 = b.col(i), X1 = pose->R.transpose() * (b.col(i) - pb.d_goal);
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

PlanRun runOne(const PlanScenario& sc, const Truth& truth, bool real, Random& rng) {
  PlanRun run = prepare(sc, truth, real, rng);
  if (!run.ok) return run;
  const int n = static_cast<int>(truth.points.cols());
  const UnifiedCamera& cam = truth.camera;
  const UnifiedCamera& model = run.problem.camera;
  const planning::PlanningProblem& pb = run.problem;

  // 5. Plan and sample the planned trajectories.
  run.plan = planning::plan(pb, sc.planner);
  run.planned = samplePlan(pb, run.plan.path, 400);
  run.unified_image_inside = run.virtual_plane_inside = true;
  for (const PlannedSample& s : run.planned)
    for (int i = 0; i < n; ++i) {
      if (!(std::isfinite(s.unified(0, i)) && cam.isInsideImage(s.unified.col(i)))) run.unified_image_inside = false;
      if (!(std::isfinite(s.virtual_px(0, i)) && cam.isInsideImage(s.virtual_px.col(i)))) run.virtual_plane_inside = false;
    }
  if (!run.plan.feasible) return run;

  // 6. Track the planned image trajectory, then regulate to its end (the measured desired image).
  const planning::PlannedImageReference reference(pb, run.plan.path, sc.tracking.duration_s);
  run.tracking = closedLoop(truth, model, sc, sc.tracking.gain, sc.tracking.duration_s + sc.tracking.settle_s, real,
                            rng, reference);
  return run;
}

}  // namespace

bool PlanOutcome::success() const {
  for (const auto* r : {&ideal, &real})
    if (*r && !((*r)->ok && (*r)->plan.feasible && (*r)->tracking.converged)) return false;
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

PlanRun preparePlanRun(const PlanScenario& sc, bool real, std::uint64_t seed) {
  Random rng(seed);
  const Truth truth = truthOf(sc);
  if (real && sc.run_ideal) prepare(sc, truth, false, rng);  // the same noise draws as simulatePlan
  return prepare(sc, truth, real, rng);
}

PlanOutcome simulatePlan(const PlanScenario& sc, std::uint64_t seed) {
  const Truth truth = truthOf(sc);
  PlanOutcome out;
  Random rng(seed);
  if (sc.run_ideal) out.ideal = runOne(sc, truth, false, rng);
  if (sc.run_real) out.real = runOne(sc, truth, true, rng);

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
      const UnifiedCamera& model = pb.camera;
      const int n = static_cast<int>(pb.points.cols());
      Eigen::VectorXd s_goal(2 * n), rho_goal(n);
      for (int i = 0; i < n; ++i) {
        s_goal.segment<2>(2 * i) = model.pixelToNormalized(base->measured_goal.col(i));
        rho_goal(i) = (pb.points.col(i) - pb.d_goal).norm();
      }
      Eigen::Matrix2Xd p_goal(2, n);
      for (int i = 0; i < n; ++i) p_goal.col(i) = model.normalizedToPixel(s_goal.segment<2>(2 * i));
      const FixedImageReference reference(s_goal, p_goal, rho_goal);
      Random quiet(seed);
      out.baselines.ibvs = closedLoop(truth, model, sc, 0.25 * sc.tracking.gain,
                                      sc.tracking.duration_s + sc.tracking.settle_s, false, quiet, reference);
    }
  }
  return out;
}

}  // namespace uvs::exp
