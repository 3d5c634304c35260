#include "uvs/sim/SimulatedCamera.h"

#include <limits>

namespace uvs::sim {

void configureSimulatedCamera(vpSimulatorCamera& robot, double dt, const vpHomogeneousMatrix& wMc) {
  robot.setSamplingTime(dt);
  robot.setMaxTranslationVelocity(1e6);  // no hidden saturation: the law's own limits apply
  robot.setMaxRotationVelocity(1e6);
  robot.setPosition(wMc);
}

Eigen::Vector3d transformPoint(const vpHomogeneousMatrix& aMb, const Eigen::Vector3d& b_X) {
  Eigen::Vector3d a_X;
  for (unsigned r = 0; r < 3; ++r)
    a_X(r) = aMb[r][0] * b_X.x() + aMb[r][1] * b_X.y() + aMb[r][2] * b_X.z() + aMb[r][3];
  return a_X;
}

ProjectedPointSource::ProjectedPointSource(const camera::CentralCamera& camera, const Eigen::Matrix3Xd& w_points,
                                           const vpSimulatorCamera& robot, PixelNoise noise, Random& rng,
                                           double margin_px, bool report_ranges)
    : camera_(camera), points_(w_points), robot_(robot), noise_(noise), rng_(rng), margin_px_(margin_px),
      report_ranges_(report_ranges), truth_(2, w_points.cols()) {}

bool ProjectedPointSource::measure(servo::PointMeasurement& out) {
  const Eigen::Index n = points_.cols();
  const vpHomogeneousMatrix cMw = robot_.getPosition().inverse();
  out.pixels.resize(2, n);
  out.ranges.resize(report_ranges_ ? n : 0);
  out.lost.clear();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d c_X = transformPoint(cMw, points_.col(i));
    Eigen::Vector2d p;
    if (!camera_->project(c_X, p)) {
      truth_.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
      out.pixels.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
      out.lost.push_back(static_cast<int>(i));
      continue;
    }
    truth_.col(i) = p;
    if (!camera_->isInsideImage(p, margin_px_)) out.lost.push_back(static_cast<int>(i));
    out.pixels.col(i) = p + noise_.draw2(rng_);
    if (report_ranges_) out.ranges(i) = c_X.norm();
  }
  return out.lost.empty();
}

void ProjectedPointSource::updateTruth() {
  const vpHomogeneousMatrix cMw = robot_.getPosition().inverse();
  for (Eigen::Index i = 0; i < points_.cols(); ++i) {
    Eigen::Vector2d p;
    if (camera_->project(transformPoint(cMw, points_.col(i)), p))
      truth_.col(i) = p;
    else
      truth_.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
  }
}

}  // namespace uvs::sim
