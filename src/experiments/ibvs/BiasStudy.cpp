#include "experiments/ibvs/BiasStudy.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "experiments/common/Imaging.h"
#include "experiments/ibvs/IbvsRun.h"
#include "uvs/imaging/Detection.h"
#include "uvs/imaging/Renderer.h"
#include "uvs/report/Csv.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"
#include "uvs/sim/SimulatedCamera.h"

namespace uvs::experiments {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kColumns = 9, kRows = 7;

// The grid: dots at `range` along the rays of a kColumns x kRows grid of pixels over the image (those the
// camera can lift), facing the camera centre.
std::vector<imaging::Disk> gridDots(const camera::CentralCamera& cam, double range, double radius) {
  std::vector<imaging::Disk> dots;
  const double mu = 0.06 * cam.width(), mv = 0.06 * cam.height();
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kColumns; ++c) {
      const Eigen::Vector2d p(mu + (cam.width() - 1 - 2 * mu) * c / (kColumns - 1),
                              mv + (cam.height() - 1 - 2 * mv) * r / (kRows - 1));
      Eigen::Vector3d ray;
      if (!cam.lift(p, ray) || !(ray.norm() > 0)) continue;
      ray.normalize();
      imaging::Disk d;
      d.centre = range * ray;
      d.normal = -ray;
      d.radius = radius;
      d.intensity = 0.85;
      dots.push_back(d);
    }
  return dots;
}

// The range of the scene's points at the desired pose (their median distance from the camera) and the radii
// studied: the scene's dot radius, twice and four times it.
void rangeAndRadii(const IbvsScenario& sc, BiasStudyResult& res) {
  const vpHomogeneousMatrix cdMw = sc.desired.wMc().inverse();
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(sc.points.size()));
  std::vector<double> ranges;
  for (std::size_t i = 0; i < sc.points.size(); ++i) {
    points.col(static_cast<Eigen::Index>(i)) = sc.points[i];
    ranges.push_back(sim::transformPoint(cdMw, sc.points[i]).norm());
  }
  std::nth_element(ranges.begin(), ranges.begin() + static_cast<long>(ranges.size() / 2), ranges.end());
  res.range_m = ranges[ranges.size() / 2];
  res.scene_dot_radius_m = sc.measurement.dot_radius_m > 0
                               ? sc.measurement.dot_radius_m
                               : automaticDotRadius(points, {sc.initial.wMc().inverse(), cdMw});
  res.radii_m = {res.scene_dot_radius_m, 2 * res.scene_dot_radius_m, 4 * res.scene_dot_radius_m};
}

// The grid dots detected in the noise-free frame I (NaN where lost: counted and named in `res`).
std::vector<Eigen::Vector2d> detectGrid(const vpImage<unsigned char>& I, const Eigen::Matrix2Xd& projected,
                                        double radius, BiasStudyResult& res) {
  const Eigen::Index n = projected.cols();
  // One tracker per dot: a grid dot lost (too small, at the border of the domain) does not lose the others.
  std::vector<Eigen::Vector2d> detected(static_cast<std::size_t>(n), Eigen::Vector2d(kNaN, kNaN));
  for (Eigen::Index i = 0; i < n; ++i) {
    imaging::DotTracker tracker;
    if (!tracker.initialise(I, projected.col(i))) {
      ++res.lost;
      res.problems.push_back("radius " + std::to_string(radius) + " m, grid dot " + std::to_string(i) + ": " +
                             tracker.status().message);
      continue;
    }
    detected[static_cast<std::size_t>(i)] = tracker.pixels().col(0);
  }
  return detected;
}

// The centroids of the detected dots in `noisy_frames` frames with sensor noise (rendered into I).
std::vector<std::vector<Eigen::Vector2d>> detectNoisy(imaging::Renderer& noisy_renderer, const imaging::Scene& scene,
                                                      const Eigen::Matrix2Xd& projected,
                                                      const std::vector<Eigen::Vector2d>& detected, int noisy_frames,
                                                      vpImage<unsigned char>& I) {
  const vpHomogeneousMatrix identity;  // the dots are given in the camera frame
  const Eigen::Index n = projected.cols();
  std::vector<std::vector<Eigen::Vector2d>> noisy(static_cast<std::size_t>(n));
  for (int f = 0; f < noisy_frames; ++f) {
    noisy_renderer.render(scene, identity, std::uint64_t(f) + 2, I);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!detected[static_cast<std::size_t>(i)].allFinite()) continue;
      imaging::DotTracker tracker;
      if (tracker.initialise(I, projected.col(i))) noisy[static_cast<std::size_t>(i)].push_back(tracker.pixels().col(0));
    }
  }
  return noisy;
}

// The sd of one dot's centroid over the noisy frames (per coordinate, pooled; NaN with fewer than two).
double noiseSd(const std::vector<Eigen::Vector2d>& s) {
  if (s.size() > 1) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : s) mean += p / double(s.size());
    double ss = 0;
    for (const auto& p : s) ss += (p - mean).squaredNorm();
    return std::sqrt(ss / (2.0 * double(s.size() - 1)));
  }
  return kNaN;
}

// The summary of the dots of one radius that vpDot2 found.
BiasRadius summariseRadius(const std::vector<BiasDot>& dots, double radius) {
  BiasRadius sum;
  sum.radius_m = radius;
  int nsd = 0;
  for (const BiasDot& b : dots) {
    if (b.radius_m != radius || !b.detected.allFinite()) continue;
    const double bias = (b.detected - b.projected).norm();
    sum.max_bias = std::max(sum.max_bias, bias);
    sum.mean_bias += bias;
    sum.max_area_bias = std::max(sum.max_area_bias, (b.area_centroid - b.projected).norm());
    sum.max_detector_error = std::max(sum.max_detector_error, (b.detected - b.area_centroid).norm());
    ++sum.dots;
    if (std::isfinite(b.noise_sd_px)) sum.mean_noise_sd += b.noise_sd_px, ++nsd;
  }
  if (sum.dots > 0) sum.mean_bias /= sum.dots;
  if (nsd > 0) sum.mean_noise_sd /= nsd;
  return sum;
}

// One radius: the grid's dots projected, outlined, detected without and with sensor noise, and summarised.
void studyRadius(const camera::CentralCamera& cam, imaging::Renderer& clean_renderer, imaging::Renderer& noisy_renderer,
                 double radius, int noisy_frames, BiasStudyResult& res) {
  const vpHomogeneousMatrix identity;  // the dots are given in the camera frame
  imaging::Scene scene;
  scene.disks = gridDots(cam, res.range_m, radius);
  const Eigen::Index n = static_cast<Eigen::Index>(scene.disks.size());
  Eigen::Matrix2Xd projected(2, n), area(2, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const imaging::Disk& d = scene.disks[static_cast<std::size_t>(i)];
    Eigen::Vector2d p;
    projected.col(i) = cam.project(d.centre, p) ? p : Eigen::Vector2d(kNaN, kNaN);
    const common::Result<Eigen::Vector2d> a = imaging::diskImageCentroid(cam, identity, d);
    area.col(i) = a ? *a : Eigen::Vector2d(kNaN, kNaN);
  }
  vpImage<unsigned char> I;
  clean_renderer.render(scene, identity, 1, I);
  const std::vector<Eigen::Vector2d> detected = detectGrid(I, projected, radius, res);
  const std::vector<std::vector<Eigen::Vector2d>> noisy =
      detectNoisy(noisy_renderer, scene, projected, detected, noisy_frames, I);
  for (Eigen::Index i = 0; i < n; ++i) {
    BiasDot b;
    b.radius_m = radius;
    b.projected = projected.col(i);
    b.detected = detected[static_cast<std::size_t>(i)];
    b.area_centroid = area.col(i);
    b.noise_sd_px = noiseSd(noisy[static_cast<std::size_t>(i)]);
    res.dots.push_back(b);
  }
  res.per_radius.push_back(summariseRadius(res.dots, radius));
}

// The loops: sensor noise off / on, desired image taught / projected.
void runBiasLoops(const IbvsScenario& sc, BiasStudyResult& res) {
  for (const bool noise : {false, true})
    for (const bool projected : {false, true}) {
      IbvsScenario s = sc;
      s.measurement.source = MeasurementConfig::Source::images;
      s.measurement.video = false;
      s.measurement.record_frames = false;
      if (!noise) s.measurement.sensor.noise_sigma = 0.0;
      s.measurement.desired = projected ? MeasurementConfig::Desired::projected : MeasurementConfig::Desired::taught;
      const IbvsOutcome o = simulateIbvs(s, *s.camera.controller(), s.seed);
      BiasLoop l;
      l.noise = noise;
      l.projected_desired = projected;
      l.label = std::string(noise ? "sensor noise" : "no sensor noise") + ", desired " + (projected ? "projected" : "taught");
      l.converged = o.converged;
      l.translation_error_m = o.final_translation_error_m;
      l.rotation_error_deg = o.final_rotation_error_deg;
      l.detection_rms_px = o.imaging.detection.rms_px;
      l.failure = o.failure;
      res.loops.push_back(l);
    }
}

// bias.csv: the three pixels of every grid dot and their differences.
std::string biasCsv(const BiasStudyResult& res, const Eigen::Vector2d& pp) {
  using namespace uvs::report;
  CsvTable csv({"radius_m", "u_projected", "v_projected", "u_detected", "v_detected", "u_area_centroid",
                "v_area_centroid", "distance_from_principal_point_px", "bias_px", "area_bias_px", "detector_error_px",
                "noise_sd_px"});
  for (const BiasDot& b : res.dots)
    csv.addRow({b.radius_m, b.projected.x(), b.projected.y(), b.detected.x(), b.detected.y(), b.area_centroid.x(),
                b.area_centroid.y(), (b.projected - pp).norm(), (b.detected - b.projected).norm(),
                (b.area_centroid - b.projected).norm(), (b.detected - b.area_centroid).norm(), b.noise_sd_px});
  return csv.text();
}

// summary.json: the range, the lost dots, each radius's summary and each loop's end.
nlohmann::json biasSummary(const IbvsScenario& sc, const BiasStudyResult& res) {
  nlohmann::json per_radius = nlohmann::json::array();
  for (const BiasRadius& r : res.per_radius)
    per_radius.push_back({{"dot_radius_m", r.radius_m},
                          {"dots", r.dots},
                          {"max_bias_px", r.max_bias},
                          {"mean_bias_px", r.mean_bias},
                          {"max_area_centroid_bias_px", r.max_area_bias},
                          {"max_detector_error_px", r.max_detector_error},
                          {"mean_noise_sd_px", r.mean_noise_sd}});
  nlohmann::json loops = nlohmann::json::array();
  for (const BiasLoop& l : res.loops)
    loops.push_back({{"loop", l.label},
                     {"converged", l.converged},
                     {"final_translation_error_m", l.translation_error_m},
                     {"final_rotation_error_deg", l.rotation_error_deg},
                     {"detection_rms_px", l.detection_rms_px},
                     {"failure", l.failure}});
  return {{"scenario", sc.name},
          {"range_m", res.range_m},
          {"scene_dot_radius_m", res.scene_dot_radius_m},
          {"grid", {{"columns", kColumns}, {"rows", kRows}}},
          {"lost_grid_dots", res.lost},
          {"problems", res.problems},
          {"radii", per_radius},
          {"loops", loops},
          {"note",
           "bias: detected centroid (noise-free frame) - projected centre; area: the "
           "centroid of the projected outline - projected centre (a perfect detector); "
           "detector error: detected - area centroid"}};
}

// The field at the largest radius: arrows from the projected centre (scaled) to the detected and outline centroids.
report::Axes biasField(const BiasStudyResult& res, const camera::AnyCamera& cam) {
  using namespace uvs::report;
  const double big = res.radii_m.back();
  const double scale = arrowScale(res.per_radius.back().max_bias, cam->width(), 0.08);
  char title[160];
  std::snprintf(title, sizeof title, "centroid - centre x%g: detected (blue), outline (red); r = %.3g m at %.2f m",
                scale, big, res.range_m);
  Axes field = imageAxes(title, cam->width(), cam->height());
  Curve det, area, tails;
  det.style = "b-2";
  area.style = "r|1";
  tails.style = "k o";
  for (const BiasDot& b : res.dots) {
    if (b.radius_m != big || !b.detected.allFinite()) continue;
    addArrow(det, b.projected, b.detected - b.projected, scale);
    addArrow(area, b.projected, b.area_centroid - b.projected, scale);
    tails.x.push_back(b.projected.x());
    tails.y.push_back(b.projected.y());
  }
  field.curves = {det, area, tails};
  field.legend = false;
  return field;
}

// The size of the biases against the distance from the principal point, at every radius, beside one frame's noise.
report::Axes biasRadial(const BiasStudyResult& res, const camera::AnyCamera& cam, const Eigen::Vector2d& pp) {
  using namespace uvs::report;
  Axes radial = lineAxes("|centroid - projected centre|",
                         "distance from the principal point (px)", "px");
  const char* colours[3] = {"b", "g", "r"};
  for (std::size_t k = 0; k < res.radii_m.size(); ++k) {
    Curve d, a;
    char label[64];
    std::snprintf(label, sizeof label, "detected, r = %.3g m", res.radii_m[k]);
    d.label = label;
    d.style = std::string(colours[k % 3]) + " o";
    std::snprintf(label, sizeof label, "outline, r = %.3g m", res.radii_m[k]);
    a.label = label;
    a.style = std::string(colours[k % 3]) + " +";
    for (const BiasDot& b : res.dots) {
      if (b.radius_m != res.radii_m[k] || !b.detected.allFinite()) continue;
      d.x.push_back((b.projected - pp).norm());
      d.y.push_back((b.detected - b.projected).norm());
      a.x.push_back((b.projected - pp).norm());
      a.y.push_back((b.area_centroid - b.projected).norm());
    }
    radial.curves.push_back(d);
    radial.curves.push_back(a);
  }
  Curve noise;
  noise.label = "one frame's noise (sd), scene radius";
  noise.style = "k|1";
  if (const double sd = res.per_radius.front().mean_noise_sd; sd > 0) {
    noise.x = {0.0, 0.5 * std::hypot(cam->width(), cam->height())};
    noise.y = {sd, sd};
    radial.curves.push_back(noise);
  }
  radial.legend_corner = 2;
  return radial;
}

}  // namespace

BiasStudyResult runBiasStudy(const IbvsScenario& sc, int noisy_frames) {
  BiasStudyResult res;
  const camera::AnyCamera lens = sc.camera.sensor();
  const camera::CentralCamera& cam = *lens;
  rangeAndRadii(sc, res);

  imaging::SensorModel clean = sc.measurement.sensor;
  clean.noise_sigma = 0.0;
  imaging::Renderer clean_renderer(cam, clean), noisy_renderer(cam, sc.measurement.sensor);
  for (double radius : res.radii_m) studyRadius(cam, clean_renderer, noisy_renderer, radius, noisy_frames, res);

  runBiasLoops(sc, res);
  return res;
}

void writeBiasStudyFolder(const std::filesystem::path& out, const IbvsScenario& sc, const BiasStudyResult& res) {
  using namespace uvs::report;
  RunFolder folder(out);
  const camera::AnyCamera cam = sc.camera.sensor();
  const Eigen::Vector2d pp(cam->intrinsics().cx, cam->intrinsics().cy);
  const std::string csv = biasCsv(res, pp);
  folder.writeJson("summary.json", biasSummary(sc, res));
  folder.writeJson("scenario.json", sc.toJson());
  folder.writeText("bias.csv", csv);

  // The field at the largest radius (arrows from the projected centre, scaled) and the size against the distance.
  Figure f;
  f.columns = 2;
  f.width_px = 1700;
  f.height_px = 700;
  f.panels = {biasField(res, cam), biasRadial(res, cam, pp)};
  savePng(f, folder.path("bias.png"));
  folder.commit();
}

}  // namespace uvs::experiments
