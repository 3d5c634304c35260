#include "experiments/projective/CalibrationScenario.h"

namespace uvs::experiments {

using namespace uvs::io;
using namespace uvs::sim;

ProjectiveCalibrationScenario ProjectiveCalibrationScenario::fromJson(const nlohmann::json& doc, const std::string& source) {
  ProjectiveCalibrationScenario s;
  ObjectReader r(doc, source);
  readScenarioHeader(r, s.name, s.description, s.seed);
  r.choice("arm", s.arm, kArms);
  r.vector3List("markers", s.markers, 3);
  {
    const double sigma = s.trials.sigma_px;
    s.trials = defaultTrials(s.arm);  // the arm's own trial motions unless the file gives them
    s.trials.sigma_px = sigma;
    ObjectReader t = r.child("trials");
    t.jointAnglesDeg("base_q_deg", s.trials.base_q);
    t.integer("positions", s.trials.positions, 3, 1000);
    double step_deg = s.trials.step / kDeg;
    t.number("step_deg", step_deg, 0.0, 60.0, true);
    s.trials.step = step_deg * kDeg;
    t.integer("configurations", s.trials.configurations, 0, 100000);
    double range_deg = s.trials.configuration_range / kDeg;
    t.number("configuration_range_deg", range_deg, 0.0, 180.0, true);
    s.trials.configuration_range = range_deg * kDeg;
    t.finish();
  }
  {
    ObjectReader n = r.child("noise");
    n.number("sigma_px", s.trials.sigma_px, 0.0, 100.0);
    n.finish();
  }
  {
    ObjectReader v = r.child("validation");
    v.integer("configurations", s.validation_configurations, 1, 100000);
    v.number("range_deg", s.validation_range_deg, 0.0, 180.0, true);
    v.finish();
  }
  {
    ObjectReader c = r.child("calibration");
    c.integer("max_iterations", s.calibration.max_iterations, 1, 100000);
    c.finish();
  }
  r.finish();
  return s;
}

nlohmann::json ProjectiveCalibrationScenario::toJson() const {
  nlohmann::json m = nlohmann::json::array();
  for (const auto& p : markers) m.push_back({p.x(), p.y(), p.z()});
  nlohmann::json q = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) q.push_back(trials.base_q(i) / kDeg);
  return {{"name", name},
          {"description", description},
          {"seed", seed},
          {"arm", sim::toString(arm)},
          {"markers", m},
          {"trials",
           {{"base_q_deg", q},
            {"positions", trials.positions},
            {"step_deg", trials.step / kDeg},
            {"configurations", trials.configurations},
            {"configuration_range_deg", trials.configuration_range / kDeg}}},
          {"noise", {{"sigma_px", trials.sigma_px}}},
          {"validation", {{"configurations", validation_configurations}, {"range_deg", validation_range_deg}}},
          {"calibration", {{"max_iterations", calibration.max_iterations}}}};
}
}  // namespace uvs::experiments
