#pragma once
/// \file KannalaBrandtCamera.h
/// The Kannala-Brandt (equidistant fisheye) model behind the camera interface of CentralCamera.h.
///
/// Frames and units: the camera frame has +Z along the optical axis, +X right, +Y down (ViSP's); pixels are
/// u right, v down. A point X projects to a pixel p; a pixel lifts to the unit bearing s of its ray
/// (s ∝ X). Every model states two domains, and every call outside one returns false with its outputs
/// untouched (no NaN): the points it projects (a cone about the optical axis, up to the model's largest
/// incidence) and the pixels it lifts.
///
/// Jacobians: `project` gives d p / d X (2 x 3) in closed form or by forward-mode automatic
/// differentiation of the model's equations (exact, not finite differences); `lift` gives d s / d p (3 x 2)
/// from it by the inverse function theorem: s stays on the sphere, so d s / d p = B (Jπ(s) B)⁻¹ with B a
/// basis of the tangent plane at s (π is constant along the ray, Jπ s = 0).
///
/// The model (parameters in the order of `parameters()`):
/// - `kannala-brandt`: θ = atan2(|(x, y)|, z), θ_d = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸),
///   p = (fx θ_d x/r + cx, fy θ_d y/r + cy): fx fy cx cy k1 k2 k3 k4 (OpenCV's cv::fisheye without skew,
///   kalibr's `pinhole` + `equidistant`, CamOdoCal's KANNALA_BRANDT). Domain: θ up to the first θ where
///   θ_d stops increasing (at most π).
///
/// Lifting solves θ_d(θ) = |m| for θ. The model's inverse θ(θ_d) is tabulated once per k (512 cells, values
/// and slopes, shared by copies and withIntrinsics). The step t1 = t0 − (θ_d(t0) − |m|) σ, σ the slopes'
/// linear interpolation (σ θ_d' = 1 − δ), leaves |δ| e + σ max|θ_d''| e² / 2 from a start e off; in a cell
/// where that bound (e the cubic Hermite interpolation's error measured at construction at 3 points of the
/// cell, times 2; δ and θ_d'' at 5 points; δ doubled) is below 1e-15 rad, one step from the interpolation;
/// elsewhere (towards a fold, where θ_d' vanishes) Newton iterated to a step below 1e-12. The ray's sin θ and
/// cos θ: in a one-step cell spanning less than 0.01 rad, from the cell's first node (sin θ_j, cos θ_j
/// tabulated) by the angle sum with the series of Δ = θ − θ_j (the first term left out below 3e-18);
/// elsewhere std::sin and std::cos. Rounding adds a few ulp (an independent check against 40-digit arithmetic,
/// 1500 pixels over TUM VI's lens, its whole 180 deg domain: each bearing component within 1.6e-15).

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "uvs/camera/CentralCamera.h"

namespace uvs::camera {

/// Kannala-Brandt with four coefficients (the equidistant fisheye model).
class KannalaBrandtCamera final : public CentralCamera {
 public:
  /// \throws std::invalid_argument for a non-positive focal length, non-finite values or image size < 1.
  KannalaBrandtCamera(double fx, double fy, double cx, double cy, const Eigen::Vector4d& k, int width, int height);
  /// From the parameter vector (in the order of parameterNames()).
  KannalaBrandtCamera(const Eigen::VectorXd& parameters, int width, int height);
  std::string model() const override { return "kannala-brandt"; }
  std::vector<std::string> parameterNames() const override;
  Eigen::VectorXd parameters() const override;
  bool project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X = nullptr) const override;
  double maxIncidence() const override { return theta_max_; }
  std::unique_ptr<CentralCamera> clone() const override { return std::make_unique<KannalaBrandtCamera>(*this); }
  std::unique_ptr<CentralCamera> withIntrinsics(const Intrinsics& k) const override;

 private:
  bool liftBearing(const Vector2& p, Vector3& s) const override;
  bool liftChecksItself() const override { return true; }
  struct InverseTable;
  Eigen::Vector4d k_;
  double theta_max_ = 0, theta_d_max_ = 0;
  double inv_fx_ = 1, inv_fy_ = 1;  // 1 / fx, 1 / fy: the lift multiplies
  std::shared_ptr<const InverseTable> inverse_;  // θ(θ_d) at the table's nodes (see the file comment)
};

}  // namespace uvs::camera
