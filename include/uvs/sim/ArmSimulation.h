#pragma once
/// \file ArmSimulation.h
/// Ground truth for the projective-kinematics experiments (never visible to
/// the estimator): a six-axis arm given by a standard Denavit-Hartenberg
/// table, a plate of markers on its end effector, and a rigid stereo rig of
/// two perspective cameras with different intrinsics (eye-to-hand).

#include <Eigen/Core>

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "uvs/arm/ArmInterfaces.h"
#include "uvs/camera/PinholeCamera.h"
#include "uvs/projective/Calibration.h"
#include "uvs/sim/Random.h"

namespace uvs::sim {

/// Standard DH: T_i = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i); wMb places the base.
struct DhArm {
  std::array<double, 6> a{}, d{}, alpha{}, theta_offset{};
  Eigen::Matrix4d wMb = Eigen::Matrix4d::Identity();
  /// PUMA 560 (docs/notes.md §4), metres.
  static DhArm puma560();
  /// World pose of the end-effector frame at q.
  Eigen::Matrix4d forward(const Eigen::Matrix<double, 6, 1>& q) const;
  /// Joint twists at q = 0 in the world frame, T̂_i = [[ [w]x, -[w]x c ], [0, 0]]
  /// (the sign of docs/notes.md §4, not the seed's eq. 6), with w, c the z axis and
  /// origin of DH frame i-1, so that forward(q) = prod exp(q_i T̂_i) forward(0).
  std::vector<Eigen::Matrix4d> twistsAtZero() const { return twistsAt(Eigen::Matrix<double, 6, 1>::Zero()); }
  /// The same at configuration q (the axes moved by the joints before them).
  std::vector<Eigen::Matrix4d> twistsAt(const Eigen::Matrix<double, 6, 1>& q) const;
};

using arm::ArmForward;
using arm::JointLimits;

/// The six-axis arms the simulation knows: the PUMA 560 (DhArm::puma560) and ViSP's Viper 850 (vpViper850's
/// kinematics, fMe).
enum class ArmKind { puma560, viper850 };
const char* toString(ArmKind kind);  ///< "puma560", "viper850"

/// The arm's forward kinematics.
ArmForward armOf(ArmKind kind);

/// The same arm with relative errors on its link lengths, as a classical controller would believe it:
/// puma560 scales (a2, a3, d3, d4) by 1 + errors[0..3] (errors[4], [5] unused), viper850 scales
/// (a1, d1, a2, a3, d4, d6) by 1 + errors[0..5].
ArmForward armWithLengthErrors(ArmKind kind, const std::array<double, 6>& errors);

/// Mechanical joint ranges (rad): puma560 as in Corke's Robotics Toolbox (mdl_puma560), viper850 from
/// vpViper850.
JointLimits jointLimitsOf(ArmKind kind);

/// Two cameras 1.6 m in front of the PUMA's workspace, 0.5 m apart, converging on `target`, different
/// intrinsics.
camera::StereoRig rigLookingAt(const Eigen::Vector3d& target);
/// rigLookingAt the flange of `arm` at q = 0: the rig of every arm experiment.
camera::StereoRig rigFacingFlange(const ArmForward& arm);

/// Four coplanar markers, 10 cm apart, on a plate 8 cm beyond the flange along its z axis and tilted
/// 45 deg about its x axis.
std::vector<Eigen::Vector3d> plateMarkers();

/// Trial motions as in the paper's Fig. 2: joint j moves alone through `positions`
/// equally spaced angles `step` apart, from base_q with the joints before j at 0.
/// Marker pixels get Gaussian noise of standard deviation sigma_px.
struct TrialSpec {
  Eigen::Matrix<double, 6, 1> base_q = (Eigen::Matrix<double, 6, 1>() << 0.0, -0.4, 0.6, 0.3, 0.5, 0.4).finished();
  int positions = 8;
  double step = 0.15;  ///< rad
  double sigma_px = 0.1;
  /// Multi-joint configurations besides the sweeps: each joint uniform in ±configuration_range (rad)
  /// about 0, drawn until every marker is in view of both cameras (CalibrationData::configurations).
  int configurations = 24;
  double configuration_range = 30.0 * EIGEN_PI / 180;
};
/// Trial motions that keep the markers of plateMarkers() (PUMA) or of the Viper example in view of
/// rigLookingAt(the flange at q = 0): the PUMA's base_q above, the Viper's sweeps centred on
/// q = 0 (-30 deg, 10 deg steps; joint 3 starts at -25 deg, inside its -29 deg limit).
/// \throws std::invalid_argument for another arm.
TrialSpec defaultTrials(ArmKind arm);
projective::CalibrationData simulateTrials(const ArmForward& arm, const camera::StereoRig& rig,
                                           const std::vector<Eigen::Vector3d>& markers, const TrialSpec& spec, Random& rng);
/// Noise-free pixels of every marker in both cameras (2 x m each). A marker behind a camera has NaN pixels
/// there; in_front says whether every marker is in front of both cameras.
struct StereoPixels {
  Eigen::Matrix2Xd left, right;
  bool in_front = true;
};
/// With the flange at the world pose wMf.
StereoPixels markerPixelsAtPose(const Eigen::Matrix4d& wMf, const camera::StereoRig& rig,
                                const std::vector<Eigen::Vector3d>& markers);
/// At the joint configuration q.
StereoPixels markerPixels(const ArmForward& arm, const camera::StereoRig& rig, const std::vector<Eigen::Vector3d>& markers,
                          const Eigen::Matrix<double, 6, 1>& q);
inline ArmForward forwardOf(const DhArm& arm) {
  return [arm](const Eigen::Matrix<double, 6, 1>& q) { return arm.forward(q); };
}

}  // namespace uvs::sim
