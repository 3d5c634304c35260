#pragma once
/// \file UnifiedRadTanCamera.h
/// A real unified-model camera: the unified model of UnifiedCamera.h followed by radial-tangential
/// (Brown-Conrady, "radtan") distortion of the normalised unified coordinates and an intrinsic matrix with
/// skew. It is Mei and Rives' model (ICRA 2007), the one of OpenCV's cv::omnidir and of kalibr's
/// `omni`/`radtan` cameras (and, with xi = 0, of OpenCV's pinhole model restricted to k1, k2, p1, p2).
///
/// ## Model (camera frame: +Z optical axis, u right, v down, as ViSP)
/// - m̄ = (X, Y) / (Z + xi rho), rho = |X|  (UnifiedCamera's projection);
/// - r² = |m̄|², radial = 1 + k1 r² + k2 r⁴,
///   m_d = radial m̄ + (2 p1 x̄ȳ + p2 (r² + 2x̄²), p1 (r² + 2ȳ²) + 2 p2 x̄ȳ);
/// - u = fx x_d + s y_d + cx, v = fy y_d + cy.
///
/// ## The two cameras of a loop
/// `ideal()` is the same camera without distortion and skew: UnifiedCamera(fx, fy, cx, cy, xi). Every
/// controller of uvs works on ideal pixels; a measurement pipeline that sees real (distorted) pixels maps
/// them to ideal ones by `toIdealPixel` (iterative undistortion), so the controllers stay unchanged.
///
/// Functions that can leave the model's domain return bool and leave their outputs untouched then.

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "uvs/camera/CentralCamera.h"
#include "uvs/camera/UnifiedCamera.h"

namespace uvs::camera {

/// Radial-tangential distortion coefficients, OpenCV's order (k1, k2, p1, p2).
struct RadTanDistortion {
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0;
  bool isZero() const { return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0; }
  /// m̄ -> m_d, with the optional 2x2 Jacobian d m_d / d m̄.
  Eigen::Vector2d apply(const Eigen::Vector2d& m, Eigen::Matrix2d* d_md_d_m = nullptr) const;
  /// Inverse of apply by Newton from m_d (at most 30 steps). False (m untouched) if it does not reach
  /// |apply(m) - m_d| < 1e-12, or reaches it beyond the fold (det J <= 0 or a radial factor <= 0): outside the invertible domain.
  bool invert(const Eigen::Vector2d& md, Eigen::Vector2d& m) const;
};

/// Behind the CentralCamera interface it is the model `unified-radtan` (parameters fx fy cx cy xi k1 k2 p1 p2
/// skew); its pinhole part is the ideal camera's.
class UnifiedRadTanCamera final : public CentralCamera {
 public:
  /// fx, fy, cx, cy, xi and the image of `ideal`, with distortion d and skew s (none by default: the ideal
  /// camera itself). \throws std::invalid_argument for a non-finite skew or coefficient.
  explicit UnifiedRadTanCamera(const UnifiedCamera& ideal, const RadTanDistortion& d = {}, double skew = 0.0);
  UnifiedRadTanCamera(double fx, double fy, double cx, double cy, double xi, const RadTanDistortion& d, double skew,
                      int width, int height);
  /// From the parameter vector (fx fy cx cy xi k1 k2 p1 p2 skew, parameters()).
  UnifiedRadTanCamera(const Eigen::VectorXd& parameters, int width, int height);

  const UnifiedCamera& ideal() const { return ideal_; }
  double skew() const { return skew_; }
  const RadTanDistortion& distortion() const { return d_; }
  bool hasDistortion() const { return skew_ != 0.0 || !d_.isZero(); }

  /// Distorted normalised m_d to pixels (with skew), and back.
  Vector2 distortedToPixel(const Vector2& md) const;
  Vector2 pixelToDistorted(const Vector2& p) const;

  /// Camera-frame point to real pixels, with the optional Jacobian d p / d c_X.
  /// False outside the unified model's projectable domain.
  bool project(const Vector3& c_X, Vector2& p, Matrix23* d_p_d_X = nullptr) const override;
  /// Real pixel to the normalised unified point m̄ (undistorted). False outside the distortion's domain.
  bool undistortNormalized(const Vector2& p, Vector2& mbar) const;
  /// Real pixel to the ideal camera's pixel ideal().normalizedToPixel(m̄).
  bool toIdealPixel(const Vector2& p, Vector2& p_ideal) const;
  /// Ideal camera's pixel to the real pixel (always defined).
  Vector2 fromIdealPixel(const Vector2& p_ideal) const;

  // --- the CentralCamera interface -------------------------------------------------------------------
  std::string model() const override { return "unified-radtan"; }
  std::vector<std::string> parameterNames() const override;
  Eigen::VectorXd parameters() const override;
  std::unique_ptr<CentralCamera> clone() const override { return std::make_unique<UnifiedRadTanCamera>(*this); }
  std::unique_ptr<CentralCamera> withIntrinsics(const Intrinsics& k) const override;
  double maxIncidence() const override;
  Eigen::Matrix<double, 2, 4> intrinsicsJacobian(const Vector2& p) const override;

 private:
  /// Real pixel to the unit sphere. False outside the distortion's or the unified model's domain.
  bool liftBearing(const Vector2& p, Vector3& Xs) const override;
  bool liftChecksItself() const override { return true; }
  UnifiedCamera ideal_;
  double skew_ = 0.0;
  RadTanDistortion d_;
};

}  // namespace uvs::camera
