// uvs plan photos: the main job on two photographs of a real target (experiments/plan/PhotoPlan.h): detect,
// match, estimate with the uncertainty, plan and certify or decline, and write what a user looks at and what
// a robot program reads.
#include <Eigen/Geometry>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "Command.h"
#include "experiments/plan/PhotoPlan.h"
#include "uvs/common/Error.h"

namespace uvs::app {

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

class PhotosCommand final : public Command {
 public:
  PhotosCommand() : Command(spec()) {}

 protected:
  void addOptions(CLI::App& cmd) override {
    cmd.add_option("--now", setup_.now_image, "The current view: a photo of the target")->required();
    cmd.add_option("--goal", setup_.goal_image, "The goal view: a photo of the same target")->required();
    cmd.add_option("--calibration", setup_.calibration,
                   "The camera's calibration file (OpenCV, ROS camera_info, kalibr, CamOdoCal, ViSP XML)")
        ->required();
    cmd.add_option("--camera", setup_.camera_entry, "The kalibr entry or ViSP camera name")->capture_default_str();
    cmd.add_option("--target", setup_.target,
                   "chessboard:COLSxROWS:SQUARE_M (inner corners), dots:COLSxROWS:SPACING_M[:light] or "
                   "apriltag:LAYOUT.yaml (36h11 tags: id, size, centre); its size gives the metric scale")
        ->required();
    cmd.add_option("--obstacle", obstacles_,
                   "x,y,z,r: a sphere in the current camera's frame (+Z along the optical axis, metres); repeatable");
    cmd.add_option("--baseline", baseline_,
                   "M[:E]: the scale from the robot's measured motion between the views instead of the target's size: "
                   "the distance M (m) between the two camera centres, E the bound of its relative error (default 0)");
    cmd.add_option("--pixel-sigma", setup_.pixel_sigma_px, "The detections' noise, px (your calibration's RMS error)")
        ->capture_default_str();
    cmd.add_option("--duration", setup_.duration_s, "The planned reference's duration, s")->capture_default_str();
    cmd.add_option("--image-margin", setup_.image_margin_px, "Planned pixels stay this far inside the image, px")
        ->capture_default_str();
  }

  int run() override {
    for (const std::string& o : obstacles_) setup_.obstacles.push_back(obstacle(o));
    if (!baseline_.empty()) parseBaseline(baseline_);
    const experiments::PhotoPlanOutcome o = experiments::planFromPhotos(setup_);
    experiments::writePhotoPlanFolder(options().out, setup_, o);
    const auto& p = o.decision;
    say("uvs plan photos: %s: %s, %zu features matched (%.0f ms to detect and match)\n", setup_.target.c_str(),
        o.camera->model().c_str(), o.features.ids.size(), o.detect_ms);
    if (p.estimated()) {
      const auto& e = p.estimate;
      const Eigen::Vector3d c = e.pose.d * e.scale;
      say("uvs plan photos: the goal camera at (%.3f, %.3f, %.3f) m, turned by %.2f deg (%s)\n", c.x(), c.y(), c.z(),
          Eigen::AngleAxisd(e.pose.R).angle() * kDegPerRad, p.uncertainty.c_str());
    }
    say("uvs plan photos: %.0f ms to estimate and plan\n", o.plan_ms);
    say("uvs plan photos: run folder %s\n", options().out.c_str());
    if (p.planned()) {
      say("uvs plan photos: planned and certified; the reference is %s/reference.csv\n", options().out.c_str());
      return kSuccess;
    }
    std::fprintf(stderr, "uvs plan photos: %s: %s\n", p.declined() ? "declined before moving" : "no plan",
                 p.status.message.c_str());
    return kGoalFailed;
  }

 private:
  // The numbers of a text split at `separator`; the option named in the error.
  static std::vector<double> numbers(const std::string& text, char separator, const std::string& option,
                                     const std::string& what) {
    std::vector<double> v;
    std::stringstream ss(text);
    for (std::string part; std::getline(ss, part, separator);) {
      try {
        std::size_t used = 0;
        v.push_back(std::stod(part, &used));
        if (used != part.size()) throw std::invalid_argument("trailing");
      } catch (const std::exception&) {
        throw common::InputError(option + " \"" + text + "\": " + what + " must be numbers");
      }
    }
    return v;
  }

  void parseBaseline(const std::string& text) {
    const std::vector<double> v = numbers(text, ':', "--baseline", "M[:E]");
    if (v.empty() || v.size() > 2) throw common::InputError("--baseline \"" + text + "\": M or M:E");
    setup_.baseline_m = v[0];
    if (v.size() == 2) setup_.baseline_relative_error = v[1];
  }

  static planning::Obstacle obstacle(const std::string& text) {
    const std::vector<double> v = numbers(text, ',', "--obstacle", "x,y,z,r");
    if (v.size() != 4) throw common::InputError("--obstacle \"" + text + "\": four numbers x,y,z,r");
    if (!(v[3] > 0)) throw common::InputError("--obstacle \"" + text + "\": the radius must be positive");
    return {Eigen::Vector3d(v[0], v[1], v[2]), v[3]};
  }

  static CommandSpec spec() {
    CommandSpec s{{"plan", "photos"},
                  "The main job on two photos of a real target: detect and match it, estimate the pose with its "
                  "uncertainty, plan and certify a path or decline, and write the reference a robot reads",
                  "",
                  "runs/plan-photos"};
    s.scenario_file = false;
    s.dump_scenario = false;
    s.seeded = false;
    s.loop_progress = false;
    return s;
  }

  experiments::PhotoPlanSetup setup_;
  std::vector<std::string> obstacles_;
  std::string baseline_;
};

}  // namespace

std::unique_ptr<Command> makePlanPhotosCommand() { return std::make_unique<PhotosCommand>(); }

}  // namespace uvs::app
