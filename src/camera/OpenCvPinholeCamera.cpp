#include "uvs/camera/OpenCvPinholeCamera.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "ModelSupport.h"

namespace uvs::camera {

using detail::kPi;
using detail::require;

OpenCvDistortion OpenCvDistortion::fromVector(const std::vector<double>& c) {
  for (double v : c) require(std::isfinite(v), "OpenCV distortion: a coefficient is not finite");
  const std::size_t n = c.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    throw std::invalid_argument("OpenCV distortion: " + std::to_string(n) +
                                " coefficients (OpenCV's vectors have 4, 5, 8, 12 or 14)");
  if (n == 14 && (c[12] != 0.0 || c[13] != 0.0))
    throw std::invalid_argument("OpenCV distortion: the tilted sensor (tauX, tauY non-zero) is not supported");
  double a[12] = {};
  for (std::size_t i = 0; i < std::min<std::size_t>(n, 12); ++i) a[i] = c[i];
  return {a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11]};
}

void OpenCvDistortion::radialTerms(double t, double& N, double& D, double& slope) const {
  N = 1 + t * (k1 + t * (k2 + t * k3));
  D = 1 + t * (k4 + t * (k5 + t * k6));
  const double dN = k1 + t * (2 * k2 + t * 3 * k3), dD = k4 + t * (2 * k5 + t * 3 * k6);
  slope = N * D + 2 * t * (dN * D - N * dD);  // d(r N/D)/dr · D²
}

Eigen::Vector2d OpenCvDistortion::apply(const Eigen::Vector2d& m, Eigen::Matrix2d* J) const {
  const double x = m.x(), y = m.y(), x2 = x * x, y2 = y * y, xy = x * y, t = x2 + y2;
  const double N = 1 + t * (k1 + t * (k2 + t * k3)), D = 1 + t * (k4 + t * (k5 + t * k6));
  const double iD = 1.0 / D, R = N * iD;
  const Eigen::Vector2d md(x * R + 2 * p1 * xy + p2 * (t + 2 * x2) + t * (s1 + s2 * t),
                           y * R + p1 * (t + 2 * y2) + 2 * p2 * xy + t * (s3 + s4 * t));
  if (J) {
    const double dN = k1 + t * (2 * k2 + t * 3 * k3), dD = k4 + t * (2 * k5 + t * 3 * k6);
    const double dR2 = 2 * (dN - R * dD) * iD;  // 2 dR/dt: d R / d x = dR2 x
    const double sx = 2 * (s1 + 2 * s2 * t), sy = 2 * (s3 + 2 * s4 * t);  // d (prism) / d t, doubled
    (*J) << R + dR2 * x2 + 2 * p1 * y + 6 * p2 * x + sx * x, dR2 * xy + 2 * p1 * x + 2 * p2 * y + sx * y,
        dR2 * xy + 2 * p1 * x + 2 * p2 * y + sy * x, R + dR2 * y2 + 6 * p1 * y + 2 * p2 * x + sy * y;
  }
  return md;
}

OpenCvPinholeCamera::OpenCvPinholeCamera(double fx, double fy, double cx, double cy, const OpenCvDistortion& d,
                                         int width, int height)
    : CentralCamera(fx, fy, cx, cy, width, height), d_(d) {
  checkIntrinsics("OpenCvPinholeCamera", fx, fy, cx, cy);
  checkImage("OpenCvPinholeCamera", width, height);
  for (double v : d.asArray()) require(std::isfinite(v), "OpenCvPinholeCamera: a distortion coefficient is not finite");
  // The radial domain: incidence from 0 up to the first where the radial map stops increasing or N, D
  // reach 0, by a scan refined by bisection; π/2 (open) when it never does.
  const auto good = [&](double theta) {
    const double r = std::tan(theta), t = r * r;
    double N, D, slope;
    d_.radialTerms(t, N, D, slope);
    return N > 0 && D > 0 && slope > 0 && std::isfinite(slope);
  };
  theta_max_ = kPi / 2;
  const int steps = 20000;
  for (int i = 1; i < steps; ++i) {
    const double theta = 0.5 * kPi * i / steps;
    if (good(theta)) continue;
    double lo = 0.5 * kPi * (i - 1) / steps, hi = theta;
    for (int b = 0; b < 60; ++b) (good(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
    theta_max_ = lo;
    break;
  }
  require(theta_max_ > 1e-6, "OpenCvPinholeCamera: the distortion folds at the optical axis");
  r_max_ = theta_max_ < kPi / 2 ? std::tan(theta_max_) : std::numeric_limits<double>::infinity();
  t_max_ = r_max_ * r_max_;
}

OpenCvPinholeCamera::OpenCvPinholeCamera(const Eigen::VectorXd& p, int width, int height)
    : OpenCvPinholeCamera(requireParameters("OpenCvPinholeCamera", p, 16)(0), p(1), p(2), p(3),
                          OpenCvDistortion{p(4), p(5), p(6), p(7), p(8), p(9), p(10), p(11), p(12), p(13), p(14), p(15)},
                          width, height) {}

std::vector<std::string> OpenCvPinholeCamera::parameterNames() const {
  return {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6", "s1", "s2", "s3", "s4"};
}

Eigen::VectorXd OpenCvPinholeCamera::parameters() const {
  Eigen::VectorXd q(16);
  q.head<4>() << fx_, fy_, cx_, cy_;
  const auto a = d_.asArray();
  for (int i = 0; i < 12; ++i) q(4 + i) = a[static_cast<std::size_t>(i)];
  return q;
}

std::unique_ptr<CentralCamera> OpenCvPinholeCamera::withIntrinsics(const Intrinsics& k) const {
  return std::make_unique<OpenCvPinholeCamera>(k.fx, k.fy, k.cx, k.cy, d_, width(), height());
}

bool OpenCvPinholeCamera::inDomain(const Vector2& m, const Eigen::Matrix2d& J) const {
  return m.squaredNorm() <= t_max_ && J.determinant() > 0;
}

bool OpenCvPinholeCamera::project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X) const {
  if (!(X.z() > 0) || !X.allFinite()) return false;
  const double iz = 1.0 / X.z();
  const Vector2 m(X.x() * iz, X.y() * iz);
  Eigen::Matrix2d J;
  const Vector2 md = d_.apply(m, &J);
  if (!inDomain(m, J) || !md.allFinite()) return false;
  p << fx_ * md.x() + cx_, fy_ * md.y() + cy_;
  if (d_p_d_X) {
    Matrix23 dm;
    dm << iz, 0, -m.x() * iz, 0, iz, -m.y() * iz;
    *d_p_d_X = Eigen::DiagonalMatrix<double, 2>(fx_, fy_) * J * dm;
  }
  return true;
}

// Newton's method on the distortion from m (analytic 2 x 2 Jacobian), the steps halved to stay inside the
// radial domain and never increase the residual; true with m at a root inside the domain.
bool OpenCvPinholeCamera::refineUndistortion(const Vector2& md, Vector2& m, int iterations) const {
  const double tol = 1e-15 * (1 + md.norm());
  Eigen::Matrix2d J;
  Vector2 r = d_.apply(m, &J) - md;
  for (int it = 0; it < iterations && r.norm() > tol; ++it) {
    const double det = J.determinant();
    if (!(det > 0)) return false;
    Vector2 step(J(1, 1) * r.x() - J(0, 1) * r.y(), -J(1, 0) * r.x() + J(0, 0) * r.y());
    step /= det;
    bool moved = false;
    for (int h = 0; h < 40 && !moved; ++h, step *= 0.5) {
      const Vector2 trial = m - step;
      if (trial.squaredNorm() > t_max_) continue;
      Eigen::Matrix2d Jt;
      const Vector2 rt = d_.apply(trial, &Jt) - md;
      if (!(rt.norm() < r.norm())) continue;
      m = trial, r = rt, J = Jt;
      moved = true;
    }
    if (!moved) break;
  }
  return r.norm() < 1e-12 * (1 + md.norm()) && inDomain(m, J);
}

bool OpenCvPinholeCamera::undistortNormalized(const Vector2& md, Vector2& m_out) const {
  if (!md.allFinite()) return false;
  // Newton from m_d itself first (a few steps: where the distortion is mild, as over most images), then, if
  // that does not converge, from the radial map's inverse along m_d's direction (safeguarded Newton on a
  // bracket, the map increasing on [0, r_max]), so that a strong distortion far from the axis starts near
  // its root.
  Vector2 m = md;
  if (m.squaredNorm() <= t_max_ && refineUndistortion(md, m, 8)) {
    m_out = m;
    return true;
  }
  m = md;
  const double rho = md.norm();
  if (rho > 0) {
    const auto g = [&](double r) {
      double N, D, slope;
      d_.radialTerms(r * r, N, D, slope);
      return r * N / D;
    };
    // A bracket [lo, hi] of at most a factor 2 (doubling from 1, or r_max), then Newton kept inside it.
    double lo = 0, hi = std::min(1.0, r_max_);
    while (g(hi) < rho) {
      if (hi >= r_max_ || hi > 1e8) return false;  // beyond the radial map's image: no ray
      lo = hi;
      hi = std::min(2 * hi, r_max_);
    }
    double r = std::clamp(rho, lo, hi);
    for (int it = 0; it < 100 && hi - lo > 1e-12 * hi; ++it) {
      double N, D, slope;
      d_.radialTerms(r * r, N, D, slope);
      const double f = r * N / D - rho;
      (f > 0 ? hi : lo) = r;
      const double next = r - f / (slope / (D * D));
      r = (next > lo && next < hi) ? next : 0.5 * (lo + hi);
      if (std::abs(f) < 1e-6 * (1 + rho)) break;  // a start: the 2-D Newton below converges from here
    }
    m = md * (r / rho);
  }
  if (!refineUndistortion(md, m, 50)) return false;
  m_out = m;
  return true;
}

bool OpenCvPinholeCamera::liftBearing(const Vector2& p, Vector3& s) const {
  Vector2 m;
  if (!undistortNormalized(pixelToNormalized(p), m)) return false;
  s << m.x(), m.y(), 1.0;
  return true;
}

}  // namespace uvs::camera
