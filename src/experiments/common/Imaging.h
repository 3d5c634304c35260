#pragma once
/// \file Imaging.h
/// The `measurement` key of the eye-in-hand and arm scenarios, and the image pipeline of a simulated camera:
/// the scenario's points drawn as dots (or a planar target's AprilTag), rendered by uvs::imaging::Renderer
/// from the simulator's true pose, detected (vpDot2 or AprilTag corners), mapped to the ideal camera's pixels
/// and scored against the true projections.
///
/// Schema (every key optional):
/// \code
/// measurement:
///   source: geometric | images      (geometric: exact projections plus the scenario's pixel noise)
///   detector: dots | apriltag       (apriltag: uvs homography, whose points become the corners of one 36h11
///                                    tag on their plane (aprilTagCorners), and uvs plan's tag scenes (its
///                                    `tags`, the default there); dot keys are refused)
///   dot_radius_m: number > 0        (default: 0.3 x the smallest separation of two points' lines of sight at the start and at the goal)
///   dot_normal: [x, y, z]           (world frame; default: each dot faces the middle of the camera centres)
///   texture: path                   (an image on a rectangle behind the dots, 1.6 x their extent)
///   supersampling: 1..8 (3)   blur_sigma_px: (0.7)   noise_sigma: gray levels (2)   vignetting: [0, 1) (0.15)
///   video: bool (true)              (run.avi, MJPG)
///   regions: bool                   (render only where the detector looks, its regions of interest about
///                                    each feature's prediction, and detect tags in those crops; the rest of
///                                    the frame flat background. Default: when no video or frames are kept,
///                                    as in every study)
///   record_frames: bool (false)     (frames/%06d.png, lossless, and replay.json: `uvs replay run/replay.json`)
///   desired: taught | projected     (uvs ibvs, uvs homography: the desired image detected at the goal, or the
///                                    true projections; see Desired)
///   teach_frames: 1..1000 (1)        (the same two: a taught image averages that many frames' detections)
///   keep_identities: bool (true)     (uvs plan: dots predicted along the planned image trajectory, set aside
///                                    when two come too close to tell apart, re-acquired; tags left out in a
///                                    frame they are not found in; the IBVS goes on with the others while its
///                                    task keeps full rank)
/// \endcode

#include <visp3/core/vpHomogeneousMatrix.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uvs/camera/UnifiedRadTanCamera.h"
#include "uvs/imaging/Detection.h"
#include "uvs/imaging/FrameRecorder.h"
#include "uvs/imaging/Renderer.h"
#include "uvs/io/ScenarioReader.h"
#include "experiments/common/Config.h"
#include "uvs/report/Plot.h"

namespace uvs::experiments {

/// The AprilTag id of a simulated planar target (uvs homography's).
constexpr int kTagId = 0;

struct MeasurementConfig {
  enum class Source { geometric, images };
  enum class Detector { dots, apriltag };
  Source source = Source::geometric;
  Detector detector = Detector::dots;
  double dot_radius_m = 0.0;  ///< 0: automatic
  std::optional<Eigen::Vector3d> dot_normal;
  std::string texture;        ///< resolved path; empty: none
  imaging::SensorModel sensor = imaging::SensorModel::typical();
  bool video = true;
  bool record_frames = false;
  std::optional<bool> regions;  ///< unset: when the run keeps no video and no frames
  /// The desired image of a loop on images: taught (rendered and detected at the desired pose: the detector's
  /// bias is in both images and cancels at the goal) or projected (the true projections of the points, as a
  /// model would predict them: the bias is not corrected, and moves the goal the loop converges to).
  enum class Desired { taught, projected } desired = Desired::taught;
  /// A taught desired image is the mean of this many detections, each on a frame of its own noise (the
  /// camera held still at the goal).
  int teach_frames = 1;
  /// Dots tracked with their identities kept (imaging::DotTrackerOptions::keep_identities): predicted along
  /// the loop's reference, set aside when too close to tell apart, re-acquired; the loop goes on with the
  /// features measured. Set (true) by the experiments that take the key (uvs plan); unset elsewhere.
  std::optional<bool> keep_identities;
  /// Set by the experiment, not read: the ids of a tag scene's tags in the points' order (the corners of the
  /// k-th are points 4 k .. 4 k + 3), assigned by id and decoded orientation. Empty: the single tag kTagId of
  /// a planar target, its corners assigned to the nearest expected ones.
  std::vector<int> tag_ids;

  bool images() const { return source == Source::images; }
  /// `allow_apriltag`: whether the experiment has a planar target for it; `allow_desired`: whether it takes
  /// `desired` (a loop with one desired image). \throws InputError.
  void read(io::ObjectReader r, bool allow_apriltag, bool allow_desired = false);
  nlohmann::json toJson() const;
};

/// The scenario names of the detectors.
inline constexpr io::NamedValue<MeasurementConfig::Detector> kDetectorNames[] = {
    {"dots", MeasurementConfig::Detector::dots}, {"apriltag", MeasurementConfig::Detector::apriltag}};

/// Detection error against the truth (real pixels) along a run, and the per-point samples of the bias figure.
struct DetectionStats {
  int frames = 0;
  double rms_px = 0.0, max_px = 0.0;
  double sum_sq = 0.0;
  long samples = 0;
  /// (true u, true v, error u, error v) of every point in every k-th frame.
  std::vector<Eigen::Vector4d> bias;
  void add(const Eigen::Matrix2Xd& truth, const Eigen::Matrix2Xd& detected, int frame);
  nlohmann::json toJson() const;
};

/// What an image run leaves for its report.
struct ImagingOutcome {
  bool used = false;               ///< the run measured on images
  DetectionStats detection;
  std::vector<imaging::FrameSnapshot> frames;  ///< the first, middle and last frame
  Eigen::Matrix2Xd desired_real;   ///< the desired features in real pixels (drawn on the frames)
  int video_frames = 0;
  double dot_radius_m = 0.0;
  std::string problem;             ///< the detector's last problem (a lost or merged dot), empty if none
  Eigen::Matrix2Xd start_pixels;   ///< where the detector started in frame 0 (real pixels)
  std::vector<Eigen::Matrix2Xd> detections;  ///< the detector's real pixels in every frame (NaN: not found)
  nlohmann::json toJson() const;
};

/// A hidden folder beside a run folder where a run streams its video and frames while it runs; moved into
/// the run folder when it is written, removed otherwise.
class MediaStaging {
 public:
  explicit MediaStaging(const std::filesystem::path& run_folder);
  ~MediaStaging();
  MediaStaging(const MediaStaging&) = delete;
  MediaStaging& operator=(const MediaStaging&) = delete;
  std::filesystem::path video() const { return dir_ / "run.avi"; }
  std::filesystem::path frames() const { return dir_ / "frames"; }
  std::filesystem::path path(const std::string& name) const { return dir_ / name; }
  /// Moves everything staged to `destination(name)` (a RunFolder's path()).
  void moveInto(const std::function<std::filesystem::path(const std::string&)>& destination);

 private:
  std::filesystem::path dir_;
};

/// The summary's `measurement` entry: the source that ran and, for images, the detection error along the run.
nlohmann::json measurementJson(const MeasurementConfig& config, const ImagingOutcome& outcome);

/// What an image run adds to its folder (nothing when the run was geometric): frames.png, bias.png,
/// features.csv (the detector's pixels, featuresCsv) and, with record_frames, replay.json: the `uvs replay`
/// scenario that runs the recorded frames through the same detector (run.avi, with its overlays, is for people).
/// `prefix` starts every file name (a stereo rig's "left_", "right_"), `frames` names the recorded frames'
/// folder in replay.json.
void writeImagingRecord(const std::function<std::filesystem::path(const std::string&)>& destination,
                        const ImagingOutcome& outcome, const CameraConfig& camera, const MeasurementConfig& config,
                        const std::string& title, const std::string& prefix = "",
                        const std::string& frames = "frames");

/// The detector's real pixels and their ideal (undistorted) pixels, a row per frame: frame, u0, v0, u1, v1,
/// ..., ideal_u0, ideal_v0, ... (empty cells where a point was not found or is outside the calibration).
std::string featuresCsv(const std::vector<Eigen::Matrix2Xd>& detections, const camera::CentralCamera& camera);

/// The image pipeline of one simulated camera.
class SimulatedImaging {
 public:
  /// With `detector: apriltag` the points are the corners of tags' black squares, 4 a tag, the scene those
  /// tags alone: of the tags config.tag_ids (their corners in tagCorners' order), else of tag kTagId
  /// (aprilTagCorners). Otherwise:
  /// `w_points` (3 x n), the views (cMw) that size the dots, the point the dots face, the camera's pose provider cMw(), the pixels where the detector starts (the
  /// projections at the initial pose: `expected` real pixels) and the desired features drawn on the frames
  /// (real pixels, may be empty). `video` empty: none; `png_folder` empty: none.
  SimulatedImaging(const MeasurementConfig& config, const camera::CentralCamera& camera, const Eigen::Matrix3Xd& w_points,
                   const std::vector<vpHomogeneousMatrix>& views, const Eigen::Vector3d& w_facing, std::function<vpHomogeneousMatrix()> cMw, std::uint64_t seed,
                   const Eigen::Matrix2Xd& desired_real, const std::filesystem::path& video,
                   const std::filesystem::path& png_folder, std::optional<Eigen::Vector2d> dead_zone_centre = {},
                   double dead_zone_radius_px = 0.0);
  ~SimulatedImaging();
  servo::PointSource& source();
  imaging::ImagePointSource& images();
  const DetectionStats& stats() const { return stats_; }
  imaging::FrameRecorder* recorder() { return recorder_.get(); }
  double dotRadius() const { return dot_radius_m_; }
  /// Renders teach_frames frames at cMw and detects the points in each with a fresh detector started at their
  /// projections, and averages: the teach-by-showing image of a goal. Returns the ideal pixels (2 x n), false with `problem` set if a
  /// point was not found. `real` receives the detected real pixels, `radii` (if given) each feature's image
  /// radius (px, averaged likewise; empty for corners).
  bool detectAt(const vpHomogeneousMatrix& cMw, Eigen::Matrix2Xd& ideal, Eigen::Matrix2Xd& real, std::string& problem,
                Eigen::VectorXd* radii = nullptr);
  /// The last frame detectAt rendered (its last teach frame).
  const vpImage<unsigned char>& lastStill() const { return still_; }
  /// The same, keeping only the ideal pixels.
  bool detectAt(const vpHomogeneousMatrix& cMw, Eigen::Matrix2Xd& ideal, std::string& problem) {
    Eigen::Matrix2Xd real;
    return detectAt(cMw, ideal, real, problem);
  }
  /// The report's share of the run (frames kept, statistics); closes the video.
  ImagingOutcome finish();
  /// The real pixels of the points at cMw (NaN where not projectable).
  Eigen::Matrix2Xd project(const vpHomogeneousMatrix& cMw) const;

 private:
  class Frames;
  void addDots(const MeasurementConfig& config, const Eigen::Matrix3Xd& w_points,
               const std::vector<vpHomogeneousMatrix>& views, const Eigen::Vector3d& w_facing);
  camera::AnyCamera camera_;
  MeasurementConfig::Detector detector_kind_ = MeasurementConfig::Detector::dots;
  Eigen::Matrix3Xd points_;
  imaging::Scene scene_;
  double dot_radius_m_ = 0.0;
  std::unique_ptr<imaging::Renderer> renderer_;
  std::unique_ptr<Frames> frames_;
  std::unique_ptr<imaging::FeatureDetector> detector_;
  std::unique_ptr<imaging::ImagePointSource> source_;
  std::unique_ptr<imaging::FrameRecorder> recorder_;
  std::function<vpHomogeneousMatrix()> cMw_;
  std::vector<int> tag_ids_;
  DetectionStats stats_;
  Eigen::Matrix2Xd start_;
  std::vector<Eigen::Matrix2Xd> detections_;
  std::uint64_t seed_ = 0;
  int teach_frames_ = 1;
  int stills_ = 0;
  bool regions_ = false;
  vpImage<unsigned char> still_;
};

/// The detector a scenario names: vpDot2 dots, or AprilTag corners: of the tags `tag_ids` by id (left out of a
/// frame they are not found in when keep_identities), or of tag kTagId alone when none are given.
std::unique_ptr<imaging::FeatureDetector> makeDetector(MeasurementConfig::Detector detector, bool keep_identities = false,
                                                       const std::vector<int>& tag_ids = {});

/// The square AprilTag that stands for a planar target of points (3 x n, n >= 3, planar): on their plane,
/// centred on their centroid, with the corners' mean distance from it equal to the points', its x edge along
/// the world's x projected on the plane. Columns: the black square's corners in order around it.
Eigen::Matrix3Xd aprilTagCorners(const Eigen::Matrix3Xd& w_points);
/// The textured rectangle of tag `id` whose black square has `corners` (4 columns in order around it: the
/// printed tag's top-left, top-right, bottom-right, bottom-left, seen from the side it faces).
imaging::TexturedPlane aprilTagPlane(const Eigen::Matrix3Xd& corners, int id = kTagId);
/// The corners of a square tag's black square (3 x 4, in aprilTagPlane's order): its centre, the direction its
/// printed face looks towards (`facing`, any length > 0), the square's side (m). The tag's x edge (top-left to
/// top-right) is the world's x projected on its plane (the world's y when x is nearly normal to it) and its y
/// edge (top to bottom) is (-facing) x x: a camera with the world's axes looking at the face sees it upright.
Eigen::Matrix3Xd tagCorners(const Eigen::Vector3d& centre, const Eigen::Vector3d& facing, double side);

/// A PointSource that measures through `images` and adds the true ranges of `w_points` (the simulated depth
/// sensor of the IBVS runs, as the geometric source gives them).
class RangesFromTruth final : public servo::PointSource {
 public:
  RangesFromTruth(servo::PointSource& inner, const Eigen::Matrix3Xd& w_points, std::function<vpHomogeneousMatrix()> cMw)
      : inner_(inner), points_(w_points), cMw_(std::move(cMw)) {}
  bool measure(servo::PointMeasurement& out) override;

 private:
  servo::PointSource& inner_;
  const Eigen::Matrix3Xd& points_;
  std::function<vpHomogeneousMatrix()> cMw_;
};

/// The bias figure: arrows from the true projection of each dot's centre to its detected centroid (scaled),
/// and the error against the distance from the principal point.
void writeBiasFigure(const std::filesystem::path& png, const DetectionStats& stats, const camera::CentralCamera& camera,
                     const std::string& title);

/// The figures' arrow scale: a power of ten that draws the largest error `max_error` px as about `fraction`
/// of the image width (1 when there is none).
double arrowScale(double max_error, int width, double fraction);
/// One arrow from `from` along `scale` x `error`, as a segment of `curve` (NaN-separated).
void addArrow(report::Curve& curve, const Eigen::Vector2d& from, const Eigen::Vector2d& error, double scale);

/// The default dot radius: 0.3 x the smallest separation, over the views cMw, of two points' lines of sight
/// (their angle times the nearer range), so that dots do not overlap in those views.
double automaticDotRadius(const Eigen::Matrix3Xd& w_points, const std::vector<vpHomogeneousMatrix>& views);

}  // namespace uvs::experiments
