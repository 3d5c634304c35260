#pragma once
/// \file UnifiedCamera.h
/// The unified central projection model (Geyer-Daniilidis, Barreto, Mei) for
/// perspective, fisheye and catadioptric cameras, as used by Shen, Chesi and
/// Hung (CCA 2010, eq. 2-8).
///
/// ## Model
/// A point X = (X, Y, Z) in the camera (mirror) frame, rho = |X|, is mapped to
/// normalised unified coordinates
/// \f[ \bar m = \left(\frac{X}{Z + \xi\rho}, \frac{Y}{Z + \xi\rho}\right) \f]
/// and to pixels p = (px x̄ + u0, py ȳ + v0). The optical axis is +Z; u grows
/// to the right (+X) and v downwards (+Y), as in ViSP.
///
/// - xi = 0: pinhole (perspective) camera;
/// - 0 < xi < 1: hyperbolic mirror; xi = 1: parabolic mirror or fisheye-like;
/// - xi > 1: wide fisheye (the unified model then folds beyond a cone).
///
/// ## Valid domains (all strict)
/// - projectable: rho > 0 and Z > -c rho with c = xi for xi <= 1 and
///   c = 1/xi for xi > 1 (beyond that cone the map is not injective);
/// - liftable: 1 + (1 - xi^2) r^2 > 0, r^2 = x̄^2 + ȳ^2 (every point when
///   xi <= 1, the open disc r^2 < 1/(xi^2 - 1) when xi > 1); a liftable
///   point lifts to a projectable direction and projects back to itself;
/// - re-projectable onto the virtual plane Z = 1: lifted direction with Z > 0.
///
/// Functions that can leave their domain return `bool` (or `std::optional`)
/// and leave their outputs untouched when they fail: never a silent NaN.
///
/// ## Usage
/// \code
///   const uvs::camera::UnifiedCamera cam(400, 400, 400, 300, /*xi=*/1.0, 800, 600);  // fx fy cx cy xi w h
///   Eigen::Vector2d p;
///   Eigen::Matrix<double, 2, 3> J;
///   if (cam.project(Eigen::Vector3d(0.1, 0.2, -0.05), p, &J)) { /* p in pixels */ }
/// \endcode
///
/// The scalar kernels in namespace uvs::camera::unified are templates, so that
/// ceres::Jet can instantiate them (autodiff cross-checks, bundle adjustment).

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uvs/camera/CentralCamera.h"

class vpCameraParameters;

namespace uvs::camera {

namespace unified {

/// Half-aperture coefficient c of the projectable cone Z > -c rho.
template <typename T>
inline T coneCoefficient(const T& xi) {
  return xi <= T(1) ? xi : T(1) / xi;
}

/// True iff X is in the projectable domain of the unified model with xi.
template <typename T>
inline bool isProjectable(const T& xi, const Eigen::Matrix<T, 3, 1>& X) {
  using std::sqrt;
  const T rho = sqrt(X.squaredNorm());
  return rho > T(0) && X.z() > -coneCoefficient(xi) * rho;
}

/// Projection to normalised unified coordinates, eq. (2).
/// \param xi the mirror parameter (>= 0)
/// \param X the point in the camera (mirror) frame
/// \param m receives m̄ = (X, Y) / (Z + xi rho)
/// \param d_m_d_X optional 2x3 Jacobian of m̄ w.r.t. X:
///   1/(rho D^2) [[rho Z + xi(Y^2+Z^2), -xi X Y, -X(rho + xi Z)],
///                [-xi X Y, rho Z + xi(X^2+Z^2), -Y(rho + xi Z)]], D = Z + xi rho.
/// \return false (outputs untouched) outside the projectable domain.
template <typename T>
inline bool project(const T& xi, const Eigen::Matrix<T, 3, 1>& X, Eigen::Matrix<T, 2, 1>& m,
                    Eigen::Matrix<T, 2, 3>* d_m_d_X = nullptr) {
  using std::sqrt;
  const T rho = sqrt(X.squaredNorm());
  if (!(rho > T(0)) || !(X.z() > -coneCoefficient(xi) * rho)) return false;
  const T D = X.z() + xi * rho;
  // Divisions (not a reciprocal) so that xi = 0 gives exactly X/Z, Y/Z.
  m << X.x() / D, X.y() / D;
  if (d_m_d_X) {
    const T k = T(1) / (D * D * rho);
    const T xx = X.x() * X.x(), yy = X.y() * X.y(), zz = X.z() * X.z();
    const T c = rho + xi * X.z();
    (*d_m_d_X) << k * (rho * X.z() + xi * (yy + zz)), -k * xi * X.x() * X.y(), -k * X.x() * c,
        -k * xi * X.x() * X.y(), k * (rho * X.z() + xi * (xx + zz)), -k * X.y() * c;
  }
  return true;
}

/// gamma = sqrt(1 + (1 - xi^2) r^2) if the normalised point is liftable.
template <typename T>
inline bool liftGamma(const T& xi, const T& r2, T& gamma) {
  using std::sqrt;
  const T disc = T(1) + (T(1) - xi * xi) * r2;
  if (!(disc > T(0))) return false;
  gamma = sqrt(disc);
  return true;
}

/// Lifting of a normalised unified point to the unit sphere (the inverse of
/// project up to the range): eta = (xi + gamma)/(1 + r^2),
/// X_s = (eta x̄, eta ȳ, eta - xi).
template <typename T>
inline bool lift(const T& xi, const Eigen::Matrix<T, 2, 1>& m, Eigen::Matrix<T, 3, 1>& Xs) {
  const T r2 = m.squaredNorm();
  T gamma;
  if (!liftGamma(xi, r2, gamma)) return false;
  const T eta = (xi + gamma) / (T(1) + r2);
  Xs << eta * m.x(), eta * m.y(), eta - xi;
  return true;
}

/// Re-projection onto the virtual plane Z = 1 (seed eq. 6-8 in closed form):
/// m = kappa m̄ with kappa = (xi + gamma)/(gamma - xi r^2), the admissible
/// root of (8). Valid iff gamma > xi r^2, i.e. the point is in front (Z > 0).
/// Covers the optical axis (m̄ = 0 gives m = 0) without a case split.
template <typename T>
inline bool toVirtualPlane(const T& xi, const Eigen::Matrix<T, 2, 1>& mbar, Eigen::Matrix<T, 2, 1>& m) {
  const T r2 = mbar.squaredNorm();
  T gamma;
  if (!liftGamma(xi, r2, gamma)) return false;
  const T den = gamma - xi * r2;
  if (!(den > T(0))) return false;
  m = mbar * ((xi + gamma) / den);
  return true;
}

/// Inverse of toVirtualPlane: m̄ = m / (1 + xi sqrt(1 + |m|^2)); defined for
/// every m (the point (m, 1) is in front and projectable for any xi >= 0).
template <typename T>
inline Eigen::Matrix<T, 2, 1> fromVirtualPlane(const T& xi, const Eigen::Matrix<T, 2, 1>& m) {
  using std::sqrt;
  return m / (T(1) + xi * sqrt(T(1) + m.squaredNorm()));
}

}  // namespace unified

/// A camera obeying the unified model: the pinhole part (fx, fy, cx, cy: ViSP's px, py, u0, v0), xi >= 0,
/// and the image size (width x height pixels; the image is the rectangle
/// [0, width] x [0, height] in continuous pixel coordinates).
///
/// Immutable and cheap to copy. Constructors validate every parameter and
/// throw std::invalid_argument naming it (non-finite values, fx or fy <= 0,
/// xi < 0, width or height <= 0).
class UnifiedCamera final : public CentralCamera {
 public:
  UnifiedCamera(double fx, double fy, double cx, double cy, double xi, int width, int height);
  /// From the parameter vector (fx fy cx cy xi, parameters()).
  UnifiedCamera(const Eigen::VectorXd& parameters, int width, int height);

  /// From ViSP intrinsics (perspective projection without distortion; the
  /// distortion coefficients, if any, are ignored) plus xi and the image size.
  static UnifiedCamera fromVisp(const vpCameraParameters& cam, double xi, int width, int height);
  /// ViSP intrinsics with px, py, u0, v0 = fx, fy, cx, cy (xi is not representable).
  vpCameraParameters toVisp() const;

  double xi() const { return xi_; }

  // --- the CentralCamera interface (model name `unified`; parameters fx fy cx cy xi) ----------------------
  std::string model() const override { return "unified"; }
  std::vector<std::string> parameterNames() const override { return {"fx", "fy", "cx", "cy", "xi"}; }
  Eigen::VectorXd parameters() const override;
  std::unique_ptr<CentralCamera> clone() const override { return std::make_unique<UnifiedCamera>(*this); }
  std::unique_ptr<CentralCamera> withIntrinsics(const Intrinsics& k) const override;
  /// acos(−c), c the cone coefficient of the projectable domain.
  double maxIncidence() const override;
  /// The same intrinsics and image with another xi (e.g. 0 for the perspective baseline).
  UnifiedCamera withXi(double xi) const { return {fx_, fy_, cx_, cy_, xi, width(), height()}; }

  // --- projection ---------------------------------------------------------
  bool isProjectable(const Vector3& c_X) const { return unified::isProjectable(xi_, c_X); }
  /// Point in the camera frame to normalised unified coordinates m̄, with
  /// optional Jacobian d m̄ / d c_X (2x3). False outside the projectable domain.
  bool projectNormalized(const Vector3& c_X, Vector2& m, Matrix23* d_m_d_X = nullptr) const {
    return unified::project(xi_, c_X, m, d_m_d_X);
  }
  /// Point in the camera frame to pixels, with optional Jacobian d p / d c_X.
  bool project(const Vector3& c_X, Vector2& p, Matrix23* d_p_d_X = nullptr) const override;

  // --- lifting (unprojection) ---------------------------------------------
  bool isLiftableNormalized(const Vector2& m) const;
  /// Normalised unified point to the unit sphere. False outside the liftable domain.
  bool liftNormalized(const Vector2& m, Vector3& Xs) const { return unified::lift(xi_, m, Xs); }

  // --- virtual plane (seed eq. 4-8) ---------------------------------------
  /// Normalised unified point to the virtual-plane point (X/Z, Y/Z).
  /// False if not liftable or not in front (Z <= 0).
  bool normalizedToVirtualPlane(const Vector2& mbar, Vector2& m) const {
    return unified::toVirtualPlane(xi_, mbar, m);
  }
  Vector2 virtualPlaneToNormalized(const Vector2& m) const { return unified::fromVirtualPlane(xi_, m); }
  /// The interface's virtual plane in closed form: normalizedToVirtualPlane(pixelToNormalized(p)).
  bool toVirtualPlane(const Vector2& p, Vector2& m) const override {
    return normalizedToVirtualPlane(pixelToNormalized(p), m);
  }
  /// Unified pixel p̄ to the perspective pixel p = K m on the virtual plane.
  bool pixelToVirtualPixel(const Vector2& p_bar, Vector2& p) const;
  /// Perspective pixel on the virtual plane back to the unified pixel.
  Vector2 virtualPixelToPixel(const Vector2& p) const;

  // --- interaction matrix -------------------------------------------------
  /// Interaction matrix L (2x6) of the normalised unified point m̄ = (x̄, ȳ) of
  /// a static point at range rho > 0, for the camera twist (v, w) expressed
  /// in the camera frame (ViSP's convention, dX/dt = -v - w x X):
  /// d m̄/dt = L (v, w). L = (d m̄/dX) [-I, [X]x] in closed form:
  ///   L_v = [[-(1 + x̄²(1 - xi(γ+xi)) + ȳ²)/(rho(γ+xi)), xi x̄ȳ/rho, x̄γ/rho],
  ///          [xi x̄ȳ/rho, -(1 + ȳ²(1 - xi(γ+xi)) + x̄²)/(rho(γ+xi)), ȳγ/rho]],
  ///   L_w = [[x̄ȳ, -((1 + x̄²)γ - xi ȳ²)/(γ+xi), ȳ],
  ///          [((1 + ȳ²)γ - xi x̄²)/(γ+xi), -x̄ȳ, -x̄]],
  /// with γ = sqrt(1 + (1 - xi²) r²). For xi = 0 it is ViSP's vpFeaturePoint
  /// matrix with Z = rho/γ. Needs the range rho, not the depth.
  /// \return false (L untouched) if m̄ is not liftable or rho <= 0.
  bool interactionMatrix(const Vector2& mbar, double rho, Matrix26& L) const override;
  /// The interface's image scale in closed form: f̄ / (Z + xi |X|) (the tangential magnification), its
  /// gradient −f̄ (e_z + xi X/|X|)ᵀ / (Z + xi |X|)²; 0 (and a zero gradient) when Z + xi |X| <= 0.
  double imageScale(const Vector3& X, Eigen::RowVector3d* d_scale_d_X = nullptr) const override;

  // --- visibility helpers -------------------------------------------------
  /// Signed distance (pixels) of p to a circular dead zone (e.g. the mirror's
  /// central blind spot, seed eq. 21): |p - centre| - radius, positive outside.
  static double deadZoneMargin(const Vector2& p, const Vector2& centre, double radius) {
    return (p - centre).norm() - radius;
  }
  static bool isOutsideDeadZone(const Vector2& p, const Vector2& centre, double radius) {
    return deadZoneMargin(p, centre, radius) > 0.0;
  }
  /// True iff the point (camera frame) is in front of the virtual plane, Z > 0.
  static bool isInFront(const Vector3& c_X) { return c_X.z() > 0.0; }

  // --- batch forms (column per point; outputs resized if needed) ---------
  /// Projects every column of c_X; valid(i) tells whether column i is
  /// projectable (its pixel column is left untouched when not). Returns the
  /// number of valid points.
  int projectBatch(const Eigen::Ref<const Eigen::Matrix3Xd>& c_X, Eigen::Matrix2Xd& pixels,
                   Eigen::Array<bool, 1, Eigen::Dynamic>& valid) const;
  /// Lifts every pixel column to the unit sphere; same validity convention.
  int liftBatch(const Eigen::Ref<const Eigen::Matrix2Xd>& pixels, Eigen::Matrix3Xd& Xs,
                Eigen::Array<bool, 1, Eigen::Dynamic>& valid) const;

 private:
  bool liftBearing(const Vector2& p, Vector3& s) const override { return liftNormalized(pixelToNormalized(p), s); }
  bool liftChecksItself() const override { return true; }
  double xi_;
};

}  // namespace uvs::camera
