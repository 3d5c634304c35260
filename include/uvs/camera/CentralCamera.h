#pragma once
/// \file CentralCamera.h
/// One interface for central cameras (every ray through one centre), and the fisheye models users calibrate
/// today beside the unified one: Kannala-Brandt, Double Sphere, Enhanced Unified.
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
/// The models (parameters in the order of `parameters()`):
/// - `unified-radtan`: Mei's model (UnifiedCamera with DistortedCamera's radial-tangential distortion and
///   skew): fx fy cx cy xi k1 k2 p1 p2 skew. xi = 0 is the pinhole camera with radtan distortion.
/// - `kannala-brandt`: θ = atan2(|(x, y)|, z), θ_d = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸),
///   p = (fx θ_d x/r + cx, fy θ_d y/r + cy): fx fy cx cy k1 k2 k3 k4 (OpenCV's cv::fisheye without skew,
///   kalibr's `pinhole` + `equidistant`, CamOdoCal's KANNALA_BRANDT). Domain: θ up to the first θ where
///   θ_d stops increasing (at most π).
/// - `double-sphere` (Usenko, Demmel, Cremers, 3DV 2018): d1 = |X|, d2 = |(x, y, ξ d1 + z)|,
///   p = (fx x, fy y) / (α d2 + (1 − α)(ξ d1 + z)) + (cx, cy): fx fy cx cy xi alpha.
/// - `eucm` (Khomutenko, Garcia, Martinet, RA-L 2016): ρ = sqrt(β (x² + y²) + z²),
///   p = (fx x, fy y) / (α ρ + (1 − α) z) + (cx, cy): fx fy cx cy alpha beta.

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "uvs/camera/DistortedCamera.h"

namespace uvs::camera {

class CentralCamera {
 public:
  using Vector2 = Eigen::Vector2d;
  using Vector3 = Eigen::Vector3d;
  using Matrix23 = Eigen::Matrix<double, 2, 3>;
  using Matrix32 = Eigen::Matrix<double, 3, 2>;

  virtual ~CentralCamera() = default;
  /// The model's name, as above.
  virtual std::string model() const = 0;
  virtual std::vector<std::string> parameterNames() const = 0;
  virtual Eigen::VectorXd parameters() const = 0;
  int width() const { return width_; }
  int height() const { return height_; }

  /// Camera-frame point to pixel, with the optional d p / d X. False outside the projectable domain.
  virtual bool project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X = nullptr) const = 0;
  /// Pixel to unit bearing, with the optional d s / d p. False outside the liftable domain.
  bool lift(const Vector2& p, Vector3& s, Matrix32* d_s_d_p = nullptr) const;
  /// The largest angle from the optical axis the model projects (rad, in (0, π]).
  virtual double maxIncidence() const = 0;
  /// The same camera, copied.
  virtual std::unique_ptr<CentralCamera> clone() const = 0;

  /// The field of view the image shows: the largest incidence of a pixel of the image's border that lifts
  /// (rad; sampled along the border every pixel), and the fraction of border pixels that lift.
  struct FieldOfView {
    double max_incidence = 0;    ///< rad
    double border_lifted = 0;    ///< fraction in [0, 1]
  };
  FieldOfView fieldOfView() const;

 protected:
  CentralCamera(int width, int height);
  /// The bearing alone (the lift without its Jacobian).
  virtual bool liftBearing(const Vector2& p, Vector3& s) const = 0;
  /// True when liftBearing itself guarantees that its bearing projects back onto the pixel (an iterative
  /// inversion that checks its residual); else lift checks it by projecting.
  virtual bool liftChecksItself() const { return false; }

 private:
  int width_, height_;
};

/// Mei's unified model with radtan distortion (a DistortedCamera behind the interface).
class UnifiedRadTanCamera final : public CentralCamera {
 public:
  explicit UnifiedRadTanCamera(const DistortedCamera& camera);
  std::string model() const override { return "unified-radtan"; }
  std::vector<std::string> parameterNames() const override;
  Eigen::VectorXd parameters() const override;
  bool project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X = nullptr) const override;
  double maxIncidence() const override;
  std::unique_ptr<CentralCamera> clone() const override { return std::make_unique<UnifiedRadTanCamera>(*this); }
  const DistortedCamera& distorted() const { return camera_; }

 private:
  bool liftBearing(const Vector2& p, Vector3& s) const override;
  bool liftChecksItself() const override { return true; }
  DistortedCamera camera_;
};

/// Kannala-Brandt with four coefficients (the equidistant fisheye model).
class KannalaBrandtCamera final : public CentralCamera {
 public:
  /// \throws std::invalid_argument for a non-positive focal length, non-finite values or image size < 1.
  KannalaBrandtCamera(double fx, double fy, double cx, double cy, const Eigen::Vector4d& k, int width, int height);
  std::string model() const override { return "kannala-brandt"; }
  std::vector<std::string> parameterNames() const override;
  Eigen::VectorXd parameters() const override;
  bool project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X = nullptr) const override;
  double maxIncidence() const override { return theta_max_; }
  std::unique_ptr<CentralCamera> clone() const override { return std::make_unique<KannalaBrandtCamera>(*this); }

 private:
  bool liftBearing(const Vector2& p, Vector3& s) const override;
  bool liftChecksItself() const override { return true; }
  double fx_, fy_, cx_, cy_;
  Eigen::Vector4d k_;
  double theta_max_ = 0, theta_d_max_ = 0;
};

/// The Double Sphere model.
class DoubleSphereCamera final : public CentralCamera {
 public:
  /// \throws std::invalid_argument for a non-positive focal length, alpha outside [0, 1], xi outside
  ///   (-1, 1], non-finite values or image size < 1.
  DoubleSphereCamera(double fx, double fy, double cx, double cy, double xi, double alpha, int width, int height);
  std::string model() const override { return "double-sphere"; }
  std::vector<std::string> parameterNames() const override;
  Eigen::VectorXd parameters() const override;
  bool project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X = nullptr) const override;
  double maxIncidence() const override;
  std::unique_ptr<CentralCamera> clone() const override { return std::make_unique<DoubleSphereCamera>(*this); }

 private:
  bool liftBearing(const Vector2& p, Vector3& s) const override;
  double fx_, fy_, cx_, cy_, xi_, alpha_;
};

/// The Enhanced Unified Camera Model.
class EnhancedUnifiedCamera final : public CentralCamera {
 public:
  /// \throws std::invalid_argument for a non-positive focal length or beta, alpha outside [0, 1],
  ///   non-finite values or image size < 1.
  EnhancedUnifiedCamera(double fx, double fy, double cx, double cy, double alpha, double beta, int width, int height);
  std::string model() const override { return "eucm"; }
  std::vector<std::string> parameterNames() const override;
  Eigen::VectorXd parameters() const override;
  bool project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X = nullptr) const override;
  double maxIncidence() const override;
  std::unique_ptr<CentralCamera> clone() const override { return std::make_unique<EnhancedUnifiedCamera>(*this); }

 private:
  bool liftBearing(const Vector2& p, Vector3& s) const override;
  double fx_, fy_, cx_, cy_, alpha_, beta_;
};

}  // namespace uvs::camera
