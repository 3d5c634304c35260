#pragma once
/// \file ImageJacobians.h
/// The image Jacobians an eye-to-hand arm servo can use, one interface, so that a reader sees what the
/// projective model buys:
/// - ProjectiveImageJacobian: the motor-image Jacobian of the calibrated projective model at the joint
///   reading and the current triangulation (Ruf et al., eq. 19-24); no metric knowledge at all.
/// - MetricImageJacobian: classical eye-to-hand IBVS. The point Jacobian of a metric arm model (central
///   differences of its forward kinematics) mapped to the image by the pinhole interaction matrix
///   K₂ [[1/Z, 0, −x/Z], [0, 1/Z, −y/Z]] R_cw, with x, y from the measured pixels and the believed
///   intrinsics and Z from the believed model.
/// - BroydenImageJacobian: no model; exploratory joint moves give the initial Jacobian, which the Broyden
///   rank-one update then corrects along the executed path.
///
/// Rows of every Jacobian and of the stacked features: (u_i, v_i, u'_i, v'_i) per marker i, left then right
/// camera, pixels; columns: joints, radians.

#include <Eigen/Core>

#include <functional>
#include <vector>

#include "uvs/arm/ArmInterfaces.h"
#include "uvs/camera/PinholeCamera.h"
#include "uvs/servo/BroydenJacobian.h"
#include "uvs/projective/ProjectiveKinematics.h"

namespace uvs::arm {

/// Stacks (u_i, v_i, u'_i, v'_i) per marker.
void stackFeatures(const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right, Eigen::VectorXd& s);
/// The inverse: left, right (2 x m, resized) from s (4m).
void unstackFeatures(const Eigen::VectorXd& s, Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right);

/// What a controller builds each period from the joint reading and the measured marker pixels.
class ArmImageJacobian {
 public:
  virtual ~ArmImageJacobian() = default;
  /// J (4m x 6). False when this model gives no Jacobian here (a point at infinity or behind a camera).
  virtual bool jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right,
                        Eigen::MatrixXd& J) = 0;
  /// Called when the error has stalled away from the goal; true if the Jacobian was renewed (the loop goes on).
  virtual bool renew(const Vector6& /*q*/) { return false; }
};

class ProjectiveImageJacobian final : public ArmImageJacobian {
 public:
  /// `model` must outlive the Jacobian.
  /// `model` must outlive the Jacobian (a temporary is refused at compile time).
  explicit ProjectiveImageJacobian(const projective::ProjectiveModel& model) : model_(model), ws_(model) {}
  explicit ProjectiveImageJacobian(const projective::ProjectiveModel&&) = delete;
  bool jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right, Eigen::MatrixXd& J) override;

 private:
  const projective::ProjectiveModel& model_;
  projective::ProjectiveData ws_;
  Eigen::Matrix<double, 2, Eigen::Dynamic> Jl_, Jr_;
};

/// What a classical controller believes about the arm, the rig and the markers.
struct MetricArmModel {
  ArmForward arm;
  camera::StereoRig rig;
  std::vector<Eigen::Vector3d> markers;  ///< in the flange frame
};

class MetricImageJacobian final : public ArmImageJacobian {
 public:
  explicit MetricImageJacobian(MetricArmModel model) : model_(std::move(model)) {}
  bool jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right, Eigen::MatrixXd& J) override;

 private:
  MetricArmModel model_;
};

/// The secants span the path since the last update, once it is options.min_step long.
/// With redundant features (4m > 6) a wrong estimate has false equilibria, e ⊥ range(Ĵ) with e ≠ 0, where the
/// steps, and with them the updates, die out; the usual remedy is to probe again, which renew() does (at most
/// max_renewals times) when a probe function is given.
struct BroydenImageJacobianOptions {
  servo::BroydenOptions update;  ///< the rank-one update
  int max_renewals = 5;          ///< fresh probes at most (>= 0)
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

class BroydenImageJacobian final : public ArmImageJacobian {
 public:
  /// Probe(q): a fresh initial Jacobian from exploratory moves around q (on a real arm: small joint moves
  /// and their measured image motion).
  using Probe = std::function<Eigen::MatrixXd(const Vector6& q)>;
  /// J0 from the probe moves; the first call's q and pixels start the secants.
  /// \throws std::invalid_argument for bad options or an empty J0.
  BroydenImageJacobian(Eigen::MatrixXd J0, const BroydenImageJacobianOptions& options, Probe probe = {});
  bool jacobian(const Vector6& q, const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right, Eigen::MatrixXd& J) override;
  bool renew(const Vector6& q) override;

 private:
  servo::BroydenJacobian broyden_;
  servo::BroydenOptions options_;
  Probe probe_;
  int max_renewals_ = 0, renewals_ = 0;
  Eigen::VectorXd s_prev_, s_;
  Vector6 q_prev_;
  bool has_prev_ = false;
};

}  // namespace uvs::arm
