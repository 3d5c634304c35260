// uvs camera FILE: what uvs reads in a calibration file (model, parameters, field of view, the image region
// where the model is valid), and with --project / --lift the model applied to stdin, a line each, so that a
// user checks in seconds that uvs reads the file as their calibration tool does.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include "Command.h"
#include "uvs/common/Error.h"
#include "uvs/io/CameraCalibrationFile.h"

namespace uvs::app {

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

class CameraCommand final : public Command {
 public:
  CameraCommand() : Command(spec()) {}

 protected:
  void addOptions(CLI::App& cmd) override {
    cmd.add_option("file", file_, "Calibration file: CamOdoCal YAML, kalibr camchain, OpenCV, ROS camera_info, ViSP XML")
        ->required();
    cmd.add_option("--camera", camera_, "The camchain entry or ViSP camera name")->capture_default_str();
    auto* p = cmd.add_flag("--project", project_, "Read 'x y z' lines (camera frame) from stdin, write 'u v' (nan nan outside the domain)");
    auto* l = cmd.add_flag("--lift", lift_, "Read 'u v' lines from stdin, write the unit bearing 'x y z' (nan nan nan outside the domain)");
    p->excludes(l);
  }

  int run() override {
    const auto cam = io::readCentralCamera(file_, camera_);
    if (project_ || lift_) return apply(*cam);
    say("uvs camera: %s: %s, %d x %d\n", file_.c_str(), cam->model().c_str(), cam->width(), cam->height());
    const auto names = cam->parameterNames();
    const Eigen::VectorXd q = cam->parameters();
    for (std::size_t i = 0; i < names.size(); ++i)
      say("uvs camera:   %-6s %.17g\n", names[i].c_str(), q(static_cast<Eigen::Index>(i)));
    say("uvs camera: projects points up to %.2f deg from the optical axis\n", cam->maxIncidence() * kDegPerRad);
    const auto fov = cam->fieldOfView();
    // The pixels that lift, on a grid of every 4th pixel, and the largest incidence among them.
    int total = 0, lifted = 0;
    double widest = 0;
    for (int v = 0; v < cam->height(); v += 4)
      for (int u = 0; u < cam->width(); u += 4) {
        ++total;
        Eigen::Vector3d s;
        if (!cam->lift(Eigen::Vector2d(u, v), s)) continue;
        ++lifted;
        widest = std::max(widest, std::acos(std::clamp(s.z(), -1.0, 1.0)));
      }
    say("uvs camera: field of view: up to %.2f deg from the axis (%.1f deg across); the image border lifts at %.1f %% "
        "of its pixels, up to %.2f deg\n",
        widest * kDegPerRad, 2 * widest * kDegPerRad, 100 * fov.border_lifted, fov.max_incidence * kDegPerRad);
    say("uvs camera: valid region: %.1f %% of the image lifts to a ray the model projects back onto its pixel\n",
        100.0 * lifted / std::max(total, 1));
    return kSuccess;
  }

 private:
  // One result line per input line; a line that is not 3 (project) or 2 (lift) numbers stops with its number.
  int apply(const camera::CentralCamera& cam) const {
    std::string line;
    int number = 0;
    std::ostringstream out;
    out.precision(17);
    while (std::getline(std::cin, line)) {
      ++number;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::istringstream in(line);
      double a[3];
      const int want = project_ ? 3 : 2;
      for (int k = 0; k < want; ++k)
        if (!(in >> a[k])) throw common::InputError("stdin line " + std::to_string(number) + ": expected " +
                                                    std::to_string(want) + " numbers");
      std::string rest;
      if (in >> rest) throw common::InputError("stdin line " + std::to_string(number) + ": more than " +
                                               std::to_string(want) + " numbers");
      if (project_) {
        Eigen::Vector2d p;
        if (cam.project(Eigen::Vector3d(a[0], a[1], a[2]), p)) out << p.x() << ' ' << p.y() << '\n';
        else out << "nan nan\n";
      } else {
        Eigen::Vector3d s;
        if (cam.lift(Eigen::Vector2d(a[0], a[1]), s)) out << s.x() << ' ' << s.y() << ' ' << s.z() << '\n';
        else out << "nan nan nan\n";
      }
    }
    std::cout << out.str();  // nothing written before every line was read
    return kSuccess;
  }

  static CommandSpec spec() {
    CommandSpec s{{"camera"},
                  "What uvs reads in a camera calibration file (model, parameters, field of view, valid image region); "
                  "with --project or --lift, the model applied to stdin",
                  "",
                  ""};
    s.scenario_file = false;
    s.dump_scenario = false;
    s.seeded = false;
    s.run_folder = false;
    return s;
  }

  std::string file_, camera_ = "cam0";
  bool project_ = false, lift_ = false;
};

}  // namespace

std::unique_ptr<Command> makeCameraCommand() { return std::make_unique<CameraCommand>(); }

}  // namespace uvs::app
