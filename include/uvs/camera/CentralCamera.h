#pragma once
/// \file CentralCamera.h
/// One interface for central cameras (every ray through one centre): what the controllers, the planner and
/// its certificate, the two-view estimation, the renderer and the detectors use of a camera. One header per
/// model, one name per model, the parameters always in the order fx, fy, cx, cy, then the model's own:
/// - PinholeCamera.h: `pinhole` (fx fy cx cy), the perspective camera;
/// - UnifiedCamera.h: `unified` (fx fy cx cy xi), the paper's unified model;
/// - UnifiedRadTanCamera.h: `unified-radtan` (fx fy cx cy xi k1 k2 p1 p2 skew), Mei's model;
/// - KannalaBrandtCamera.h: `kannala-brandt` (fx fy cx cy k1 k2 k3 k4);
/// - DoubleSphereCamera.h: `double-sphere` (fx fy cx cy xi alpha);
/// - EnhancedUnifiedCamera.h: `eucm` (fx fy cx cy alpha beta);
/// - OpenCvPinholeCamera.h: `opencv-pinhole` (fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4), OpenCV's
///   pinhole camera with its radial (rational), tangential and thin-prism distortion.
/// CameraFactory.h builds any of them from its name and parameter vector; CameraModels.h includes them all.
///
/// Frames and units: the camera frame has +Z along the optical axis, +X right, +Y down (ViSP's); pixels are
/// u right, v down; the image is the rectangle [0, width] x [0, height]. A point X projects to a pixel p; a
/// pixel lifts to the unit bearing s of its ray (s ∝ X). Every model states two domains, and every call
/// outside one returns false with its outputs untouched (no NaN): the points it projects (a cone about the
/// optical axis, up to the model's largest incidence) and the pixels it lifts.
///
/// Every model has a pinhole part (fx, fy, cx, cy): its **normalised coordinates** n = ((u − cx)/fx,
/// (v − cy)/fy) are the affine image of the pixels the image-based controllers servo (for the unified model,
/// the paper's m̄), and its **virtual plane** is the plane Z = 1 the points are re-projected onto (seed eq. 4-8):
/// m = (X/Z, Y/Z) of the lifted ray, defined for rays in front (Z > 0), with K m its perspective pixel.
///
/// Jacobians: `project` gives d p / d X (2 x 3) analytically; `lift` gives d s / d p (3 x 2) from it by the
/// inverse function theorem: s stays on the sphere, so d s / d p = B (Jπ(s) B)⁻¹ with B a basis of the tangent
/// plane at s (π is constant along the ray, Jπ s = 0). `interactionMatrix` is the motion of n under the camera
/// twist (v, ω) in the camera frame, ViSP's convention: dX/dt = −v − ω × X.

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace uvs::camera {

class UnifiedCamera;

class CentralCamera {
 public:
  using Vector2 = Eigen::Vector2d;
  using Vector3 = Eigen::Vector3d;
  using Matrix23 = Eigen::Matrix<double, 2, 3>;
  using Matrix32 = Eigen::Matrix<double, 3, 2>;
  using Matrix26 = Eigen::Matrix<double, 2, 6>;

  /// The pinhole part of a model.
  struct Intrinsics {
    double fx, fy, cx, cy;
  };

  virtual ~CentralCamera() = default;
  /// The model's name: `pinhole`, `unified`, `unified-radtan`, `kannala-brandt`, `double-sphere`, `eucm`,
  /// `opencv-pinhole`.
  virtual std::string model() const = 0;
  virtual std::vector<std::string> parameterNames() const = 0;
  virtual Eigen::VectorXd parameters() const = 0;
  /// The same camera, copied.
  virtual std::unique_ptr<CentralCamera> clone() const = 0;
  /// The same model with another pinhole part (an estimate of a camera's intrinsics, a calibration's
  /// uncertainty). \throws std::invalid_argument for a non-positive or non-finite focal length.
  virtual std::unique_ptr<CentralCamera> withIntrinsics(const Intrinsics& k) const = 0;

  int width() const { return width_; }
  int height() const { return height_; }
  Intrinsics intrinsics() const { return {fx_, fy_, cx_, cy_}; }
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  /// K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]: the pinhole part (the virtual plane's camera).
  Eigen::Matrix3d K() const;

  /// Camera-frame point to pixel, with the optional d p / d X. False outside the projectable domain.
  virtual bool project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X = nullptr) const = 0;
  /// Pixel to unit bearing, with the optional d s / d p. False outside the liftable domain.
  bool lift(const Vector2& p, Vector3& s, Matrix32* d_s_d_p = nullptr) const;
  /// The largest angle from the optical axis the model projects (rad, in (0, π]).
  virtual double maxIncidence() const = 0;

  // --- pixels <-> normalised coordinates (affine, always valid) ------------------------------------------
  Vector2 pixelToNormalized(const Vector2& p) const { return {(p.x() - cx_) / fx_, (p.y() - cy_) / fy_}; }
  Vector2 normalizedToPixel(const Vector2& n) const { return {fx_ * n.x() + cx_, fy_ * n.y() + cy_}; }

  /// d p / d (fx, fy, cx, cy) at the pixel p of a fixed ray (the model's own normalised point held): how a
  /// projection moves with the pinhole part, [[m_x, 0, 1, 0], [0, m_y, 0, 1]] with m the pixel's normalised
  /// coordinates before the pinhole part (the model with skew removes it). What self-calibration
  /// (geometry/TwoViewCalibration.h) differentiates.
  virtual Eigen::Matrix<double, 2, 4> intrinsicsJacobian(const Vector2& p) const;

  /// Pixel to the virtual-plane point m = (X/Z, Y/Z) of its ray. False if the pixel does not lift or its
  /// ray is not in front (Z <= 0).
  virtual bool toVirtualPlane(const Vector2& p, Vector2& m) const;

  /// Interaction matrix L (2 x 6) of the normalised coordinates n of a static point at range rho > 0 on the
  /// ray of n, for the camera twist (v, ω) in the camera frame: dn/dt = L (v, ω),
  /// L = K₂⁻¹ (d p / d X) [−I, [X]×] with X = rho s(n), K₂ = diag(fx, fy). Needs the range, not the depth.
  /// \return false (L untouched) if n does not lift, rho <= 0 or X does not project.
  virtual bool interactionMatrix(const Vector2& n, double rho, Matrix26& L) const;

  /// Pixels per metre of a small disc at X facing the centre, along the image's tangential direction:
  /// f̄ |K₂⁻¹ (d p / d X) t| with f̄ = (fx + fy)/2 and t the unit vector normal to X and to the optical axis
  /// (the image radius of a feature of radius r is r imageScale(X)). 0 outside the projectable domain.
  /// \param X the point in the camera frame
  /// \param d_scale_d_X optional gradient (1 x 3): central differences of the same expression by default
  ///   (the models override it in closed form where they have one).
  virtual double imageScale(const Vector3& X, Eigen::RowVector3d* d_scale_d_X = nullptr) const;

  // --- the image rectangle ------------------------------------------------------------------------------
  /// Signed distance (pixels) of p to the border of the image rectangle, positive inside:
  /// min(u, width − u, v, height − v).
  double imageMargin(const Vector2& p) const;
  /// True iff p lies inside the image rectangle shrunk by margin pixels.
  bool isInsideImage(const Vector2& p, double margin = 0.0) const { return imageMargin(p) >= margin; }
  /// True iff X projects to a pixel inside the image shrunk by margin.
  bool isVisible(const Vector3& X, double margin = 0.0) const;

  /// The field of view the image shows: the largest incidence of a pixel of the image's border that lifts
  /// (rad; sampled along the border every pixel), and the fraction of border pixels that lift.
  struct FieldOfView {
    double max_incidence = 0;    ///< rad
    double border_lifted = 0;    ///< fraction in [0, 1]
  };
  FieldOfView fieldOfView() const;

 protected:
  /// Stores the pinhole part and the image size; the models validate them (checkIntrinsics, checkImage)
  /// with their own messages.
  CentralCamera(double fx, double fy, double cx, double cy, int width, int height)
      : fx_(fx), fy_(fy), cx_(cx), cy_(cy), width_(width), height_(height) {}
  CentralCamera(const CentralCamera&) = default;
  CentralCamera& operator=(const CentralCamera&) = default;
  /// \throws std::invalid_argument "<who>: ..." for a non-finite or non-positive focal length, a non-finite
  ///   principal point, or an image smaller than 1 x 1.
  static void checkIntrinsics(const char* who, double fx, double fy, double cx, double cy);
  static void checkImage(const char* who, int width, int height);
  /// p itself, once it holds n parameters. \throws std::invalid_argument "<who>: ..." otherwise.
  static const Eigen::VectorXd& requireParameters(const char* who, const Eigen::VectorXd& p, Eigen::Index n);
  /// The bearing alone (the lift without its Jacobian).
  virtual bool liftBearing(const Vector2& p, Vector3& s) const = 0;
  /// True when liftBearing itself guarantees that its bearing projects back onto the pixel (an iterative
  /// inversion that checks its residual, or an exact inverse); else lift checks it by projecting.
  virtual bool liftChecksItself() const { return false; }

  double fx_, fy_, cx_, cy_;

 private:
  int width_, height_;
};

/// A central camera held by value: a shared, immutable model (copies share it). What the planning problem,
/// the controllers and the scenarios keep, so that any model can stand where the unified one stood.
class AnyCamera {
 public:
  /// A copy of `camera` (implicit: any model converts).
  AnyCamera(const CentralCamera& camera);  // NOLINT(google-explicit-constructor)
  explicit AnyCamera(std::shared_ptr<const CentralCamera> camera);
  const CentralCamera& operator*() const { return *camera_; }
  const CentralCamera* operator->() const { return camera_.get(); }
  operator const CentralCamera&() const { return *camera_; }  // NOLINT(google-explicit-constructor)
  /// The model as the paper's unified camera, or null when it is another model.
  const UnifiedCamera* unified() const;

 private:
  std::shared_ptr<const CentralCamera> camera_;
};

}  // namespace uvs::camera
