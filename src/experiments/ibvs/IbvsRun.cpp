#include "experiments/ibvs/IbvsRun.h"

#include <visp3/core/vpThetaUVector.h>
#include <visp3/robot/vpSimulatorCamera.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "uvs/servo/IbvsController.h"
#include "uvs/servo/VpRobotAdapter.h"
#include "uvs/sim/Random.h"
#include "uvs/sim/Faults.h"
#include "uvs/sim/SimulatedCamera.h"

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {

// The desired image, taken once at the desired pose (noise-free teach-by-showing), with its ranges.
bool desiredImage(const IbvsScenario& sc, const camera::CentralCamera& cam, const Eigen::Matrix3Xd& points, IbvsOutcome& out,
                  Eigen::VectorXd& rho_d) {
  const vpHomogeneousMatrix cdMw = sc.desired.wMc().inverse();
  const Eigen::Index n = points.cols();
  out.desired_pixels.setConstant(2, n, std::numeric_limits<double>::quiet_NaN());
  rho_d.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d cd_X = transformPoint(cdMw, points.col(i));
    Eigen::Vector2d p;
    if (!cam.project(cd_X, p) || !cam.isInsideImage(p, sc.simulation.image_margin_px)) {
      out.lost_points.push_back(static_cast<int>(i));
      continue;
    }
    out.desired_pixels.col(i) = p;
    rho_d(i) = cd_X.norm();
  }
  if (out.lost_points.empty()) return true;
  out.features_lost = true;
  out.lost_iteration = 0;
  out.failure = "points outside the image at the desired pose";
  return false;
}

// The truth of one period: the camera pose and the noise-free image against the desired one.
void recordPeriod(const camera::CentralCamera& camera, const vpSimulatorCamera& robot, const ProjectedPointSource& source, const servo::IbvsController& controller,
                  const vpHomogeneousMatrix& wMcd, const servo::EyeInHandPeriod& period, IbvsOutcome& out) {
  const vpHomogeneousMatrix wMc = robot.getPosition();
  IbvsSample sample;
  sample.t = period.t;
  const vpThetaUVector tu(wMc.getRotationMatrix());
  sample.position = Eigen::Vector3d(wMc[0][3], wMc[1][3], wMc[2][3]);
  sample.theta_u = Eigen::Vector3d(tu[0], tu[1], tu[2]);
  sample.pixels = source.truth();
  const bool measured = !(period.last && period.stop == servo::LoopStop::features_lost);
  sample.error_px = measured ? controller.errorPx() : std::numeric_limits<double>::quiet_NaN();
  sample.velocity = period.command;
  double sq_true = 0.0;
  for (Eigen::Index i = 0; i < sample.pixels.cols(); ++i) {
    sq_true += (sample.pixels.col(i) - out.desired_pixels.col(i)).squaredNorm();
    const double margin = std::isfinite(sample.pixels(0, i)) ? camera.imageMargin(sample.pixels.col(i)) : -1.0;
    out.min_image_margin_px = std::min(out.min_image_margin_px, margin);
  }
  out.final_image_error_px = std::sqrt(sq_true / double(sample.pixels.cols()));
  out.final_translation_error_m = translationError(wMc, wMcd);
  out.final_rotation_error_deg = rotationErrorDeg(wMc, wMcd);
  out.samples.push_back(std::move(sample));
}

// The image pipeline: dots facing the middle of the two camera centres, rendered from the simulator's pose
// through the lens `real`, and its desired image (taught: rendered and detected at the desired pose, or the
// true projections). False, with the failure in `out`, when the desired image cannot be taught.
bool startImaging(const IbvsScenario& sc, const camera::CentralCamera& real, const Eigen::Matrix3Xd& points,
                  const vpSimulatorCamera& robot, std::uint64_t seed, MediaStaging* media, IbvsOutcome& out,
                  std::unique_ptr<SimulatedImaging>& imaging, std::unique_ptr<RangesFromTruth>& ranged) {
  const Eigen::Vector3d facing =
      0.5 * (Eigen::Vector3d(sc.initial.position) + Eigen::Vector3d(sc.desired.position));
  const auto cMw = [&robot] { return robot.getPosition().inverse(); };  // the caller's robot
  imaging = std::make_unique<SimulatedImaging>(
      sc.measurement, real, points, std::vector<vpHomogeneousMatrix>{sc.initial.wMc().inverse(), sc.desired.wMc().inverse()}, facing, cMw, seed, Eigen::Matrix2Xd(),
      media && sc.measurement.video ? media->video() : std::filesystem::path(),
      media && sc.measurement.record_frames ? media->frames() : std::filesystem::path());
  if (sc.measurement.desired == MeasurementConfig::Desired::taught) {
    Eigen::Matrix2Xd taught, taught_real;
    std::string problem;
    if (!imaging->detectAt(sc.desired.wMc().inverse(), taught, taught_real, problem)) {
      out.features_lost = true;
      out.lost_iteration = 0;
      out.failure = "the desired image: " + problem;
      out.imaging = imaging->finish();
      return false;
    }
    out.desired_pixels = taught;
    if (imaging->recorder()) imaging->recorder()->setDesired(taught_real);
  } else if (imaging->recorder()) {  // the true projections (desiredImage) stay the desired image
    imaging->recorder()->setDesired(imaging->project(sc.desired.wMc().inverse()));
  }
  ranged = std::make_unique<RangesFromTruth>(imaging->source(), points, cMw);
  return true;
}

// The controller's options: the scenario's law, interaction, convergence and period, and the fault handling.
servo::IbvsControllerOptions ibvsOptions(const IbvsScenario& sc) {
  servo::IbvsControllerOptions options;
  options.law.lambda = sc.control.gain;
  options.law.max_linear_speed = sc.control.max_linear_speed;
  options.law.max_angular_speed = sc.control.max_angular_speed;
  options.interaction = sc.control.interaction;
  options.convergence_px = sc.simulation.convergence_px;
  options.dt = sc.simulation.dt;
  configureForFaults(sc.faults, options);
  return options;
}

// How the loop ended: converged, a point lost, the controller failed, or out of iterations.
void recordLoopEnd(const IbvsScenario& sc, const servo::EyeInHandLoopEnd& end, const servo::IbvsController& controller,
                   SimulatedImaging* imaging, IbvsOutcome& out) {
  out.iterations = end.iterations;
  out.converged = end.stop == servo::LoopStop::converged;
  switch (end.stop) {
    case servo::LoopStop::converged: break;
    case servo::LoopStop::features_lost:
      out.features_lost = true;
      out.lost_iteration = end.last_period;
      out.lost_points = end.lost;
      out.failure = imaging ? imaging->images().problem()
                            : "features lost at iteration " + std::to_string(end.last_period);
      break;
    case servo::LoopStop::controller_failed:
      out.features_lost = true;
      out.lost_iteration = end.last_period;
      if (controller.failedPoint()) out.lost_points = {*controller.failedPoint()};
      out.failure = end.controller.message;
      break;
    default: out.failure = "no convergence within " + std::to_string(sc.simulation.max_iterations) + " iterations";
  }
}

}  // namespace

IbvsOutcome simulateIbvs(const IbvsScenario& sc, const camera::CentralCamera& cam, std::uint64_t seed, MediaStaging* media) {
  const int n = static_cast<int>(sc.points.size());
  Eigen::Matrix3Xd points(3, n);
  for (int i = 0; i < n; ++i) points.col(i) = sc.points[static_cast<std::size_t>(i)];
  IbvsOutcome out;
  Eigen::VectorXd rho_d;
  if (!desiredImage(sc, cam, points, out, rho_d)) return out;

  Random rng(seed);
  FaultySimulatorCamera robot(sc.faults.actuation);
  configureSimulatedCamera(robot, sc.simulation.dt, sc.initial.wMc());
  servo::VpRobotAdapter plant(robot);
  ProjectedPointSource geometric(cam, points, robot, sc.noise.pixelNoise(), rng, sc.simulation.image_margin_px, true);
  // The image pipeline: dots facing the middle of the two camera centres, rendered from the simulator's pose.
  std::unique_ptr<SimulatedImaging> imaging;
  std::unique_ptr<RangesFromTruth> ranged;
  // The lens: the unified camera with the scenario's distortion, or the other model itself.
  const auto* unified = dynamic_cast<const camera::UnifiedCamera*>(&cam);
  const camera::AnyCamera real =
      unified ? camera::AnyCamera(camera::UnifiedRadTanCamera(*unified, sc.camera.distortion, sc.camera.skew)) : camera::AnyCamera(cam);
  if (sc.measurement.images() && !startImaging(sc, *real, points, robot, seed, media, out, imaging, ranged))
    return out;
  servo::PointSource& measured = ranged ? static_cast<servo::PointSource&>(*ranged) : geometric;
  std::optional<FaultyPointSource> faulty;
  if (sc.faults.measurement.any()) faulty.emplace(measured, sc.faults.measurement, sc.simulation.dt, seed);
  servo::PointSource& source = faulty ? static_cast<servo::PointSource&>(*faulty) : measured;
  const servo::FixedImageReference reference(cam, out.desired_pixels, rho_d);
  servo::IbvsController controller(cam, reference, ibvsOptions(sc));

  servo::EyeInHandLoopLimits limits;
  limits.max_iterations = sc.simulation.max_iterations;
  out.samples.reserve(static_cast<std::size_t>(sc.simulation.max_iterations) + 1);
  const vpHomogeneousMatrix wMcd = sc.desired.wMc();
  // Wall-clock cost of the controller side of a period: measurement, features, interaction matrix, law.
  double busy_us = 0.0;
  auto t0 = std::chrono::steady_clock::now();
  const servo::EyeInHandLoopEnd end = servo::runEyeInHandLoop(plant, source, controller, limits, [&](const servo::EyeInHandPeriod& p) {
    busy_us += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    if (imaging) geometric.updateTruth();
    recordPeriod(cam, robot, geometric, controller, wMcd, p, out);
    t0 = std::chrono::steady_clock::now();
  });
  recordLoopEnd(sc, end, controller, imaging.get(), out);
  out.min_rank = controller.minRank();
  out.max_condition = controller.maxCondition();
  out.time_per_iteration_us = end.last_period > 0 ? busy_us / (end.last_period + 1) : 0.0;
  if (imaging) out.imaging = imaging->finish();
  out.faults = faultsJson(sc.faults, faulty ? &*faulty : nullptr, robot, &controller);
  return out;
}

}  // namespace uvs::experiments
