// Images in the loop: rendering an 800x600 frame (unified and perspective), vpDot2 and AprilTag detection per frame, and
// one image-in-the-loop iteration (render, detect, undistort, IBVS law), against the 33 ms of a 30 Hz camera.
// Peer: ViSP's vpImageSimulator (perspective only, textured plane) on the same plane, same image.
// The main job's image loop (uvs plan on images): one period of the dot scene (1600x1200) and of the tag scene
// (800x600) rendered and detected only in the detector's regions of interest ("/uvs") against the full frame
// ("/full_frame"), through the experiments' own pipeline (SimulatedImaging), with the camera moving.
#include <benchmark/benchmark.h>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/robot/vpImageSimulator.h>

#include <cmath>

#include "experiments/common/Imaging.h"
#include "experiments/plan/PlanScenario.h"
#include "uvs/io/ScenarioReader.h"
#include "uvs/servo/IbvsController.h"
#include "uvs/imaging/Detection.h"
#include "uvs/imaging/Renderer.h"

namespace {

using namespace uvs;

vpImage<unsigned char> texture() {
  vpImage<unsigned char> T(256, 256);
  for (unsigned r = 0; r < 256; ++r)
    for (unsigned c = 0; c < 256; ++c) T[r][c] = static_cast<unsigned char>(128 + 100 * std::sin(c * 0.2) * std::cos(r * 0.15));
  return T;
}

imaging::Scene dots(int n) {
  imaging::Scene s;
  for (int i = 0; i < n; ++i) {
    imaging::Disk d;
    d.centre = Eigen::Vector3d(0.1 * std::cos(2 * EIGEN_PI * i / n), 0.1 * std::sin(2 * EIGEN_PI * i / n), 0.5);
    d.normal = -Eigen::Vector3d::UnitZ();
    d.radius = 0.012;
    s.disks.push_back(d);
  }
  return s;
}

imaging::SensorModel sensor() { return imaging::SensorModel::typical(); }

void BM_RenderDots(benchmark::State& state) {
  const double xi = state.range(0) / 10.0;
  imaging::Renderer r(camera::UnifiedRadTanCamera(camera::UnifiedCamera(400, 400, 400, 300, xi, 800, 600)), sensor());
  const imaging::Scene scene = dots(8);
  vpImage<unsigned char> I;
  std::uint64_t k = 0;
  for (auto _ : state) {
    r.render(scene, vpHomogeneousMatrix(), ++k, I);
    benchmark::DoNotOptimize(I.bitmap);
  }
}
BENCHMARK(BM_RenderDots)->Arg(0)->Arg(10)->Unit(benchmark::kMillisecond);

// A 0.6 m textured plane filling most of a perspective 800x600 view, without sensor effects (as the peer).
constexpr double kSide = 0.6;
void BM_RenderTexture_uvs(benchmark::State& state) {
  imaging::SensorModel s;
  s.supersampling = 1;
  imaging::Renderer r(camera::UnifiedRadTanCamera(camera::UnifiedCamera(400, 400, 400, 300, 0.0, 800, 600)), s);
  imaging::Scene scene;
  imaging::TexturedPlane p;
  p.texture = texture();
  p.width_m = p.height_m = kSide;
  p.wMo.buildFrom(0, 0, 0.6, 0.2, 0, 0);
  scene.planes.push_back(p);
  vpImage<unsigned char> I;
  for (auto _ : state) {
    r.render(scene, vpHomogeneousMatrix(), 1, I);
    benchmark::DoNotOptimize(I.bitmap);
  }
}
BENCHMARK(BM_RenderTexture_uvs)->Name("RenderTexture/uvs")->Unit(benchmark::kMillisecond);

void BM_RenderTexture_visp(benchmark::State& state) {
  vpImageSimulator sim;
  vpImage<unsigned char> T = texture();
  vpColVector X[4];
  const double h = kSide / 2;
  const double corners[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  for (int i = 0; i < 4; ++i) {
    X[i].resize(3);
    X[i][0] = corners[i][0], X[i][1] = corners[i][1], X[i][2] = 0;
  }
  sim.init(T, X);
  vpHomogeneousMatrix cMo;
  cMo.buildFrom(0, 0, 0.6, 0.2, 0, 0);
  const vpCameraParameters cam(400, 400, 400, 300);
  vpImage<unsigned char> I(600, 800, 0);
  for (auto _ : state) {
    sim.setCameraPosition(cMo);
    sim.getImage(I, cam);
    benchmark::DoNotOptimize(I.bitmap);
  }
}
BENCHMARK(BM_RenderTexture_visp)->Name("RenderTexture/visp")->Unit(benchmark::kMillisecond);

Eigen::Matrix2Xd projections(const camera::UnifiedRadTanCamera& cam, const imaging::Scene& s, const vpHomogeneousMatrix& cMw) {
  Eigen::Matrix2Xd p(2, static_cast<Eigen::Index>(s.disks.size()));
  for (std::size_t i = 0; i < s.disks.size(); ++i) {
    const Eigen::Vector3d& X = s.disks[i].centre;
    Eigen::Vector3d c;
    for (int r = 0; r < 3; ++r) c(r) = cMw[r][0] * X.x() + cMw[r][1] * X.y() + cMw[r][2] * X.z() + cMw[r][3];
    Eigen::Vector2d q;
    cam.project(c, q);
    p.col(static_cast<Eigen::Index>(i)) = q;
  }
  return p;
}

void BM_DetectDots(benchmark::State& state) {
  const camera::UnifiedRadTanCamera cam(camera::UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600));
  imaging::Renderer r(cam, sensor());
  const imaging::Scene scene = dots(8);
  vpImage<unsigned char> I;
  r.render(scene, vpHomogeneousMatrix(), 1, I);
  imaging::DotTracker tracker;
  tracker.initialise(I, projections(cam, scene, vpHomogeneousMatrix()));
  Eigen::Matrix2Xd p;
  for (auto _ : state) {
    if (!tracker.detect(I, p)) state.SkipWithError(tracker.status().message.c_str());
    benchmark::DoNotOptimize(p.data());
  }
}
BENCHMARK(BM_DetectDots)->Unit(benchmark::kMicrosecond);

// AprilTag corners (vpDetectorAprilTag, 36h11, quads at half resolution) on a 640x480 frame of one tag
// 0.2 m wide at 1 m, the homography servo's target.
void BM_DetectAprilTag(benchmark::State& state) {
  const camera::UnifiedRadTanCamera cam(camera::UnifiedCamera(400, 400, 320, 240, 0.0, 640, 480));
  imaging::Renderer r(cam, sensor());
  imaging::Scene scene;
  imaging::TexturedPlane tag;
  tag.wMo = vpHomogeneousMatrix(0.0, 0.0, 1.0, 0.1, -0.2, 0.3);
  tag.width_m = tag.height_m = 0.25;
  tag.texture = imaging::aprilTag36h11Image(0, 40);
  scene.planes.push_back(tag);
  vpImage<unsigned char> I;
  r.render(scene, vpHomogeneousMatrix(), 1, I);
  Eigen::Matrix2Xd corners(2, 4);
  const double h = 0.1;
  const double xy[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  for (int c = 0; c < 4; ++c) {
    const vpColVector X = tag.wMo * vpColVector({xy[c][0], xy[c][1], 0.0, 1.0});
    Eigen::Vector2d q;
    cam.project(Eigen::Vector3d(X[0], X[1], X[2]), q);
    corners.col(c) = q;
  }
  imaging::AprilTagCorners detector({0});
  if (!detector.initialise(I, corners)) state.SkipWithError(detector.status().message.c_str());
  Eigen::Matrix2Xd p;
  for (auto _ : state) {
    if (!detector.detect(I, p)) state.SkipWithError(detector.status().message.c_str());
    benchmark::DoNotOptimize(p.data());
  }
}
BENCHMARK(BM_DetectAprilTag)->Unit(benchmark::kMillisecond);

class StillFrames final : public imaging::FrameSource {
 public:
  StillFrames(imaging::Renderer& r, const imaging::Scene& s) : r_(r), s_(s) {}
  bool grab(vpImage<unsigned char>& I) override {
    r_.render(s_, vpHomogeneousMatrix(), ++k_, I);
    return true;
  }

 private:
  imaging::Renderer& r_;
  const imaging::Scene& s_;
  std::uint64_t k_ = 0;
};

// The IBVS law of the loop benchmarks: the desired image the first one shifted by 5 px, the desired
// interaction matrix, every range `rho`.
struct ShiftedGoalLaw {
  servo::FixedImageReference reference;
  servo::IbvsController controller;
  static Eigen::Matrix2Xd shifted(Eigen::Matrix2Xd p) {
    p.row(0).array() += 5.0;
    return p;
  }
  static servo::IbvsControllerOptions options() {
    servo::IbvsControllerOptions o;
    o.interaction = servo::Interaction::desired;
    return o;
  }
  ShiftedGoalLaw(const camera::UnifiedCamera& cam, const Eigen::Matrix2Xd& first, double rho)
      : reference(cam, shifted(first), Eigen::VectorXd::Constant(first.cols(), rho)), controller(cam, reference, options()) {}
};

// One period of an image-in-the-loop IBVS: render the frame, track 8 dots, undistort, the control law.
void BM_ImageLoopIteration(benchmark::State& state) {
  const camera::UnifiedRadTanCamera cam(camera::UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600),
                                        camera::RadTanDistortion{-0.1, 0.02, 0.001, -0.0005}, 0.5);
  imaging::Renderer r(cam, sensor());
  const imaging::Scene scene = dots(8);
  StillFrames frames(r, scene);
  imaging::DotTracker tracker;
  imaging::ImagePointSource source(frames, tracker, cam, projections(cam, scene, vpHomogeneousMatrix()));
  servo::PointMeasurement m;
  source.measure(m);
  ShiftedGoalLaw law(cam.ideal(), m.pixels, 0.51);
  common::Vector6d v;
  double t = 0;
  for (auto _ : state) {
    if (!source.measure(m)) state.SkipWithError(source.problem().c_str());
    law.controller.update(t += 0.04, m, v);
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["budget_30Hz_ms"] = 33.3;
}
BENCHMARK(BM_ImageLoopIteration)->Unit(benchmark::kMillisecond);

// One period of `uvs plan`'s image loop: render (the full frame, or the detector's regions), detect (dots kept
// by identity, or tags by id), undistort, the IBVS law; the camera sways a few centimetres.
void planPeriod(benchmark::State& state, const char* scenario, bool regions) {
  experiments::PlanScenario sc = experiments::PlanScenario::defaults();
  if (scenario) sc = experiments::PlanScenario::fromJson(io::loadDocument(std::string(UVS_EXAMPLES) + "/images/" + scenario), scenario);
  sc.measurement.regions = regions;
  const camera::UnifiedRadTanCamera cam = sc.camera.makeReal();
  Eigen::Matrix3Xd points(3, Eigen::Index(sc.points.size()));
  for (std::size_t i = 0; i < sc.points.size(); ++i) points.col(Eigen::Index(i)) = sc.points[i];
  const vpHomogeneousMatrix wMcd = sc.desired.wMc();
  int k = 0;
  const auto cMw = [&k] {
    return vpHomogeneousMatrix(0.01 * std::sin(0.05 * k), 0.005 * std::cos(0.07 * k), 0.0, 0.0, 0.02 * std::sin(0.03 * k), 0.0);
  };
  experiments::SimulatedImaging imaging(sc.measurement, cam, points, {vpHomogeneousMatrix(), wMcd.inverse()},
                                0.5 * Eigen::Vector3d(wMcd[0][3], wMcd[1][3], wMcd[2][3]), cMw, 7, Eigen::Matrix2Xd(), {}, {});
  // The features' motion from frame to frame, as the plan loop hands the tracker the planned image
  // trajectory's step (here the true one: the camera's sway is not planned).
  imaging.images().setMotion([&](int frame, Eigen::Matrix2Xd& displacement) {
    const int now = k;
    k = frame - 1;
    const Eigen::Matrix2Xd before = imaging.project(cMw());
    k = frame;
    displacement = imaging.project(cMw()) - before;
    k = now;
    return displacement.allFinite();
  });
  servo::PointMeasurement m;
  if (!imaging.source().measure(m)) state.SkipWithError(imaging.images().problem().c_str());
  ShiftedGoalLaw law(cam.ideal(), m.pixels, 0.45);
  common::Vector6d v;
  double t = 0;
  for (auto _ : state) {
    ++k;
    if (!imaging.source().measure(m)) state.SkipWithError(imaging.images().problem().c_str());
    law.controller.update(t += 0.02, m, v);
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["rms_px"] = imaging.stats().rms_px;
}
BENCHMARK_CAPTURE(planPeriod, dots_regions, "plan_images.yaml", true)->Name("plan_dots_1600x1200_period/uvs")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(planPeriod, dots_full, "plan_images.yaml", false)->Name("plan_dots_1600x1200_period/full_frame")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(planPeriod, tags_regions, "plan_tags.yaml", true)->Name("plan_tags_800x600_period/uvs")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(planPeriod, tags_full, "plan_tags.yaml", false)->Name("plan_tags_800x600_period/full_frame")->Unit(benchmark::kMillisecond);

}  // namespace
