#include "uvs/sim/IbvsSimulation.h"

#include <visp3/core/vpThetaUVector.h>
#include <visp3/robot/vpSimulatorCamera.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "uvs/sim/Random.h"

namespace uvs::sim {

namespace {

Eigen::Vector3d transform(const vpHomogeneousMatrix& aMb, const Eigen::Vector3d& b_X) {
  Eigen::Vector3d a_X;
  for (unsigned r = 0; r < 3; ++r)
    a_X(r) = aMb[r][0] * b_X.x() + aMb[r][1] * b_X.y() + aMb[r][2] * b_X.z() + aMb[r][3];
  return a_X;
}

}  // namespace

IbvsOutcome simulateIbvs(const IbvsScenario& sc, const UnifiedCamera& cam, std::uint64_t seed) {
  const int n = static_cast<int>(sc.points.size());
  const vpHomogeneousMatrix wMcd = sc.desired.wMc();
  const vpHomogeneousMatrix cdMw = wMcd.inverse();
  Random rng(seed);
  auto noise = [&]() {
    const double a = sc.noise.amplitude_px;
    if (a == 0.0) return 0.0;
    return sc.noise.model == "gaussian" ? a * rng.gaussian() : rng.uniform(-a, a);
  };

  IbvsOutcome out;
  out.desired_pixels.setConstant(2, n, std::numeric_limits<double>::quiet_NaN());
  // Desired features: the image taken at the desired pose (noise-free teach-by-showing).
  Eigen::Matrix2Xd sd(2, n);
  Eigen::VectorXd rho_d(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d cd_X = transform(cdMw, sc.points[static_cast<std::size_t>(i)]);
    Eigen::Vector2d p;
    if (!cam.project(cd_X, p) || !cam.isInsideImage(p, sc.simulation.image_margin_px)) {
      out.features_lost = true;
      out.lost_iteration = 0;
      out.lost_points.push_back(i);
      continue;
    }
    out.desired_pixels.col(i) = p;
    sd.col(i) = cam.pixelToNormalized(p);
    rho_d(i) = cd_X.norm();
  }
  if (out.features_lost) {
    out.failure = "points outside the image at the desired pose";
    return out;
  }

  vpSimulatorCamera robot;
  robot.setSamplingTime(sc.simulation.dt);
  robot.setMaxTranslationVelocity(1e6);  // no hidden saturation: the law's own limits apply
  robot.setMaxRotationVelocity(1e6);
  robot.setPosition(sc.initial.wMc());

  IbvsLawOptions law_options;
  law_options.lambda = sc.control.gain;
  law_options.max_linear_speed = sc.control.max_linear_speed;
  law_options.max_angular_speed = sc.control.max_angular_speed;
  const IbvsLaw law(law_options);

  // Work space, allocated once.
  Eigen::Matrix<double, Eigen::Dynamic, 6> L(2 * n, 6), Ld(2 * n, 6);
  Eigen::VectorXd e(2 * n);
  Eigen::Matrix2Xd truth(2, n), measured(2, n);
  Eigen::VectorXd rho(n);
  UnifiedCamera::Matrix26 Li;
  if (sc.control.interaction != "current") {
    for (int i = 0; i < n; ++i) {
      cam.interactionMatrix(sd.col(i), rho_d(i), Li);
      Ld.middleRows<2>(2 * i) = Li;
    }
  }
  out.samples.reserve(static_cast<std::size_t>(sc.simulation.max_iterations) + 1);

  double busy_us = 0.0;
  int timed = 0;
  vpColVector v_visp(6);
  for (int k = 0;; ++k) {
    const vpHomogeneousMatrix wMc = robot.getPosition();
    const vpHomogeneousMatrix cMw = wMc.inverse();
    IbvsSample sample;
    sample.t = k * sc.simulation.dt;
    const vpThetaUVector tu(wMc.getRotationMatrix());
    sample.position = Eigen::Vector3d(wMc[0][3], wMc[1][3], wMc[2][3]);
    sample.theta_u = Eigen::Vector3d(tu[0], tu[1], tu[2]);

    const auto t0 = std::chrono::steady_clock::now();
    // Measure.
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d c_X = transform(cMw, sc.points[static_cast<std::size_t>(i)]);
      Eigen::Vector2d p;
      if (!cam.project(c_X, p)) {
        truth.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
        out.lost_points.push_back(i);
        continue;
      }
      truth.col(i) = p;
      if (!cam.isInsideImage(p, sc.simulation.image_margin_px)) out.lost_points.push_back(i);
      measured.col(i) = p + Eigen::Vector2d(noise(), noise());
      rho(i) = c_X.norm();
    }
    sample.pixels = truth;
    double sq = 0.0, sq_true = 0.0;
    for (int i = 0; i < n; ++i) {
      sq += (measured.col(i) - out.desired_pixels.col(i)).squaredNorm();
      sq_true += (truth.col(i) - out.desired_pixels.col(i)).squaredNorm();
    }
    sample.error_px = std::sqrt(sq / n);
    out.final_image_error_px = std::sqrt(sq_true / n);
    out.final_translation_error_m = translationError(wMc, wMcd);
    out.final_rotation_error_deg = rotationErrorDeg(wMc, wMcd);

    if (!out.lost_points.empty()) {
      out.features_lost = true;
      out.lost_iteration = k;
      out.failure = "features lost at iteration " + std::to_string(k);
      out.samples.push_back(std::move(sample));
      break;
    }
    if (sample.error_px < sc.simulation.convergence_px) {
      out.converged = true;
      out.samples.push_back(std::move(sample));
      break;
    }
    if (k >= sc.simulation.max_iterations) {
      out.failure = "no convergence within " + std::to_string(sc.simulation.max_iterations) + " iterations";
      out.samples.push_back(std::move(sample));
      break;
    }

    // Features, interaction matrix, law.
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d m = cam.pixelToNormalized(measured.col(i));
      e.segment<2>(2 * i) = m - sd.col(i);
      if (sc.control.interaction == "desired") continue;
      if (!cam.interactionMatrix(m, rho(i), Li)) {
        out.features_lost = true;
        out.lost_iteration = k;
        out.lost_points.push_back(i);
        out.failure = "measured point " + std::to_string(i + 1) + " left the model's liftable domain";
        break;
      }
      L.middleRows<2>(2 * i) = Li;
    }
    if (out.features_lost) {
      out.samples.push_back(std::move(sample));
      break;
    }
    if (sc.control.interaction == "desired")
      L = Ld;
    else if (sc.control.interaction == "mean")
      L = 0.5 * (L + Ld);
    Vector6d v;
    const IbvsLawStatus status = law.compute(L, e, nullptr, v);
    busy_us += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    ++timed;
    out.min_rank = std::min(out.min_rank, status.rank);
    out.max_condition = std::max(out.max_condition, status.condition);

    sample.velocity = v;
    out.samples.push_back(std::move(sample));
    for (unsigned j = 0; j < 6; ++j) v_visp[j] = v(j);
    robot.setVelocity(vpRobot::CAMERA_FRAME, v_visp);
    out.iterations = k + 1;
  }
  out.time_per_iteration_us = timed ? busy_us / timed : 0.0;
  return out;
}

}  // namespace uvs::sim
