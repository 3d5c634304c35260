#pragma once
/// \file TwoViewInternal.h (private to uvs::planning: not installed)
/// What the three sources of TwoViewPlanner.h share: TwoViewEstimation.cpp (steps 1-4), UncertaintyRegion.cpp
/// (the estimate's joint uncertainty region and its scenes) and TwoViewPlanning.cpp (step 5: plan, certify,
/// decline). The argument check, the normal and chi-square quantiles of the tests, a reconstruction's scale,
/// and the region with the scene at one of its points.

#include <Eigen/Core>

#include <stdexcept>
#include <string>

#include "uvs/planning/TwoViewPlanner.h"

namespace uvs::planning::detail {

/// \throws std::invalid_argument(what) unless ok.
inline void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

using common::normalQuantile;

/// ½χ²_k(p) at the stated confidence p = confidenceLevel(u.confidence_sigma): the cost rise of the
/// likelihood-ratio test over k dofs (UncertaintyRegion.cpp).
double chiSquareHalfQuantile(int k, const UncertaintyOptions& u);

/// Metres per unit of |d| from the scale source, for a reconstruction with |d| = 1: a known object's size over
/// the points', the robot's measured |d|, or 1 (TwoViewEstimation.cpp).
double scaleFrom(const ScaleSource& source, const Eigen::Matrix3Xd& points);

/// The angle between a and b (any lengths), in degrees (TwoViewEstimation.cpp).
double angleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

/// A point of the uncertainty region, whitened: δ = L z. The dimensions: the pose (5, the bundle adjustment's
/// tangent space), the scale (robot motion: relative, sigma e / sqrt 3), and px, py, u0, v0 (calibration).
struct Region {
  int k = 0;
  int pose_dims = 5;       // 5: the free adjustment's relative pose; 12: the model's two poses
  Eigen::MatrixXd L_pose;  // Σ_pose = L Lᵀ
  int scale_dim = -1;
  double scale_sigma = 0.0;                // relative
  int intrinsics_dim = -1;                 // first of px, py, u0, v0 (consecutive)
  Eigen::Vector4d intrinsics = Eigen::Vector4d::Zero();  // the centre: the estimate's camera's
  Eigen::Matrix4d L_intrinsics = Eigen::Matrix4d::Zero();  // Σ_K^½ (symmetric): the prior's diagonal, or the posterior's
  double radius = 0.0;                     // c: the joint chi-square radius at the stated confidence
};

/// The estimate's joint region at the stated confidence (UncertaintyRegion.cpp).
Region regionOf(const TwoViewEstimate& e, const UncertaintyOptions& u);

/// The scene at the whitened point z of region r, labelled `label`, into h; false when the data cannot be
/// fitted there (UncertaintyRegion.cpp).
bool sceneAt(const TwoViewEstimate& e, const TwoViewPlannerOptions& options, const Region& r,
             const Eigen::VectorXd& z, const std::string& label, SceneHypothesis& h);

}  // namespace uvs::planning::detail
