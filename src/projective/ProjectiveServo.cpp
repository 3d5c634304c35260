#include "uvs/projective/ProjectiveServo.h"

#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace uvs::projective {

bool motorImageJacobian(const ProjectiveModel& model, const ProjectiveData& data, const Vector4d& M,
                        Eigen::Matrix<double, 2, Eigen::Dynamic>& J, Eigen::Matrix<double, 2, Eigen::Dynamic>& Jp) {
  const int n = model.joints();
  Eigen::Matrix<double, 4, Eigen::Dynamic> JH(4, n);
  for (int i = 0; i < n; ++i) JH.col(i) = data.operators_at_q[static_cast<std::size_t>(i)] * M;
  Eigen::Vector2d x;
  Eigen::Matrix<double, 2, 4> JP, JPp;
  if (!projectPoint(model.P, M, x, &JP) || !projectPoint(model.Pp, M, x, &JPp)) return false;
  J = JP * JH;
  Jp = JPp * JH;
  return true;
}

void ProjectiveServoOptions::validate() const {
  auto bad = [](const char* f) { throw std::invalid_argument(std::string("ProjectiveServoOptions: '") + f + "' is out of range"); };
  if (!(lambda > 0)) bad("lambda");
  if (adaptive && !(lambda_inf > 0 && lambda_inf <= lambda)) bad("lambda_inf");
  if (adaptive && !(slope > 0)) bad("slope");
  if (!(damping >= 0)) bad("damping");
  if (!(max_joint_speed >= 0)) bad("max_joint_speed");
  if (!(limit_avoidance >= 0)) bad("limit_avoidance");
}

ServoCommand projectiveServoLaw(const ProjectiveServoOptions& o, const Eigen::MatrixXd& J, const Eigen::VectorXd& e,
                                const Eigen::VectorXd& q, double dt, const Eigen::VectorXd& q_min,
                                const Eigen::VectorXd& q_max) {
  ServoCommand c;
  const double x = e.lpNorm<Eigen::Infinity>();
  c.gain = o.lambda;
  if (o.adaptive) {
    const double d = o.lambda - o.lambda_inf;
    c.gain = d > 0 ? d * std::exp(-o.slope * x / d) + o.lambda_inf : o.lambda;
  }
  const Eigen::Index n = J.cols();
  // Normal equations: J⁺e = V diag(1/(sigma_i² + mu²)) Vᵀ Jᵀe over the directions with sigma_i > 1e-7 sigma_max
  // (the eigenvalues of JᵀJ are accurate to about 1e-16 of the largest, so sigma to about 1e-8).
  const Eigen::MatrixXd A = J.transpose() * J;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
  const Eigen::VectorXd& s2 = eig.eigenvalues();  // ascending
  const double s2_max = std::max(s2(n - 1), 0.0), mu2 = o.damping * o.damping;
  c.condition = s2(0) > 0 ? std::sqrt(s2_max / s2(0)) : std::numeric_limits<double>::infinity();
  Eigen::VectorXd y = eig.eigenvectors().transpose() * (J.transpose() * e);
  const bool limits = q_min.size() == n && q_max.size() == n;
  Eigen::VectorXd g;  // -k ∇h in the eigenbasis, kept only along the null directions
  if (limits && o.limit_avoidance > 0) {
    const Eigen::ArrayXd range = (q_max - q_min).array();
    g = eig.eigenvectors().transpose() *
        (-o.limit_avoidance * ((q.array() - 0.5 * (q_max + q_min).array()) / (range * range))).matrix();
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool kept = s2(i) > 1e-14 * s2_max && s2(i) > 0;
    c.rank += kept;
    y(i) = kept ? -c.gain * y(i) / (s2(i) + mu2) : (g.size() ? g(i) : 0.0);
  }
  c.dq = eig.eigenvectors() * y;
  double scale = 1.0;
  if (o.max_joint_speed > 0) {
    const double m = c.dq.lpNorm<Eigen::Infinity>();
    if (m > o.max_joint_speed) scale = o.max_joint_speed / m;
  }
  if (limits) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double step = scale * c.dq(i) * dt;
      double f = 1.0;
      if (step > 0 && q(i) + step > q_max(i)) f = std::max(0.0, (q_max(i) - q(i)) / step);
      if (step < 0 && q(i) + step < q_min(i)) f = std::max(0.0, (q_min(i) - q(i)) / step);
      if (f < 1.0) {
        scale *= f;
        c.limited_by_joint = true;
        c.limiting_joint = static_cast<int>(i);  // later joints only scale what is left: the last one binds
      }
    }
  }
  c.dq *= scale;
  c.scale = scale;
  return c;
}

}  // namespace uvs::projective
