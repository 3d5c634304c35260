#include "experiments/ibvs/IbvsScenario.h"

#include <limits>

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

namespace {
constexpr NamedValue<servo::Interaction> kInteractions[] = {
    {"current", servo::Interaction::current}, {"desired", servo::Interaction::desired}, {"mean", servo::Interaction::mean}};
constexpr double kInf = std::numeric_limits<double>::infinity();
}

IbvsScenario IbvsScenario::defaults() {
  IbvsScenario s;
  s.name = "ibvs-fisheye-large-rotation";
  s.description =
      "Eye-in-hand IBVS of a fisheye camera (unified model, xi = 1) with the seed paper's K (eq. 32) and an "
      "800x600 image. Eight points on two squares (0.2 m and 0.1 m wide, 0.1 m apart in depth), desired view "
      "0.35 m in front. The camera starts 0.75 m away, rotated 72 deg about an oblique axis so that the target "
      "lies about 60 deg off its optical axis: the fisheye sees every point, a perspective camera with the same "
      "K sees at most one of them.";
  s.camera = CameraConfig{};  // 400, 400, 400, 300, xi = 1, 800x600
  s.points = {{-0.1, -0.1, 0.0}, {0.1, -0.1, 0.0}, {0.1, 0.1, 0.0},    {-0.1, 0.1, 0.0},
              {-0.05, -0.05, -0.1}, {0.05, -0.05, -0.1}, {0.05, 0.05, -0.1}, {-0.05, 0.05, -0.1}};
  s.desired.position = {0.0, 0.0, -0.35};
  s.desired.axis = {0.0, 0.0, 1.0};
  s.desired.angle_deg = 0.0;
  s.initial.position = {0.25, -0.15, -0.7};
  s.initial.axis = {0.3, -1.0, 0.45};
  s.initial.angle_deg = 72.0;
  s.seed = 1;
  return s;
}

IbvsScenario IbvsScenario::fromJson(const nlohmann::json& doc, const std::string& source) {
  IbvsScenario s = defaults();
  ObjectReader r(doc, source);
  readScenarioHeader(r, s.name, s.description, s.seed);
  s.camera.read(r.child("camera"));
  r.vector3List("points", s.points, 4);
  s.initial.read(r.child("initial"));
  s.desired.read(r.child("desired"));
  {
    ObjectReader c = r.child("control");
    c.number("gain", s.control.gain, 0.0, 1000.0, true);
    c.choice("interaction", s.control.interaction, kInteractions);
    c.number("max_linear_speed", s.control.max_linear_speed, 0.0, kInf);
    c.number("max_angular_speed", s.control.max_angular_speed, 0.0, kInf);
    c.finish();
  }
  {
    ObjectReader c = r.child("simulation");
    c.number("dt", s.simulation.dt, 0.0, 10.0, true);
    c.integer("max_iterations", s.simulation.max_iterations, 1, 10000000);
    c.number("convergence_px", s.simulation.convergence_px, 0.0, kInf, true);
    c.number("image_margin_px", s.simulation.image_margin_px, 0.0, kInf);
    c.finish();
  }
  s.noise.read(r.child("noise"));
  s.measurement.read(r.child("measurement"), false, true);
  s.faults.read(r.child("faults"));
  s.faults.checkFeatures(r, s.points.size());
  r.boolean("perspective_baseline", s.perspective_baseline);
  r.finish();
  for (std::size_t i = 0; i < s.points.size(); ++i)
    if (!s.points[i].allFinite()) r.fail("points", "item " + std::to_string(i + 1) + " is not finite");
  return s;
}

nlohmann::json IbvsScenario::toJson() const {
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : points) pts.push_back({p.x(), p.y(), p.z()});
  return {{"name", name},
          {"description", description},
          {"seed", seed},
          {"camera", camera.toJson()},
          {"points", pts},
          {"initial", initial.toJson()},
          {"desired", desired.toJson()},
          {"control",
           {{"gain", control.gain},
            {"interaction", nameOf(control.interaction, kInteractions)},
            {"max_linear_speed", control.max_linear_speed},
            {"max_angular_speed", control.max_angular_speed}}},
          {"simulation",
           {{"dt", simulation.dt},
            {"max_iterations", simulation.max_iterations},
            {"convergence_px", simulation.convergence_px},
            {"image_margin_px", simulation.image_margin_px}}},
          {"noise", noise.toJson()},
          {"measurement", measurement.toJson()},
          {"faults", faults.toJson()},
          {"perspective_baseline", perspective_baseline}};
}

void IbvsScenario::checkGeometry(const std::string& source) const {
  if (points.size() < 4)
    throw common::InputError(source + ": points: needs at least 4 points (got " + std::to_string(points.size()) + ")");
  const camera::AnyCamera cam = camera.controller();
  checkPointsVisible(source, "initial", *cam, points, initial.wMc(), simulation.image_margin_px);
  checkPointsVisible(source, "desired", *cam, points, desired.wMc(), simulation.image_margin_px);
}

}  // namespace uvs::experiments
