#pragma once
/// \file EnhancedUnifiedCamera.h
/// The Enhanced Unified Camera Model behind the camera interface of CentralCamera.h.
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
/// - `eucm` (Khomutenko, Garcia, Martinet, RA-L 2016): ρ = sqrt(β (x² + y²) + z²),
///   p = (fx x, fy y) / (α ρ + (1 − α) z) + (cx, cy): fx fy cx cy alpha beta.


#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "uvs/camera/CentralCamera.h"

namespace uvs::camera {

/// The Enhanced Unified Camera Model.
class EnhancedUnifiedCamera final : public CentralCamera {
 public:
  /// \throws std::invalid_argument for a non-positive focal length or beta, alpha outside [0, 1],
  ///   non-finite values or image size < 1.
  EnhancedUnifiedCamera(double fx, double fy, double cx, double cy, double alpha, double beta, int width, int height);
  /// From the parameter vector (in the order of parameterNames()).
  EnhancedUnifiedCamera(const Eigen::VectorXd& parameters, int width, int height);
  std::string model() const override { return "eucm"; }
  std::vector<std::string> parameterNames() const override;
  Eigen::VectorXd parameters() const override;
  bool project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X = nullptr) const override;
  double maxIncidence() const override;
  std::unique_ptr<CentralCamera> clone() const override { return std::make_unique<EnhancedUnifiedCamera>(*this); }
  std::unique_ptr<CentralCamera> withIntrinsics(const Intrinsics& k) const override;

 private:
  bool liftBearing(const Vector2& p, Vector3& s) const override;
  double alpha_, beta_;
};

}  // namespace uvs::camera
