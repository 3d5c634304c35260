// uvs replay: recorded frames through the image loops' detector.
#include "Command.h"
#include "experiments/replay/Replay.h"
#include "uvs/common/Error.h"

namespace uvs::app {

namespace {

class ReplayCommand final : public Command {
 public:
  ReplayCommand() : Command(spec()) {}

 protected:
  void addOptions(CLI::App& cmd) override {
    cmd.add_option("--frames", frames_, "The frames to read (overrides the scenario's frames)");
  }

  int run() override {
    if (options().scenario.empty())
      throw common::InputError("a replay scenario is required (an image run's replay.json, or the schema in "
                       "src/experiments/replay/Replay.h)");
    experiments::ReplayScenario sc = experiments::ReplayScenario::fromJson(io::loadDocument(options().scenario), options().scenario);
    if (!frames_.empty()) sc.frames = frames_;
    if (dumped(sc.toJson())) return kSuccess;
    const experiments::ReplayOutcome outcome = experiments::replayFrames(sc);
    experiments::writeReplayRunFolder(options().out, sc, outcome);
    say("uvs replay: %d frames of %s, %s; detection %.3g ms a frame\n", outcome.frames, sc.frames.c_str(),
        outcome.complete ? "every point found in every frame" : outcome.problem.c_str(),
        1e3 * outcome.seconds_per_frame);
    say("uvs replay: run folder %s\n", options().out.c_str());
    return outcome.complete ? kSuccess : kGoalFailed;
  }

 private:
  static CommandSpec spec() {
    CommandSpec s{{"replay"},
                  "Recorded frames (a folder of numbered images or a video) through the detector of the image loops: "
                  "the features every frame gives, as a loop would measure them",
                  "none: a replay scenario is required (an image run's replay.json, or the schema in "
                  "src/experiments/replay/Replay.h)",
                  "runs/replay"};
    s.seeded = false;  // nothing is drawn
    return s;
  }
  std::string frames_;
};

}  // namespace

std::unique_ptr<Command> makeReplayCommand() { return std::make_unique<ReplayCommand>(); }

}  // namespace uvs::app
