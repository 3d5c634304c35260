// uvs: one program, a subcommand per simulation.
// Exit codes: 0 success, 1 the simulation ran but missed its goal,
// 2 bad usage or bad input, 3 internal error.
#include <CLI/CLI.hpp>

#include "Command.h"
#include "HomographyCommand.h"
#include "IbvsCommand.h"
#include "PlanCommand.h"
#include "ProjectiveCommand.h"

int main(int argc, char** argv) {
  CLI::App app{"uvs: visual servoing for unified-model (perspective, fisheye, catadioptric) cameras"};
  app.set_version_flag("--version", "uvs " UVS_VERSION);
  app.require_subcommand(1);

  uvs::app::IbvsOptions ibvs;
  CLI::App* ibvs_cmd = uvs::app::setupIbvs(app, ibvs);
  uvs::app::PlanOptions plan;
  CLI::App* plan_cmd = uvs::app::setupPlan(app, plan);
  uvs::app::HomographyOptions homography;
  CLI::App* homography_cmd = uvs::app::setupHomography(app, homography);
  uvs::app::ProjectiveCommands projective;
  uvs::app::setupProjective(app, projective);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? uvs::app::kSuccess : uvs::app::kBadInput;
  }
  if (ibvs_cmd->parsed()) return uvs::app::runIbvs(ibvs);
  if (plan_cmd->parsed()) return uvs::app::runPlan(plan);
  if (homography_cmd->parsed()) return uvs::app::runHomography(homography);
  if (projective.calibrate_cmd->parsed()) return uvs::app::runProjectiveCalibrate(projective.calibrate);
  if (projective.servo_cmd->parsed()) return uvs::app::runProjectiveServo(projective.servo);
  if (projective.study_cmd->parsed()) return uvs::app::runProjectiveStudy(projective.study);
  return uvs::app::kBadInput;
}
