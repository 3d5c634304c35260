#include "uvs/imaging/Renderer.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace uvs::imaging {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SensorModel: " + what);
}

Eigen::Vector3d toCamera(const vpHomogeneousMatrix& cMw, const Eigen::Vector3d& w_X) {
  return {cMw[0][0] * w_X.x() + cMw[0][1] * w_X.y() + cMw[0][2] * w_X.z() + cMw[0][3],
          cMw[1][0] * w_X.x() + cMw[1][1] * w_X.y() + cMw[1][2] * w_X.z() + cMw[1][3],
          cMw[2][0] * w_X.x() + cMw[2][1] * w_X.y() + cMw[2][2] * w_X.z() + cMw[2][3]};
}

Eigen::Vector3d rotate(const vpHomogeneousMatrix& cMw, const Eigen::Vector3d& w_v) {
  return {cMw[0][0] * w_v.x() + cMw[0][1] * w_v.y() + cMw[0][2] * w_v.z(),
          cMw[1][0] * w_v.x() + cMw[1][1] * w_v.y() + cMw[1][2] * w_v.z(),
          cMw[2][0] * w_v.x() + cMw[2][1] * w_v.y() + cMw[2][2] * w_v.z()};
}

// Two unit vectors spanning the plane orthogonal to n.
void planeAxes(const Eigen::Vector3d& n, Eigen::Vector3d& a, Eigen::Vector3d& b) {
  const Eigen::Vector3d helper = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  a = n.cross(helper).normalized();
  b = n.cross(a);
}

// The plane n . X = n . o in the camera frame: where a ray from the centre meets it, relative to o.
struct RayPlane {
  float nx, ny, nz, ox, oy, oz, no;
  RayPlane(const Eigen::Vector3d& n, const Eigen::Vector3d& o)
      : nx(float(n.x())), ny(float(n.y())), nz(float(n.z())), ox(float(o.x())), oy(float(o.y())), oz(float(o.z())),
        no(nx * ox + ny * oy + nz * oz) {}
  /// False if the ray is parallel or meets the plane behind the centre.
  bool hit(float x, float y, float z, float& dx, float& dy, float& dz) const {
    const float den = nx * x + ny * y + nz * z;
    if (den == 0.0f) return false;
    const float t = no / den;
    if (!(t > 0.0f)) return false;
    dx = t * x - ox, dy = t * y - oy, dz = t * z - oz;
    return true;
  }
};

float bilinear(const vpImage<unsigned char>& T, float x, float y) {
  const int w = static_cast<int>(T.getWidth()), h = static_cast<int>(T.getHeight());
  x = std::min(std::max(x, 0.0f), float(w - 1));
  y = std::min(std::max(y, 0.0f), float(h - 1));
  const int x0 = std::min(static_cast<int>(x), w - 2 < 0 ? 0 : w - 2);
  const int y0 = std::min(static_cast<int>(y), h - 2 < 0 ? 0 : h - 2);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const float fx = x - float(x0), fy = y - float(y0);
  const float top = (1 - fx) * T[y0][x0] + fx * T[y0][x1];
  const float bottom = (1 - fx) * T[y1][x0] + fx * T[y1][x1];
  return ((1 - fy) * top + fy * bottom) * (1.0f / 255.0f);
}

}  // namespace

common::Result<Eigen::Vector2d> diskImageCentroid(const camera::CentralCamera& camera, const vpHomogeneousMatrix& cMw,
                                                  const Disk& disk, int samples) {
  using common::Status;
  using common::StatusCode;
  if (samples < 3) throw std::invalid_argument("diskImageCentroid: samples must be >= 3");
  const Status outside = Status::failure(StatusCode::outside_domain, "a point of the disk's outline does not project");
  const Eigen::Vector3d c = toCamera(cMw, disk.centre), n = rotate(cMw, disk.normal).normalized();
  Eigen::Vector3d a, b;
  planeAxes(n, a, b);
  auto boundary = [&](int k, Eigen::Vector2d& p) {
    const double phi = 2.0 * EIGEN_PI * k / samples;
    return camera.project(c + disk.radius * (std::cos(phi) * a + std::sin(phi) * b), p);
  };
  double area = 0.0, cx = 0.0, cy = 0.0;
  Eigen::Vector2d first = Eigen::Vector2d::Zero(), prev = Eigen::Vector2d::Zero(), p = Eigen::Vector2d::Zero();
  if (!boundary(0, first)) return outside;
  prev = first;
  for (int k = 1; k <= samples; ++k) {  // the edges prev -> p of the boundary polygon, the last back to the first
    if (k < samples) {
      if (!boundary(k, p)) return outside;
    } else {
      p = first;
    }
    const double cross = prev.x() * p.y() - p.x() * prev.y();
    area += cross;
    cx += (prev.x() + p.x()) * cross;
    cy += (prev.y() + p.y()) * cross;
    prev = p;
  }
  if (!(std::abs(area) > 0.0)) return Status::failure(StatusCode::degenerate, "the disk's outline has no area");
  return Eigen::Vector2d(Eigen::Vector2d(cx, cy) / (3.0 * area));
}

void SensorModel::validate() const {
  require(supersampling >= 1 && supersampling <= 8, "supersampling must be in [1, 8]");
  require(std::isfinite(blur_sigma_px) && blur_sigma_px >= 0.0 && blur_sigma_px <= 20.0,
          "blur_sigma_px must be in [0, 20]");
  require(std::isfinite(noise_sigma) && noise_sigma >= 0.0 && noise_sigma <= 100.0, "noise_sigma must be in [0, 100]");
  require(std::isfinite(vignetting) && vignetting >= 0.0 && vignetting < 1.0, "vignetting must be in [0, 1)");
  require(std::isfinite(dead_zone_radius_px) && dead_zone_radius_px >= 0.0, "dead_zone_radius_px must be >= 0");
  require(dead_zone_centre.allFinite(), "dead_zone_centre must be finite");
}

SensorModel SensorModel::typical() {
  SensorModel s;
  s.supersampling = 3;
  s.blur_sigma_px = 0.7;
  s.noise_sigma = 2.0;
  s.vignetting = 0.15;
  return s;
}

Renderer::Renderer(const camera::CentralCamera& camera, const SensorModel& sensor)
    : camera_(camera), sensor_(sensor), width_(camera.width()), height_(camera.height()) {
  sensor_.validate();
  const int S = sensor_.supersampling;
  offsets_.resize(static_cast<std::size_t>(S));
  for (int s = 0; s < S; ++s) offsets_[static_cast<std::size_t>(s)] = (float(s) + 0.5f) / float(S) - 0.5f;
  const std::size_t npix = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  rays_.assign(9 * npix, 0.0f);
  sample_live_.assign(npix * static_cast<std::size_t>(S * S), 0);
  live_.assign(npix, 0.0f);
  gain_.assign(npix, 1.0f);
  image_.assign(npix, 0.0f);
  noise_.assign(npix, 0.0f);

  // Pixel corners (u +- 1/2, v +- 1/2), lifted once: they give each pixel's ray derivative and tell the
  // pixels that straddle the border of the model's domain.
  const int cw = width_ + 1;
  std::vector<Eigen::Vector3d> corner(static_cast<std::size_t>(cw) * static_cast<std::size_t>(height_ + 1));
  std::vector<unsigned char> corner_ok(corner.size(), 0);
  for (int v = 0; v <= height_; ++v)
    for (int u = 0; u <= width_; ++u) {
      const std::size_t k = static_cast<std::size_t>(v * cw + u);
      corner_ok[k] = camera_->lift(Eigen::Vector2d(u - 0.5, v - 0.5), corner[k]) ? 1 : 0;
    }
  const Eigen::Vector2d pp(camera_->intrinsics().cx, camera_->intrinsics().cy);
  const double r_corner = std::max({pp.norm(), (pp - Eigen::Vector2d(width_, 0)).norm(),
                                    (pp - Eigen::Vector2d(0, height_)).norm(),
                                    (pp - Eigen::Vector2d(width_, height_)).norm()});
  const double dz_r2 = sensor_.dead_zone_radius_px * sensor_.dead_zone_radius_px;
  for (int v = 0; v < height_; ++v)
    for (int u = 0; u < width_; ++u) {
      const std::size_t p = static_cast<std::size_t>(v * width_ + u);
      const Eigen::Vector2d pix(u, v);
      gain_[p] = static_cast<float>(1.0 - sensor_.vignetting * (pix - pp).squaredNorm() / (r_corner * r_corner));
      Eigen::Vector3d centre;
      const std::size_t c00 = static_cast<std::size_t>(v * cw + u), c10 = c00 + 1, c01 = c00 + std::size_t(cw),
                        c11 = c01 + 1;
      const bool corners = corner_ok[c00] && corner_ok[c10] && corner_ok[c01] && corner_ok[c11];
      if (!corners || !camera_->lift(pix, centre)) continue;  // straddles the domain's border: black
      const Eigen::Vector3d du = 0.5 * ((corner[c10] - corner[c00]) + (corner[c11] - corner[c01]));
      const Eigen::Vector3d dv = 0.5 * ((corner[c01] - corner[c00]) + (corner[c11] - corner[c10]));
      for (int i = 0; i < 3; ++i) {
        rays_[9 * p + std::size_t(i)] = static_cast<float>(centre(i));
        rays_[9 * p + 3 + std::size_t(i)] = static_cast<float>(du(i));
        rays_[9 * p + 6 + std::size_t(i)] = static_cast<float>(dv(i));
      }
      int live = 0;
      for (int sv = 0; sv < S; ++sv)
        for (int su = 0; su < S; ++su) {
          const Eigen::Vector2d sub(u + offsets_[std::size_t(su)], v + offsets_[std::size_t(sv)]);
          const bool ok = dz_r2 == 0.0 || (sub - sensor_.dead_zone_centre).squaredNorm() > dz_r2;
          sample_live_[p * std::size_t(S * S) + std::size_t(sv * S + su)] = ok ? 1 : 0;
          live += ok ? 1 : 0;
        }
      live_[p] = float(live) / float(S * S);
    }
}

PixelBox Renderer::outline(const Eigen::Matrix3Xd& c_boundary) const {
  const PixelBox full{0, 0, width_ - 1, height_ - 1};
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (Eigen::Index i = 0; i < c_boundary.cols(); ++i) {
    Eigen::Vector2d p;
    if (!camera_->project(c_boundary.col(i), p) || !p.allFinite()) return full;
    umin = std::min(umin, p.x());
    umax = std::max(umax, p.x());
    vmin = std::min(vmin, p.y());
    vmax = std::max(vmax, p.y());
  }
  // The sampled outline's chords cut a little inside the curve; two pixels cover them at the sizes used here.
  const double pad = 2.0;
  // Clamped before the conversion: a point near the domain's border projects arbitrarily far.
  const auto clampU = [&](double x) { return std::min(std::max(x, -1.0), double(width_)); };
  const auto clampV = [&](double y) { return std::min(std::max(y, -1.0), double(height_)); };
  PixelBox b{static_cast<int>(std::floor(clampU(umin - pad))), static_cast<int>(std::floor(clampV(vmin - pad))),
        static_cast<int>(std::ceil(clampU(umax + pad))), static_cast<int>(std::ceil(clampV(vmax + pad)))};
  b.u0 = std::max(b.u0, 0);
  b.v0 = std::max(b.v0, 0);
  b.u1 = std::min(b.u1, width_ - 1);
  b.v1 = std::min(b.v1, height_ - 1);
  return b;
}

template <typename Hit>
void Renderer::paint(const PixelBox& box, Hit&& hit) {
  const int S = sensor_.supersampling;
  if (S == 1) {  // one ray a pixel, live or dead: a hit replaces the pixel
    for (int v = box.v0; v <= box.v1; ++v) {
      const std::size_t row = static_cast<std::size_t>(v) * std::size_t(width_);
      for (int u = box.u0; u <= box.u1; ++u) {
        const std::size_t p = row + std::size_t(u);
        if (live_[p] == 0.0f) continue;
        const float* r = &rays_[9 * p];
        float shade;
        if (hit(r[0], r[1], r[2], shade)) image_[p] = shade;
      }
    }
    return;
  }
  const float inv = 1.0f / float(S * S);
  for (int v = box.v0; v <= box.v1; ++v)
    for (int u = box.u0; u <= box.u1; ++u) {
      const std::size_t p = static_cast<std::size_t>(v * width_ + u);
      if (live_[p] == 0.0f) continue;
      const float* r = &rays_[9 * p];
      const unsigned char* live = &sample_live_[p * std::size_t(S * S)];
      const float old = image_[p] / live_[p];  // the mean over the pixel's live sub-rays
      float sum = 0.0f;
      for (int sv = 0; sv < S; ++sv) {
        const float ov = offsets_[std::size_t(sv)];
        for (int su = 0; su < S; ++su) {
          if (!live[sv * S + su]) continue;
          const float ou = offsets_[std::size_t(su)];
          const float x = r[0] + ou * r[3] + ov * r[6], y = r[1] + ou * r[4] + ov * r[7],
                      z = r[2] + ou * r[5] + ov * r[8];
          float shade;
          if (hit(x, y, z, shade)) sum += shade - old;
        }
      }
      image_[p] += sum * inv;
    }
}

void Renderer::outlinePrimitives(const Scene& scene, const vpHomogeneousMatrix& cMw) {
  // Far to near: the painter's order of the primitives' centres (disks first in the index, then planes).
  const int nd = static_cast<int>(scene.disks.size()), np = static_cast<int>(scene.planes.size());
  order_.resize(static_cast<std::size_t>(nd + np));
  std::iota(order_.begin(), order_.end(), 0);
  const auto distanceOf = [&](int i) {
    const Eigen::Vector3d w_c = i < nd ? scene.disks[std::size_t(i)].centre
                                       : Eigen::Vector3d(scene.planes[std::size_t(i - nd)].wMo[0][3],
                                                         scene.planes[std::size_t(i - nd)].wMo[1][3],
                                                         scene.planes[std::size_t(i - nd)].wMo[2][3]);
    return toCamera(cMw, w_c).norm();
  };
  distance_.resize(order_.size());
  for (int i : order_) distance_[std::size_t(i)] = distanceOf(i);
  std::sort(order_.begin(), order_.end(),
            [&](int a, int b) { return distance_[std::size_t(a)] > distance_[std::size_t(b)]; });
  // Each primitive's image box, from its outline.
  boxes_.resize(order_.size());
  for (int i = 0; i < nd + np; ++i) {
    if (i < nd) {
      const Disk& d = scene.disks[std::size_t(i)];
      const Eigen::Vector3d c = toCamera(cMw, d.centre), n = rotate(cMw, d.normal).normalized();
      Eigen::Vector3d a, b;
      planeAxes(n, a, b);
      for (int k = 0; k < kOutline; ++k) {
        const double phi = 2.0 * EIGEN_PI * k / kOutline;
        boundary_.col(k) = c + d.radius * (std::cos(phi) * a + std::sin(phi) * b);
      }
    } else {
      const TexturedPlane& pl = scene.planes[std::size_t(i - nd)];
      const vpHomogeneousMatrix cMo = cMw * pl.wMo;
      const Eigen::Vector3d o(cMo[0][3], cMo[1][3], cMo[2][3]);
      const Eigen::Vector3d ex(cMo[0][0], cMo[1][0], cMo[2][0]), ey(cMo[0][1], cMo[1][1], cMo[2][1]);
      const double hw = 0.5 * pl.width_m, hh = 0.5 * pl.height_m;
      for (int k = 0; k < kOutline; ++k) {  // eight samples along each edge
        const double s = -1.0 + 2.0 * double(k % 8) / 8.0;
        const int edge = k / 8;
        const double x = edge == 0 ? s * hw : edge == 1 ? hw : edge == 2 ? -s * hw : -hw;
        const double y = edge == 0 ? -hh : edge == 1 ? s * hh : edge == 2 ? hh : -s * hh;
        boundary_.col(k) = o + x * ex + y * ey;
      }
    }
    boxes_[std::size_t(i)] = outline(boundary_);
  }
}

void Renderer::paintRegion(const Scene& scene, const vpHomogeneousMatrix& cMw, const PixelBox& region) {
  const float bg = static_cast<float>(scene.background);
  for (int v = region.v0; v <= region.v1; ++v) {
    const std::size_t row = static_cast<std::size_t>(v) * std::size_t(width_);
    for (int u = region.u0; u <= region.u1; ++u) image_[row + std::size_t(u)] = bg * live_[row + std::size_t(u)];
  }
  const int nd = static_cast<int>(scene.disks.size());
  for (int i : order_) {
    const PixelBox box = boxes_[std::size_t(i)].intersection(region);
    if (box.empty()) continue;
    if (i < nd) {
      const Disk& d = scene.disks[std::size_t(i)];
      const Eigen::Vector3d c = toCamera(cMw, d.centre), n = rotate(cMw, d.normal).normalized();
      const RayPlane plane(n, c);
      const float r2 = float(d.radius * d.radius), shade = float(d.intensity);
      paint(box, [&](float x, float y, float z, float& out) {
        float dx, dy, dz;
        if (!plane.hit(x, y, z, dx, dy, dz) || dx * dx + dy * dy + dz * dz >= r2) return false;
        out = shade;
        return true;
      });
    } else {
      const TexturedPlane& pl = scene.planes[std::size_t(i - nd)];
      const vpHomogeneousMatrix cMo = cMw * pl.wMo;
      const Eigen::Vector3d o(cMo[0][3], cMo[1][3], cMo[2][3]);
      const Eigen::Vector3d ex(cMo[0][0], cMo[1][0], cMo[2][0]), ey(cMo[0][1], cMo[1][1], cMo[2][1]),
          ez(cMo[0][2], cMo[1][2], cMo[2][2]);
      const RayPlane plane(ez, o);
      const float tw = float(pl.texture.getWidth()), th = float(pl.texture.getHeight());
      const float su = tw / float(pl.width_m), sv = th / float(pl.height_m);
      const float fhw = float(0.5 * pl.width_m), fhh = float(0.5 * pl.height_m);
      const Eigen::Vector3f fex = ex.cast<float>(), fey = ey.cast<float>();
      paint(box, [&](float x, float y, float z, float& out) {
        float dx, dy, dz;
        if (!plane.hit(x, y, z, dx, dy, dz)) return false;
        const float px = dx * fex.x() + dy * fex.y() + dz * fex.z(), py = dx * fey.x() + dy * fey.y() + dz * fey.z();
        if (px < -fhw || px > fhw || py < -fhh || py > fhh) return false;
        // Texel centres at (i + 1/2) / tw of the width: texel i covers [i, i + 1) / tw.
        out = bilinear(pl.texture, (px + fhw) * su - 0.5f, (py + fhh) * sv - 0.5f);
        return true;
      });
    }
  }
}

void Renderer::quantise(const PixelBox& region, const float* image, bool noisy, vpImage<unsigned char>& I) const {
  for (int v = region.v0; v <= region.v1; ++v) {
    const std::size_t row = static_cast<std::size_t>(v) * std::size_t(width_);
    unsigned char* out = I.bitmap + row;
    for (int u = region.u0; u <= region.u1; ++u) {
      const std::size_t p = row + std::size_t(u);
      const float value = 255.0f * (image[p] + (noisy ? noise_[p] : 0.0f));
      out[u] = live_[p] == 0.0f ? 0 : static_cast<unsigned char>(std::min(std::max(value + 0.5f, 0.0f), 255.0f));
    }
  }
}

void Renderer::render(const Scene& scene, const vpHomogeneousMatrix& cMw, std::uint64_t noise_seed,
                      vpImage<unsigned char>& I) {
  const PixelBox full{0, 0, width_ - 1, height_ - 1};
  outlinePrimitives(scene, cMw);
  paintRegion(scene, cMw, full);
  const std::size_t npix = image_.size();
  for (std::size_t p = 0; p < npix; ++p) image_[p] *= gain_[p];
  cv::Mat frame(height_, width_, CV_32F, image_.data());
  if (sensor_.blur_sigma_px > 0.0) cv::GaussianBlur(frame, frame, cv::Size(0, 0), sensor_.blur_sigma_px);
  const bool noisy = sensor_.noise_sigma > 0.0;
  if (noisy) {
    cv::Mat noise(height_, width_, CV_32F, noise_.data());
    cv::RNG rng(noise_seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, sensor_.noise_sigma / 255.0);
  }
  I.resize(static_cast<unsigned int>(height_), static_cast<unsigned int>(width_));
  quantise(full, image_.data(), noisy, I);
  regions_frame_ = nullptr;  // the next regions-only frame starts from the flat background
}

void Renderer::render(const Scene& scene, const vpHomogeneousMatrix& cMw, std::uint64_t noise_seed,
                      vpImage<unsigned char>& I, const std::vector<PixelBox>& regions) {
  const PixelBox full{0, 0, width_ - 1, height_ - 1};
  // Outside the regions: the background through the lens (vignetting, the dead pixels black), without noise.
  if (flat_.empty() || flat_background_ != scene.background) {
    flat_.resize(image_.size());
    for (std::size_t p = 0; p < image_.size(); ++p) {
      const float value = 255.0f * float(scene.background) * live_[p] * gain_[p];
      flat_[p] = live_[p] == 0.0f ? 0 : static_cast<unsigned char>(std::min(std::max(value + 0.5f, 0.0f), 255.0f));
    }
    flat_background_ = scene.background;
    regions_frame_ = nullptr;
  }
  const bool same_frame = regions_frame_ == I.bitmap && I.getWidth() == unsigned(width_) && I.getHeight() == unsigned(height_);
  if (same_frame) {  // restore what the last frame's regions painted
    for (const PixelBox& r : painted_)
      for (int v = r.v0; v <= r.v1; ++v) {
        const std::size_t row = std::size_t(v) * std::size_t(width_);
        std::copy(flat_.begin() + std::ptrdiff_t(row + std::size_t(r.u0)), flat_.begin() + std::ptrdiff_t(row + std::size_t(r.u1) + 1),
                  I.bitmap + row + std::size_t(r.u0));
      }
  } else {
    I.resize(static_cast<unsigned int>(height_), static_cast<unsigned int>(width_));
    std::copy(flat_.begin(), flat_.end(), I.bitmap);
  }
  painted_.clear();
  outlinePrimitives(scene, cMw);
  blurred_.resize(image_.size());
  const bool noisy = sensor_.noise_sigma > 0.0;
  // The blur reaches ceil(4 sigma) pixels (OpenCV's kernel for float images): each region is painted that much
  // wider, so that inside it the frame is the full frame's (noise apart: drawn per region).
  const int reach = sensor_.blur_sigma_px > 0.0 ? (cvRound(sensor_.blur_sigma_px * 8.0 + 1.0) | 1) / 2 + 1 : 0;
  for (std::size_t k = 0; k < regions.size(); ++k) {
    const PixelBox r = regions[k].intersection(full);
    if (r.empty()) continue;
    const PixelBox e = PixelBox{r.u0 - reach, r.v0 - reach, r.u1 + reach, r.v1 + reach}.intersection(full);
    paintRegion(scene, cMw, e);
    for (int v = e.v0; v <= e.v1; ++v)
      for (int u = e.u0; u <= e.u1; ++u) image_[std::size_t(v) * std::size_t(width_) + std::size_t(u)] *= gain_[std::size_t(v) * std::size_t(width_) + std::size_t(u)];
    const cv::Rect inner(r.u0, r.v0, r.u1 - r.u0 + 1, r.v1 - r.v0 + 1), outer(e.u0, e.v0, e.u1 - e.u0 + 1, e.v1 - e.v0 + 1);
    cv::Mat frame(height_, width_, CV_32F, image_.data()), blurred(height_, width_, CV_32F, blurred_.data());
    if (reach > 0)
      cv::GaussianBlur(frame(outer), blurred(outer), cv::Size(0, 0), sensor_.blur_sigma_px);
    else
      frame(outer).copyTo(blurred(outer));
    if (noisy) {
      cv::Mat noise(height_, width_, CV_32F, noise_.data());
      cv::RNG rng(noise_seed * 0x9E3779B97F4A7C15ULL + k + 1);
      cv::Mat target = noise(inner);
      rng.fill(target, cv::RNG::NORMAL, 0.0, sensor_.noise_sigma / 255.0);
    }
    quantise(r, blurred_.data(), noisy, I);
    painted_.push_back(r);
  }
  regions_frame_ = I.bitmap;
}

}  // namespace uvs::imaging
