#include "uvs/camera/KannalaBrandtCamera.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ModelSupport.h"

namespace uvs::camera {

using detail::kPi;
using detail::projectWith;
using detail::require;

namespace {

// Kannala-Brandt: θ_d(θ) and its derivative.
double thetaD(const Eigen::Vector4d& k, double t) {
  const double t2 = t * t;
  return t * (1 + t2 * (k(0) + t2 * (k(1) + t2 * (k(2) + t2 * k(3)))));
}
double thetaDPrime(const Eigen::Vector4d& k, double t) {
  const double t2 = t * t;
  return 1 + t2 * (3 * k(0) + t2 * (5 * k(1) + t2 * (7 * k(2) + t2 * 9 * k(3))));
}
double thetaDSecond(const Eigen::Vector4d& k, double t) {
  const double t2 = t * t;
  return t * (6 * k(0) + t2 * (20 * k(1) + t2 * (42 * k(2) + t2 * 72 * k(3))));
}

// θ_d(θ) = td by Newton, kept in [0, θ_max] where θ_d increases, from the series inverse θ ≈ td (1 − k1 td²);
// Newton converges quadratically, so a step below 1e-12 leaves an error far below 1e-15. NaN if it does not
// converge to a root.
double solveTheta(const Eigen::Vector4d& k, double theta_max, double td) {
  double t = std::clamp(td * (1 - k(0) * td * td), 0.0, theta_max);
  bool converged = false;
  for (int it = 0; it < 50 && !converged; ++it) {
    const double step = (thetaD(k, t) - td) / thetaDPrime(k, t);
    t = std::clamp(t - step, 0.0, theta_max);
    converged = std::abs(step) < 1e-12;
  }
  // A step that small is a root (a clamped start without one keeps a large step); otherwise check.
  if (!converged && !(std::abs(thetaD(k, t) - td) < 1e-12 * (1 + td))) return std::numeric_limits<double>::quiet_NaN();
  return t;
}

struct KannalaBrandtEquations {
  double fx, fy, cx, cy;
  Eigen::Vector4d k;
  double theta_max;
  bool inDomain(const Eigen::Vector3d& X) const {
    const double r2 = X.x() * X.x() + X.y() * X.y(), n2 = r2 + X.z() * X.z();
    // Straight behind (r = 0, z < 0) the image is a circle, not a point: outside.
    if (!(n2 > 0) || (r2 <= 1e-30 * n2 && X.z() < 0)) return false;
    return theta_max >= kPi || std::atan2(std::sqrt(r2), X.z()) <= theta_max;
  }
  template <typename T>
  void operator()(const T& x, const T& y, const T& z, T& u, T& v) const {
    using std::atan2;
    using std::sqrt;
    const T r2 = x * x + y * y;
    if (r2 < T(1e-30)) {  // on the axis: θ_d / r → 1 / z (θ ≈ r / z, θ_d ≈ θ)
      u = T(fx) * x / z + T(cx);
      v = T(fy) * y / z + T(cy);
      return;
    }
    const T r = sqrt(r2);
    const T t = atan2(r, z), t2 = t * t;
    const T td = t * (T(1) + t2 * (T(k(0)) + t2 * (T(k(1)) + t2 * (T(k(2)) + t2 * T(k(3))))));
    u = T(fx) * td * x / r + T(cx);
    v = T(fy) * td * y / r + T(cy);
  }
};


}  // namespace

// --- Kannala-Brandt ------------------------------------------------------------------------------------

struct KannalaBrandtCamera::InverseTable {
  static constexpr int kCells = 512;
  double cells_per_td = 0, td_per_cell = 0;
  std::vector<double> theta, slope;  // θ and dθ/dθ_d = 1 / θ_d'(θ) at θ_d = j θ_d_max / kCells, j = 0..kCells
  std::vector<char> one_step;        // per cell: one step from the interpolation reaches 1e-15 rad
  std::vector<double> sin_node, cos_node;  // sin θ_j, cos θ_j at the nodes
  static constexpr double kNarrow = 0.01;  // a cell spanning less θ takes the sine's series (sinCos)

  InverseTable(const Eigen::Vector4d& k, double theta_max, double theta_d_max) {
    cells_per_td = kCells / theta_d_max;
    td_per_cell = theta_d_max / kCells;
    theta.resize(kCells + 1);
    slope.resize(kCells + 1);
    sin_node.resize(kCells + 1);
    cos_node.resize(kCells + 1);
    one_step.assign(kCells, 0);
    for (int j = 0; j <= kCells; ++j) {
      const double t = j == kCells ? theta_max : solveTheta(k, theta_max, theta_d_max * j / kCells);
      theta[static_cast<std::size_t>(j)] = t;
      slope[static_cast<std::size_t>(j)] = 1.0 / thetaDPrime(k, t);
      sin_node[static_cast<std::size_t>(j)] = std::sin(t);
      cos_node[static_cast<std::size_t>(j)] = std::cos(t);
    }
    // The step t − (θ_d(t) − td) σ with σ the slopes' linear interpolation (σ θ_d'(t) = 1 − δ) leaves
    // |δ| e + (σ max|θ_d''| / 2) e² from a start e off. Per cell, e is the interpolation's error measured at
    // three points (times 2 for what lies between), δ and θ_d'' at five.
    for (int j = 0; j < kCells; ++j) {
      const double a = theta[static_cast<std::size_t>(j)], b = theta[static_cast<std::size_t>(j) + 1];
      double e = 0.0, second = 0.0, delta = 0.0, sigma = 0.0;
      for (double f : {0.25, 0.5, 0.75}) {
        const double err = std::abs(interpolate(j, f) - solveTheta(k, theta_max, theta_d_max * (j + f) / kCells));
        e = std::isfinite(err) ? std::max(e, err) : std::numeric_limits<double>::infinity();  // unsolved
      }
      for (double f : {0.0, 0.25, 0.5, 0.75, 1.0}) {
        const double t = interpolate(j, f), sg = slopeAt(j, f);
        second = std::max(second, std::abs(thetaDSecond(k, t)));
        delta = std::max(delta, std::abs(1.0 - sg * thetaDPrime(k, t)));
        sigma = std::max(sigma, std::abs(sg));
      }
      const double e2 = 2 * e;
      one_step[static_cast<std::size_t>(j)] = std::isfinite(a) && std::isfinite(b) && std::isfinite(sigma) &&
                                              2 * delta * e2 + 0.5 * sigma * second * e2 * e2 < 1e-15;
    }
  }
  // The cubic Hermite interpolation of θ in cell j at fraction u (the nodes' values and slopes).
  double interpolate(int j, double u) const {
    const std::size_t i = static_cast<std::size_t>(j);
    const double a = theta[i], b = theta[i + 1], ma = slope[i] * td_per_cell, mb = slope[i + 1] * td_per_cell;
    return a + u * (ma + u * (3 * (b - a) - 2 * ma - mb + u * (2 * (a - b) + ma + mb)));
  }
  // The slopes' linear interpolation in cell j at fraction u.
  double slopeAt(int j, double u) const {
    const std::size_t i = static_cast<std::size_t>(j);
    return slope[i] + u * (slope[i + 1] - slope[i]);
  }
  // sin θ and cos θ for θ = td's solution: in a cell where one step suffices and θ spans less than kNarrow,
  // from the cell's first node by the angle sum, sin(θ_j + Δ) = sin θ_j cos Δ + cos θ_j sin Δ with Δ's
  // series (|Δ| < 0.01: the first term left out is below 3e-18); elsewhere θ by Newton iterated (solveTheta)
  // and the library's sine and cosine. False without a root.
  bool sinCos(const Eigen::Vector4d& k, double theta_max, double td, double& s, double& c) const {
    const double x = td * cells_per_td;
    const int j = std::min(static_cast<int>(x), kCells - 1);
    const std::size_t i = static_cast<std::size_t>(j);
    if (!one_step[i]) return fromTheta(solveTheta(k, theta_max, td), s, c);
    const double u = x - j, t0 = interpolate(j, u);
    const double t = std::clamp(t0 - (thetaD(k, t0) - td) * slopeAt(j, u), 0.0, theta_max);
    if (!(theta[i + 1] - theta[i] < kNarrow)) return fromTheta(t, s, c);
    const double d = t - theta[i], d2 = d * d;
    const double sd = d * (1 - d2 / 6 * (1 - d2 / 20)), cd = 1 - d2 / 2 * (1 - d2 / 12 * (1 - d2 / 30));
    s = sin_node[i] * cd + cos_node[i] * sd;
    c = cos_node[i] * cd - sin_node[i] * sd;
    return true;
  }
  static bool fromTheta(double t, double& s, double& c) {
    if (!(t >= 0)) return false;
    s = std::sin(t);
    c = std::cos(t);
    return true;
  }
};

KannalaBrandtCamera::KannalaBrandtCamera(double fx, double fy, double cx, double cy, const Eigen::Vector4d& k,
                                         int width, int height)
    : CentralCamera(fx, fy, cx, cy, width, height), k_(k) {
  checkIntrinsics("KannalaBrandtCamera", fx, fy, cx, cy);
  checkImage("KannalaBrandtCamera", width, height);
  require(k.allFinite(), "KannalaBrandtCamera: k1..k4 must be finite");
  // The domain: θ from 0 up to where θ_d stops increasing (the model folds beyond), at most π.
  theta_max_ = kPi;
  const int steps = 20000;
  for (int i = 1; i <= steps; ++i) {
    const double t = kPi * i / steps;
    if (!(thetaDPrime(k_, t) > 0)) {
      theta_max_ = kPi * (i - 1) / steps;
      break;
    }
  }
  require(theta_max_ > 0, "KannalaBrandtCamera: the model folds at the optical axis");
  theta_d_max_ = thetaD(k_, theta_max_);
  inverse_ = std::make_shared<const InverseTable>(k_, theta_max_, theta_d_max_);
  inv_fx_ = 1.0 / fx_;
  inv_fy_ = 1.0 / fy_;
}

KannalaBrandtCamera::KannalaBrandtCamera(const Eigen::VectorXd& p, int width, int height)
    : KannalaBrandtCamera(requireParameters("KannalaBrandtCamera", p, 8)(0), p(1), p(2), p(3), p.tail<4>(), width, height) {}

std::unique_ptr<CentralCamera> KannalaBrandtCamera::withIntrinsics(const Intrinsics& q) const {
  checkIntrinsics("KannalaBrandtCamera", q.fx, q.fy, q.cx, q.cy);
  auto c = std::make_unique<KannalaBrandtCamera>(*this);  // the same k: its domain and inverse table shared
  c->fx_ = q.fx;
  c->fy_ = q.fy;
  c->cx_ = q.cx;
  c->cy_ = q.cy;
  c->inv_fx_ = 1.0 / q.fx;
  c->inv_fy_ = 1.0 / q.fy;
  return c;
}

std::vector<std::string> KannalaBrandtCamera::parameterNames() const {
  return {"fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"};
}

Eigen::VectorXd KannalaBrandtCamera::parameters() const {
  Eigen::VectorXd q(8);
  q << fx_, fy_, cx_, cy_, k_;
  return q;
}

bool KannalaBrandtCamera::project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X) const {
  return projectWith(KannalaBrandtEquations{fx_, fy_, cx_, cy_, k_, theta_max_}, X, p, d_p_d_X);
}

bool KannalaBrandtCamera::liftBearing(const Vector2& p, Vector3& s) const {
  const Vector2 m((p.x() - cx_) * inv_fx_, (p.y() - cy_) * inv_fy_);
  const double td = m.norm();
  if (!(td <= theta_d_max_)) return false;
  if (td < 1e-15) {
    s = Vector3(m.x(), m.y(), 1.0);
    return true;
  }
  double sin_t = 0, cos_t = 1;
  if (!inverse_->sinCos(k_, theta_max_, td, sin_t, cos_t)) return false;
  const double r = sin_t / td;
  s = Vector3(r * m.x(), r * m.y(), cos_t);
  return true;
}

}  // namespace uvs::camera
