#include "uvs/camera/UnifiedRadTanCamera.h"

#include <Eigen/LU>

#include <cmath>
#include <stdexcept>
#include <string>

namespace uvs::camera {

Eigen::Vector2d RadTanDistortion::apply(const Eigen::Vector2d& m, Eigen::Matrix2d* J) const {
  const double x = m.x(), y = m.y();
  const double x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
  const double radial = 1.0 + r2 * (k1 + k2 * r2);
  const Eigen::Vector2d md(radial * x + 2.0 * p1 * xy + p2 * (r2 + 2.0 * x2),
                           radial * y + p1 * (r2 + 2.0 * y2) + 2.0 * p2 * xy);
  if (J) {
    const double d_radial = 2.0 * (k1 + 2.0 * k2 * r2);  // d radial / d x = d_radial x
    (*J) << radial + d_radial * x2 + 2.0 * p1 * y + 6.0 * p2 * x, d_radial * xy + 2.0 * p1 * x + 2.0 * p2 * y,
        d_radial * xy + 2.0 * p1 * x + 2.0 * p2 * y, radial + d_radial * y2 + 6.0 * p1 * y + 2.0 * p2 * x;
  }
  return md;
}

bool RadTanDistortion::invert(const Eigen::Vector2d& md, Eigen::Vector2d& m_out) const {
  if (!md.allFinite()) return false;
  if (isZero()) {
    m_out = md;
    return true;
  }
  Eigen::Vector2d m = md;
  for (int it = 0; it < 30; ++it) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d r = apply(m, &J) - md;
    const double det = J.determinant();
    if (r.norm() < 1e-12 * (1.0 + md.norm())) {
      // A root beyond the fold (orientation reversed) or through it (the point mirrored to the other side).
      const double r2 = m.squaredNorm();
      if (!(det > 0.0) || !(1.0 + r2 * (k1 + k2 * r2) > 0.0)) return false;
      // One more Newton step, kept if it is closer (quadratic convergence: to rounding).
      const Eigen::Vector2d polished = m - J.inverse() * r;
      m_out = (apply(polished) - md).norm() < r.norm() ? polished : m;
      return true;
    }
    if (!(std::abs(det) > 1e-9)) return false;  // the fold of the distortion: not invertible here
    m -= J.inverse() * r;
    if (!m.allFinite()) return false;
  }
  return false;
}

std::vector<std::string> UnifiedRadTanCamera::parameterNames() const {
  return {"fx", "fy", "cx", "cy", "xi", "k1", "k2", "p1", "p2", "skew"};
}

Eigen::VectorXd UnifiedRadTanCamera::parameters() const {
  Eigen::VectorXd q(10);
  q << ideal_.fx(), ideal_.fy(), ideal_.cx(), ideal_.cy(), ideal_.xi(), d_.k1, d_.k2, d_.p1, d_.p2, skew_;
  return q;
}

std::unique_ptr<CentralCamera> UnifiedRadTanCamera::withIntrinsics(const Intrinsics& k) const {
  return std::make_unique<UnifiedRadTanCamera>(UnifiedCamera(k.fx, k.fy, k.cx, k.cy, ideal_.xi(), width(), height()), d_, skew_);
}

double UnifiedRadTanCamera::maxIncidence() const { return ideal_.maxIncidence(); }

UnifiedRadTanCamera::UnifiedRadTanCamera(double fx, double fy, double cx, double cy, double xi, const RadTanDistortion& d,
                                         double skew, int width, int height)
    : UnifiedRadTanCamera(UnifiedCamera(fx, fy, cx, cy, xi, width, height), d, skew) {}

UnifiedRadTanCamera::UnifiedRadTanCamera(const Eigen::VectorXd& p, int width, int height)
    : UnifiedRadTanCamera(requireParameters("UnifiedRadTanCamera", p, 10)(0), p(1), p(2), p(3), p(4),
                          RadTanDistortion{p(5), p(6), p(7), p(8)}, p(9), width, height) {}

UnifiedRadTanCamera::UnifiedRadTanCamera(const UnifiedCamera& ideal, const RadTanDistortion& d, double skew)
    : CentralCamera(ideal.fx(), ideal.fy(), ideal.cx(), ideal.cy(), ideal.width(), ideal.height()),
      ideal_(ideal), skew_(skew), d_(d) {
  const auto check = [](double v, const char* name) {
    if (!std::isfinite(v)) throw std::invalid_argument(std::string("UnifiedRadTanCamera: ") + name + " is not finite");
  };
  check(skew, "skew");
  check(d.k1, "k1");
  check(d.k2, "k2");
  check(d.p1, "p1");
  check(d.p2, "p2");
}

Eigen::Vector2d UnifiedRadTanCamera::distortedToPixel(const Vector2& md) const {
  return {ideal_.fx() * md.x() + skew_ * md.y() + ideal_.cx(), ideal_.fy() * md.y() + ideal_.cy()};
}

Eigen::Vector2d UnifiedRadTanCamera::pixelToDistorted(const Vector2& p) const {
  const double y = (p.y() - ideal_.cy()) / ideal_.fy();
  return {(p.x() - ideal_.cx() - skew_ * y) / ideal_.fx(), y};
}

Eigen::Matrix<double, 2, 4> UnifiedRadTanCamera::intrinsicsJacobian(const Vector2& p) const {
  const Vector2 md = pixelToDistorted(p);  // u = fx m_x + skew m_y + cx, v = fy m_y + cy
  Eigen::Matrix<double, 2, 4> J;
  J << md.x(), 0, 1, 0, 0, md.y(), 0, 1;
  return J;
}

bool UnifiedRadTanCamera::project(const Vector3& c_X, Vector2& p, Matrix23* J) const {
  Vector2 m;
  Matrix23 dm;
  if (!ideal_.projectNormalized(c_X, m, J ? &dm : nullptr)) return false;
  Eigen::Matrix2d dd;
  const Vector2 md = d_.apply(m, J ? &dd : nullptr);
  p = distortedToPixel(md);
  if (J) {
    Eigen::Matrix2d K;
    K << ideal_.fx(), skew_, 0.0, ideal_.fy();
    *J = K * dd * dm;
  }
  return true;
}

bool UnifiedRadTanCamera::undistortNormalized(const Vector2& p, Vector2& mbar) const {
  return d_.invert(pixelToDistorted(p), mbar);
}

bool UnifiedRadTanCamera::toIdealPixel(const Vector2& p, Vector2& p_ideal) const {
  Vector2 m;
  if (!undistortNormalized(p, m)) return false;
  p_ideal = ideal_.normalizedToPixel(m);
  return true;
}

Eigen::Vector2d UnifiedRadTanCamera::fromIdealPixel(const Vector2& p_ideal) const {
  return distortedToPixel(d_.apply(ideal_.pixelToNormalized(p_ideal)));
}

bool UnifiedRadTanCamera::liftBearing(const Vector2& p, Vector3& Xs) const {
  Vector2 m;
  return undistortNormalized(p, m) && ideal_.liftNormalized(m, Xs);
}

}  // namespace uvs::camera
