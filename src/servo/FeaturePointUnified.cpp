#include "uvs/servo/FeaturePointUnified.h"

#include <visp3/core/vpDisplay.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/visual_features/vpFeatureException.h>

#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>

namespace uvs::servo {

FeaturePointUnified::FeaturePointUnified(double xi) : xi_(xi) {
  if (!(xi >= 0.0) || !std::isfinite(xi))
    throw std::invalid_argument("FeaturePointUnified: xi must be finite and >= 0 (got " + std::to_string(xi) + ")");
  init();
}

FeaturePointUnified::FeaturePointUnified(double xi, const Eigen::Vector2d& mbar, double rho)
    : FeaturePointUnified(xi) {
  set(mbar, rho);
}

void FeaturePointUnified::init() {
  dim_s = 2;
  nbParameters = 0;  // no "set yet" flags: the object is always complete
  s.resize(dim_s);
  s = 0.0;
  rho_ = 1.0;
}

void FeaturePointUnified::set(const Eigen::Vector2d& mbar, double rho) {
  if (!mbar.allFinite() || !(rho > 0.0) || !std::isfinite(rho))
    throw std::invalid_argument("FeaturePointUnified::set: needs finite coordinates and a range > 0 (got rho = " +
                                std::to_string(rho) + ")");
  s[0] = mbar.x();
  s[1] = mbar.y();
  rho_ = rho;
}

bool FeaturePointUnified::buildFrom(const camera::UnifiedCamera& cam, const Eigen::Vector3d& c_X) {
  Eigen::Vector2d m;
  if (!cam.projectNormalized(c_X, m)) return false;
  xi_ = cam.xi();
  s[0] = m.x();
  s[1] = m.y();
  rho_ = c_X.norm();
  return true;
}

bool FeaturePointUnified::buildFrom(const camera::UnifiedCamera& cam, const Eigen::Vector2d& pixel, double rho) {
  const Eigen::Vector2d m = cam.pixelToNormalized(pixel);
  if (!(rho > 0.0) || !std::isfinite(rho) || !cam.isLiftableNormalized(m)) return false;
  xi_ = cam.xi();
  s[0] = m.x();
  s[1] = m.y();
  rho_ = rho;
  return true;
}

vpMatrix FeaturePointUnified::interaction(unsigned int select) {
  // Any finite px, py give the same normalised-coordinate matrix: only xi matters.
  const camera::UnifiedCamera model(1.0, 1.0, 0.0, 0.0, xi_, 1, 1);
  camera::UnifiedCamera::Matrix26 L;
  if (!model.interactionMatrix(Eigen::Vector2d(s[0], s[1]), rho_, L))
    throw vpFeatureException(vpFeatureException::badInitializationError,
                             "FeaturePointUnified: point outside the liftable domain of the unified model");
  vpMatrix out(0, 6);
  for (unsigned int r = 0; r < 2; ++r) {
    if (!(FEATURE_LINE[r] & select)) continue;
    vpMatrix row(1, 6);
    for (unsigned int c = 0; c < 6; ++c) row[0][c] = L(r, c);
    out.stack(row);
  }
  return out;
}

void FeaturePointUnified::print(unsigned int select) const {
  std::cout << "FeaturePointUnified (xi = " << xi_ << ", rho = " << rho_ << "):";
  if (FEATURE_LINE[0] & select) std::cout << " x = " << s[0];
  if (FEATURE_LINE[1] & select) std::cout << " y = " << s[1];
  std::cout << '\n';
}

vpBasicFeature* FeaturePointUnified::duplicate() const { return new FeaturePointUnified(*this); }

namespace {
template <typename Image>
void drawCross(const vpCameraParameters& cam, const Image& I, double x, double y, const vpColor& color,
               unsigned int thickness) {
  double u = 0.0, v = 0.0;
  vpMeterPixelConversion::convertPoint(cam, x, y, u, v);  // p̄ = K m̄, the same affine map
  vpDisplay::displayCross(I, vpImagePoint(v, u), 2 * thickness + 1, color, thickness);
}
}  // namespace

void FeaturePointUnified::display(const vpCameraParameters& cam, const vpImage<unsigned char>& I,
                                  const vpColor& color, unsigned int thickness) const {
  drawCross(cam, I, s[0], s[1], color, thickness);
}

void FeaturePointUnified::display(const vpCameraParameters& cam, const vpImage<vpRGBa>& I, const vpColor& color,
                                  unsigned int thickness) const {
  drawCross(cam, I, s[0], s[1], color, thickness);
}

}  // namespace uvs::servo
