#include "experiments/homography/HomographyRun.h"

#include <visp3/robot/vpSimulatorCamera.h>

#include <Eigen/Geometry>

#include <cmath>
#include <memory>
#include <optional>

#include "uvs/report/Csv.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"
#include "uvs/homography/HomographyController.h"
#include "uvs/servo/VpRobotAdapter.h"
#include "uvs/sim/Random.h"
#include "uvs/sim/Faults.h"
#include "uvs/sim/SimulatedCamera.h"

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

using homography::Solution;

namespace {

// The truth of one period: cMc* (t in units of d*), which candidate is the truth, the pose errors.
void recordHomography(const vpSimulatorCamera& robot, const homography::HomographyController& controller,
                      const Eigen::Vector3d& n_star, double d_star, const servo::EyeInHandPeriod& period,
                      HomographyOutcome& out) {
  const vpHomogeneousMatrix wMc = robot.getPosition();
  const vpHomogeneousMatrix cMw = wMc.inverse();  // = cMc*
  HomographySample smp;
  smp.k = period.k;
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 3; ++c) smp.truth.R(r, c) = cMw[r][c];
    smp.truth.t(r) = cMw[r][3] / d_star;
  }
  smp.truth.n = n_star;
  smp.translation_error_m = translationError(wMc, vpHomogeneousMatrix());
  smp.rotation_error_deg = rotationErrorDeg(wMc, vpHomogeneousMatrix());
  out.final_translation_error_m = smp.translation_error_m;
  out.final_rotation_error_deg = smp.rotation_error_deg;
  if (period.last && (period.stop == servo::LoopStop::features_lost || period.stop == servo::LoopStop::controller_failed)) return;
  smp.step = controller.lastStep();
  auto err = [&](const Solution& s) { return (s.n - n_star).norm() + (s.t - smp.truth.t).norm(); };
  smp.true_candidate = err(smp.step.a) <= err(smp.step.b) ? 0 : 1;
  smp.candidate_separation = std::abs(err(smp.step.a) - err(smp.step.b));
  out.final_task_norm = smp.step.e.norm();
  out.samples.push_back(smp);
}

// The truth's view at one period k: every point's true pixel inside the image (the margin, and the first period
// out of view with its point).
void checkView(const camera::CentralCamera& cam, const Eigen::Matrix3Xd& points, const vpHomogeneousMatrix& wMc, int k,
               HomographyOutcome& out) {
  const vpHomogeneousMatrix cMw = wMc.inverse();
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3d c_X = transformPoint(cMw, points.col(i));
    Eigen::Vector2d p;
    const bool seen = c_X.z() > 0 && cam.project(c_X, p);
    const double m = seen ? cam.imageMargin(p) : -std::numeric_limits<double>::infinity();
    out.min_image_margin_px = std::min(out.min_image_margin_px, m);
    if (!(m >= 0) && !out.out_of_view_iteration) {
      out.out_of_view_iteration = k;
      out.out_of_view_point = static_cast<int>(i);
    }
  }
}

// The image pipeline: dots printed on the plane (or the tag), rendered from the simulator's pose, and the
// reference image (taught: rendered and detected at the goal, else the projections p_star). False, with the
// failure in `out`, when the reference image cannot be taught.
bool startImaging(const HomographyScenario& sc, const Eigen::Matrix3Xd& points, const Eigen::Vector3d& n_star,
                  const vpSimulatorCamera& robot, std::uint64_t seed, MediaStaging* media, Eigen::Matrix2Xd& p_star,
                  HomographyOutcome& out, std::unique_ptr<SimulatedImaging>& imaging) {
  MeasurementConfig config = sc.measurement;
  if (!config.dot_normal) config.dot_normal = n_star;
  const auto cMw = [&robot] { return robot.getPosition().inverse(); };  // the caller's robot
  imaging = std::make_unique<SimulatedImaging>(
      config, *sc.camera.sensor(), points,
      std::vector<vpHomogeneousMatrix>{sc.initial.wMc().inverse(), vpHomogeneousMatrix()}, Eigen::Vector3d::Zero(),
      cMw, seed, Eigen::Matrix2Xd(), media && config.video ? media->video() : std::filesystem::path(),
      media && config.record_frames ? media->frames() : std::filesystem::path());
  if (config.desired == MeasurementConfig::Desired::taught) {
    Eigen::Matrix2Xd taught, taught_real;
    std::string problem;
    if (!imaging->detectAt(vpHomogeneousMatrix(), taught, taught_real, problem)) {
      out.failure = "the reference image: " + problem;
      out.imaging = imaging->finish();
      return false;
    }
    p_star = taught;
    if (imaging->recorder()) imaging->recorder()->setDesired(taught_real);
  } else if (imaging->recorder()) {  // the projections (p_star above) stay the reference image
    imaging->recorder()->setDesired(imaging->project(vpHomogeneousMatrix()));
  }
  return true;
}

// How the loop ended: converged, or why not (a point lost, the controller failed, out of iterations).
void recordLoopEnd(const HomographyScenario& sc, const servo::EyeInHandLoopEnd& end, SimulatedImaging* imaging,
                   HomographyOutcome& out) {
  out.iterations = end.iterations;
  out.converged = end.stop == servo::LoopStop::converged;
  const int k = end.last_period;
  if (end.stop == servo::LoopStop::features_lost)
    out.failure = imaging ? imaging->images().problem() : "a point left the image at iteration " + std::to_string(k);
  else if (end.stop == servo::LoopStop::controller_failed)
    out.failure = "iteration " + std::to_string(k) + ": " + end.controller.message;
  else if (!out.converged)
    out.failure = "no convergence within " + std::to_string(sc.max_iterations) + " iterations";
}

// The controller's decision between the two candidates (when, how often revised, whether it is the truth's),
// its convergence threshold and the noise it estimated.
void recordDecision(const HomographyScenario& sc, const homography::HomographyController& controller,
                    HomographyOutcome& out) {
  out.detection_iteration = controller.servo().detectionIteration();
  out.first_detection_iteration = controller.servo().firstDetectionIteration();
  out.revisions = controller.servo().revisions();
  out.convergence_threshold = controller.threshold();
  if (!out.samples.empty()) out.noise_sigma_px = out.samples.back().step.sigma * sc.estimated.px;
  // Identified: the candidate believed true at the decision in force is the truth's, judged at that
  // iteration (where one candidate violates visibility, so the two are distinct; near the goal t -> 0 and
  // the two candidates meet, and which one is "true" is no longer a question the images can answer).
  for (const HomographySample& smp : out.samples)
    if (smp.k == out.detection_iteration)
      out.true_solution_identified =
          smp.step.believed_true && (*smp.step.believed_true == smp.true_candidate || smp.candidate_separation < 0.05);
}

}  // namespace

HomographyOutcome simulateHomography(const HomographyScenario& sc, homography::Mode mode, std::uint64_t seed,
                                     MediaStaging* media) {
  const int n = static_cast<int>(sc.points.size());
  // The truth, and the controller's camera: the same model with the estimated intrinsics (the unified
  // camera's: a perspective one).
  const camera::AnyCamera truth = sc.camera.controller();
  const camera::CentralCamera& cam = *truth;
  const camera::AnyCamera est = sc.estimatedCamera();
  Eigen::Vector3d n_star;
  double d_star = 1.0;
  sc.plane(n_star, d_star);
  Random rng(seed);
  const PixelNoise noise = sc.noise.pixelNoise();
  Eigen::Matrix3Xd points(3, n);
  // The reference image, measured once (pixels).
  Eigen::Matrix2Xd p_star(2, n);
  for (int i = 0; i < n; ++i) {
    points.col(i) = sc.points[static_cast<std::size_t>(i)];
    Eigen::Vector2d p;
    cam.project(points.col(i), p);
    p_star.col(i) = p + noise.draw2(rng);
  }
  HomographyOutcome out;
  out.mode = mode;
  FaultySimulatorCamera robot(sc.faults.actuation);
  configureSimulatedCamera(robot, sc.dt, sc.initial.wMc());
  servo::VpRobotAdapter plant(robot);
  ProjectedPointSource geometric(cam, points, robot, noise, rng);
  // The image pipeline: dots printed on the plane (or the tag), rendered from the simulator's pose.
  std::unique_ptr<SimulatedImaging> imaging;
  if (sc.measurement.images() && !startImaging(sc, points, n_star, robot, seed, media, p_star, out, imaging))
    return out;
  servo::PointSource& measured = imaging ? imaging->source() : static_cast<servo::PointSource&>(geometric);
  std::optional<FaultyPointSource> faulty;
  if (sc.faults.measurement.any()) faulty.emplace(measured, sc.faults.measurement, sc.dt, seed);
  servo::PointSource& source = faulty ? static_cast<servo::PointSource&>(*faulty) : measured;
  homography::HomographyController controller =
      homography::HomographyController::fromReferencePixels(*est, p_star, sc.controllerOptions(mode));

  servo::EyeInHandLoopLimits limits;
  limits.max_iterations = sc.max_iterations;
  const servo::EyeInHandLoopEnd end = servo::runEyeInHandLoop(plant, source, controller, limits, [&](const servo::EyeInHandPeriod& p) {
    recordHomography(robot, controller, n_star, d_star, p, out);
    checkView(cam, points, robot.getPosition(), p.k, out);
  });
  out.braking_periods = brakeToRest(robot, [&](int k) { checkView(cam, points, robot.getPosition(), end.last_period + 1 + k, out); });
  recordLoopEnd(sc, end, imaging.get(), out);
  if (imaging) out.imaging = imaging->finish();
  if (sc.faults.any()) {
    out.faults = faultsJson(sc.faults, faulty ? &*faulty : nullptr, robot, nullptr);
    out.faults["points_rejected"] = controller.rejectedPoints();
    out.faults["frames_without_consensus"] = controller.unusableFrames();
  }
  recordDecision(sc, controller, out);
  return out;
}

}  // namespace uvs::experiments
