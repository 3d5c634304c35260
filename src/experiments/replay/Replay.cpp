#include "experiments/replay/Replay.h"

#include <chrono>
#include <memory>

#include "uvs/common/Error.h"
#include "uvs/imaging/Detection.h"
#include "uvs/report/RunFolder.h"

namespace uvs::experiments {

using io::ObjectReader;

namespace {
constexpr const auto& kDetectors = kDetectorNames;

// Tells the end of the recording from a detector's failure.
class EndAware final : public imaging::FrameSource {
 public:
  explicit EndAware(imaging::FrameSource& inner, int max_frames) : inner_(inner), max_(max_frames) {}
  bool grab(vpImage<unsigned char>& I) override {
    if ((max_ > 0 && read_ >= max_) || !inner_.grab(I)) {
      ended_ = true;
      return false;
    }
    ++read_;
    return true;
  }
  bool ended() const { return ended_; }
  int read() const { return read_; }

 private:
  imaging::FrameSource& inner_;
  int max_ = 0, read_ = 0;
  bool ended_ = false;
};
}  // namespace

ReplayScenario ReplayScenario::fromJson(const nlohmann::json& doc, const std::string& source) {
  ReplayScenario s;
  ObjectReader r(doc, source);
  r.text("name", s.name);
  r.text("description", s.description);
  if (!r.has("frames")) r.fail("frames", "is required: a pattern such as frames/%06d.png, or a video");
  r.text("frames", s.frames);
  const std::filesystem::path dir = std::filesystem::path(source).parent_path();
  if (std::filesystem::path(s.frames).is_relative() && !dir.empty()) s.frames = (dir / s.frames).string();
  s.camera.read(r.child("camera"));
  r.choice("detector", s.detector, kDetectors);
  const nlohmann::json& start = r.raw("start_pixels");
  if (!start.is_array() || start.empty()) r.fail("start_pixels", "must be a non-empty list of [u, v]");
  s.start_pixels.resize(2, static_cast<Eigen::Index>(start.size()));
  for (std::size_t i = 0; i < start.size(); ++i) {
    const nlohmann::json& p = start[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      r.fail("start_pixels", "entry " + std::to_string(i) + " must be [u, v]");
    const double u = p[0].get<double>(), v = p[1].get<double>();
    if (!(u >= 0 && v >= 0 && u <= s.camera.width - 1 && v <= s.camera.height - 1))
      r.fail("start_pixels", "entry " + std::to_string(i) + " is outside the " + std::to_string(s.camera.width) +
                                 "x" + std::to_string(s.camera.height) + " image");
    s.start_pixels.col(static_cast<Eigen::Index>(i)) = Eigen::Vector2d(u, v);
  }
  if (s.detector == MeasurementConfig::Detector::apriltag && s.start_pixels.cols() != 4)
    r.fail("start_pixels", "apriltag needs the tag's 4 corners (got " + std::to_string(s.start_pixels.cols()) + ")");
  r.integer("max_frames", s.max_frames, 1, 100000000);
  r.finish();
  return s;
}

nlohmann::json ReplayScenario::toJson() const {
  nlohmann::json start = nlohmann::json::array();
  for (Eigen::Index i = 0; i < start_pixels.cols(); ++i) start.push_back({start_pixels(0, i), start_pixels(1, i)});
  nlohmann::json j = {{"name", name},       {"description", description},
                      {"frames", frames},   {"camera", camera.toJson()},
                      {"detector", io::nameOf(detector, kDetectors)}, {"start_pixels", start}};
  if (max_frames > 0) j["max_frames"] = max_frames;
  return j;
}

ReplayOutcome replayFrames(const ReplayScenario& sc) {
  imaging::RecordedFrames recording(sc.frames);  // InputError if unreadable
  if (recording.width() != sc.camera.width || recording.height() != sc.camera.height)
    throw common::InputError(sc.frames + ": frames are " + std::to_string(recording.width()) + "x" +
                     std::to_string(recording.height()) + ", the camera " + std::to_string(sc.camera.width) + "x" +
                     std::to_string(sc.camera.height));
  const camera::AnyCamera camera = sc.camera.sensor();
  const std::unique_ptr<imaging::FeatureDetector> detector = makeDetector(sc.detector);
  EndAware frames(recording, sc.max_frames);
  imaging::ImagePointSource source(frames, *detector, *camera, sc.start_pixels);
  imaging::FrameRecorder keep({}, {}, sc.camera.width, sc.camera.height, 25.0, Eigen::Matrix2Xd());
  ReplayOutcome out;
  source.setObserver([&](const imaging::FrameView& view) {
    out.detections.push_back(*view.detected);
    keep.add(view.index, *view.image, *view.detected);
  });
  servo::PointMeasurement m;
  double busy = 0.0;
  for (;;) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = source.measure(m);
    busy += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!ok) {
      out.complete = frames.ended() && frames.read() > 0;
      if (!out.complete) out.problem = frames.read() == 0 ? "no frame in the recording" : source.problem();
      break;
    }
  }
  out.frames = static_cast<int>(out.detections.size());
  out.seconds_per_frame = out.frames > 0 ? busy / out.frames : 0.0;
  for (const imaging::FrameSnapshot* f : keep.firstMiddleLast()) out.snapshots.push_back(*f);
  return out;
}

void writeReplayRunFolder(const std::filesystem::path& out, const ReplayScenario& sc, const ReplayOutcome& o) {
  report::RunFolder folder(out);
  nlohmann::json summary = {{"scenario", sc.name},
                            {"frames", sc.frames},
                            {"detector", io::nameOf(sc.detector, kDetectors)},
                            {"frames_read", o.frames},
                            {"complete", o.complete},
                            {"problem", o.problem},
                            {"detection_ms_per_frame", 1e3 * o.seconds_per_frame}};
  folder.writeJson("summary.json", summary);
  folder.writeJson("scenario.json", sc.toJson());
  folder.writeText("features.csv", featuresCsv(o.detections, *sc.camera.sensor()));
  std::vector<const imaging::FrameSnapshot*> frames;
  for (const imaging::FrameSnapshot& f : o.snapshots) frames.push_back(&f);
  if (!frames.empty()) imaging::writeFramesFigure(folder.path("frames.png"), frames, Eigen::Matrix2Xd(), sc.name);
  folder.commit();
}

}  // namespace uvs::experiments
