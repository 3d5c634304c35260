// uvs bias: the centroid bias of dots through the scenario's camera, and its effect on the IBVS loop.
#include "Command.h"
#include "experiments/ibvs/BiasStudy.h"

namespace uvs::app {

namespace {

class BiasCommand final : public Command {
 public:
  BiasCommand() : Command(spec()) {}

 protected:
  int run() override {
    experiments::IbvsScenario sc = scenario(experiments::IbvsScenario::defaults(), experiments::IbvsScenario::fromJson);
    if (dumped(sc.toJson())) return kSuccess;
    sc.checkGeometry(options().source());
    const experiments::BiasStudyResult res = experiments::runBiasStudy(sc);
    experiments::writeBiasStudyFolder(options().out, sc, res);
    say("uvs bias: %s: dots at %.2f m across the %dx%d image (xi = %g)\n", sc.name.c_str(), res.range_m,
        sc.camera.width, sc.camera.height, sc.camera.xi);
    for (const experiments::BiasRadius& r : res.per_radius)
      say("uvs bias: radius %.3g m: detected centroid - projected centre up to %.3g px (outline centroid %.3g px)\n",
          r.radius_m, r.max_bias, r.max_area_bias);
    for (const auto& l : res.loops) {
      if (l.converged)
        say("uvs bias: loop, %s: converged, final pose error %.3g mm, %.3g deg\n", l.label.c_str(),
            1e3 * l.translation_error_m, l.rotation_error_deg);
      else
        say("uvs bias: loop, %s: %s\n", l.label.c_str(), l.failure.c_str());
    }
    if (res.lost > 0) say("uvs bias: %d grid dots not found (summary.json names them)\n", res.lost);
    say("uvs bias: run folder %s\n", options().out.c_str());
    return kSuccess;
  }

 private:
  static CommandSpec spec() {
    CommandSpec s{{"bias"},
                  "The centroid bias of round dots through the scenario's camera (a grid across the image, three dot "
                  "sizes, vpDot2 against the projected centre and the outline's centroid) and its effect on the "
                  "IBVS loop (desired image taught or projected)",
                  "uvs ibvs's embedded scenario",
                  "runs/bias"};
    s.seeded = true;
    return s;
  }
};

}  // namespace

std::unique_ptr<Command> makeBiasCommand() { return std::make_unique<BiasCommand>(); }

}  // namespace uvs::app
