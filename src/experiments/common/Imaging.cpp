#include "experiments/common/Imaging.h"

#include <visp3/core/vpException.h>
#include <visp3/io/vpImageIo.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <unistd.h>

#include "uvs/common/Error.h"
#include "uvs/report/Plot.h"
#include "uvs/sim/SimulatedCamera.h"

namespace uvs::experiments {

using io::NamedValue;
using io::ObjectReader;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr NamedValue<MeasurementConfig::Source> kSources[] = {{"geometric", MeasurementConfig::Source::geometric},
                                                              {"images", MeasurementConfig::Source::images}};
constexpr const auto& kDetectors = kDetectorNames;
constexpr NamedValue<MeasurementConfig::Desired> kDesired[] = {{"taught", MeasurementConfig::Desired::taught},
                                                               {"projected", MeasurementConfig::Desired::projected}};

using sim::transformPoint;
}  // namespace

void MeasurementConfig::read(ObjectReader r, bool allow_apriltag, bool allow_desired) {
  r.choice("source", source, kSources);
  if (r.has("desired") && !allow_desired)
    r.fail("desired", "this experiment's goal images are not one desired image (it takes no desired key)");
  r.choice("desired", desired, kDesired);
  r.choice("detector", detector, kDetectors);
  if (detector == Detector::apriltag && !allow_apriltag)
    r.fail("detector", "apriltag needs a planar target (uvs homography) or a scene of tags (uvs plan's tags); use dots");
  r.number("dot_radius_m", dot_radius_m, 0.0, 1.0, true);
  if (r.has("dot_normal")) {
    Eigen::Vector3d n;
    r.vector3("dot_normal", n);
    if (!(n.norm() > 0.0)) r.fail("dot_normal", "must be non-zero");
    dot_normal = n.normalized();
  }
  if (r.has("texture")) {
    r.text("texture", texture);
    std::filesystem::path file(texture);
    const std::filesystem::path dir = std::filesystem::path(r.source()).parent_path();
    if (file.is_relative() && !dir.empty() && std::filesystem::exists(dir / file)) file = dir / file;
    if (!std::filesystem::is_regular_file(file)) r.fail("texture", "no such image file: " + file.string());
    vpImage<unsigned char> probe;
    try {
      vpImageIo::read(probe, file.string());
    } catch (const vpException&) {
      r.fail("texture", "cannot read the image " + file.string());
    }
    if (probe.getWidth() < 2 || probe.getHeight() < 2) r.fail("texture", "the image " + file.string() + " is empty");
    texture = file.string();
  }
  if (detector == Detector::apriltag)
    for (const char* key : {"texture", "dot_radius_m", "dot_normal"})
      if (r.has(key)) r.fail(key, "is for dots: the apriltag target is one tag, its own texture");
  r.integer("supersampling", sensor.supersampling, 1, 8);
  r.number("blur_sigma_px", sensor.blur_sigma_px, 0.0, 20.0);
  r.number("noise_sigma", sensor.noise_sigma, 0.0, 100.0);
  r.number("vignetting", sensor.vignetting, 0.0, 0.99);
  r.boolean("video", video);
  r.boolean("record_frames", record_frames);
  if (r.has("regions")) {
    bool b = false;
    r.boolean("regions", b);
    regions = b;
  }
  if (r.has("teach_frames") && !allow_desired)
    r.fail("teach_frames", "this experiment teaches no desired image by averaging (it takes no teach_frames key)");
  r.integer("teach_frames", teach_frames, 1, 1000);
  if (r.has("keep_identities")) {
    if (!keep_identities) r.fail("keep_identities", "this experiment's loops track every dot or stop (it takes no keep_identities key)");
    bool keep = true;
    r.boolean("keep_identities", keep);
    keep_identities = keep;
  }
  r.finish();
}

nlohmann::json MeasurementConfig::toJson() const {
  nlohmann::json j = {{"source", io::nameOf(source, kSources)},
                      {"detector", io::nameOf(detector, kDetectors)},
                      {"supersampling", sensor.supersampling},
                      {"blur_sigma_px", sensor.blur_sigma_px},
                      {"noise_sigma", sensor.noise_sigma},
                      {"vignetting", sensor.vignetting},
                      {"video", video},
                      {"record_frames", record_frames}};
  if (desired != Desired::taught) j["desired"] = io::nameOf(desired, kDesired);  // only where it was allowed
  if (teach_frames != 1) j["teach_frames"] = teach_frames;
  if (regions) j["regions"] = *regions;
  if (keep_identities) j["keep_identities"] = *keep_identities;
  if (dot_radius_m > 0.0) j["dot_radius_m"] = dot_radius_m;
  if (dot_normal) j["dot_normal"] = {dot_normal->x(), dot_normal->y(), dot_normal->z()};
  if (!texture.empty()) j["texture"] = texture;
  return j;
}

void DetectionStats::add(const Eigen::Matrix2Xd& truth, const Eigen::Matrix2Xd& detected, int frame) {
  ++frames;
  for (Eigen::Index i = 0; i < truth.cols(); ++i) {
    if (!truth.col(i).allFinite() || !detected.col(i).allFinite()) continue;
    const Eigen::Vector2d e = detected.col(i) - truth.col(i);
    sum_sq += e.squaredNorm();
    ++samples;
    max_px = std::max(max_px, e.norm());
    if (frame % 5 == 0) bias.emplace_back(truth(0, i), truth(1, i), e.x(), e.y());
  }
  rms_px = samples > 0 ? std::sqrt(sum_sq / double(samples)) : 0.0;
}

nlohmann::json DetectionStats::toJson() const {
  return {{"frames", frames}, {"detection_rms_px", rms_px}, {"detection_max_px", max_px}, {"point_samples", samples}};
}

double automaticDotRadius(const Eigen::Matrix3Xd& w_points, const std::vector<vpHomogeneousMatrix>& views) {
  double sep = std::numeric_limits<double>::infinity();
  for (const vpHomogeneousMatrix& cMw : views)
    for (Eigen::Index i = 0; i < w_points.cols(); ++i)
      for (Eigen::Index j = i + 1; j < w_points.cols(); ++j) {
        const Eigen::Vector3d a = transformPoint(cMw, w_points.col(i)), b = transformPoint(cMw, w_points.col(j));
        const double angle = std::atan2(a.cross(b).norm(), a.dot(b));
        sep = std::min(sep, angle * std::min(a.norm(), b.norm()));
      }
  return std::isfinite(sep) && sep > 0.0 ? 0.3 * sep : 0.01;
}

namespace {
// The square of half side h centred on c in the plane of unit normal n: x the world's x projected on the plane
// (its y when x is nearly normal to the plane), y = n x x; corners (-h, -h), (h, -h), (h, h), (-h, h).
Eigen::Matrix3Xd squareOnPlane(const Eigen::Vector3d& c, const Eigen::Vector3d& n, double h) {
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - n.x() * n;
  if (x.norm() < 0.3) x = Eigen::Vector3d::UnitY() - n.y() * n;
  x.normalize();
  const Eigen::Vector3d y = n.cross(x);
  Eigen::Matrix3Xd corners(3, 4);
  corners.col(0) = c - h * x - h * y;
  corners.col(1) = c + h * x - h * y;
  corners.col(2) = c + h * x + h * y;
  corners.col(3) = c - h * x + h * y;
  return corners;
}
}  // namespace

Eigen::Matrix3Xd aprilTagCorners(const Eigen::Matrix3Xd& w_points) {
  const Eigen::Vector3d c = w_points.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd((w_points.colwise() - c).transpose(), Eigen::ComputeThinV);
  double mean_radius = 0.0;
  for (Eigen::Index i = 0; i < w_points.cols(); ++i) mean_radius += (w_points.col(i) - c).norm();
  mean_radius /= double(w_points.cols());
  // Half the side: the corners' mean radius is the points'.
  return squareOnPlane(c, svd.matrixV().col(2), 0.5 * std::sqrt(2.0) * mean_radius);
}

Eigen::Matrix3Xd tagCorners(const Eigen::Vector3d& centre, const Eigen::Vector3d& facing, double side) {
  // The plane's normal away from the face, so that aprilTagPlane's texture is seen unmirrored from it.
  return squareOnPlane(centre, -facing.normalized(), 0.5 * side);
}

namespace {
// wMo with o's axes x, y, z (columns) at o.
vpHomogeneousMatrix poseFromAxes(const Eigen::Vector3d& x, const Eigen::Vector3d& y, const Eigen::Vector3d& z,
                                 const Eigen::Vector3d& o) {
  vpHomogeneousMatrix wMo;
  for (unsigned r = 0; r < 3; ++r) {
    wMo[r][0] = x(r);
    wMo[r][1] = y(r);
    wMo[r][2] = z(r);
    wMo[r][3] = o(r);
  }
  return wMo;
}
}  // namespace

imaging::TexturedPlane aprilTagPlane(const Eigen::Matrix3Xd& corners, int id) {
  imaging::TexturedPlane plane;
  const Eigen::Vector3d x = (corners.col(1) - corners.col(0)).normalized(), y0 = corners.col(3) - corners.col(0);
  const Eigen::Vector3d z = x.cross(y0).normalized(), y = z.cross(x);
  plane.wMo = poseFromAxes(x, y, z, corners.rowwise().mean());
  // The black square spans the central 8 of the texture's 10 cells.
  plane.width_m = plane.height_m = 1.25 * (corners.col(1) - corners.col(0)).norm();
  plane.texture = imaging::aprilTag36h11Image(id, 40);
  return plane;
}

// --- the simulated camera's frames ---------------------------------------------

class SimulatedImaging::Frames final : public imaging::FrameSource {
 public:
  Frames(SimulatedImaging& owner, std::uint64_t seed) : owner_(owner), seed_(seed) {}
  bool grab(vpImage<unsigned char>& I) override {
    const vpHomogeneousMatrix cMw = owner_.cMw_();
    // One noise seed per frame, from the run's seed and the frame index: the same run gives the same frames.
    const std::uint64_t seed = seed_ * 0x9E3779B97F4A7C15ULL + std::uint64_t(index_) + 1;
    if (owner_.regions_ && index_ > 0 && owner_.detector_->regions(boxes_))
      owner_.renderer_->render(owner_.scene_, cMw, seed, I, boxes_);
    else
      owner_.renderer_->render(owner_.scene_, cMw, seed, I);
    truth_ = owner_.project(cMw);
    ++index_;
    return true;
  }
  const Eigen::Matrix2Xd& truth() const { return truth_; }

 private:
  SimulatedImaging& owner_;
  std::uint64_t seed_;
  int index_ = 0;
  Eigen::Matrix2Xd truth_;
  std::vector<imaging::PixelBox> boxes_;
};

SimulatedImaging::SimulatedImaging(const MeasurementConfig& config, const camera::CentralCamera& camera,
                                   const Eigen::Matrix3Xd& w_points, const std::vector<vpHomogeneousMatrix>& views,
                                   const Eigen::Vector3d& w_facing,
                                   std::function<vpHomogeneousMatrix()> cMw, std::uint64_t seed,
                                   const Eigen::Matrix2Xd& desired_real, const std::filesystem::path& video,
                                   const std::filesystem::path& png_folder,
                                   std::optional<Eigen::Vector2d> dead_zone_centre, double dead_zone_radius_px)
    : camera_(camera), points_(w_points), cMw_(std::move(cMw)), tag_ids_(config.tag_ids), seed_(seed),
      teach_frames_(config.teach_frames) {
  detector_kind_ = config.detector;
  scene_.background = 0.1;
  if (detector_kind_ == MeasurementConfig::Detector::apriltag) {
    const std::vector<int> ids = config.tag_ids.empty() ? std::vector<int>{kTagId} : config.tag_ids;
    if (w_points.cols() != 4 * Eigen::Index(ids.size()))
      throw std::invalid_argument("SimulatedImaging: " + std::to_string(ids.size()) + " AprilTags have " +
                                  std::to_string(4 * ids.size()) + " corners, got " + std::to_string(w_points.cols()));
    for (std::size_t k = 0; k < ids.size(); ++k)
      scene_.planes.push_back(aprilTagPlane(w_points.middleCols(4 * Eigen::Index(k), 4), ids[k]));
  } else {
    addDots(config, w_points, views, w_facing);
  }
  imaging::SensorModel sensor = config.sensor;
  if (dead_zone_centre) {
    sensor.dead_zone_centre = *dead_zone_centre;
    sensor.dead_zone_radius_px = dead_zone_radius_px;
  }
  renderer_ = std::make_unique<imaging::Renderer>(*camera_, sensor);
  frames_ = std::make_unique<Frames>(*this, seed);
  detector_ = makeDetector(detector_kind_, config.keep_identities.value_or(false), tag_ids_);
  regions_ = config.regions.value_or(video.empty() && png_folder.empty());
  if (auto* tags = dynamic_cast<imaging::AprilTagCorners*>(detector_.get())) tags->setCropping(regions_);
  start_ = project(cMw_());
  source_ = std::make_unique<imaging::ImagePointSource>(*frames_, *detector_, *camera_, start_);
  if (!video.empty() || !png_folder.empty())
    recorder_ = std::make_unique<imaging::FrameRecorder>(video, png_folder, camera_->width(), camera_->height(), 25.0,
                                                         desired_real);
  source_->setObserver([this](const imaging::FrameView& view) {
    stats_.add(frames_->truth(), *view.detected, view.index);
    detections_.push_back(*view.detected);
    if (recorder_) recorder_->add(view.index, *view.image, *view.detected);
  });
}

void SimulatedImaging::addDots(const MeasurementConfig& config, const Eigen::Matrix3Xd& w_points,
                               const std::vector<vpHomogeneousMatrix>& views, const Eigen::Vector3d& w_facing) {
  dot_radius_m_ = config.dot_radius_m > 0.0 ? config.dot_radius_m : automaticDotRadius(w_points, views);
  for (Eigen::Index i = 0; i < w_points.cols(); ++i) {
    imaging::Disk d;
    d.centre = w_points.col(i);
    const Eigen::Vector3d towards = w_facing - d.centre;
    d.normal = config.dot_normal ? *config.dot_normal
                                 : (towards.norm() > 0 ? towards.normalized() : Eigen::Vector3d::UnitZ());
    d.radius = dot_radius_m_;
    d.intensity = 0.85;
    scene_.disks.push_back(d);
  }
  if (!config.texture.empty()) {
    imaging::TexturedPlane plane;
    vpImageIo::read(plane.texture, config.texture);
    const Eigen::Vector3d centre = w_points.rowwise().mean();
    const Eigen::Vector3d n = scene_.disks.front().normal;
    double extent = 0.0;
    for (Eigen::Index i = 0; i < w_points.cols(); ++i) extent = std::max(extent, (w_points.col(i) - centre).norm());
    // The plane a little behind the dots, facing the same way; o's z axis is -n (o looks at the scene).
    const Eigen::Vector3d z = -n;
    const Eigen::Vector3d helper = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d x = helper.cross(z).normalized(), y = z.cross(x);
    plane.wMo = poseFromAxes(x, y, z, centre - 0.25 * dot_radius_m_ * n);
    plane.width_m = plane.height_m = 3.2 * extent + 4.0 * dot_radius_m_;
    scene_.planes.push_back(std::move(plane));
  }
}

std::unique_ptr<imaging::FeatureDetector> makeDetector(MeasurementConfig::Detector detector, bool keep_identities,
                                                       const std::vector<int>& tag_ids) {
  using imaging::AprilTagCorners;
  if (detector == MeasurementConfig::Detector::apriltag)
    return tag_ids.empty() ? std::make_unique<AprilTagCorners>(std::vector<int>{kTagId})
                           : std::make_unique<AprilTagCorners>(tag_ids, AprilTagCorners::Assignment::by_id, keep_identities);
  imaging::DotTrackerOptions o;
  o.keep_identities = keep_identities;
  return std::make_unique<imaging::DotTracker>(o);
}

SimulatedImaging::~SimulatedImaging() = default;

servo::PointSource& SimulatedImaging::source() { return *source_; }
imaging::ImagePointSource& SimulatedImaging::images() { return *source_; }

Eigen::Matrix2Xd SimulatedImaging::project(const vpHomogeneousMatrix& cMw) const {
  Eigen::Matrix2Xd p(2, points_.cols());
  for (Eigen::Index i = 0; i < points_.cols(); ++i) {
    Eigen::Vector2d q;
    if (camera_->project(transformPoint(cMw, points_.col(i)), q))
      p.col(i) = q;
    else
      p.col(i).setConstant(kNaN);
  }
  return p;
}

bool RangesFromTruth::measure(servo::PointMeasurement& out) {
  const bool ok = inner_.measure(out);
  const vpHomogeneousMatrix cMw = cMw_();
  out.ranges.resize(points_.cols());
  for (Eigen::Index i = 0; i < points_.cols(); ++i) out.ranges(i) = transformPoint(cMw, points_.col(i)).norm();
  return ok;
}

bool SimulatedImaging::detectAt(const vpHomogeneousMatrix& cMw, Eigen::Matrix2Xd& ideal, Eigen::Matrix2Xd& real,
                                std::string& problem, Eigen::VectorXd* radii) {
  // Teaching holds the camera still: the mean of teach_frames detections, each on its own frame's noise.
  vpImage<unsigned char>& I = still_;
  const Eigen::Matrix2Xd expected = project(cMw);
  real.setZero(2, expected.cols());
  if (radii) radii->resize(0);
  for (int f = 0; f < teach_frames_; ++f) {
    renderer_->render(scene_, cMw, (seed_ ^ 0x5EED5EEDULL) * 0xBF58476D1CE4E5B9ULL + std::uint64_t(++stills_), I);
    const std::unique_ptr<imaging::FeatureDetector> detector = makeDetector(detector_kind_, false, tag_ids_);
    if (const common::Status found = detector->initialise(I, expected); !found) {
      problem = found.message;
      return false;
    }
    real += detector->pixels() / double(teach_frames_);
    if (radii) {
      const Eigen::VectorXd r = detector->radii();
      if (radii->size() == 0) radii->setZero(r.size());
      if (r.size() == radii->size()) *radii += r / double(teach_frames_);
    }
  }
  ideal.resize(2, real.cols());
  for (Eigen::Index i = 0; i < real.cols(); ++i) {
    Eigen::Vector2d p;
    if (!imaging::controllerPixel(*camera_, real.col(i), p)) {
      problem = "point " + std::to_string(i) + " outside the calibration's domain";
      return false;
    }
    ideal.col(i) = p;
  }
  return true;
}

ImagingOutcome SimulatedImaging::finish() {
  ImagingOutcome out;
  out.used = true;
  out.detection = stats_;
  out.dot_radius_m = dot_radius_m_;
  out.problem = source_->problem();
  out.start_pixels = start_;
  out.detections = std::move(detections_);
  if (recorder_) {
    recorder_->close();
    out.video_frames = recorder_->frames();
    for (const imaging::FrameSnapshot* f : recorder_->firstMiddleLast()) out.frames.push_back(*f);
    out.desired_real = recorder_->desired();
  }
  return out;
}

nlohmann::json ImagingOutcome::toJson() const {
  nlohmann::json j = detection.toJson();
  j["dot_radius_m"] = dot_radius_m;
  j["video_frames"] = video_frames;
  if (!problem.empty()) j["detector_problem"] = problem;
  return j;
}

nlohmann::json measurementJson(const MeasurementConfig& config, const ImagingOutcome& outcome) {
  nlohmann::json j = {{"source", io::nameOf(config.source, kSources)}};
  if (outcome.used) {
    j["detector"] = io::nameOf(config.detector, kDetectors);
    j.update(outcome.toJson());
  }
  return j;
}

MediaStaging::MediaStaging(const std::filesystem::path& run_folder) {
  const std::filesystem::path target = std::filesystem::absolute(run_folder);
  dir_ = target.parent_path() / ("." + target.filename().string() + ".media-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir_);
  std::filesystem::create_directories(dir_);
}

MediaStaging::~MediaStaging() {
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

void MediaStaging::moveInto(const std::function<std::filesystem::path(const std::string&)>& destination) {
  for (const auto& entry : std::filesystem::directory_iterator(dir_))
    std::filesystem::rename(entry.path(), destination(entry.path().filename().string()));
}

void writeImagingRecord(const std::function<std::filesystem::path(const std::string&)>& destination,
                        const ImagingOutcome& outcome, const CameraConfig& camera, const MeasurementConfig& config,
                        const std::string& title, const std::string& prefix, const std::string& frames_folder) {
  if (!outcome.used) return;
  const camera::AnyCamera real = camera.sensor();
  std::vector<const imaging::FrameSnapshot*> frames;
  for (const imaging::FrameSnapshot& f : outcome.frames) frames.push_back(&f);
  if (!frames.empty())
    imaging::writeFramesFigure(destination(prefix + "frames.png"), frames, outcome.desired_real, title);
  if (!outcome.detection.bias.empty()) writeBiasFigure(destination(prefix + "bias.png"), outcome.detection, real, title);
  {
    std::ofstream csv(destination(prefix + "features.csv"));
    csv << featuresCsv(outcome.detections, real);
    if (!csv) throw std::runtime_error("cannot write " + destination(prefix + "features.csv").string());
  }
  // run.avi has the features drawn over the frames (for people, not for a detector): replay.json only with the
  // lossless frames.
  if (!config.record_frames) return;
  nlohmann::json start = nlohmann::json::array();
  for (Eigen::Index i = 0; i < outcome.start_pixels.cols(); ++i)
    start.push_back({outcome.start_pixels(0, i), outcome.start_pixels(1, i)});
  const nlohmann::json replay = {
      {"name", title + "-replay"},
      {"description", "the frames this run recorded, through the same detector"},
      {"frames", frames_folder + "/%06d.png"},
      {"camera", camera.toJson()},
      {"detector", io::nameOf(config.detector, kDetectors)},
      {"start_pixels", start}};
  std::ofstream out(destination(prefix + "replay.json"));
  out << replay.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + destination(prefix + "replay.json").string());
}

std::string featuresCsv(const std::vector<Eigen::Matrix2Xd>& detections, const camera::CentralCamera& camera) {
  const Eigen::Index n = detections.empty() ? 0 : detections.front().cols();
  std::ostringstream s;
  s.precision(17);
  s << "frame";
  for (Eigen::Index i = 0; i < n; ++i) s << ",u" << i << ",v" << i;
  for (Eigen::Index i = 0; i < n; ++i) s << ",ideal_u" << i << ",ideal_v" << i;
  s << "\n";
  for (std::size_t k = 0; k < detections.size(); ++k) {
    const Eigen::Matrix2Xd& d = detections[k];
    s << k;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (d.col(i).allFinite())
        s << "," << d(0, i) << "," << d(1, i);
      else
        s << ",,";
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Vector2d ideal;
      if (d.col(i).allFinite() && imaging::controllerPixel(camera, d.col(i), ideal))
        s << "," << ideal.x() << "," << ideal.y();
      else
        s << ",,";
    }
    s << "\n";
  }
  return s.str();
}

double arrowScale(double max_error, int width, double fraction) {
  return max_error > 0.0 ? std::pow(10.0, std::floor(std::log10(fraction * width / max_error))) : 1.0;
}

void addArrow(report::Curve& curve, const Eigen::Vector2d& from, const Eigen::Vector2d& error, double scale) {
  curve.x.insert(curve.x.end(), {from.x(), from.x() + scale * error.x(), kNaN});
  curve.y.insert(curve.y.end(), {from.y(), from.y() + scale * error.y(), kNaN});
}

void writeBiasFigure(const std::filesystem::path& png, const DetectionStats& stats, const camera::CentralCamera& camera,
                     const std::string& title) {
  using namespace uvs::report;
  double max_e = 0.0;
  for (const Eigen::Vector4d& b : stats.bias) max_e = std::max(max_e, std::hypot(b(2), b(3)));
  const double scale = arrowScale(max_e, camera.width(), 0.06);
  Axes field = imageAxes(title + ": detected - projected centre, x" + std::to_string(static_cast<int>(scale)),
                         camera.width(), camera.height());
  Curve arrows;
  arrows.style = "b-1";
  Curve tails;
  tails.style = "k o";
  for (const Eigen::Vector4d& b : stats.bias) {
    addArrow(arrows, b.head<2>(), b.tail<2>(), scale);
    tails.x.push_back(b(0));
    tails.y.push_back(b(1));
  }
  field.curves = {arrows, tails};
  Axes radial = lineAxes("centroid error against the distance from the principal point", "distance (px)",
                         "|detected - projected| (px)");
  Curve pts;
  pts.style = "b o";
  const Eigen::Vector2d pp(camera.intrinsics().cx, camera.intrinsics().cy);
  for (const Eigen::Vector4d& b : stats.bias) {
    pts.x.push_back(std::hypot(b(0) - pp.x(), b(1) - pp.y()));
    pts.y.push_back(std::hypot(b(2), b(3)));
  }
  radial.curves = {pts};
  radial.legend = false;
  Figure f;
  f.columns = 2;
  f.width_px = 1600;
  f.height_px = 650;
  f.panels = {field, radial};
  savePng(f, png);
}

}  // namespace uvs::experiments
