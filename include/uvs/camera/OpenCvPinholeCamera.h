#pragma once
/// \file OpenCvPinholeCamera.h
/// OpenCV's pinhole camera with its whole distortion model (cv::projectPoints, cv::calibrateCamera with or
/// without CALIB_RATIONAL_MODEL and CALIB_THIN_PRISM_MODEL; ROS's `plumb_bob` and `rational_polynomial`)
/// behind the camera interface of CentralCamera.h: model `opencv-pinhole`, parameters
/// fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4 (OpenCV's coefficient order after the pinhole part; a
/// shorter OpenCV vector is this one with the rest zero).
///
/// Frames and units: the camera frame has +Z along the optical axis, +X right, +Y down (ViSP's, OpenCV's);
/// pixels are u right, v down.
///
/// ## Model
/// - x = X/Z, y = Y/Z, t = r² = x² + y²;
/// - radial R(t) = N(t) / D(t), N = 1 + k1 t + k2 t² + k3 t³, D = 1 + k4 t + k5 t² + k6 t³;
/// - x_d = x R + 2 p1 x y + p2 (t + 2x²) + s1 t + s2 t², y_d = y R + p1 (t + 2y²) + 2 p2 x y + s3 t + s4 t²;
/// - u = fx x_d + cx, v = fy y_d + cy.
///
/// ## Domains (outside them every call returns false, outputs untouched, never NaN)
/// - Projected: points in front (Z > 0) whose radius r is at most r_max, the first radius where the radial
///   map r ↦ r R(r²) stops increasing, or where N or D reaches 0 (the polynomial's fold, beyond which two
///   rays share a pixel); and, point by point, where the distortion's 2 x 2 Jacobian has a positive
///   determinant (the tangential and prism terms' fold; r_max does not include it, so beyond such a fold a
///   region where the determinant is positive again is not excluded: with a calibration's tangential terms,
///   of order 1e-3, the fold lies near r = 1/(3 |p|), about 89.7 deg off the axis). `maxIncidence()` is
///   atan(r_max) (π/2, open, when the radial map increases for every incidence below π/2).
/// - Lifted: the pixels whose undistortion by Newton's method (analytic 2 x 2 Jacobian, step halving; from
///   the distorted point, else from the radial map's inverse) reaches a residual below 1e-12 inside that
///   domain; anything else is refused, not extrapolated.
///
/// Jacobian d p / d X in closed form: diag(fx, fy) J_d [[1/Z, 0, −x/Z], [0, 1/Z, −y/Z]], with J_d the
/// distortion's Jacobian written out (tests: against finite differences and cv::projectPoints).

#include <Eigen/Core>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "uvs/camera/CentralCamera.h"

namespace uvs::camera {

/// OpenCV's distortion coefficients in its order: k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4.
struct OpenCvDistortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0, k4 = 0, k5 = 0, k6 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  /// From OpenCV's vector of 4, 5, 8 or 12 coefficients (14: the tilt τx, τy must be 0).
  /// \throws std::invalid_argument for another length, a non-zero tilt or a non-finite value.
  static OpenCvDistortion fromVector(const std::vector<double>& c);
  std::array<double, 12> asArray() const { return {k1, k2, p1, p2, k3, k4, k5, k6, s1, s2, s3, s4}; }
  /// Normalised undistorted m = (x, y) to distorted m_d, with the optional d m_d / d m.
  Eigen::Vector2d apply(const Eigen::Vector2d& m, Eigen::Matrix2d* d_md_d_m = nullptr) const;
  /// N(t)/D(t)'s numerator and denominator and d(r R)/dr's sign-carrying part at t = r²:
  /// N D + 2 t (N' D − N D'). The radial map increases at r iff it is positive (with D > 0).
  void radialTerms(double t, double& N, double& D, double& slope) const;
};

class OpenCvPinholeCamera final : public CentralCamera {
 public:
  /// \throws std::invalid_argument for a non-positive focal length, non-finite values, an image below 1 x 1,
  ///   or a distortion that folds at the optical axis.
  OpenCvPinholeCamera(double fx, double fy, double cx, double cy, const OpenCvDistortion& d, int width, int height);
  /// From the parameter vector (fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4).
  OpenCvPinholeCamera(const Eigen::VectorXd& parameters, int width, int height);
  std::string model() const override { return "opencv-pinhole"; }
  std::vector<std::string> parameterNames() const override;
  Eigen::VectorXd parameters() const override;
  std::unique_ptr<CentralCamera> clone() const override { return std::make_unique<OpenCvPinholeCamera>(*this); }
  std::unique_ptr<CentralCamera> withIntrinsics(const Intrinsics& k) const override;
  bool project(const Vector3& X, Vector2& p, Matrix23* d_p_d_X = nullptr) const override;
  double maxIncidence() const override { return theta_max_; }
  const OpenCvDistortion& distortion() const { return d_; }
  /// The largest undistorted normalised radius projected (r_max above; infinity when unbounded).
  double maxRadius() const { return r_max_; }
  /// Distorted normalised coordinates m_d = ((u − cx)/fx, (v − cy)/fy) to the undistorted m (Newton).
  /// False (m untouched) outside the lifted domain.
  bool undistortNormalized(const Vector2& m_d, Vector2& m) const;

 private:
  bool liftBearing(const Vector2& p, Vector3& s) const override;
  bool liftChecksItself() const override { return true; }
  bool inDomain(const Vector2& m, const Eigen::Matrix2d& J) const;
  bool refineUndistortion(const Vector2& md, Vector2& m, int iterations) const;
  OpenCvDistortion d_;
  double r_max_ = 0, t_max_ = 0, theta_max_ = 0;
};

}  // namespace uvs::camera
