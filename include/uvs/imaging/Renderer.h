#pragma once
/// \file Renderer.h
/// Images of planar targets as a central camera sees them (any model of CentralCamera.h: the unified one with
/// any xi, with radial-tangential distortion and skew, Kannala-Brandt, Double Sphere, EUCM): the measurement
/// seam's source of frames in a simulation.
///
/// ## Method (ray casting)
/// Each pixel is lifted once, when the renderer is made, to its ray in the camera frame (CentralCamera::lift),
/// with the ray's derivative across the pixel. A frame
/// casts S x S rays per pixel (supersampling; sub-pixel rays to first order from that derivative) against the
/// scene's primitives, painted far to near (disks and textured rectangles; each primitive only over the
/// pixels its projected outline covers), then applies vignetting, Gaussian defocus blur, Gaussian sensor
/// noise and 8-bit quantisation. Pixels outside the model's domain (beyond the liftable disc when xi > 1,
/// where the distortion folds, beyond a fisheye's image circle) and inside the mirror's dead zone stay black.
///
/// Frames and conventions: primitives are given in the world frame; a frame is rendered for cMw (ViSP's
/// name: the world seen from the camera). Pixel (u, v) is the centre of column u, row v of the vpImage; the
/// continuous image is [-0.5, width - 0.5] x [-0.5, height - 0.5] in those coordinates, as ViSP's detectors
/// and the projection functions of uvs assume.
///
/// Intensities are in [0, 1] of the sensor's full scale (255).

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "uvs/camera/CentralCamera.h"
#include "uvs/camera/UnifiedCamera.h"
#include "uvs/common/Status.h"
#include "uvs/imaging/PixelBox.h"

namespace uvs::imaging {

/// A flat disk (a dot of a target): centre and unit normal in the world frame, radius (m).
struct Disk {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double radius = 0.01;
  double intensity = 0.9;
};

/// A textured rectangle: the plane z = 0 of frame o (wMo), centred on o's origin, width_m along o's x (the
/// texture's columns, left to right) and height_m along o's y (its rows, top to bottom). The texture is
/// sampled bilinearly.
struct TexturedPlane {
  vpHomogeneousMatrix wMo;
  double width_m = 0.1, height_m = 0.1;
  vpImage<unsigned char> texture;
};

struct Scene {
  std::vector<Disk> disks;
  std::vector<TexturedPlane> planes;
  double background = 0.1;  ///< what the rays that hit nothing see
};

/// The sensor and lens effects applied after the geometry.
struct SensorModel {
  int supersampling = 3;          ///< rays per pixel side (1..8)
  double blur_sigma_px = 0.0;     ///< Gaussian defocus blur, standard deviation (px); 0 = none
  double noise_sigma = 0.0;       ///< Gaussian sensor noise, standard deviation (gray levels of 255)
  double vignetting = 0.0;        ///< gain 1 - vignetting (r / r_corner)^2, r from the principal point
  double dead_zone_radius_px = 0.0;  ///< a mirror's central blind spot (black), around the dead-zone centre
  Eigen::Vector2d dead_zone_centre = Eigen::Vector2d::Zero();
  /// \throws std::invalid_argument naming the first field out of range.
  void validate() const;
  /// A plausible machine-vision camera: 3x3 supersampling, 0.7 px defocus, 2 gray levels of noise,
  /// 15 % vignetting at the corners (the scenarios' default).
  static SensorModel typical();
};

/// Where the image of a disk has its centre of area: the centroid of the region its projected boundary encloses
/// (Green's theorem over `samples` boundary points, the disk in the world frame, seen from cMw). That is what an
/// ideal blob detector measures, and it is not the projection of the disk's centre unless the projection is
/// affine over the disk (a perspective camera looking straight at it): the centroid bias of a fisheye. Fails
/// (outside_domain) when a boundary point does not project, (degenerate) when the outline has no area.
/// \throws std::invalid_argument for samples < 3.
common::Result<Eigen::Vector2d> diskImageCentroid(const camera::CentralCamera& camera, const vpHomogeneousMatrix& cMw,
                                                  const Disk& disk, int samples = 4096);

class Renderer {
 public:
  /// Lifts every pixel of the camera (width x height rays). \throws std::invalid_argument (sensor out of range).
  Renderer(const camera::CentralCamera& camera, const SensorModel& sensor);

  /// Renders the scene seen from cMw into I (resized to the camera's image). `noise_seed` seeds the sensor
  /// noise of this frame (the same seed gives the same frame). Allocates nothing after the first frame.
  void render(const Scene& scene, const vpHomogeneousMatrix& cMw, std::uint64_t noise_seed, vpImage<unsigned char>& I);
  /// Renders only `regions` (a detector's regions of interest: FeatureDetector::regions): inside each, the
  /// frame render() makes, but for the sensor noise (drawn per region from `noise_seed`); outside, the
  /// background through the lens (vignetting, dead pixels), flat and noiseless. The cost is that of the
  /// regions' pixels (plus the blur's reach around each). A frame rendered into the same I as the last one
  /// only restores that one's regions.
  void render(const Scene& scene, const vpHomogeneousMatrix& cMw, std::uint64_t noise_seed, vpImage<unsigned char>& I,
              const std::vector<PixelBox>& regions);

  const camera::CentralCamera& camera() const { return *camera_; }
  const SensorModel& sensor() const { return sensor_; }
  /// Fraction of the pixel's sub-rays inside the model's domain and outside the dead zone (0 = black pixel).
  float liveFraction(int u, int v) const { return live_[static_cast<std::size_t>(v * width_ + u)]; }

 private:
  static constexpr int kOutline = 32;
  PixelBox outline(const Eigen::Matrix3Xd& c_boundary) const;
  template <typename Hit>
  void paint(const PixelBox& box, Hit&& hit);
  /// The painting order and each primitive's image box (boxes_), for this frame.
  void outlinePrimitives(const Scene& scene, const vpHomogeneousMatrix& cMw);
  /// The background, then the primitives far to near, inside `region` of image_.
  void paintRegion(const Scene& scene, const vpHomogeneousMatrix& cMw, const PixelBox& region);
  void quantise(const PixelBox& region, const float* image, bool noisy, vpImage<unsigned char>& I) const;

  camera::AnyCamera camera_;
  SensorModel sensor_;
  int width_, height_;
  // Per pixel: ray at the centre (3), d ray / du (3), d ray / dv (3); a zero ray marks a dead pixel.
  std::vector<float> rays_;
  std::vector<unsigned char> sample_live_;  // per pixel and sub-ray: inside the domain
  std::vector<float> live_;                 // per pixel: fraction of live sub-rays
  std::vector<float> gain_;                 // per pixel: vignetting gain
  std::vector<float> offsets_;              // sub-pixel offsets, S of them
  std::vector<float> image_;                // the frame being made, [0, 1]
  std::vector<float> blurred_;              // regions: the blurred frame
  std::vector<float> noise_;                // scratch of the sensor noise
  std::vector<int> order_;                  // scratch of the painting order
  std::vector<double> distance_;            // scratch: each primitive's distance from the camera
  std::vector<PixelBox> boxes_;             // scratch: each primitive's image box
  Eigen::Matrix3Xd boundary_{3, kOutline};  // scratch: a primitive's outline
  // Regions: the flat background frame, the background it was made for, the regions the last frame painted
  // and the image they were painted in.
  std::vector<unsigned char> flat_;
  double flat_background_ = -1.0;
  std::vector<PixelBox> painted_;
  const unsigned char* regions_frame_ = nullptr;
};

}  // namespace uvs::imaging
