#pragma once
/// \file FeaturePointUnified.h
/// A ViSP visual feature for an image point of a unified-model camera.

#include <visp3/visual_features/vpBasicFeature.h>

#include <Eigen/Core>

#include "uvs/camera/UnifiedCamera.h"

namespace uvs::servo {

/// Image point s = (x̄, ȳ) in normalised unified coordinates (m̄ = K⁻¹ p̄) of a
/// camera with parameter xi, plus the range rho = |c_X| that its interaction
/// matrix needs (UnifiedCamera::interactionMatrix). Drop-in for
/// vpFeaturePoint in a vpServo eye-in-hand task (camera twist in the camera
/// frame). Unlike vpFeaturePoint it accepts points behind the camera plane
/// (Z <= 0) wherever the unified model can still see them.
///
/// The object is complete at construction (no "is it set yet" flags). Note
/// that vpServo keeps raw pointers to its features: they must outlive the task.
///
/// \code
///   uvs::servo::FeaturePointUnified s(cam.xi()), sd(cam.xi());
///   sd.buildFrom(cam, cd_X);          // desired
///   vpServo task; task.setServo(vpServo::EYEINHAND_CAMERA);
///   task.setInteractionMatrixType(vpServo::CURRENT);
///   task.addFeature(s, sd);
///   s.buildFrom(cam, c_X);            // each iteration
///   vpColVector v = task.computeControlLaw();
/// \endcode
class FeaturePointUnified final : public vpBasicFeature {
 public:
  /// A point on the optical axis at unit range.
  explicit FeaturePointUnified(double xi = 0.0);
  /// \throws std::invalid_argument if xi < 0, rho <= 0 or a value is not finite.
  FeaturePointUnified(double xi, const Eigen::Vector2d& mbar, double rho);

  /// Sets s from a point in the camera frame (metres). Returns false, leaving
  /// the feature unchanged, if the point is not projectable. Adopts cam.xi().
  bool buildFrom(const camera::UnifiedCamera& cam, const Eigen::Vector3d& c_X);
  /// Sets s from a pixel and a range. Returns false, leaving the feature
  /// unchanged, if the pixel is not liftable or rho <= 0.
  bool buildFrom(const camera::UnifiedCamera& cam, const Eigen::Vector2d& pixel, double rho);
  /// Sets s = mbar and the range directly. \throws std::invalid_argument if
  /// rho <= 0 or a value is not finite.
  void set(const Eigen::Vector2d& mbar, double rho);

  double xi() const { return xi_; }
  double x() const { return s[0]; }
  double y() const { return s[1]; }
  double rho() const { return rho_; }

  static unsigned int selectX() { return FEATURE_LINE[0]; }
  static unsigned int selectY() { return FEATURE_LINE[1]; }

  /// Rows of the 2x6 interaction matrix selected by `select`.
  /// \throws vpFeatureException if s is outside the liftable domain of xi.
  vpMatrix interaction(unsigned int select = FEATURE_ALL) override;
  void print(unsigned int select = FEATURE_ALL) const override;
  vpBasicFeature* duplicate() const override;
  /// Draws the point as a cross; cam supplies px, py, u0, v0 (p̄ = K m̄).
  void display(const vpCameraParameters& cam, const vpImage<unsigned char>& I, const vpColor& color = vpColor::green,
               unsigned int thickness = 1) const override;
  void display(const vpCameraParameters& cam, const vpImage<vpRGBa>& I, const vpColor& color = vpColor::green,
               unsigned int thickness = 1) const override;
  void init() override;

 private:
  double xi_;
  double rho_ = 1.0;
};

}  // namespace uvs::servo
