#include "uvs/sim/PlanSimulation.h"

#include <visp3/core/vpThetaUVector.h>
#include <visp3/robot/vpSimulatorCamera.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>

#include "uvs/sim/Random.h"

namespace uvs::sim {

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

Eigen::Vector3d transform(const vpHomogeneousMatrix& aMb, const Eigen::Vector3d& b_X) {
  return rotationOf(aMb) * b_X + translationOf(aMb);
}

// Quintic time law w(t) = 10 tau³ - 15 tau⁴ + 6 tau⁵ with zero velocity and acceleration at both ends.
void timeLaw(double t, double T, double& w, double& w_dot) {
  if (t >= T) {
    w = 1.0;
    w_dot = 0.0;
    return;
  }
  const double s = std::max(0.0, t / T);
  w = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
  w_dot = 30.0 * s * s * (1.0 - s) * (1.0 - s) / T;
}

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
    if (truth.camera.project(transform(cMw, truth.points.col(i)), q)) {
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

// Closed loop on vpSimulatorCamera. reference(t, s*, s*_dot, rho) gives the desired normalised features,
// their derivative and the ranges used by the interaction matrix; the loop ends when t >= t_track and the
// RMS measured error is below tol, when a point is lost, or at t_max.
template <typename Reference>
TrackingOutcome closedLoop(const Truth& truth, const UnifiedCamera& model, const PlanScenario& sc, double gain,
                           double t_track, double t_max, bool noisy, Random& rng, Reference reference) {
  const int n = static_cast<int>(truth.points.cols());
  TrackingOutcome out;
  vpSimulatorCamera robot;
  robot.setSamplingTime(sc.tracking.dt);
  robot.setMaxTranslationVelocity(1e6);
  robot.setMaxRotationVelocity(1e6);
  robot.setPosition(vpHomogeneousMatrix());
  IbvsLawOptions lo;
  lo.lambda = gain;
  const IbvsLaw law(lo);
  Eigen::Matrix2Xd desired_true;
  imageAt(truth, truth.wMcd, desired_true);

  Eigen::Matrix<double, Eigen::Dynamic, 6> L(2 * n, 6);
  Eigen::VectorXd e(2 * n), sdot(2 * n), s_star(2 * n), rho(n);
  Eigen::Matrix2Xd pixels(2, n), measured(2, n);
  UnifiedCamera::Matrix26 Li;
  vpColVector vv(6);
  out.min_obstacle_clearance_m = std::numeric_limits<double>::infinity();
  // The measured error cannot fall below the noise: RMS of a point's noise is a sqrt(2/3) (uniform in
  // [-a, a] per coordinate) or sigma sqrt(2) (Gaussian).
  const double noise_rms = !noisy ? 0.0
                           : sc.noise.model == "gaussian" ? sc.noise.amplitude_px * std::sqrt(2.0)
                                                          : sc.noise.amplitude_px * std::sqrt(2.0 / 3.0);
  const double threshold = sc.tracking.convergence_px + 1.25 * noise_rms;
  auto noise = [&]() {
    if (!noisy || sc.noise.amplitude_px == 0.0) return 0.0;
    return sc.noise.model == "gaussian" ? sc.noise.amplitude_px * rng.gaussian()
                                        : rng.uniform(-sc.noise.amplitude_px, sc.noise.amplitude_px);
  };
  for (int k = 0;; ++k) {
    const double t = k * sc.tracking.dt;
    const vpHomogeneousMatrix wMc = robot.getPosition();
    TrackingSample smp;
    smp.t = t;
    smp.position = translationOf(wMc);
    smp.theta_u = thetaU(rotationOf(wMc));
    out.min_obstacle_clearance_m = std::min(out.min_obstacle_clearance_m, clearance(truth, smp.position));
    const bool projectable = imageAt(truth, wMc, pixels);
    smp.pixels = pixels;
    double w = 1.0;
    reference(t, s_star, sdot, rho, w);
    smp.w = w;
    smp.reference.resize(2, n);
    double sq = 0.0, sq_true = 0.0, dev = 0.0;
    bool lost = !projectable;
    for (int i = 0; i < n; ++i) {
      smp.reference.col(i) = model.normalizedToPixel(s_star.segment<2>(2 * i));
      if (!projectable) continue;
      if (!truth.camera.isInsideImage(pixels.col(i))) lost = true;
      measured.col(i) = pixels.col(i) + Eigen::Vector2d(noise(), noise());
      sq += (measured.col(i) - smp.reference.col(i)).squaredNorm();
      sq_true += (pixels.col(i) - desired_true.col(i)).squaredNorm();
      if (t <= t_track) dev = std::max(dev, (pixels.col(i) - smp.reference.col(i)).norm());
    }
    smp.error_px = std::sqrt(sq / n);
    out.max_deviation_px = std::max(out.max_deviation_px, dev);
    out.final_image_error_px = std::sqrt(sq_true / n);
    out.final_translation_error_m = translationError(wMc, truth.wMcd);
    out.final_rotation_error_deg = rotationErrorDeg(wMc, truth.wMcd);
    if (lost) {
      out.features_lost = true;
      out.failure = "a point left the image at t = " + std::to_string(t) + " s";
      out.samples.push_back(std::move(smp));
      break;
    }
    if (t >= t_track && smp.error_px < threshold) {
      out.converged = true;
      out.samples.push_back(std::move(smp));
      break;
    }
    if (t >= t_max) {
      out.failure = "no convergence by t = " + std::to_string(t_max) + " s";
      out.samples.push_back(std::move(smp));
      break;
    }
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d m = model.pixelToNormalized(measured.col(i));
      e.segment<2>(2 * i) = m - s_star.segment<2>(2 * i);
      if (!model.interactionMatrix(m, rho(i), Li)) Li.setZero();
      L.middleRows<2>(2 * i) = Li;
    }
    Vector6d v;
    law.compute(L, e, &sdot, v);
    smp.velocity = v;
    out.samples.push_back(std::move(smp));
    for (unsigned j = 0; j < 6; ++j) vv[j] = v(static_cast<Eigen::Index>(j));
    robot.setVelocity(vpRobot::CAMERA_FRAME, vv);
    out.iterations = k + 1;
  }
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
  auto noise = [&]() {
    if (!real || sc.noise.amplitude_px == 0.0) return 0.0;
    return sc.noise.model == "gaussian" ? sc.noise.amplitude_px * rng.gaussian()
                                        : rng.uniform(-sc.noise.amplitude_px, sc.noise.amplitude_px);
  };
  // 1. The two measured unified images.
  Eigen::Matrix2Xd p0, p1;
  imageAt(truth, vpHomogeneousMatrix(), p0);
  imageAt(truth, truth.wMcd, p1);
  for (int i = 0; i < n; ++i) {
    p0.col(i) += Eigen::Vector2d(noise(), noise());
    p1.col(i) += Eigen::Vector2d(noise(), noise());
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
  to.method = sc.pose_estimation == "essential"    ? geometry::PoseMethod::essential
              : sc.pose_estimation == "homography" ? geometry::PoseMethod::homography
                                                   : geometry::PoseMethod::automatic;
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
  if (sc.scale == "known") {
    const Eigen::Matrix3Xd bc = b.colwise() - b.rowwise().mean();
    const Eigen::Matrix3Xd tc = truth.points.colwise() - truth.points.rowwise().mean();
    scale = std::sqrt(tc.squaredNorm() / bc.squaredNorm());
  }
  const double to_planning = sc.scale == "known" ? 1.0 : 1.0 / d_true.norm();
  run.planning_scale = sc.scale == "known" ? 1.0 : d_true.norm();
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
  const double T = sc.tracking.duration_s;
  auto reference = [&](double t, Eigen::VectorXd& s, Eigen::VectorXd& sdot, Eigen::VectorXd& rho, double& w_out) {
    double w, w_dot;
    timeLaw(t, T, w, w_dot);
    w_out = w;
    const double h = 1e-5;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector2d p, pp, pm;
      planning::plannedPixel(pb, run.plan.path, i, w, p);
      s.segment<2>(2 * i) = model.pixelToNormalized(p);
      const double wp = std::min(1.0, w + h), wm = std::max(0.0, w - h);
      planning::plannedPixel(pb, run.plan.path, i, wp, pp);
      planning::plannedPixel(pb, run.plan.path, i, wm, pm);
      sdot.segment<2>(2 * i) = (model.pixelToNormalized(pp) - model.pixelToNormalized(pm)) / (wp - wm) * w_dot;
      rho(i) = (pb.points.col(i) - run.plan.path.d(w)).norm();
    }
  };
  run.tracking = closedLoop(truth, model, sc, sc.tracking.gain, T, T + sc.tracking.settle_s, real, rng, reference);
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
      auto reference = [&](double, Eigen::VectorXd& s, Eigen::VectorXd& sdot, Eigen::VectorXd& rho, double& w) {
        s = s_goal;
        sdot.setZero();
        rho = rho_goal;
        w = 1.0;
      };
      Random quiet(seed);
      out.baselines.ibvs = closedLoop(truth, model, sc, 0.25 * sc.tracking.gain, 0.0,
                                      sc.tracking.duration_s + sc.tracking.settle_s, false, quiet, reference);
    }
  }
  return out;
}

}  // namespace uvs::sim
