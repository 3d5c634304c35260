#include "uvs/planning/RobustCertificate.h"
#include "uvs/common/Skew.h"
#include "uvs/common/TangentBasis.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace uvs::planning {

bool resectFromBearings(const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& bearings, Eigen::Matrix3d& R,
                        Eigen::Vector3d& c, int iterations) {
  const Eigen::Index n = points.cols();
  // The tangent bases of the observed bearings, once per call.
  Eigen::Matrix<double, 3, Eigen::Dynamic> E1(3, n), E2(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Matrix<double, 3, 2> B = common::tangentBasis(bearings.col(i));
    E1.col(i) = B.col(0);
    E2.col(i) = B.col(1);
  }
  Eigen::Matrix<double, 6, 6> H;
  Eigen::Matrix<double, 6, 1> g;
  for (int it = 0; it < iterations; ++it) {
    H.setZero();
    g.setZero();
    for (Eigen::Index i = 0; i < n; ++i) {
      // X = Rᵀ(b - c); r = Bᵀ X/|X|; perturbation R ← R exp([δθ]×), c ← c + δc.
      const Eigen::Vector3d X = R.transpose() * (points.col(i) - c);
      const double rho = X.norm();
      if (!(rho > 1e-9)) return false;
      const Eigen::Vector3d u = X / rho;
      Eigen::Matrix<double, 3, 2> B;
      B << E1.col(i), E2.col(i);
      const Eigen::Matrix3d du_dX = (Eigen::Matrix3d::Identity() - u * u.transpose()) / rho;
      Eigen::Matrix<double, 3, 6> dX;
      dX.leftCols<3>() = common::skew(X);            // d(exp(-[δθ]×) X)/dδθ = [X]×
      dX.rightCols<3>() = -R.transpose();    // dX/dδc
      const Eigen::Matrix<double, 2, 6> J = B.transpose() * du_dX * dX;
      const Eigen::Vector2d r = B.transpose() * u;
      H += J.transpose() * J;
      g += J.transpose() * r;
    }
    const Eigen::Matrix<double, 6, 1> step = -(H + 1e-12 * Eigen::Matrix<double, 6, 6>::Identity()).ldlt().solve(g);
    if (!step.allFinite()) return false;
    const Eigen::Vector3d dtheta = step.head<3>();
    if (dtheta.norm() > 0) R = R * Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()).toRotationMatrix();
    c += step.tail<3>();
    if (step.norm() < 1e-11) break;
  }
  return R.allFinite() && c.allFinite();
}

RobustMargin certifyUnderHypotheses(const PlanningProblem& pb, const PolynomialPath& path,
                                    const std::vector<SceneHypothesis>& hypotheses, int samples) {
  if (samples < 2) throw std::invalid_argument("certifyUnderHypotheses: samples must be >= 2");
  const Eigen::Index n = pb.points.cols();
  RobustMargin m;
  m.clearance = m.depth = std::numeric_limits<double>::infinity();
  // The planned pixels at every sample, lifted by each hypothesis' camera.
  std::vector<Eigen::Matrix2Xd> pixels(static_cast<std::size_t>(samples), Eigen::Matrix2Xd(2, n));
  for (int k = 0; k < samples; ++k)
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Vector2d p;
      if (!plannedPixel(pb, path, static_cast<int>(i), double(k) / (samples - 1), p)) {
        m.resected = false;
        return m;
      }
      pixels[static_cast<std::size_t>(k)].col(i) = p;
    }
  Eigen::Matrix3Xd bearings(3, n);
  Eigen::Array<bool, 1, Eigen::Dynamic> valid(n);
  for (std::size_t h = 0; h < hypotheses.size(); ++h) {
    const SceneHypothesis& hyp = hypotheses[h];
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    const camera::UnifiedCamera& cam = hyp.camera ? *hyp.camera : pb.camera;
    for (int k = 0; k < samples; ++k) {
      const double w = double(k) / (samples - 1);
      const bool lifted = cam.liftBatch(pixels[static_cast<std::size_t>(k)], bearings, valid) == n;
      if (!lifted || !resectFromBearings(hyp.points, bearings, R, c)) {
        m.resected = false;
        m.hypothesis = static_cast<int>(h);
        m.w = w;
        return m;
      }
      for (std::size_t j = 0; j < pb.obstacles.size(); ++j) {
        const double cl = (c - pb.obstacles[j].centre).norm() - pb.obstacles[j].radius;
        if (cl < m.clearance) m = RobustMargin{cl, static_cast<int>(j), m.depth, m.point, static_cast<int>(h), w, true};
      }
      for (Eigen::Index i = 0; i < n; ++i) {
        const double z = (R.transpose() * (hyp.points.col(i) - c)).z() - pb.min_depth;
        if (z < m.depth) {
          m.depth = z;
          m.point = static_cast<int>(i);
          if (z <= 0) {
            m.hypothesis = static_cast<int>(h);
            m.w = w;
          }
        }
      }
    }
  }
  return m;
}

}  // namespace uvs::planning
