// uvs::imaging and the real camera: UnifiedRadTanCamera against cv::omnidir, the calibration readers, the
// renderer against the geometry (centroids, a texture round trip, the model's domain), vpDot2 tracking and
// the replay of a recorded sequence.
#include <gtest/gtest.h>

#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/core.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <map>
#include <fstream>
#include <random>
#include <unistd.h>

#include "uvs/camera/UnifiedRadTanCamera.h"
#include "uvs/common/Error.h"
#include "uvs/imaging/Detection.h"
#include "uvs/imaging/FrameRecorder.h"
#include "uvs/imaging/Renderer.h"
#include "uvs/io/CameraCalibrationFile.h"

namespace {

using namespace uvs;
using Eigen::Vector2d;
using Eigen::Vector3d;

const camera::RadTanDistortion kD{-0.21, 0.05, 0.0012, -0.0008};

camera::UnifiedRadTanCamera realCamera(double xi) {
  return camera::UnifiedRadTanCamera(camera::UnifiedCamera(410, 395, 402, 297, xi, 800, 600), kD, 0.7);
}

std::filesystem::path tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("uvs_test_imaging_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(UnifiedRadTanCamera, ProjectionEqualsOpenCvOmnidirWithDistortionAndSkew) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (double xi : {0.0, 0.8, 1.0, 1.4}) {
    const camera::UnifiedRadTanCamera cam = realCamera(xi);
    std::vector<cv::Vec3d> object;
    for (int i = 0; i < 500; ++i) object.emplace_back(u(rng), u(rng), 1.0);
    const cv::Matx33d K(cam.ideal().fx(), cam.skew(), cam.ideal().cx(), 0, cam.ideal().fy(), cam.ideal().cy(), 0, 0, 1);
    std::vector<cv::Vec2d> image;
    cv::omnidir::projectPoints(object, image, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, xi,
                               cv::Vec4d(kD.k1, kD.k2, kD.p1, kD.p2));
    for (std::size_t i = 0; i < object.size(); ++i) {
      Vector2d p;
      ASSERT_TRUE(cam.project(Vector3d(object[i][0], object[i][1], object[i][2]), p));
      EXPECT_NEAR(p.x(), image[i][0], 1e-9) << "xi " << xi;
      EXPECT_NEAR(p.y(), image[i][1], 1e-9) << "xi " << xi;
    }
  }
}

TEST(UnifiedRadTanCamera, UndistortionEqualsOpenCvOmnidir) {
  // cv::omnidir::undistortPoints with R = I and P = K of the ideal camera gives the ideal pixels of the
  // perspective re-projection (the virtual plane): compare with toIdealPixel followed by uvs's virtual plane.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(220, 580), v(160, 440);  // in front (Z > 0) for xi = 1 too
  for (double xi : {0.0, 1.0}) {
    const camera::UnifiedRadTanCamera cam = realCamera(xi);
    const cv::Matx33d K(cam.ideal().fx(), cam.skew(), cam.ideal().cx(), 0, cam.ideal().fy(), cam.ideal().cy(), 0, 0, 1);
    std::vector<cv::Vec2d> distorted, undistorted;
    for (int i = 0; i < 300; ++i) distorted.emplace_back(u(rng), v(rng));
    cv::omnidir::undistortPoints(distorted, undistorted, K, cv::Vec4d(kD.k1, kD.k2, kD.p1, kD.p2), cv::Vec<double, 1>(xi),
                                 cv::Matx33d::eye());
    for (std::size_t i = 0; i < distorted.size(); ++i) {
      Vector2d ideal, m;
      ASSERT_TRUE(cam.toIdealPixel(Vector2d(distorted[i][0], distorted[i][1]), ideal))
          << distorted[i][0] << " " << distorted[i][1] << " xi " << xi;
      ASSERT_TRUE(cam.ideal().normalizedToVirtualPlane(cam.ideal().pixelToNormalized(ideal), m));
      // OpenCV's undistortPoints stops its fixed-point iteration after 20 steps: agreement to 1e-6.
      EXPECT_NEAR(m.x(), undistorted[i][0], 1e-6) << "xi " << xi;
      EXPECT_NEAR(m.y(), undistorted[i][1], 1e-6) << "xi " << xi;
    }
  }
}

TEST(UnifiedRadTanCamera, JacobianMatchesFiniteDifferencesAndRoundTrips) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (double xi : {0.0, 1.0, 1.6}) {
    const camera::UnifiedRadTanCamera cam = realCamera(xi);
    for (int k = 0; k < 100; ++k) {
      const Vector3d X(u(rng), u(rng), 1.0 + u(rng));
      Vector2d p;
      camera::UnifiedRadTanCamera::Matrix23 J;
      ASSERT_TRUE(cam.project(X, p, &J));
      for (int c = 0; c < 3; ++c) {
        const double h = 1e-6;
        Vector3d a = X, b = X;
        a(c) += h;
        b(c) -= h;
        Vector2d pa, pb;
        ASSERT_TRUE(cam.project(a, pa) && cam.project(b, pb));
        EXPECT_LT(((pa - pb) / (2 * h) - J.col(c)).norm(), 1e-5 * (1.0 + J.col(c).norm()));
      }
      Vector3d Xs;
      ASSERT_TRUE(cam.lift(p, Xs));
      EXPECT_LT((Xs - X.normalized()).norm(), 1e-9);
      Vector2d ideal;
      ASSERT_TRUE(cam.toIdealPixel(p, ideal));
      EXPECT_LT((cam.fromIdealPixel(ideal) - p).norm(), 1e-8);
    }
  }
  // Beyond the fold of a strongly barrel-distorted lens there is no inverse: an explicit failure, no NaN.
  const camera::UnifiedRadTanCamera folded(camera::UnifiedCamera(400, 400, 400, 300, 0.0, 800, 600), camera::RadTanDistortion{-0.5, 0, 0, 0});
  Vector2d m;
  EXPECT_FALSE(folded.undistortNormalized(Vector2d(400 + 400 * 0.9, 300), m));
}

TEST(CameraCalibrationFile, ReadsOpenCvOmnidirAndKalibr) {
  const auto dir = tempDir("calib");
  {
    cv::FileStorage fs((dir / "omni.yaml").string(), cv::FileStorage::WRITE);
    fs << "camera_matrix" << cv::Mat(cv::Matx33d(410, 0.7, 402, 0, 395, 297, 0, 0, 1));
    fs << "distortion_coefficients" << cv::Mat(cv::Matx14d(kD.k1, kD.k2, kD.p1, kD.p2));
    fs << "xi" << 0.93;
    fs << "image_width" << 800 << "image_height" << 600;
  }
  const camera::UnifiedRadTanCamera a = io::readCameraCalibration(dir / "omni.yaml");
  EXPECT_DOUBLE_EQ(a.ideal().fx(), 410);
  EXPECT_DOUBLE_EQ(a.skew(), 0.7);
  EXPECT_DOUBLE_EQ(a.ideal().xi(), 0.93);
  EXPECT_DOUBLE_EQ(a.distortion().k1, kD.k1);
  EXPECT_DOUBLE_EQ(a.distortion().p2, kD.p2);
  EXPECT_EQ(a.width(), 800);

  std::ofstream(dir / "camchain.yaml") << "cam0:\n  camera_model: omni\n  intrinsics: [1.1, 700.5, 701.0, 640.0, 512.0]\n"
                                          "  distortion_model: radtan\n  distortion_coeffs: [-0.1, 0.02, 0.001, 0.002]\n"
                                          "  resolution: [1280, 1024]\n"
                                          "cam1:\n  camera_model: ds\n  intrinsics: [0.1, 0.5, 300, 300, 320, 240]\n"
                                          "  distortion_model: none\n  resolution: [640, 480]\n";
  const camera::UnifiedRadTanCamera b = io::readCameraCalibration(dir / "camchain.yaml", "cam0");
  EXPECT_DOUBLE_EQ(b.ideal().xi(), 1.1);
  EXPECT_DOUBLE_EQ(b.ideal().fx(), 700.5);
  EXPECT_DOUBLE_EQ(b.ideal().cy(), 512.0);
  EXPECT_DOUBLE_EQ(b.distortion().p2, 0.002);
  EXPECT_EQ(b.height(), 1024);

  const auto message = [&](const std::filesystem::path& f, const std::string& cam) {
    try {
      io::readCameraCalibration(f, cam);
    } catch (const common::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(dir / "camchain.yaml", "cam1").find("the camera model is double-sphere: this loop takes the unified model"), std::string::npos);
  EXPECT_NE(message(dir / "camchain.yaml", "cam7").find("cam7: no such camera"), std::string::npos);
  EXPECT_NE(message(dir / "missing.yaml", "cam0").find("cannot open"), std::string::npos);
  {
    cv::FileStorage fs((dir / "pinhole8.yaml").string(), cv::FileStorage::WRITE);
    fs << "camera_matrix" << cv::Mat(cv::Matx33d(410, 0, 402, 0, 395, 297, 0, 0, 1));
    fs << "distortion_coefficients" << cv::Mat(cv::Matx<double, 1, 8>(0.1, 0, 0, 0, 0, 0, 0, 0));
    fs << "xi" << 0.0;
  }
  // With xi, cv::omnidir's model: four coefficients (eight are OpenCV's pinhole model, which has no xi).
  EXPECT_NE(message(dir / "pinhole8.yaml", "").find("cv::omnidir's model (xi) takes 4 (k1 k2 p1 p2)"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// The centroid of the region bounded by the projected outline of a disk (Green's theorem on 4096 projected
// boundary points): a computation independent of the renderer's ray casting.
Vector2d projectedDiskCentroid(const camera::UnifiedRadTanCamera& cam, const imaging::Disk& d) {
  const auto c = imaging::diskImageCentroid(cam, vpHomogeneousMatrix(), d);
  EXPECT_TRUE(c) << c.status().message;
  return c ? *c : Vector2d::Constant(std::nan(""));
}

// Intensity-weighted centroid of the rendered disk (background subtracted).
Vector2d renderedCentroid(const vpImage<unsigned char>& I, int background) {
  double s = 0, su = 0, sv = 0;
  for (unsigned v = 0; v < I.getHeight(); ++v)
    for (unsigned u = 0; u < I.getWidth(); ++u) {
      const double w = std::max(0, int(I[v][u]) - background);
      s += w;
      su += w * u;
      sv += w * v;
    }
  return Vector2d(su, sv) / s;
}

TEST(Renderer, DiskCentroidIsTheCentroidOfTheProjectedDiskNotTheProjectedCentre) {
  imaging::SensorModel sensor;
  sensor.supersampling = 4;
  for (double xi : {0.0, 1.0}) {
    const camera::UnifiedRadTanCamera cam = realCamera(xi);
    imaging::Renderer renderer(cam, sensor);
    double max_bias = 0.0;
    for (const Vector3d& c : {Vector3d(0.0, 0.0, 0.5), Vector3d(0.25, 0.1, 0.5), Vector3d(-0.3, -0.2, 0.45)}) {
      imaging::Scene scene;
      scene.background = 0.1;
      imaging::Disk d;
      d.centre = c;
      d.normal = Vector3d(0.2, -0.1, -1.0).normalized();
      d.radius = 0.02;
      d.intensity = 0.9;
      scene.disks.push_back(d);
      vpImage<unsigned char> I;
      renderer.render(scene, vpHomogeneousMatrix(), 1, I);
      const Vector2d rendered = renderedCentroid(I, static_cast<int>(std::lround(255 * 0.1)));
      const Vector2d expected = projectedDiskCentroid(cam, d);
      Vector2d centre;
      ASSERT_TRUE(cam.project(c, centre));
      EXPECT_LT((rendered - expected).norm(), 0.03) << "xi " << xi << " centre " << c.transpose();
      max_bias = std::max(max_bias, (expected - centre).norm());
    }
    // Off axis the image of a disk is not centred on the image of its centre (perspective and fisheye bias).
    EXPECT_GT(max_bias, 0.1) << "xi " << xi;
  }
}

TEST(Renderer, TextureRoundTripThroughAFisheye) {
  // A smooth texture on a tilted plane: rendered by casting rays (lifting), sampled back at the forward
  // projection of each texel centre. The two directions agree to a few gray levels.
  const camera::UnifiedRadTanCamera cam = realCamera(1.0);
  imaging::SensorModel sensor;
  sensor.supersampling = 3;
  imaging::Renderer renderer(cam, sensor);
  imaging::TexturedPlane plane;
  plane.texture.resize(200, 200);
  for (unsigned r = 0; r < 200; ++r)
    for (unsigned c = 0; c < 200; ++c)
      plane.texture[r][c] =
          static_cast<unsigned char>(128 + 90 * std::sin(c * 2 * EIGEN_PI / 50.0) * std::cos(r * 2 * EIGEN_PI / 70.0));
  plane.width_m = plane.height_m = 0.6;
  plane.wMo.buildFrom(0.05, -0.02, 0.6, 0.3, -0.2, 0.1);
  imaging::Scene scene;
  scene.planes.push_back(plane);
  vpImage<unsigned char> I;
  renderer.render(scene, vpHomogeneousMatrix(), 1, I);
  double sum = 0;
  int count = 0;
  for (unsigned r = 10; r < 190; r += 3)
    for (unsigned c = 10; c < 190; c += 3) {
      const Vector3d o_X((c + 0.5) / 200.0 * 0.6 - 0.3, (r + 0.5) / 200.0 * 0.6 - 0.3, 0.0);
      vpColVector h(4);
      h[0] = o_X.x(), h[1] = o_X.y(), h[2] = 0, h[3] = 1;
      const vpColVector w = plane.wMo * h;
      Vector2d p;
      ASSERT_TRUE(cam.project(Vector3d(w[0], w[1], w[2]), p));
      const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
      if (u < 1 || v < 1 || u > 798 || v > 598) continue;
      // Bilinear sample of the rendered image at p.
      const double fx = p.x() - std::floor(p.x()), fy = p.y() - std::floor(p.y());
      const int x0 = int(std::floor(p.x())), y0 = int(std::floor(p.y()));
      const double s = (1 - fx) * (1 - fy) * I[y0][x0] + fx * (1 - fy) * I[y0][x0 + 1] + (1 - fx) * fy * I[y0 + 1][x0] +
                       fx * fy * I[y0 + 1][x0 + 1];
      sum += std::abs(s - plane.texture[r][c]);
      ++count;
    }
  ASSERT_GT(count, 1000);
  EXPECT_LT(sum / count, 3.0);
}

TEST(Renderer, PixelsOutsideTheModelsDomainAndInTheDeadZoneAreBlack) {
  // xi = 1.6: the liftable disc is r^2 < 1/(xi^2 - 1), about 0.8 in normalised units: 320 px at px = 400.
  const camera::UnifiedRadTanCamera cam(camera::UnifiedCamera(400, 400, 400, 300, 1.6, 800, 600));
  imaging::SensorModel sensor;
  sensor.noise_sigma = 5.0;
  sensor.dead_zone_radius_px = 30;
  sensor.dead_zone_centre = Vector2d(400, 300);
  imaging::Renderer renderer(cam, sensor);
  imaging::Scene scene;
  scene.background = 0.5;
  vpImage<unsigned char> I;
  renderer.render(scene, vpHomogeneousMatrix(), 7, I);
  const double r_max = 400.0 / std::sqrt(1.6 * 1.6 - 1.0);
  for (unsigned v = 0; v < 600; v += 7)
    for (unsigned u = 0; u < 800; u += 7) {
      const double r = std::hypot(u - 400.0, v - 300.0);
      if (r > r_max + 1 || r < 29) {
        EXPECT_EQ(I[v][u], 0) << u << "," << v;
      }
      if (r < r_max - 2 && r > 32) {
        EXPECT_GT(I[v][u], 80) << u << "," << v;
      }
    }
  // The same seed gives the same frame; another seed, other noise.
  vpImage<unsigned char> J, K;
  renderer.render(scene, vpHomogeneousMatrix(), 7, J);
  renderer.render(scene, vpHomogeneousMatrix(), 8, K);
  EXPECT_TRUE(I == J);
  EXPECT_FALSE(I == K);
}

// A 36h11 tag on the plane z = 0 of o, its black square `side` wide; corners in order around the square.
imaging::TexturedPlane tagPlane(const vpHomogeneousMatrix& wMo, double side, Eigen::Matrix3Xd& w_corners) {
  imaging::TexturedPlane plane;
  plane.wMo = wMo;
  plane.width_m = plane.height_m = 1.25 * side;
  plane.texture = imaging::aprilTag36h11Image(0, 40);
  const double h = 0.5 * side;
  w_corners.resize(3, 4);
  const double xy[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  for (int c = 0; c < 4; ++c) {
    const vpColVector X = wMo * vpColVector({xy[c][0], xy[c][1], 0.0, 1.0});
    w_corners.col(c) = Vector3d(X[0], X[1], X[2]);
  }
  return plane;
}

// Five dots moving across a fisheye image, frame by frame.
struct MovingDots {
  camera::UnifiedRadTanCamera cam = realCamera(1.0);
  imaging::Renderer renderer{cam, [] {
                               imaging::SensorModel s;
                               s.noise_sigma = 2.0;
                               s.blur_sigma_px = 0.7;
                               return s;
                             }()};
  imaging::Scene scene;
  MovingDots() {
    for (int i = 0; i < 5; ++i) {
      imaging::Disk d;
      d.centre = Vector3d(-0.12 + 0.06 * i, 0.03 * (i % 2), 0.6);
      d.normal = -Vector3d::UnitZ();
      d.radius = 0.012;
      scene.disks.push_back(d);
    }
  }
  vpHomogeneousMatrix cMw(int k) const { return vpHomogeneousMatrix(0.004 * k, -0.002 * k, 0.0, 0.0, 0.01 * k, 0.0); }
  Eigen::Matrix2Xd projected(int k) const { return projectedFrom(cMw(k)); }
  // The dots' centres seen from cMw (real pixels).
  Eigen::Matrix2Xd projectedFrom(const vpHomogeneousMatrix& cMw) const {
    Eigen::Matrix2Xd p(2, 5);
    for (int i = 0; i < 5; ++i) {
      const Vector3d& X = scene.disks[std::size_t(i)].centre;
      const vpColVector c = cMw * vpColVector({X.x(), X.y(), X.z(), 1.0});
      Vector2d q;
      EXPECT_TRUE(cam.project(Vector3d(c[0], c[1], c[2]), q));
      p.col(i) = q;
    }
    return p;
  }
};

class LiveFrames final : public imaging::FrameSource {
 public:
  explicit LiveFrames(MovingDots& dots, int count) : dots_(dots), count_(count) {}
  bool grab(vpImage<unsigned char>& I) override {
    if (k_ >= count_) return false;
    dots_.renderer.render(dots_.scene, dots_.cMw(k_), 100 + std::uint64_t(k_), I);
    ++k_;
    return true;
  }

 private:
  MovingDots& dots_;
  int count_, k_ = 0;
};

TEST(DotTracker, TracksRenderedDotsWithinAFractionOfAPixelAndReplaysARecordingIdentically) {
  MovingDots dots;
  const int frames = 25;
  const auto dir = tempDir("replay");
  LiveFrames live(dots, frames);
  imaging::DotTracker tracker;
  const camera::UnifiedRadTanCamera ideal_cam(dots.cam.ideal());  // pixels out as detected (no undistortion) for comparison
  imaging::ImagePointSource source(live, tracker, ideal_cam, dots.projected(0));
  std::vector<Eigen::Matrix2Xd> live_features;
  source.setObserver([&](const imaging::FrameView& v) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", v.index);
    imaging::writePng(dir / name, *v.image);
  });
  servo::PointMeasurement m;
  for (int k = 0; k < frames; ++k) {
    ASSERT_TRUE(source.measure(m)) << source.problem();
    live_features.push_back(source.detected());
    // The centroid of a 6-px dot is within a fraction of a pixel of the projected centre.
    EXPECT_LT((source.detected() - dots.projected(k)).colwise().norm().maxCoeff(), 0.35) << "frame " << k;
  }
  EXPECT_FALSE(source.measure(m));  // the live source ends
  EXPECT_NE(source.problem().find("no frame 25"), std::string::npos);

  imaging::RecordedFrames recorded((dir / "%06d.png").string());
  imaging::DotTracker replay_tracker;
  imaging::ImagePointSource replay(recorded, replay_tracker, ideal_cam, dots.projected(0));
  for (int k = 0; k < frames; ++k) {
    ASSERT_TRUE(replay.measure(m)) << replay.problem();
    EXPECT_EQ(replay.detected(), live_features[std::size_t(k)]) << "frame " << k;
  }
  std::filesystem::remove_all(dir);
}

// Regions of interest: without noise, a frame rendered only in regions is the full frame inside them (the
// blur's reach painted around each), and outside them the flat background the full frame shows where the
// scene has nothing; a second frame into the same image restores the first one's regions.
TEST(Renderer, RegionsAreTheFullFrameInsideAndTheBackgroundOutside) {
  const camera::UnifiedRadTanCamera cam = realCamera(1.0);
  imaging::SensorModel sensor = imaging::SensorModel::typical();
  sensor.noise_sigma = 0.0;
  imaging::Renderer full(cam, sensor), partial(cam, sensor);
  imaging::Scene scene;
  for (int i = 0; i < 6; ++i) {
    imaging::Disk d;
    d.centre = Vector3d(-0.15 + 0.06 * i, 0.02 * (i % 3), 0.5);
    d.normal = -Vector3d::UnitZ();
    d.radius = 0.012;
    scene.disks.push_back(d);
  }
  Eigen::Matrix3Xd corners;
  scene.planes.push_back(tagPlane(vpHomogeneousMatrix(0.05, 0.12, 0.7, 0.2, -0.1, 0.3), 0.1, corners));
  imaging::Scene empty;
  const vpHomogeneousMatrix cMw(0.01, -0.02, 0.0, 0.02, 0.05, 0.01);
  vpImage<unsigned char> A, B, flat;
  full.render(scene, cMw, 1, A);
  full.render(empty, cMw, 1, flat);
  // Overlapping boxes, one across the image's border, one outside it altogether.
  const std::vector<imaging::PixelBox> first = {{300, 200, 380, 260}, {350, 240, 420, 330}, {-20, -10, 40, 30}, {900, 900, 950, 950}};
  const std::vector<imaging::PixelBox> second = {{100, 100, 160, 150}};
  partial.render(scene, cMw, 1, B, first);
  auto inside = [](const std::vector<imaging::PixelBox>& boxes, int u, int v) {
    for (const imaging::PixelBox& b : boxes)
      if (u >= b.u0 && u <= b.u1 && v >= b.v0 && v <= b.v1) return true;
    return false;
  };
  auto compare = [&](const vpImage<unsigned char>& frame, const std::vector<imaging::PixelBox>& boxes) {
    int worst_in = 0, worst_out = 0;
    long in = 0;
    for (int v = 0; v < int(A.getHeight()); ++v)
      for (int u = 0; u < int(A.getWidth()); ++u) {
        if (inside(boxes, u, v)) {
          ++in;
          worst_in = std::max(worst_in, std::abs(int(frame[v][u]) - int(A[v][u])));
        } else {
          worst_out = std::max(worst_out, std::abs(int(frame[v][u]) - int(flat[v][u])));
        }
      }
    EXPECT_GT(in, 3000);
    EXPECT_LE(worst_in, 1);   // float rounding of the blur at most
    EXPECT_LE(worst_out, 1);  // the blurred background against the unblurred one
  };
  compare(B, first);
  // The scene's content is inside the first boxes (dots at 300-420 px), not a flat frame.
  int darker = 0;
  for (int v = 200; v <= 330; ++v)
    for (int u = 300; u <= 420; ++u) darker += std::abs(int(B[v][u]) - int(flat[v][u])) > 20;
  EXPECT_GT(darker, 200);
  partial.render(scene, cMw, 2, B, second);
  compare(B, second);
}

// A tracker reading only its regions of frames rendered only there follows the dots as on full frames.
TEST(DotTracker, OnFramesRenderedInItsRegionsTracksAsOnFullFrames) {
  MovingDots dots;
  imaging::SensorModel sensor;
  sensor.blur_sigma_px = 0.7;
  imaging::Renderer full(dots.cam, sensor), partial(dots.cam, sensor);
  for (bool keep : {false, true}) {
    imaging::DotTrackerOptions o;
    o.keep_identities = keep;
    imaging::DotTracker a(o), b(o);
    vpImage<unsigned char> I, J;
    std::vector<imaging::PixelBox> boxes;
    Eigen::Matrix2Xd pa, pb;
    for (int k = 0; k < 20; ++k) {
      full.render(dots.scene, dots.cMw(k), 5, I);
      if (k == 0) {
        partial.render(dots.scene, dots.cMw(k), 5, J);
        ASSERT_TRUE(a.initialise(I, dots.projected(0)));
        ASSERT_TRUE(b.initialise(J, dots.projected(0)));
        continue;
      }
      ASSERT_TRUE(b.regions(boxes));
      ASSERT_EQ(boxes.size(), 5u);
      partial.render(dots.scene, dots.cMw(k), 5, J, boxes);
      ASSERT_TRUE(a.detect(I, pa)) << a.status().message;
      ASSERT_TRUE(b.detect(J, pb)) << b.status().message;
      EXPECT_LT((pa - pb).cwiseAbs().maxCoeff(), 0.02) << "frame " << k << " keep " << keep;
    }
  }
}

TEST(DotTracker, ALostDotStopsNamingThePointAndTheFrame) {
  // The dot of point 2 disappears: its tracker finds nothing, or jumps onto its neighbour's blob; either way
  // the stop names point 2 and frame 1.
  MovingDots dots;
  imaging::DotTracker tracker;
  vpImage<unsigned char> I;
  dots.renderer.render(dots.scene, dots.cMw(0), 1, I);
  ASSERT_TRUE(tracker.initialise(I, dots.projected(0))) << tracker.status().message;
  imaging::Scene without = dots.scene;
  without.disks.erase(without.disks.begin() + 2);
  dots.renderer.render(without, dots.cMw(1), 2, I);
  Eigen::Matrix2Xd p;
  EXPECT_FALSE(tracker.detect(I, p));
  EXPECT_EQ(tracker.failedPoint(), 2);
  const std::string& why = tracker.status().message;
  EXPECT_TRUE(why.find("point 2 lost in frame 1") != std::string::npos ||
              why.find("points 1 and 2 merged into one blob") != std::string::npos)
      << why;
  EXPECT_NE(why.find("frame 1"), std::string::npos) << why;
}

// Identity keeping: dot 2 is hidden in frames 5 to 8. Those frames succeed without it (NaN, a reason given),
// the others stay on their dots, and dot 2 is re-acquired at its prediction once it shows again.
TEST(DotTracker, KeepingIdentitiesAHiddenDotIsReacquiredNearItsPrediction) {
  MovingDots dots;
  imaging::DotTrackerOptions o;
  o.keep_identities = true;
  imaging::DotTracker tracker(o);
  vpImage<unsigned char> I;
  dots.renderer.render(dots.scene, dots.cMw(0), 1, I);
  ASSERT_TRUE(tracker.initialise(I, dots.projected(0))) << tracker.status().message;
  imaging::Scene without = dots.scene;
  without.disks.erase(without.disks.begin() + 2);
  for (int k = 1; k <= 20; ++k) {
    const bool hidden = k >= 5 && k <= 8;
    dots.renderer.render(hidden ? without : dots.scene, dots.cMw(k), 1 + std::uint64_t(k), I);
    tracker.predict(dots.projected(k) - dots.projected(k - 1));  // the planned motion, as a plan loop gives it
    Eigen::Matrix2Xd p;
    ASSERT_TRUE(tracker.detect(I, p)) << tracker.status().message;
    for (int i = 0; i < 5; ++i) {
      if (i == 2 && hidden) {
        EXPECT_FALSE(p.col(i).allFinite()) << "frame " << k;
        EXPECT_FALSE(tracker.notMeasured()[2].empty()) << "frame " << k;
        continue;
      }
      ASSERT_TRUE(p.col(i).allFinite()) << "point " << i << " frame " << k << ": " << tracker.notMeasured()[std::size_t(i)];
      EXPECT_LT((p.col(i) - dots.projected(k).col(i)).norm(), 0.5) << "point " << i << " frame " << k;
      EXPECT_TRUE(tracker.notMeasured()[std::size_t(i)].empty());
    }
  }
}

// Two dots at different depths whose images cross while the camera slides: while their predicted discs
// nearly touch both are set aside (too close to tell apart); when they part, each is re-acquired at its own
// prediction, never at the other's: the identities survive the crossing. Without identity keeping the same
// frames stop the tracker.
// Dots that move several radii a frame (a fast stretch of a planned path): with the planned motion handed
// to it, the tracker looks for each blob at its prediction and measures every dot in every frame.
TEST(DotTracker, KeepingIdentitiesFastDotsAreFoundAtTheirPrediction) {
  MovingDots dots;
  imaging::DotTrackerOptions o;
  o.keep_identities = true;
  imaging::DotTracker tracker(o);
  const auto cMw = [](int k) { return vpHomogeneousMatrix(0.03 * k, 0.01 * k, 0.0, 0.0, 0.0, 0.0); };
  const auto projected = [&](int k) { return dots.projectedFrom(cMw(k)); };
  vpImage<unsigned char> I;
  dots.renderer.render(dots.scene, cMw(0), 1, I);
  ASSERT_TRUE(tracker.initialise(I, projected(0))) << tracker.status().message;
  const double radius = tracker.radii().maxCoeff();
  for (int k = 1; k <= 8; ++k) {
    dots.renderer.render(dots.scene, cMw(k), 1 + std::uint64_t(k), I);
    const Eigen::Matrix2Xd step = projected(k) - projected(k - 1);
    ASSERT_GT(step.colwise().norm().minCoeff(), 2.0 * radius);  // each dot moves past its own blob
    tracker.predict(step);
    Eigen::Matrix2Xd p;
    ASSERT_TRUE(tracker.detect(I, p)) << tracker.status().message;
    for (int i = 0; i < 5; ++i) {
      ASSERT_TRUE(p.col(i).allFinite()) << "point " << i << " frame " << k << ": " << tracker.notMeasured()[std::size_t(i)];
      EXPECT_LT((p.col(i) - projected(k).col(i)).norm(), 0.5) << "point " << i << " frame " << k;
    }
  }
}

TEST(DotTracker, KeepingIdentitiesTwoCrossingDotsAreSetAsideAndComeBackUnswapped) {
  MovingDots dots;
  dots.scene.disks.clear();
  for (const Vector3d& c : {Vector3d(-0.05, 0.0, 0.5), Vector3d(0.05, 0.0, 1.0), Vector3d(0.0, 0.08, 0.6),
                            Vector3d(0.08, -0.08, 0.7)}) {
    imaging::Disk d;
    d.centre = c;
    d.normal = -Vector3d::UnitZ();
    d.radius = 0.02 * c.z();  // the same angular size at every depth
    dots.scene.disks.push_back(d);
  }
  auto cMw = [](int k) { return vpHomogeneousMatrix(0.01 * k, 0.0, 0.0, 0.0, 0.0, 0.0); };  // crossing at k = 15
  auto projected = [&](int k) {
    Eigen::Matrix2Xd p(2, 4);
    for (int i = 0; i < 4; ++i) {
      Vector2d q;
      EXPECT_TRUE(dots.cam.project(dots.scene.disks[std::size_t(i)].centre + Vector3d(0.01 * k, 0, 0), q));
      p.col(i) = q;
    }
    return p;
  };
  for (bool keep : {true, false}) {
    imaging::DotTrackerOptions o;
    o.keep_identities = keep;
    imaging::DotTracker tracker(o);
    vpImage<unsigned char> I;
    dots.renderer.render(dots.scene, cMw(0), 1, I);
    ASSERT_TRUE(tracker.initialise(I, projected(0))) << tracker.status().message;
    int set_aside = 0, stopped_at = -1;
    for (int k = 1; k <= 30; ++k) {
      dots.renderer.render(dots.scene, cMw(k), 1 + std::uint64_t(k), I);
      tracker.predict(projected(k) - projected(k - 1));
      Eigen::Matrix2Xd p;
      if (!tracker.detect(I, p)) {
        stopped_at = k;
        break;
      }
      const Eigen::Matrix2Xd truth = projected(k);
      for (int i = 0; i < 4; ++i) {
        if (!p.col(i).allFinite()) {
          EXPECT_LT(i, 2) << "only the crossing pair is set aside, frame " << k;
          set_aside += i == 0;
          continue;
        }
        EXPECT_LT((p.col(i) - truth.col(i)).norm(), 0.5) << "point " << i << " frame " << k;
      }
      if (k == 30) {
        EXPECT_TRUE(p.allFinite()) << "both re-acquired after the crossing";
      }
    }
    if (keep) {
      EXPECT_EQ(stopped_at, -1);
      EXPECT_GT(set_aside, 0);
      EXPECT_LT(set_aside, 12);
    } else {
      EXPECT_GT(stopped_at, 5);  // merged or lost near the crossing
      EXPECT_LT(stopped_at, 20);
    }
  }
}

TEST(AprilTagCorners, FindsTheRenderedTagsCornersInTheOrderOfTheExpectedOnes) {
  const camera::UnifiedRadTanCamera cam(camera::UnifiedCamera(400, 400, 320, 240, 0.0, 640, 480));
  Eigen::Matrix3Xd corners;
  imaging::Scene scene;
  scene.planes.push_back(tagPlane(vpHomogeneousMatrix(0.02, -0.01, 1.0, 0.1, -0.2, 0.3), 0.2, corners));
  imaging::Renderer renderer(cam, imaging::SensorModel::typical());
  auto projections = [&](const vpHomogeneousMatrix& cMw) {
    Eigen::Matrix2Xd p(2, 4);
    for (int c = 0; c < 4; ++c) {
      const vpColVector X = cMw * vpColVector({corners(0, c), corners(1, c), corners(2, c), 1.0});
      Vector2d q;
      EXPECT_TRUE(cam.project(Vector3d(X[0], X[1], X[2]), q));
      p.col(c) = q;
    }
    return p;
  };
  // The expected pixels in another order than the detector's (reversed and shifted): the corners follow them.
  const int order[4] = {2, 1, 0, 3};
  auto reorder = [&](const Eigen::Matrix2Xd& p) {
    Eigen::Matrix2Xd q(2, 4);
    for (int c = 0; c < 4; ++c) q.col(c) = p.col(order[c]);
    return q;
  };
  imaging::AprilTagCorners detector({0});
  for (int frame = 0; frame < 6; ++frame) {
    const vpHomogeneousMatrix cMw(0.01 * frame, 0.005 * frame, 0.0, 0.0, vpMath::rad(4.0 * frame), vpMath::rad(-3.0 * frame));
    vpImage<unsigned char> I;
    renderer.render(scene, cMw, std::uint64_t(frame) + 1, I);
    const Eigen::Matrix2Xd truth = reorder(projections(cMw));
    Eigen::Matrix2Xd found;
    const bool ok = (frame == 0 ? detector.initialise(I, truth) : detector.detect(I, found)).ok();
    ASSERT_TRUE(ok) << detector.status().message;
    for (int c = 0; c < 4; ++c)
      EXPECT_LT((detector.pixels().col(c) - truth.col(c)).norm(), 0.3) << "frame " << frame << " corner " << c;
  }
  // A frame without the tag: named with its points and the frame.
  scene.planes.clear();
  vpImage<unsigned char> empty;
  renderer.render(scene, vpHomogeneousMatrix(), 9, empty);
  Eigen::Matrix2Xd found;
  EXPECT_FALSE(detector.detect(empty, found));
  EXPECT_EQ(detector.status().message, "tag 0 (points 0-3) lost in frame 6");
  EXPECT_THROW(imaging::aprilTag36h11Image(587, 4), std::invalid_argument);
}

// Tag scenes: the corners of each tag follow its id and its printed orientation, not where the tags are in
// the image. Three tags (ids 5, 17, 2) are listed to the detector in another order (17, 2, 5); the second view
// is rolled by 180 deg about the optical axis, so the tags' left-to-right order and each tag's corners are
// reversed in the image. Corner c of the k-th listed tag must be the projection of that tag's printed corner c
// (the test's own construction of the texture: top-left, top-right, bottom-right, bottom-left) in both views.
TEST(AprilTagCorners, TagsAreMatchedByIdWhateverTheirOrderInTheImage) {
  const camera::UnifiedRadTanCamera cam(camera::UnifiedCamera(500, 500, 320, 240, 0.0, 640, 480));
  const int ids[3] = {5, 17, 2};
  const Vector3d centres[3] = {{-0.22, 0.02, 1.0}, {0.0, -0.05, 1.1}, {0.22, 0.03, 0.95}};
  imaging::Scene scene;
  std::map<int, Eigen::Matrix3Xd> corners;
  for (int k = 0; k < 3; ++k) {
    Eigen::Matrix3Xd c;
    scene.planes.push_back(tagPlane(vpHomogeneousMatrix(centres[k].x(), centres[k].y(), centres[k].z(), 0.1 * k, -0.2, 0.05 * k), 0.14, c));
    scene.planes.back().texture = imaging::aprilTag36h11Image(ids[k], 40);
    corners[ids[k]] = c;
  }
  imaging::Renderer renderer(cam, imaging::SensorModel::typical());
  const std::vector<int> listed = {17, 2, 5};
  const vpHomogeneousMatrix views[2] = {vpHomogeneousMatrix(),
                                        vpHomogeneousMatrix(0.0, 0.0, 0.0, 0.0, 0.0, vpMath::rad(180.0)) *
                                            vpHomogeneousMatrix(0.03, 0.0, 0.05, 0.0, vpMath::rad(8.0), 0.0)};
  for (int v = 0; v < 2; ++v) {
    vpImage<unsigned char> I;
    renderer.render(scene, views[v], std::uint64_t(v) + 3, I);
    imaging::AprilTagCorners detector(listed, imaging::AprilTagCorners::Assignment::by_id);
    // The expected pixels are not used by_id: all zero here.
    ASSERT_TRUE(detector.initialise(I, Eigen::Matrix2Xd::Zero(2, 12))) << detector.status().message;
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 4; ++c) {
        const Eigen::Vector3d X = corners[listed[std::size_t(k)]].col(c);
        const vpColVector cX = views[v] * vpColVector({X.x(), X.y(), X.z(), 1.0});
        Vector2d truth;
        ASSERT_TRUE(cam.project(Vector3d(cX[0], cX[1], cX[2]), truth));
        EXPECT_LT((detector.pixels().col(4 * k + c) - truth).norm(), 0.5)
            << "view " << v << " tag " << listed[std::size_t(k)] << " corner " << c;
      }
    if (v == 1) {  // rolled: the first listed tag (17, in the middle) keeps its place, 5 and 2 swap sides
      EXPECT_GT(detector.pixels()(0, 8), detector.pixels()(0, 4));
    }
  }
  // Partial tracking: tag 2 hidden in a frame leaves NaN at its corners and the others measured; with every
  // tag hidden the frame fails.
  imaging::AprilTagCorners tracker(listed, imaging::AprilTagCorners::Assignment::by_id, /*partial=*/true);
  vpImage<unsigned char> I;
  renderer.render(scene, views[0], 11, I);
  ASSERT_TRUE(tracker.initialise(I, Eigen::Matrix2Xd::Zero(2, 12)));
  imaging::Scene hidden = scene;
  hidden.planes.erase(hidden.planes.begin() + 2);  // id 2
  renderer.render(hidden, views[0], 12, I);
  Eigen::Matrix2Xd found;
  ASSERT_TRUE(tracker.detect(I, found)) << tracker.status().message;
  EXPECT_FALSE(found.middleCols(4, 4).allFinite());
  EXPECT_TRUE(found.middleCols(0, 4).allFinite());
  EXPECT_TRUE(found.middleCols(8, 4).allFinite());
  hidden.planes.clear();
  renderer.render(hidden, views[0], 13, I);
  EXPECT_FALSE(tracker.detect(I, found));
  EXPECT_THROW(imaging::AprilTagCorners({3, 3}), std::invalid_argument);

  // Cropping: a tracker that looks for each tag in a box about its last corners, on frames rendered only in
  // those boxes, finds the corners the full-frame detector finds, as the camera moves.
  imaging::SensorModel quiet = imaging::SensorModel::typical();
  quiet.noise_sigma = 0.0;
  imaging::Renderer full(cam, quiet), partial(cam, quiet);
  imaging::AprilTagCorners whole(listed, imaging::AprilTagCorners::Assignment::by_id);
  imaging::AprilTagCorners cropped(listed, imaging::AprilTagCorners::Assignment::by_id);
  cropped.setCropping(true);
  std::vector<imaging::PixelBox> boxes;
  EXPECT_FALSE(cropped.regions(boxes));  // nothing known before the first frame
  vpImage<unsigned char> F, P;
  for (int k = 0; k < 8; ++k) {
    const vpHomogeneousMatrix cMw(0.004 * k, -0.003 * k, 0.01 * k, 0.0, vpMath::rad(1.0 * k), vpMath::rad(2.0 * k));
    full.render(scene, cMw, 1, F);
    if (k == 0) {
      partial.render(scene, cMw, 1, P);
      ASSERT_TRUE(whole.initialise(F, Eigen::Matrix2Xd::Zero(2, 12)));
      ASSERT_TRUE(cropped.initialise(P, Eigen::Matrix2Xd::Zero(2, 12)));
      continue;
    }
    ASSERT_TRUE(cropped.regions(boxes));
    ASSERT_EQ(boxes.size(), 3u);
    partial.render(scene, cMw, 1, P, boxes);
    Eigen::Matrix2Xd a, b;
    ASSERT_TRUE(whole.detect(F, a)) << whole.status().message;
    ASSERT_TRUE(cropped.detect(P, b)) << cropped.status().message;
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 0.2) << "frame " << k;
  }
}

TEST(RecordedFrames, AnUnreadableVideoIsAnInputError) {
  const auto dir = tempDir("video");
  std::ofstream(dir / "broken.avi") << "not a video";
  EXPECT_THROW(imaging::RecordedFrames((dir / "broken.avi").string()), common::InputError);
  EXPECT_THROW(imaging::RecordedFrames((dir / "missing_%06d.png").string()), common::InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
