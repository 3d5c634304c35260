#include "uvs/arm/ImageJacobians.h"

#include <stdexcept>

#include <Eigen/Geometry>

#include <array>

#include "uvs/projective/ProjectiveGeometry.h"
#include "uvs/projective/ProjectiveServo.h"

namespace uvs::arm {

void stackFeatures(const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right, Eigen::VectorXd& s) {
  const Eigen::Index m = left.cols();
  s.resize(4 * m);
  for (Eigen::Index i = 0; i < m; ++i) {
    s.segment<2>(4 * i) = left.col(i);
    s.segment<2>(4 * i + 2) = right.col(i);
  }
}

void unstackFeatures(const Eigen::VectorXd& s, Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right) {
  const Eigen::Index m = s.size() / 4;
  left.resize(2, m);
  right.resize(2, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    left.col(i) = s.segment<2>(4 * i);
    right.col(i) = s.segment<2>(4 * i + 2);
  }
}

bool ProjectiveImageJacobian::jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right,
                                       Eigen::MatrixXd& J) {
  const Eigen::Index m = left.cols();
  J.resize(4 * m, 6);
  projective::forwardKinematics(model_, ws_, q);
  for (Eigen::Index i = 0; i < m; ++i) {
    const projective::Vector4d M = projective::triangulate(model_.P, model_.Pp, left.col(i), right.col(i));
    if (!projective::motorImageJacobian(model_, ws_, M, Jl_, Jr_)) return false;
    J.middleRows(4 * i, 2) = Jl_;
    J.middleRows(4 * i + 2, 2) = Jr_;
  }
  return true;
}

bool MetricImageJacobian::jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right,
                                   Eigen::MatrixXd& J) {
  const Eigen::Index m = left.cols();
  J.resize(4 * m, 6);
  // Point Jacobians of the believed arm by central differences of its forward kinematics.
  const double h = 1e-6;
  std::array<Eigen::Matrix4d, 12> Ts;
  for (int j = 0; j < 6; ++j) {
    Vector6 qp = q, qm = q;
    qp(j) += h;
    qm(j) -= h;
    Ts[static_cast<std::size_t>(2 * j)] = model_.arm(qp);
    Ts[static_cast<std::size_t>(2 * j + 1)] = model_.arm(qm);
  }
  const Eigen::Matrix4d T = model_.arm(q);
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::Vector4d X = model_.markers[static_cast<std::size_t>(i)].homogeneous();
    Eigen::Matrix<double, 3, 6> Jp;
    for (std::size_t j = 0; j < 6; ++j) Jp.col(static_cast<Eigen::Index>(j)) = ((Ts[2 * j] - Ts[2 * j + 1]) * X).head<3>() / (2 * h);
    const Eigen::Vector3d p = (T * X).head<3>();
    for (int cam = 0; cam < 2; ++cam) {
      const camera::PosedCamera& c = cam == 0 ? model_.rig.left : model_.rig.right;
      const Eigen::Vector2d s = (cam == 0 ? left : right).col(i);
      const double Z = (c.cMw.row(2).head<3>().dot(p)) + c.cMw(2, 3);
      if (!(Z > 0)) return false;
      const double fx = c.K(0, 0), fy = c.K(1, 1);
      const double x = (s.x() - c.K(0, 2)) / fx, y = (s.y() - c.K(1, 2)) / fy;
      Eigen::Matrix<double, 2, 3> L;
      L << fx / Z, 0, -fx * x / Z, 0, fy / Z, -fy * y / Z;
      J.middleRows(4 * i + 2 * cam, 2) = L * c.cMw.topLeftCorner<3, 3>() * Jp;
    }
  }
  return true;
}

void BroydenImageJacobianOptions::validate() const {
  update.validate();
  if (max_renewals < 0) throw std::invalid_argument("BroydenImageJacobianOptions: 'max_renewals' must be >= 0");
}

BroydenImageJacobian::BroydenImageJacobian(Eigen::MatrixXd J0, const BroydenImageJacobianOptions& options, Probe probe)
    : broyden_(std::move(J0), options.update),
      options_(options.update),
      probe_(std::move(probe)),
      max_renewals_((options.validate(), options.max_renewals)) {}

bool BroydenImageJacobian::jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right,
                                    Eigen::MatrixXd& J) {
  // Secants over the path since the last update, once it is min_step long: per-period steps shrink with the
  // error, and a secant over a step shorter than noise / |J| would be mostly noise.
  stackFeatures(left, right, s_);
  if (!has_prev_) {
    s_prev_ = s_;
    q_prev_ = q;
    has_prev_ = true;
  } else if ((q - q_prev_).norm() >= options_.min_step && broyden_.update(s_ - s_prev_, q - q_prev_)) {
    s_prev_ = s_;
    q_prev_ = q;
  }
  J = broyden_.jacobian();
  return true;
}

bool BroydenImageJacobian::renew(const Vector6& q) {
  if (!probe_ || renewals_ >= max_renewals_) return false;
  broyden_ = servo::BroydenJacobian(probe_(q), options_);
  has_prev_ = false;
  ++renewals_;
  return true;
}

}  // namespace uvs::arm
